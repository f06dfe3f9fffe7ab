// The physical camera of a scene: light, lens, exposure, sensor and motion during the shutter.
//
// Every section is optional (DESIGN §6): a scene without them renders ideally (no blur, no
// noise, reflectance mapped linearly to grey). Keys of each section are listed with their
// parsers below; unknown keys are rejected, out-of-range values throw
// Error("<file>", "<section>.<key>", "...").
//
// Scene YAML (all keys optional inside a present section; defaults in the structs):
//   light:  {illuminance_lux: 800, ambient_fraction: 0.2, photons_per_lm_s: 1.08e16,
//            point_lights: [{position_m: [0, 0, 0], intensity_cd: 500}]}
//   optics: {focal_length_mm: 25, f_number: 4, focus_distance_m: 3.0, pixel_pitch_um: 5.5,
//            psf: diffraction|gaussian|none, wavelength_nm: 550, psf_sigma_px: 0.7,
//            psf_radius_px: 8, vignetting: cos4|none, transmittance: 0.9, defocus: true}
//   exposure_us: 1000
//   sensor: {quantum_efficiency: 0.6, full_well_e: 13500, read_noise_e: 13,
//            dark_current_e_per_s: 125, dsnu_e: 2, prnu: 0.01, gain_dn_per_e: 0.075,
//            black_level_dn: 16, bit_depth: 10, output_bit_depth: 8, fixed_pattern_seed: 0}
//   motion: {shutter_us: <exposure_us>, time_samples: 16, rolling_shutter_line_us: 0,
//            velocity_m_per_s: [0, 0, 0], angular_velocity_deg_per_s: [0, 0, 0]}
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/rigid3d.h"

namespace ringsim {

// An isotropic point light in the camera frame.
struct PointLight {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // camera frame, m
  double intensity_cd = 500;                              // luminous intensity, cd (lm/sr), >= 0
};

// Light on the scene. The key light is a distant light at the camera (a ring light or a lamp
// beside the lens): a surface whose normal points at the camera receives
// illuminance_lux * (ambient_fraction + (1 - ambient_fraction) * cos(incidence)).
struct LightSettings {
  double illuminance_lux = 800;   // illuminance of a surface facing the camera, lx, >= 0
  double ambient_fraction = 0.2;  // share of illuminance_lux that arrives from all directions, [0, 1]
  // Photons per lumen-second (photons / (s m^2) per lux) of the light's spectrum, > 0.
  // 1.08e16 is daylight over 400-700 nm (1 klx of sunlight ~ 18 umol m^-2 s^-1 PPFD);
  // a 555 nm monochromatic source would give 4.09e15 (683 lm/W, 3.58e-19 J per photon).
  double photons_per_lm_s = 1.08e16;
  std::vector<PointLight> point_lights;  // added to the key light

  void Check(const std::string& file = "") const;
};

enum class PsfModel { kNone, kDiffraction, kGaussian };
enum class VignettingModel { kNone, kCos4 };

// The lens. The pinhole intrinsics (fx, fy) stay in the camera section; focal_length_mm and
// pixel_pitch_um give the physical aperture D = f / N and pixel area. fx should be close to
// focal_length_mm / pixel_pitch_um (the image distance v = f s / (s - f), over the pitch).
struct OpticsSettings {
  double focal_length_mm = 25;   // f, mm, > 0
  double f_number = 4;           // N = f / D, [0.5, 128]
  double focus_distance_m = 3.0; // s, object distance in focus, m, > focal length
  double pixel_pitch_um = 5.5;   // p, um, > 0
  PsfModel psf = PsfModel::kNone;
  double wavelength_nm = 550;    // lambda for the Airy PSF, nm, [200, 2000]
  double psf_sigma_px = 0.7;     // Gaussian PSF standard deviation, px, > 0 (psf: gaussian)
  int psf_radius_px = 8;         // PSF kernel half size, px, [1, 64]; energy beyond is dropped
  VignettingModel vignetting = VignettingModel::kCos4;
  double transmittance = 0.9;    // lens transmittance tau, (0, 1]
  bool defocus = true;           // sample the aperture (thin-lens depth of field)

  double aperture_diameter_m() const { return focal_length_mm * 1e-3 / f_number; }
  // Working f-number N_w = N v / f with v = f s / (s - f): the lens is extended to focus at s.
  double working_f_number() const;

  void Check(const std::string& file = "") const;
};

// EMVA 1288 linear sensor model (see render/sensor.h for the order of the steps).
struct SensorSettings {
  double quantum_efficiency = 0.6;    // eta, electrons per photon (fill factor included), (0, 1]
  double full_well_e = 13500;         // saturation capacity, e-, > 0
  double read_noise_e = 13;           // temporal dark noise sigma_d, e- rms, >= 0
  double dark_current_e_per_s = 125;  // mean dark current, e-/s, >= 0
  double dsnu_e = 2;                  // dark signal non-uniformity (fixed offset pattern), e- rms, >= 0
  double prnu = 0.01;                 // photo-response non-uniformity (fixed gain pattern), rms ratio, [0, 0.5]
  double gain_dn_per_e = 0.075;       // overall system gain K, DN / e-, > 0
  double black_level_dn = 16;         // offset added before quantisation, DN, >= 0
  int bit_depth = 10;                 // ADC resolution, bits, [1, 16]
  int output_bit_depth = 8;           // PNG depth, 8 or 16; ADC full scale maps to output full scale
  uint64_t fixed_pattern_seed = 0;    // seed of the DSNU/PRNU patterns: one camera unit, every frame

  void Check(const std::string& file = "") const;
};

// Motion during the shutter. The scene's cam_from_marker is the pose at mid-exposure; every
// marker moves with the constant camera-frame twist below, so at time t from mid-exposure
// cam_from_marker(t) = Exp(t * [w, v]) * cam_from_marker (rotation about the marker origin
// expressed in the camera frame: p(t) = R(w t) (p - c) + c + v t, c = marker origin).
struct MotionSettings {
  std::optional<double> shutter_us;     // time the shutter is open, us, > 0; default exposure_us
  int time_samples = 16;                // time strata per pixel sample set, [1, 1024]
  double rolling_shutter_line_us = 0;   // row r opens r * this later than row 0, us, >= 0
  Eigen::Vector3d velocity_m_per_s = Eigen::Vector3d::Zero();          // camera frame
  Eigen::Vector3d angular_velocity_deg_per_s = Eigen::Vector3d::Zero(); // camera frame

  bool IsStatic() const;
  void Check(const std::string& file = "") const;
};

// The marker pose at time t_s from mid-exposure under `motion`'s twist (above). The renderer
// poses each shutter instant with it, and a randomised scene measures its sheets' travel.
Rigid3d PoseAtTime(const Rigid3d& cam_from_marker_mid, const MotionSettings& motion, double t_s);

// The physical sections of a scene; each absent section is nullopt (ideal behaviour).
struct PhysicsSettings {
  std::optional<LightSettings> light;
  std::optional<OpticsSettings> optics;
  std::optional<SensorSettings> sensor;
  std::optional<MotionSettings> motion;
  std::optional<double> exposure_us;  // us, >= 0 (0 gives a dark frame)

  // Exposure used by radiometry and the sensor: exposure_us, else 1000 us.
  double exposure_or_default_us() const { return exposure_us.value_or(1000.0); }
  // Shutter interval for motion: motion.shutter_us, else the exposure.
  double shutter_us() const;
};

// Section parsers: `node` is the section's map (e.g. root.Child("sensor")).
// Keys absent from the node keep the value in `base`.
LightSettings ParseLightSection(const ConfigNode& node, const LightSettings& base = {});
OpticsSettings ParseOpticsSection(const ConfigNode& node, const OpticsSettings& base = {});
SensorSettings ParseSensorSection(const ConfigNode& node, const SensorSettings& base = {});
MotionSettings ParseMotionSection(const ConfigNode& node, const MotionSettings& base = {});
double ParseExposureUs(const ConfigNode& root);  // root.exposure_us

// The top-level keys this file parses ("light", "optics", "sensor", "exposure_us", "motion").
const std::vector<std::string>& PhysicsSceneKeys();
// Reads whichever of those keys `root` holds. A section the scene gives starts from the
// matching section of `defaults` (a camera preset's optics and sensor) and overrides it key by
// key, so `sensor: {}` means "this camera's sensor as it is". A section the scene does not
// give stays absent, whatever the preset holds: a scene without optics or sensor renders
// ideally (DESIGN §6) even on a preset camera.
PhysicsSettings ParsePhysicsSections(const ConfigNode& root,
                                     const PhysicsSettings& defaults = PhysicsSettings());

// A camera preset file's optional `optics:` and `sensor:` sections (configs/cameras/*.yaml).
PhysicsSettings LoadCameraPresetPhysics(const std::string& preset_path);

}  // namespace ringsim
