#include "scene/camera_model.h"

#include <cmath>
#include <sstream>

#include "core/error.h"

namespace ringsim {
namespace {

std::string Str(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

void Require(bool ok, const std::string& file, const std::string& key, const std::string& what) {
  if (!ok) throw Error(file, "camera_model." + key, what);
}

void RequireRange(double v, double lo, double hi, const std::string& file, const std::string& key) {
  Require(std::isfinite(v) && v >= lo && v <= hi, file, key,
          "must be in [" + Str(lo) + ", " + Str(hi) + "], got " + Str(v));
}

}  // namespace

void CameraModel::Check(const std::string& file) const {
  RequireRange(psf_sigma_px, 0, 10, file, "psf_sigma_px");
  RequireRange(psf_sigma_edge_px, 0, 10, file, "psf_sigma_edge_px");
  Require(std::isfinite(black_level_dn) && black_level_dn >= 0 && black_level_dn < 255, file,
          "black_level_dn", "must be in [0, 255), got " + Str(black_level_dn));
  Require(std::isfinite(white_level_dn) && white_level_dn > black_level_dn && white_level_dn <= 4096,
          file, "white_level_dn",
          "must be in (black_level_dn = " + Str(black_level_dn) + ", 4096], got " + Str(white_level_dn));
  RequireRange(gamma, 0.2, 5, file, "gamma");
  RequireRange(vignetting_k2, -1, 1, file, "vignetting_k2");
  RequireRange(vignetting_k4, -1, 1, file, "vignetting_k4");
  // The polynomial's minimum over [0, 1] is at an end or at r^2 = -k2 / (2 k4).
  double min_v = std::min(1.0, CameraModelVignetting(*this, 1.0));
  if (vignetting_k4 != 0) {
    const double r2 = -vignetting_k2 / (2 * vignetting_k4);
    if (r2 > 0 && r2 < 1) min_v = std::min(min_v, CameraModelVignetting(*this, std::sqrt(r2)));
  }
  Require(min_v > 0, file, "vignetting_k4",
          "1 + k2 r^2 + k4 r^4 must stay > 0 for r in [0, 1], its minimum is " + Str(min_v));
  RequireRange(read_noise_dn, 0, 64, file, "read_noise_dn");
  RequireRange(shot_noise_gain_dn, 0, 16, file, "shot_noise_gain_dn");
  RequireRange(noise_correlation_px, 0, 5, file, "noise_correlation_px");
  Require(std::isfinite(saturation_dn) && saturation_dn > black_level_dn && saturation_dn <= 255, file,
          "saturation_dn",
          "must be in (black_level_dn = " + Str(black_level_dn) + ", 255], got " + Str(saturation_dn));
  Require(jpeg_quality >= 0 && jpeg_quality <= 100, file, "jpeg_quality",
          "must be 0 (no JPEG) or in [1, 100], got " + std::to_string(jpeg_quality));
}

double CameraModelVignetting(const CameraModel& model, double r) {
  const double r2 = r * r;
  return 1 + model.vignetting_k2 * r2 + model.vignetting_k4 * r2 * r2;
}

CameraModel ParseCameraModelSection(const ConfigNode& node, const CameraModel& base) {
  if (!node.IsMap()) throw node.MakeError("", "expected a map of camera model keys");
  node.CheckKeys({"psf_sigma_px", "psf_sigma_edge_px", "black_level_dn", "white_level_dn", "gamma",
                  "vignetting_k2", "vignetting_k4", "read_noise_dn", "shot_noise_gain_dn",
                  "noise_correlation_px", "saturation_dn", "jpeg_quality"});
  CameraModel m = base;
  m.psf_sigma_px = node.Number("psf_sigma_px", base.psf_sigma_px);
  // Without its own value the edge blur follows the centre's (a uniform blur).
  m.psf_sigma_edge_px = node.Number("psf_sigma_edge_px", node.Has("psf_sigma_px")
                                                             ? m.psf_sigma_px
                                                             : base.psf_sigma_edge_px);
  m.black_level_dn = node.Number("black_level_dn", base.black_level_dn);
  m.white_level_dn = node.Number("white_level_dn", base.white_level_dn);
  m.gamma = node.Number("gamma", base.gamma);
  m.vignetting_k2 = node.Number("vignetting_k2", base.vignetting_k2);
  m.vignetting_k4 = node.Number("vignetting_k4", base.vignetting_k4);
  m.read_noise_dn = node.Number("read_noise_dn", base.read_noise_dn);
  m.shot_noise_gain_dn = node.Number("shot_noise_gain_dn", base.shot_noise_gain_dn);
  m.noise_correlation_px = node.Number("noise_correlation_px", base.noise_correlation_px);
  m.saturation_dn = node.Number("saturation_dn", base.saturation_dn);
  m.jpeg_quality = node.Integer("jpeg_quality", base.jpeg_quality);
  m.Check(node.file());
  return m;
}

CameraModel LoadCameraModelFile(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  if (!root.IsMap()) throw Error(path, "", "expected a map with a camera_model section");
  // `fit:` is what `ringsim camera fit` measured (provenance for people, not read back);
  // `board_shape:` is the photographed board's (scene/board_shape.h), read by `ringsim twin`.
  root.CheckKeys({"camera_model", "board_shape", "fit"});
  return ParseCameraModelSection(root.Child("camera_model"));
}

std::string CameraModelToYaml(const CameraModel& m) {
  std::ostringstream out;
  out << "camera_model:\n"
      << "  psf_sigma_px: " << Str(m.psf_sigma_px) << "\n"
      << "  psf_sigma_edge_px: " << Str(m.psf_sigma_edge_px) << "\n"
      << "  black_level_dn: " << Str(m.black_level_dn) << "\n"
      << "  white_level_dn: " << Str(m.white_level_dn) << "\n"
      << "  gamma: " << Str(m.gamma) << "\n"
      << "  vignetting_k2: " << Str(m.vignetting_k2) << "\n"
      << "  vignetting_k4: " << Str(m.vignetting_k4) << "\n"
      << "  read_noise_dn: " << Str(m.read_noise_dn) << "\n"
      << "  shot_noise_gain_dn: " << Str(m.shot_noise_gain_dn) << "\n"
      << "  noise_correlation_px: " << Str(m.noise_correlation_px) << "\n"
      << "  saturation_dn: " << Str(m.saturation_dn) << "\n"
      << "  jpeg_quality: " << m.jpeg_quality << "\n";
  return out.str();
}

}  // namespace ringsim
