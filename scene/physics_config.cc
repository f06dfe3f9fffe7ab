#include "scene/physics_config.h"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace ringsim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Str(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

void Require(bool ok, const std::string& file, const std::string& key, const std::string& what) {
  if (!ok) throw Error(file, key, what);
}

Eigen::Vector3d Vec3(const ConfigNode& node, const std::string& key, const Eigen::Vector3d& base) {
  const auto v = node.Numbers(key, 3, std::vector<double>{base.x(), base.y(), base.z()});
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

}  // namespace

// ---------------------------------------------------------------------------------------
void LightSettings::Check(const std::string& file) const {
  Require(std::isfinite(illuminance_lux) && illuminance_lux >= 0, file, "light.illuminance_lux",
          "must be >= 0, got " + Str(illuminance_lux));
  Require(ambient_fraction >= 0 && ambient_fraction <= 1, file, "light.ambient_fraction",
          "must be in [0, 1], got " + Str(ambient_fraction));
  Require(std::isfinite(photons_per_lm_s) && photons_per_lm_s > 0, file, "light.photons_per_lm_s",
          "must be > 0, got " + Str(photons_per_lm_s));
  for (size_t i = 0; i < point_lights.size(); ++i) {
    Require(point_lights[i].intensity_cd >= 0, file,
            "light.point_lights[" + std::to_string(i) + "].intensity_cd", "must be >= 0");
  }
}

double OpticsSettings::working_f_number() const {
  const double f_m = focal_length_mm * 1e-3;
  const double v_m = f_m * focus_distance_m / (focus_distance_m - f_m);
  return f_number * v_m / f_m;
}

void OpticsSettings::Check(const std::string& file) const {
  Require(focal_length_mm > 0 && focal_length_mm <= 1e4, file, "optics.focal_length_mm",
          "must be in (0, 10000], got " + Str(focal_length_mm));
  Require(f_number >= 0.5 && f_number <= 128, file, "optics.f_number",
          "must be in [0.5, 128] (0.5 is the physical limit of a lens in air), got " + Str(f_number));
  Require(focus_distance_m > focal_length_mm * 1e-3, file, "optics.focus_distance_m",
          "must be farther than the focal length (" + Str(focal_length_mm * 1e-3) + " m), got " +
              Str(focus_distance_m));
  Require(pixel_pitch_um > 0 && pixel_pitch_um <= 1000, file, "optics.pixel_pitch_um",
          "must be in (0, 1000], got " + Str(pixel_pitch_um));
  Require(wavelength_nm >= 200 && wavelength_nm <= 2000, file, "optics.wavelength_nm",
          "must be in [200, 2000], got " + Str(wavelength_nm));
  Require(psf_sigma_px > 0 && psf_sigma_px <= 64, file, "optics.psf_sigma_px",
          "must be in (0, 64], got " + Str(psf_sigma_px));
  Require(psf_radius_px >= 1 && psf_radius_px <= 64, file, "optics.psf_radius_px",
          "must be in [1, 64], got " + std::to_string(psf_radius_px));
  Require(transmittance > 0 && transmittance <= 1, file, "optics.transmittance",
          "must be in (0, 1], got " + Str(transmittance));
}

void SensorSettings::Check(const std::string& file) const {
  Require(quantum_efficiency > 0 && quantum_efficiency <= 1, file, "sensor.quantum_efficiency",
          "must be in (0, 1], got " + Str(quantum_efficiency));
  Require(full_well_e > 0 && std::isfinite(full_well_e), file, "sensor.full_well_e",
          "must be > 0, got " + Str(full_well_e));
  Require(read_noise_e >= 0, file, "sensor.read_noise_e", "must be >= 0, got " + Str(read_noise_e));
  Require(dark_current_e_per_s >= 0, file, "sensor.dark_current_e_per_s",
          "must be >= 0, got " + Str(dark_current_e_per_s));
  Require(dsnu_e >= 0, file, "sensor.dsnu_e", "must be >= 0, got " + Str(dsnu_e));
  Require(prnu >= 0 && prnu <= 0.5, file, "sensor.prnu", "must be in [0, 0.5], got " + Str(prnu));
  Require(gain_dn_per_e > 0 && std::isfinite(gain_dn_per_e), file, "sensor.gain_dn_per_e",
          "must be > 0, got " + Str(gain_dn_per_e));
  Require(bit_depth >= 1 && bit_depth <= 16, file, "sensor.bit_depth",
          "must be in [1, 16], got " + std::to_string(bit_depth));
  Require(output_bit_depth == 8 || output_bit_depth == 16, file, "sensor.output_bit_depth",
          "must be 8 or 16, got " + std::to_string(output_bit_depth));
  const double max_dn = std::ldexp(1.0, bit_depth) - 1;
  Require(black_level_dn >= 0 && black_level_dn < max_dn, file, "sensor.black_level_dn",
          "must be in [0, " + Str(max_dn) + ") for bit_depth " + std::to_string(bit_depth) +
              ", got " + Str(black_level_dn));
}

bool MotionSettings::IsStatic() const {
  return velocity_m_per_s.isZero(0) && angular_velocity_deg_per_s.isZero(0) &&
         rolling_shutter_line_us == 0;
}

Rigid3d PoseAtTime(const Rigid3d& cam_from_marker_mid, const MotionSettings& motion, double t_s) {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  const Eigen::Vector3d w = motion.angular_velocity_deg_per_s * kDegToRad * t_s;
  const double angle = w.norm();
  const Eigen::Quaterniond dq =
      angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle))
                : Eigen::Quaterniond::Identity();
  return Rigid3d(dq * cam_from_marker_mid.rotation,
                 cam_from_marker_mid.translation + motion.velocity_m_per_s * t_s);
}

void MotionSettings::Check(const std::string& file) const {
  if (shutter_us) {
    Require(*shutter_us > 0 && std::isfinite(*shutter_us), file, "motion.shutter_us",
            "must be > 0, got " + Str(*shutter_us));
  }
  Require(time_samples >= 1 && time_samples <= 1024, file, "motion.time_samples",
          "must be in [1, 1024], got " + std::to_string(time_samples));
  Require(rolling_shutter_line_us >= 0 && std::isfinite(rolling_shutter_line_us), file,
          "motion.rolling_shutter_line_us", "must be >= 0, got " + Str(rolling_shutter_line_us));
  Require(velocity_m_per_s.allFinite(), file, "motion.velocity_m_per_s", "must be finite");
  Require(angular_velocity_deg_per_s.allFinite(), file, "motion.angular_velocity_deg_per_s",
          "must be finite");
}

double PhysicsSettings::shutter_us() const {
  if (motion && motion->shutter_us) return *motion->shutter_us;
  return exposure_or_default_us();
}

// ---------------------------------------------------------------------------------------
LightSettings ParseLightSection(const ConfigNode& node, const LightSettings& base) {
  node.CheckKeys({"illuminance_lux", "ambient_fraction", "photons_per_lm_s", "point_lights"});
  LightSettings s = base;
  s.illuminance_lux = node.Number("illuminance_lux", base.illuminance_lux, 0);
  s.ambient_fraction = node.Number("ambient_fraction", base.ambient_fraction, 0, 1);
  s.photons_per_lm_s = node.Number("photons_per_lm_s", base.photons_per_lm_s, 0, kInf, true);
  if (auto lights = node.FindChild("point_lights")) {
    s.point_lights.clear();
    for (const ConfigNode& l : lights->Elements()) {
      l.CheckKeys({"position_m", "intensity_cd"});
      PointLight p;
      const auto pos = l.Numbers("position_m", 3);
      p.position_m = Eigen::Vector3d(pos[0], pos[1], pos[2]);
      p.intensity_cd = l.Number("intensity_cd", std::nullopt, 0);
      s.point_lights.push_back(p);
    }
  }
  s.Check(node.file());
  return s;
}

OpticsSettings ParseOpticsSection(const ConfigNode& node, const OpticsSettings& base) {
  node.CheckKeys({"focal_length_mm", "f_number", "focus_distance_m", "pixel_pitch_um", "psf",
                  "wavelength_nm", "psf_sigma_px", "psf_radius_px", "vignetting", "transmittance",
                  "defocus"});
  OpticsSettings s = base;
  s.focal_length_mm = node.Number("focal_length_mm", base.focal_length_mm, 0, 1e4, true);
  s.f_number = node.Number("f_number", base.f_number, 0.5, 128);
  s.focus_distance_m = node.Number("focus_distance_m", base.focus_distance_m, 0, kInf, true);
  s.pixel_pitch_um = node.Number("pixel_pitch_um", base.pixel_pitch_um, 0, 1000, true);
  const char* psf_names[] = {"none", "diffraction", "gaussian"};
  const std::string psf = node.Choice("psf", {"none", "diffraction", "gaussian"},
                                      std::string(psf_names[static_cast<int>(base.psf)]));
  s.psf = psf == "diffraction" ? PsfModel::kDiffraction
          : psf == "gaussian"  ? PsfModel::kGaussian
                               : PsfModel::kNone;
  s.wavelength_nm = node.Number("wavelength_nm", base.wavelength_nm, 200, 2000);
  s.psf_sigma_px = node.Number("psf_sigma_px", base.psf_sigma_px, 0, 64, true);
  s.psf_radius_px = node.Integer("psf_radius_px", base.psf_radius_px, 1, 64);
  const std::string vignetting =
      node.Choice("vignetting", {"cos4", "none"},
                  std::string(base.vignetting == VignettingModel::kCos4 ? "cos4" : "none"));
  s.vignetting = vignetting == "cos4" ? VignettingModel::kCos4 : VignettingModel::kNone;
  s.transmittance = node.Number("transmittance", base.transmittance, 0, 1, true);
  s.defocus = node.Boolean("defocus", base.defocus);
  s.Check(node.file());
  return s;
}

SensorSettings ParseSensorSection(const ConfigNode& node, const SensorSettings& base) {
  node.CheckKeys({"quantum_efficiency", "full_well_e", "read_noise_e", "dark_current_e_per_s",
                  "dsnu_e", "prnu", "gain_dn_per_e", "black_level_dn", "bit_depth",
                  "output_bit_depth", "fixed_pattern_seed"});
  SensorSettings s = base;
  s.quantum_efficiency = node.Number("quantum_efficiency", base.quantum_efficiency, 0, 1, true);
  s.full_well_e = node.Number("full_well_e", base.full_well_e, 0, kInf, true);
  s.read_noise_e = node.Number("read_noise_e", base.read_noise_e, 0);
  s.dark_current_e_per_s = node.Number("dark_current_e_per_s", base.dark_current_e_per_s, 0);
  s.dsnu_e = node.Number("dsnu_e", base.dsnu_e, 0);
  s.prnu = node.Number("prnu", base.prnu, 0, 0.5);
  s.gain_dn_per_e = node.Number("gain_dn_per_e", base.gain_dn_per_e, 0, kInf, true);
  s.bit_depth = node.Integer("bit_depth", base.bit_depth, 1, 16);
  s.output_bit_depth = node.Integer("output_bit_depth", base.output_bit_depth, 8, 16);
  if (s.output_bit_depth != 8 && s.output_bit_depth != 16) {
    throw node.MakeError("output_bit_depth",
                         "must be 8 or 16, got " + std::to_string(s.output_bit_depth));
  }
  s.black_level_dn = node.Number("black_level_dn", base.black_level_dn, 0);
  s.fixed_pattern_seed = static_cast<uint64_t>(
      node.Integer64("fixed_pattern_seed", static_cast<int64_t>(base.fixed_pattern_seed), 0));
  s.Check(node.file());
  return s;
}

MotionSettings ParseMotionSection(const ConfigNode& node, const MotionSettings& base) {
  node.CheckKeys({"shutter_us", "time_samples", "rolling_shutter_line_us", "velocity_m_per_s",
                  "angular_velocity_deg_per_s"});
  MotionSettings s = base;
  if (node.Has("shutter_us")) s.shutter_us = node.Number("shutter_us", std::nullopt, 0, kInf, true);
  s.time_samples = node.Integer("time_samples", base.time_samples, 1, 1024);
  s.rolling_shutter_line_us = node.Number("rolling_shutter_line_us", base.rolling_shutter_line_us, 0);
  s.velocity_m_per_s = Vec3(node, "velocity_m_per_s", base.velocity_m_per_s);
  s.angular_velocity_deg_per_s =
      Vec3(node, "angular_velocity_deg_per_s", base.angular_velocity_deg_per_s);
  s.Check(node.file());
  return s;
}

double ParseExposureUs(const ConfigNode& root) {
  return root.Number("exposure_us", std::nullopt, 0, 1e9);
}

const std::vector<std::string>& PhysicsSceneKeys() {
  static const std::vector<std::string> keys = {"light", "optics", "sensor", "exposure_us",
                                                "motion"};
  return keys;
}

PhysicsSettings ParsePhysicsSections(const ConfigNode& root, const PhysicsSettings& defaults) {
  PhysicsSettings out;  // a section the scene does not give stays absent (ideal)
  if (auto n = root.FindChild("light")) {
    out.light = ParseLightSection(*n, defaults.light.value_or(LightSettings()));
  }
  if (auto n = root.FindChild("optics")) {
    out.optics = ParseOpticsSection(*n, defaults.optics.value_or(OpticsSettings()));
  }
  if (auto n = root.FindChild("sensor")) {
    out.sensor = ParseSensorSection(*n, defaults.sensor.value_or(SensorSettings()));
  }
  if (auto n = root.FindChild("motion")) {
    out.motion = ParseMotionSection(*n, defaults.motion.value_or(MotionSettings()));
  }
  if (root.Has("exposure_us")) out.exposure_us = ParseExposureUs(root);
  if (out.exposure_us && out.motion && out.motion->shutter_us &&
      *out.motion->shutter_us < *out.exposure_us) {
    throw root.MakeError("motion.shutter_us",
                         "must be >= exposure_us (" + Str(*out.exposure_us) + " us): light is "
                         "only collected while the shutter is open");
  }
  return out;
}

PhysicsSettings LoadCameraPresetPhysics(const std::string& preset_path) {
  const ConfigNode root = ConfigNode::LoadFile(preset_path);
  PhysicsSettings out;
  if (auto n = root.FindChild("optics")) out.optics = ParseOpticsSection(*n);
  if (auto n = root.FindChild("sensor")) out.sensor = ParseSensorSection(*n);
  return out;
}

}  // namespace ringsim
