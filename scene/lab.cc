#include "scene/lab.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "scene/arm.h"
#include "scene/camera_model.h"

namespace ringsim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The printed marker of MakePrintedMarker.
class PrintedMarker : public MarkerModel {
 public:
  PrintedMarker(std::shared_ptr<const MarkerModel> base, double scale, std::optional<LabSheet> sheet,
                const Eigen::Vector3d& camera_in_marker_m)
      : base_(std::move(base)), scale_(scale), sheet_(std::move(sheet)), camera_(camera_in_marker_m) {}

  std::string family() const override { return base_->family(); }
  int id() const override { return base_->id(); }
  double size_m() const override { return base_->size_m() * scale_; }
  std::string variant() const override { return base_->variant(); }
  Eigen::Vector2d HalfExtent_m() const override { return base_->HalfExtent_m() * scale_; }

  bool IsInk(const Eigen::Vector2d& p) const override {
    Eigen::Vector2d q = p;
    if (sheet_ && camera_.z() > 0) {
      // Three fixed-point steps: h changes by under 1e-3 of itself per step for sheets a few
      // mm from flat seen from >= 0.3 m (|dh/dq| |p - c| / c_z << 1).
      const Eigen::Vector2d half = HalfExtent_m();
      for (int i = 0; i < 3; ++i) {
        const double h = SheetHeight(*sheet_, half, q);
        q = p - h / camera_.z() * (p - camera_.head<2>());
      }
    }
    return base_->IsInk(q / scale_);
  }

  std::vector<NamedPoint3d> Keypoints() const override {
    std::vector<NamedPoint3d> points = base_->Keypoints();
    const Eigen::Vector2d half = HalfExtent_m();
    for (NamedPoint3d& point : points) {
      point.marker_m.head<2>() *= scale_;
      if (sheet_) point.marker_m.z() += SheetHeight(*sheet_, half, point.marker_m.head<2>());
    }
    return points;
  }

  std::string SvgInk_mm() const override { return base_->SvgInk_mm(); }

 private:
  std::shared_ptr<const MarkerModel> base_;
  double scale_;
  std::optional<LabSheet> sheet_;
  Eigen::Vector3d camera_;
};

Eigen::Vector3d UniformDirection(Rng* rng) {
  for (;;) {
    const Eigen::Vector3d v(rng->Normal(), rng->Normal(), rng->Normal());
    if (v.norm() > 1e-6) return v.normalized();
  }
}

LabPoseScatter ParsePoseScatter(const ConfigNode& n) {
  n.CheckKeys({"translation_sigma_mm", "rotation_sigma_deg"});
  LabPoseScatter p;
  p.translation_sigma_mm = n.Number("translation_sigma_mm", 0.0, 0, 100);
  p.rotation_sigma_deg = n.Number("rotation_sigma_deg", 0.0, 0, 10);
  return p;
}

// The sources drawn afresh per frame: repeatability, vibration, focus_drift, temporal_noise.
void ParseFrameSources(const ConfigNode& node, LabOptions* lab) {
  if (auto n = node.FindChild("repeatability")) lab->repeatability = ParsePoseScatter(*n);
  if (auto n = node.FindChild("vibration")) lab->vibration = ParsePoseScatter(*n);
  if (auto n = node.FindChild("focus_drift")) {
    n->CheckKeys({"image_shift_sigma_um"});
    lab->focus_drift = LabFocusDrift{n->Number("image_shift_sigma_um", std::nullopt, 0, 1000)};
  }
  if (auto n = node.FindChild("temporal_noise")) {
    n->CheckKeys({"sigma_dn"});
    lab->temporal_noise = LabTemporalNoise{n->Number("sigma_dn", std::nullopt, 0, 50)};
  }
}

}  // namespace

const std::vector<std::string>& LabSourceNames() {
  static const std::vector<std::string> names = {"calibration", "print_scale", "sheet", "illumination",
                                                 "vignetting", "hand_eye", "jpeg", "repeatability",
                                                 "vibration", "focus_drift", "temporal_noise"};
  return names;
}

bool LabOptions::Any() const { return !On().empty(); }

std::vector<std::string> LabOptions::On() const {
  std::vector<std::string> on;
  if (calibration) on.push_back("calibration");
  if (print_scale) on.push_back("print_scale");
  if (sheet) on.push_back("sheet");
  if (illumination) on.push_back("illumination");
  if (vignetting) on.push_back("vignetting");
  if (hand_eye) on.push_back("hand_eye");
  if (jpeg) on.push_back("jpeg");
  if (repeatability) on.push_back("repeatability");
  if (vibration) on.push_back("vibration");
  if (focus_drift) on.push_back("focus_drift");
  if (temporal_noise) on.push_back("temporal_noise");
  return on;
}

LabOptions LabOptions::Only(const std::vector<std::string>& keep) const {
  LabOptions out;
  if (Contains(keep, "calibration")) out.calibration = calibration;
  if (Contains(keep, "print_scale")) out.print_scale = print_scale;
  if (Contains(keep, "sheet")) out.sheet = sheet;
  if (Contains(keep, "illumination")) out.illumination = illumination;
  if (Contains(keep, "vignetting")) out.vignetting = vignetting;
  if (Contains(keep, "hand_eye")) out.hand_eye = hand_eye;
  if (Contains(keep, "jpeg")) out.jpeg = jpeg;
  if (Contains(keep, "repeatability")) out.repeatability = repeatability;
  if (Contains(keep, "vibration")) out.vibration = vibration;
  if (Contains(keep, "focus_drift")) out.focus_drift = focus_drift;
  if (Contains(keep, "temporal_noise")) out.temporal_noise = temporal_noise;
  return out;
}

LabOptions ParseLabSection(const ConfigNode& given) {
  ConfigNode node = given;
  if (given.IsScalar()) {
    // A file holding `lab:`; its own keys are then named in its messages.
    const std::string file = ResolvePath(given.file(), given.yaml().as<std::string>());
    const ConfigNode root = ConfigNode::LoadFile(file);
    root.CheckKeys({"lab"});
    node = root.Child("lab");
  }
  if (!node.IsMap()) throw Error(node.file(), node.key_path(), "expected a map of error sources or a file name");
  node.CheckKeys(LabSourceNames());
  LabOptions lab;
  const double inf = std::numeric_limits<double>::infinity();
  if (auto n = node.FindChild("calibration")) {
    n->CheckKeys({"views", "squares", "board_fraction", "distance_m", "max_tilt_deg", "fix_k3", "seed"});
    LabCalibration c;
    c.views = n->Integer("views", c.views, 3, 200);
    if (n->Has("squares")) {
      const auto sq = n->Numbers("squares", 2);
      for (double v : sq) {
        if (!(v >= 3 && v <= 40 && v == std::floor(v))) throw n->MakeError("squares", "expected two integers in [3, 40]");
      }
      if (sq[0] == sq[1]) throw n->MakeError("squares", "must differ (a square board's orientation is ambiguous)");
      c.squares_x = static_cast<int>(sq[0]);
      c.squares_y = static_cast<int>(sq[1]);
    }
    c.board_fraction = n->Number("board_fraction", c.board_fraction, 0, 1, true);
    c.distance_m = n->Number("distance_m", c.distance_m, 0, 1e3);
    c.max_tilt_deg = n->Number("max_tilt_deg", c.max_tilt_deg, 0, 60);
    c.fix_k3 = n->Boolean("fix_k3", c.fix_k3);
    c.seed = static_cast<uint64_t>(n->Integer64("seed", 1, 0));
    lab.calibration = c;
  }
  if (auto n = node.FindChild("print_scale")) {
    n->CheckKeys({"error"});
    LabPrintScale p;
    p.error = n->Number("error", std::nullopt, -0.5, 0.5);
    if (std::abs(p.error) >= 0.5) throw n->MakeError("error", "must lie in (-0.5, 0.5)");
    lab.print_scale = p;
  }
  if (auto n = node.FindChild("sheet")) {
    n->CheckKeys({"bow_mm", "bow_axis_deg", "wave_amplitude_mm", "wave_period_mm"});
    LabSheet s;
    s.bow_mm = n->Number("bow_mm", 0.0, -50, 50);
    s.bow_axis_deg = n->Number("bow_axis_deg", 0.0, -360, 360);
    s.wave_amplitude_mm = n->Number("wave_amplitude_mm", 0.0, 0, 50);
    s.wave_period_mm = n->Number("wave_period_mm", s.wave_period_mm, 0, 1e4, true);
    lab.sheet = s;
  }
  if (auto n = node.FindChild("illumination")) {
    n->CheckKeys({"gradient", "angle_deg"});
    LabIllumination l;
    l.gradient = n->Number("gradient", std::nullopt, -0.9, 0.9);
    l.angle_deg = n->Number("angle_deg", 0.0, -360, 360);
    lab.illumination = l;
  }
  if (auto n = node.FindChild("vignetting")) {
    n->CheckKeys({"k2", "k4"});
    LabVignetting v;
    v.k2 = n->Number("k2", 0.0, -1, 1);
    v.k4 = n->Number("k4", 0.0, -1, 1);
    if (!(1 + v.k2 + v.k4 > 0)) throw n->MakeError("k4", "1 + k2 + k4 must be > 0 (light at the corner)");
    lab.vignetting = v;
  }
  if (auto n = node.FindChild("hand_eye")) {
    n->CheckKeys({"translation_mm", "rotation_deg", "seed"});
    LabHandEye h;
    h.translation_mm = n->Number("translation_mm", 0.0, 0, inf);
    h.rotation_deg = n->Number("rotation_deg", 0.0, 0, 10);
    h.seed = static_cast<uint64_t>(n->Integer64("seed", 1, 0));
    lab.hand_eye = h;
  }
  if (auto n = node.FindChild("jpeg")) {
    n->CheckKeys({"quality"});
    LabJpeg j;
    j.quality = n->Integer("quality", std::nullopt, 1, 100);
    lab.jpeg = j;
  }
  ParseFrameSources(node, &lab);
  return lab;
}

nlohmann::json LabToJson(const LabOptions& lab) {
  nlohmann::json j = nlohmann::json::object();
  if (const auto& c = lab.calibration) {
    j["calibration"] = {{"views", c->views}, {"squares", {c->squares_x, c->squares_y}},
                        {"board_fraction", c->board_fraction}, {"distance_m", c->distance_m},
                        {"max_tilt_deg", c->max_tilt_deg}, {"fix_k3", c->fix_k3}, {"seed", c->seed}};
  }
  if (lab.print_scale) j["print_scale"] = {{"error", lab.print_scale->error}};
  if (const auto& s = lab.sheet) {
    j["sheet"] = {{"bow_mm", s->bow_mm}, {"bow_axis_deg", s->bow_axis_deg},
                  {"wave_amplitude_mm", s->wave_amplitude_mm}, {"wave_period_mm", s->wave_period_mm}};
  }
  if (lab.illumination) {
    j["illumination"] = {{"gradient", lab.illumination->gradient}, {"angle_deg", lab.illumination->angle_deg}};
  }
  if (lab.vignetting) j["vignetting"] = {{"k2", lab.vignetting->k2}, {"k4", lab.vignetting->k4}};
  if (const auto& h = lab.hand_eye) {
    j["hand_eye"] = {{"translation_mm", h->translation_mm}, {"rotation_deg", h->rotation_deg}, {"seed", h->seed}};
  }
  if (lab.jpeg) j["jpeg"] = {{"quality", lab.jpeg->quality}};
  auto scatter = [](const LabPoseScatter& p) {
    return nlohmann::json{{"translation_sigma_mm", p.translation_sigma_mm}, {"rotation_sigma_deg", p.rotation_sigma_deg}};
  };
  if (lab.repeatability) j["repeatability"] = scatter(*lab.repeatability);
  if (lab.vibration) j["vibration"] = scatter(*lab.vibration);
  if (lab.focus_drift) j["focus_drift"] = {{"image_shift_sigma_um", lab.focus_drift->image_shift_sigma_um}};
  if (lab.temporal_noise) j["temporal_noise"] = {{"sigma_dn", lab.temporal_noise->sigma_dn}};
  return j;
}

double SheetHeight(const LabSheet& sheet, const Eigen::Vector2d& half_extent_m, const Eigen::Vector2d& p) {
  const double a = sheet.bow_axis_deg * kDegToRad;
  // Sheet coordinates turned so that the bow's axis is y'.
  const double x = std::cos(a) * p.x() + std::sin(a) * p.y();
  const double y = -std::sin(a) * p.x() + std::cos(a) * p.y();
  const double hx = std::abs(std::cos(a)) * half_extent_m.x() + std::abs(std::sin(a)) * half_extent_m.y();
  const double u = hx > 0 ? x / hx : 0;
  return 1e-3 * (sheet.bow_mm * (1 - u * u) +
                 sheet.wave_amplitude_mm * std::sin(2 * M_PI * y / (sheet.wave_period_mm * 1e-3)));
}

std::shared_ptr<const MarkerModel> MakePrintedMarker(std::shared_ptr<const MarkerModel> base,
                                                     const std::optional<LabPrintScale>& scale,
                                                     const std::optional<LabSheet>& sheet,
                                                     const Eigen::Vector3d& camera_in_marker_m) {
  if (!scale && !sheet) return base;
  return std::make_shared<PrintedMarker>(std::move(base), scale ? 1 + scale->error : 1.0, sheet,
                                         camera_in_marker_m);
}

double LabLightFactor(const std::optional<LabIllumination>& illumination,
                      const std::optional<LabVignetting>& vignetting, const CameraIntrinsics& camera,
                      double x, double y) {
  double f = 1;
  if (illumination) {
    const double a = illumination->angle_deg * kDegToRad;
    const double u = (x - camera.cx) / (0.5 * camera.width), v = (y - camera.cy) / (0.5 * camera.height);
    f *= std::max(0.0, 1 + illumination->gradient * (u * std::cos(a) + v * std::sin(a)));
  }
  if (vignetting) {
    // The fitted camera model's radial fall-off (scene/camera_model.h), reused.
    CameraModel model;
    model.vignetting_k2 = vignetting->k2;
    model.vignetting_k4 = vignetting->k4;
    const double r = std::hypot(x - camera.cx, y - camera.cy) / (0.5 * std::hypot(camera.width, camera.height));
    f *= std::max(0.0, CameraModelVignetting(model, r));
  }
  return f;
}

void ApplyLabLight(const std::optional<LabIllumination>& illumination,
                   const std::optional<LabVignetting>& vignetting, const CameraIntrinsics& camera,
                   ImageF* radiance) {
  if (!illumination && !vignetting) return;
  for (int y = 0; y < radiance->height(); ++y) {
    float* row = radiance->row(y);
    for (int x = 0; x < radiance->width(); ++x) {
      row[x] = static_cast<float>(row[x] * LabLightFactor(illumination, vignetting, camera, x, y));
    }
  }
}

Rigid3d HandEyeError(const LabHandEye& hand_eye) {
  Rng rng(DeriveSeed(hand_eye.seed, 0x68616e64ull));  // "hand"
  const Eigen::Vector3d t = UniformDirection(&rng) * hand_eye.translation_mm * 1e-3;
  const Eigen::Vector3d axis = UniformDirection(&rng);
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(hand_eye.rotation_deg * kDegToRad, axis)), t);
}

Rigid3d DrawPoseScatter(const LabPoseScatter& scatter, uint64_t seed) {
  Rng rng(seed);
  // The arm's own repeatability draw: three translation, then three rotation-vector normals.
  return DrawRepeatabilityError({scatter.translation_sigma_mm, scatter.rotation_sigma_deg}, rng);
}

Rigid3d LabFrameMotion(const LabOptions& lab, uint64_t frame_seed, const Rigid3d& cam_from_board) {
  Rigid3d motion;
  if (lab.repeatability) {
    const Rigid3d d = DrawPoseScatter(*lab.repeatability, DeriveSeed(frame_seed, 0x726570ull));  // "rep"
    const Rigid3d moved(cam_from_board.rotation * d.rotation, cam_from_board.translation + d.translation);
    motion = moved * cam_from_board.Inverse();
  }
  if (lab.vibration) {
    motion = DrawPoseScatter(*lab.vibration, DeriveSeed(frame_seed, 0x766962ull)) * motion;  // "vib"
  }
  return motion;
}

double DriftedFocusDistance(const LabFocusDrift& drift, double focal_length_mm, double focus_distance_m,
                            uint64_t frame_seed) {
  Rng rng(DeriveSeed(frame_seed, 0x666f63ull));  // "foc"
  const double f = focal_length_mm * 1e-3, s = focus_distance_m;
  const double v = f * s / (s - f) + rng.Normal(0, drift.image_shift_sigma_um * 1e-6);
  return v > f ? f * v / (v - f) : s;
}

ImageU8 AddTemporalNoise(const ImageU8& image, const LabTemporalNoise& noise, uint64_t frame_seed) {
  Rng rng(DeriveSeed(frame_seed, 0x746e6full));  // "tno"
  ImageU8 out = image;
  for (size_t i = 0; i < out.size(); ++i) {
    const double v = std::round(out.data()[i] + rng.Normal(0, noise.sigma_dn));
    out.data()[i] = static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
  }
  return out;
}

}  // namespace ringsim
