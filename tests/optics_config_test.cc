// The light/optics/sensor/exposure/motion sections: defaults, overrides, and bad values that
// must fail with one clear line naming the file and the key.
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "scene/physics_config.h"

namespace ringsim {
namespace {

PhysicsSettings Parse(const std::string& yaml, const PhysicsSettings& defaults = {}) {
  return ParsePhysicsSections(ConfigNode::FromString(yaml, "bad_scene.yaml"), defaults);
}

// Parsing `yaml` throws an Error whose message names the file, the key and contains `what`.
void ExpectError(const std::string& yaml, const std::string& key, const std::string& what) {
  try {
    Parse(yaml);
    ADD_FAILURE() << "no error for: " << yaml;
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("bad_scene.yaml"), std::string::npos) << message;
    EXPECT_NE(message.find(key), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
  }
}

TEST(OpticsConfig, AbsentSectionsStayIdeal) {
  const PhysicsSettings p = Parse("render: {samples_per_pixel: 4}\n");
  EXPECT_FALSE(p.light);
  EXPECT_FALSE(p.optics);
  EXPECT_FALSE(p.sensor);
  EXPECT_FALSE(p.motion);
  EXPECT_FALSE(p.exposure_us);
}

TEST(OpticsConfig, ReadsTheIssueExample) {
  const PhysicsSettings p = Parse(R"(
light:  {illuminance_lux: 800, ambient_fraction: 0.2}
optics: {focal_length_mm: 25, f_number: 4, focus_distance_m: 3.0, pixel_pitch_um: 5.5,
         psf: diffraction, vignetting: cos4}
exposure_us: 1000
sensor: {quantum_efficiency: 0.6, full_well_e: 13500, read_noise_e: 13, dark_current_e_per_s: 125,
         dsnu_e: 2, prnu: 0.01, gain_dn_per_e: 0.3, black_level_dn: 16, bit_depth: 12,
         output_bit_depth: 8}
motion: {shutter_us: 1000, time_samples: 16, rolling_shutter_line_us: 0}
)");
  ASSERT_TRUE(p.light && p.optics && p.sensor && p.motion && p.exposure_us);
  EXPECT_EQ(p.light->illuminance_lux, 800);
  EXPECT_EQ(p.optics->psf, PsfModel::kDiffraction);
  EXPECT_EQ(p.optics->vignetting, VignettingModel::kCos4);
  EXPECT_EQ(p.sensor->bit_depth, 12);
  EXPECT_EQ(p.sensor->gain_dn_per_e, 0.3);
  EXPECT_EQ(*p.exposure_us, 1000);
  EXPECT_EQ(p.shutter_us(), 1000);
  EXPECT_TRUE(p.motion->IsStatic());
  // 25 mm focused at 3 m: the lens sits v = 25.21 mm from the sensor, N_w = 4 * 1.0084.
  EXPECT_NEAR(p.optics->working_f_number(), 4.0 * 3.0 / (3.0 - 0.025), 1e-12);
}

TEST(OpticsConfig, SceneKeysOverridePresetKeyByKey) {
  PhysicsSettings preset;
  preset.sensor = SensorSettings();
  preset.sensor->full_well_e = 20000;
  preset.sensor->bit_depth = 12;
  const PhysicsSettings p = Parse("sensor: {bit_depth: 8}\n", preset);
  ASSERT_TRUE(p.sensor);
  EXPECT_EQ(p.sensor->bit_depth, 8);
  EXPECT_EQ(p.sensor->full_well_e, 20000);  // kept from the preset
  const PhysicsSettings q = Parse("exposure_us: 10\n", preset);
  EXPECT_EQ(q.sensor->bit_depth, 12);
}

TEST(OpticsConfig, BadValuesNameFileAndKey) {
  ExpectError("exposure_us: -5\n", "exposure_us", ">= 0");
  ExpectError("exposure_us: fast\n", "exposure_us", "expected a number");
  ExpectError("optics: {f_number: 0.4}\n", "optics.f_number", ">= 0.5");
  ExpectError("optics: {psf: airy}\n", "optics.psf", "airy");
  ExpectError("optics: {vignetting: cos3}\n", "optics.vignetting", "cos3");
  ExpectError("optics: {focal_length_mm: 25, focus_distance_m: 0.02}\n", "optics.focus_distance_m",
              "farther than the focal length");
  ExpectError("optics: {fnumber: 4}\n", "optics.fnumber", "unknown key");
  ExpectError("sensor: {bit_depth: 0}\n", "sensor.bit_depth", ">= 1");
  ExpectError("sensor: {bit_depth: 17}\n", "sensor.bit_depth", "<= 16");
  ExpectError("sensor: {output_bit_depth: 12}\n", "sensor.output_bit_depth", "8 or 16");
  ExpectError("sensor: {quantum_efficiency: 1.5}\n", "sensor.quantum_efficiency", "<= 1");
  ExpectError("sensor: {gain_dn_per_e: 0}\n", "sensor.gain_dn_per_e", "> 0");
  ExpectError("sensor: {bit_depth: 8, black_level_dn: 300}\n", "sensor.black_level_dn", "[0, 255)");
  ExpectError("light: {illuminance_lux: -1}\n", "light.illuminance_lux", ">= 0");
  ExpectError("light: {ambient_fraction: 2}\n", "light.ambient_fraction", "<= 1");
  ExpectError("light: {point_lights: [{position_m: [0, 0], intensity_cd: 5}]}\n",
              "light.point_lights[0].position_m", "3");
  ExpectError("motion: {time_samples: 0}\n", "motion.time_samples", ">= 1");
  ExpectError("motion: {shutter_us: -1}\n", "motion.shutter_us", "> 0");
  ExpectError("exposure_us: 2000\nmotion: {shutter_us: 1000}\n", "motion.shutter_us",
              "exposure_us");
}

}  // namespace
}  // namespace ringsim
