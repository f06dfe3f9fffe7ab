// The light/optics/sensor/exposure/motion sections: defaults, overrides, and bad values that
// must fail with one clear line naming the file and the key.
#include <gtest/gtest.h>

#include <string>

#include <fstream>

#include "core/camera_io.h"
#include "core/error.h"
#include "scene/physics_config.h"
#include "scene/scene.h"
#include "tests/test_util.h"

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
  // A section the scene leaves out stays ideal even when the preset has one.
  const PhysicsSettings q = Parse("exposure_us: 10\n", preset);
  EXPECT_FALSE(q.sensor);
  const PhysicsSettings r = Parse("sensor: {}\n", preset);
  ASSERT_TRUE(r.sensor);
  EXPECT_EQ(r.sensor->bit_depth, 12);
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

// The paper's three cameras: optics and sensor present, consistent with the intrinsics
// (fx = image distance / pitch = f s / ((s - f) p)) and with the ADC range.
TEST(OpticsConfig, CameraPresetsCarryConsistentOpticsAndSensor) {
  for (const char* name : {"ts4mcl_180m_25mm", "jhsm130bs_1280x1024", "jhsm130bs_640x480"}) {
    const std::string path = testing::SourcePath(std::string("configs/cameras/") + name + ".yaml");
    const PhysicsSettings p = LoadCameraPresetPhysics(path);
    ASSERT_TRUE(p.optics && p.sensor) << name;
    const CameraIntrinsics cam = LoadCameraFile(path);  // still reads as a camera file
    const double f = p.optics->focal_length_mm * 1e-3, s = p.optics->focus_distance_m;
    const double fx_expected = f * s / (s - f) / (p.optics->pixel_pitch_um * 1e-6);
    EXPECT_NEAR(cam.fx / fx_expected, 1.0, 0.01) << name;
    const double full_well_dn = p.sensor->black_level_dn + p.sensor->gain_dn_per_e * p.sensor->full_well_e;
    const double max_dn = std::ldexp(1.0, p.sensor->bit_depth) - 1;
    EXPECT_LE(full_well_dn, max_dn) << name << ": the ADC would clip before the well";
    EXPECT_GT(full_well_dn, 0.8 * max_dn) << name << ": most of the ADC range unused";
  }
}

std::string WriteScene(const std::string& dir, const std::string& body) {
  const std::string path = dir + "/scene.yaml";
  std::ofstream(path) << "camera: {preset: ts4mcl_180m_25mm}\n"
                         "markers:\n"
                         "  - {family: ring, id: 0, size_mm: 90,\n"
                         "     cam_from_marker: {rvec_rad: [3.14159265, 0, 0], translation_m: [0, 0, 2]}}\n"
                      << body;
  return path;
}

TEST(OpticsConfig, SceneLoaderReadsSectionsOverThePreset) {
  const std::string dir = testing::MakeTempDir("optics_scene");
  const std::string presets = testing::SourcePath("configs/cameras");
  const Scene ideal = LoadSceneFile(WriteScene(dir, ""), presets);
  EXPECT_FALSE(ideal.physics.optics);
  EXPECT_FALSE(ideal.physics.sensor);
  const Scene physical = LoadSceneFile(
      WriteScene(dir, "exposure_us: 2500\noptics: {f_number: 8}\nsensor: {}\n"
                      "light: {illuminance_lux: 1500}\nmotion: {time_samples: 4}\n"),
      presets);
  ASSERT_TRUE(physical.physics.optics && physical.physics.sensor && physical.physics.light &&
              physical.physics.motion);
  EXPECT_EQ(physical.physics.optics->f_number, 8);           // scene
  EXPECT_EQ(physical.physics.optics->pixel_pitch_um, 5.5);   // preset
  EXPECT_EQ(physical.physics.sensor->gain_dn_per_e, 0.075);  // preset
  EXPECT_EQ(*physical.physics.exposure_us, 2500);
  try {
    LoadSceneFile(WriteScene(dir, "sensor: {bit_depth: 0}\n"), presets);
    ADD_FAILURE() << "bit_depth 0 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.yaml:sensor.bit_depth"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ringsim
