#include "scene/randomize.h"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include <Eigen/Geometry>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/rng.h"
#include "scene/gltf_scene.h"
#include "scene/image_texture.h"
#include "scene/scene.h"

namespace ringsim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180;
constexpr uint64_t kRandomizeStream = 0x72616e64ull;  // "rand": apart from the renderer's streams
constexpr double kLightDistanceM = 10;                // the drawn key light's distance
constexpr int kInViewGrid = 16;                       // InViewFraction's grid per side
constexpr int kBoundaryPointsPerSide = 8;             // the projected sheet's hull
constexpr double kNearM = 0.01;                       // sheet corners must lie beyond this z
constexpr double kBackgroundGapM = 0.05;              // markers stay this far in front of it
constexpr double kBackgroundMargin = 1.1;             // the quad's size over the view's
constexpr int kDistractorAttempts = 100;              // draws before a distractor is dropped

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// A number, [lo, hi] or {log_uniform: [lo, hi]}, each bound in [min, max].
RandomRange ParseRange(const ConfigNode& parent, const std::string& key, double min, double max) {
  const ConfigNode node = parent.Child(key);
  RandomRange r;
  auto check = [&](double v) {
    if (!std::isfinite(v) || v < min || v > max) {
      throw parent.MakeError(key, "expected values in [" + FormatNumber(min) + ", " + FormatNumber(max) +
                                      "], got " + FormatNumber(v));
    }
  };
  if (node.IsMap()) {
    node.CheckKeys({"log_uniform"});
    const auto b = node.Numbers("log_uniform", 2);
    r = {b[0], b[1], true};
    if (!(b[0] > 0)) throw node.MakeError("log_uniform", "needs bounds > 0");
  } else if (node.IsSequence()) {
    const auto b = parent.Numbers(key, 2);
    r = {b[0], b[1], false};
  } else {
    const double v = parent.Number(key);
    r = {v, v, false};
  }
  check(r.lo);
  check(r.hi);
  if (r.lo > r.hi) throw parent.MakeError(key, "expected [lo, hi] with lo <= hi");
  return r;
}

double Draw(const RandomRange& r, Rng& rng) {
  if (r.lo == r.hi) return r.lo;
  if (r.log_uniform) return std::exp(rng.Uniform(std::log(r.lo), std::log(r.hi)));
  return rng.Uniform(r.lo, r.hi);
}

Eigen::Vector3d UniformOnSphere(Rng& rng) {
  const double z = rng.Uniform(-1, 1), phi = rng.Uniform(0, 2 * kPi);
  const double s = std::sqrt(std::max(0.0, 1 - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

// Convex hull (Andrew's monotone chain), counter-clockwise in pixel coordinates.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// Separating axis test of two convex polygons, with a gap: true when they come closer
// than gap_px along every edge normal (they overlap, or nearly).
bool TooClose(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b, double gap_px) {
  for (const auto* poly : {&a, &b}) {
    for (size_t i = 0; i < poly->size(); ++i) {
      const Eigen::Vector2d e = (*poly)[(i + 1) % poly->size()] - (*poly)[i];
      if (e.norm() == 0) continue;
      const Eigen::Vector2d n = Eigen::Vector2d(-e.y(), e.x()).normalized();
      double a_lo = 1e300, a_hi = -1e300, b_lo = 1e300, b_hi = -1e300;
      for (const auto& p : a) {
        a_lo = std::min(a_lo, n.dot(p));
        a_hi = std::max(a_hi, n.dot(p));
      }
      for (const auto& p : b) {
        b_lo = std::min(b_lo, n.dot(p));
        b_hi = std::max(b_hi, n.dot(p));
      }
      if (a_hi + gap_px <= b_lo || b_hi + gap_px <= a_lo) return false;
    }
  }
  return true;
}

// Camera-frame rotation of a marker whose normal (+z) points at the camera from `t`, with
// its +y toward the image's up (-y of the camera), as DESIGN §6's facing pose.
Eigen::Matrix3d Facing(const Eigen::Vector3d& t) {
  const Eigen::Vector3d z = -t.normalized();
  Eigen::Vector3d y = Eigen::Vector3d(0, -1, 0) - Eigen::Vector3d(0, -1, 0).dot(z) * z;
  if (y.norm() < 1e-9) y = Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 0, 0).dot(z) * z;
  y.normalize();
  Eigen::Matrix3d r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  return r;
}


// A tilt cone draw: the angle uniform over the cone's solid angle, in degrees.
double DrawConeDeg(const RandomRange& tilt_deg, Rng& rng) {
  const double cos_lo = std::cos(tilt_deg.lo * kDegToRad), cos_hi = std::cos(tilt_deg.hi * kDegToRad);
  return std::acos(std::clamp(rng.Uniform(cos_hi, cos_lo), -1.0, 1.0)) / kDegToRad;
}

// `facing` tilted by tilt_deg about the in-plane axis at tilt_azimuth_deg, then rolled.
Eigen::Matrix3d TiltedRotation(const Eigen::Matrix3d& facing, double tilt_deg, double tilt_azimuth_deg, double roll_deg) {
  const double az = tilt_azimuth_deg * kDegToRad;
  const Eigen::Vector3d axis = std::cos(az) * facing.col(0) + std::sin(az) * facing.col(1);
  return Eigen::AngleAxisd(tilt_deg * kDegToRad, axis).toRotationMatrix() * facing *
         Eigen::AngleAxisd(roll_deg * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Whole numbers N or [min, max] in [min, max].
RandomRange ParseCount(const ConfigNode& node, const std::string& key, double min, double max) {
  RandomRange r = ParseRange(node, key, min, max);
  if (r.log_uniform || r.lo != std::floor(r.lo) || r.hi != std::floor(r.hi)) {
    throw node.MakeError(key, "expected whole numbers: N or [min, max]");
  }
  return r;
}

void ParsePose(const ConfigNode& p, RandomPoseSpec* pose) {
  p.CheckKeys({"distance_m", "position_in_view", "tilt_deg", "roll_deg", "min_visible_fraction",
               "min_gap_px", "max_attempts"});
  if (p.Has("distance_m")) pose->distance_m = ParseRange(p, "distance_m", 0.02, 1e4);
  pose->position_in_view = p.Number("position_in_view", pose->position_in_view, 1e-6, 1.0);
  if (p.Has("tilt_deg")) pose->tilt_deg = ParseRange(p, "tilt_deg", 0, 89);
  if (p.Has("roll_deg")) pose->roll_deg = ParseRange(p, "roll_deg", -360, 360);
  pose->min_visible_fraction = p.Number("min_visible_fraction", pose->min_visible_fraction, 0, 1);
  pose->min_gap_px = p.Number("min_gap_px", pose->min_gap_px, 0, 1e4);
  pose->max_attempts = p.Integer("max_attempts", pose->max_attempts, 1, 1000000);
  if (pose->tilt_deg.log_uniform) throw p.MakeError("tilt_deg", "a cone: [min, max], not log_uniform");
}

// light, exposure_us, defocus, motion.
void ParsePhysicsDraws(const ConfigNode& node, RandomizeSpec* spec) {
  if (node.Has("light")) {
    const ConfigNode l = node.Child("light");
    l.CheckKeys({"illuminance_lux", "ambient_fraction", "direction_deg"});
    if (l.Has("illuminance_lux")) spec->illuminance_lux = ParseRange(l, "illuminance_lux", 0, 1e7);
    if (l.Has("ambient_fraction")) spec->ambient_fraction = ParseRange(l, "ambient_fraction", 0, 1);
    if (l.Has("direction_deg")) spec->light_direction_deg = ParseRange(l, "direction_deg", 0, 89);
  }
  if (node.Has("exposure_us")) spec->exposure_us = ParseRange(node, "exposure_us", 0, 1e8);
  if (node.Has("defocus")) {
    const ConfigNode d = node.Child("defocus");
    d.CheckKeys({"focus_distance_m", "f_number"});
    if (d.Has("focus_distance_m")) spec->focus_distance_m = ParseRange(d, "focus_distance_m", 0.05, 1e6);
    if (d.Has("f_number")) spec->f_number = ParseRange(d, "f_number", 0.5, 128);
  }
  if (node.Has("motion")) {
    const ConfigNode m = node.Child("motion");
    m.CheckKeys({"speed_m_per_s", "angular_speed_deg_per_s", "instant_spacing_px"});
    if (m.Has("instant_spacing_px")) {
      spec->instant_spacing_px = m.Number("instant_spacing_px", std::nullopt, 0, 1e6, /*min_exclusive=*/true);
    }
    if (m.Has("speed_m_per_s")) spec->speed_m_per_s = ParseRange(m, "speed_m_per_s", 0, 1e3);
    if (m.Has("angular_speed_deg_per_s")) {
      spec->angular_speed_deg_per_s = ParseRange(m, "angular_speed_deg_per_s", 0, 1e5);
    }
  }
}

// camera_presets; returns whether every preset's physics has an optics section.
bool ParseCameraPresets(const ConfigNode& node, const ConfigNode& scene_root, const std::string& presets_dir,
                        RandomizeSpec* spec) {
  const ConfigNode list = node.Child("camera_presets");
  if (!list.IsSequence() || list.Elements().empty()) {
    throw node.MakeError("camera_presets", "expected a list of camera preset names or paths");
  }
  bool every_preset_has_optics = true;
  int i = 0;
  for (const ConfigNode& entry : list.Elements()) {
    RandomCameraPreset preset;
    preset.name = entry.yaml().as<std::string>();
    const std::string key = "camera_presets[" + std::to_string(i++) + "]";
    const std::string path = ResolveCameraPreset(preset.name, presets_dir, node.file());
    try {
      preset.camera = ParseCameraSection(ConfigNode::FromString("{preset: '" + preset.name + "'}", node.file()),
                                         presets_dir);
      preset.physics = ParsePhysicsSections(scene_root, LoadCameraPresetPhysics(path));
    } catch (const Error& e) {
      throw node.MakeError(key, e.what());
    }
    every_preset_has_optics = every_preset_has_optics && preset.physics.optics.has_value();
    spec->camera_presets.push_back(std::move(preset));
  }
  return every_preset_has_optics;
}

// True when `path` (symbolic links resolved) lies inside `folder` (or is it).
bool ResolvesInside(const std::string& folder, const std::string& path) {
  std::error_code ec;
  const std::string root = std::filesystem::weakly_canonical(folder.empty() ? "." : folder, ec).string();
  if (ec) return false;
  const std::string p = std::filesystem::weakly_canonical(path, ec).string();
  if (ec) return false;
  if (p == root) return true;
  return p.size() > root.size() && p.compare(0, root.size(), root) == 0 && (root.back() == '/' || p[root.size()] == '/');
}

bool IsPhotoFile(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

// `images:` {folders, exclude, allow_outside_folder, max_images}: the PNG and JPEG files
// directly in each folder (sorted by path) whose names match no `exclude` pattern (fnmatch:
// e.g. OpenCV's calibration chessboards, which a checkerboard detector would find), as grey.
std::shared_ptr<const RandomPhotos> ParsePhotos(const ConfigNode& node) {
  node.CheckKeys({"folders", "exclude", "allow_outside_folder", "max_images"});
  std::vector<std::string> exclude;
  if (node.Has("exclude")) {
    const ConfigNode patterns = node.Child("exclude");
    if (!patterns.IsSequence()) throw node.MakeError("exclude", "expected a list of file name patterns");
    for (const ConfigNode& p : patterns.Elements()) exclude.push_back(p.yaml().as<std::string>());
  }
  auto excluded = [&](const std::string& name) {
    return std::any_of(exclude.begin(), exclude.end(), [&](const std::string& p) { return fnmatch(p.c_str(), name.c_str(), 0) == 0; });
  };
  const bool allow_outside = node.Boolean("allow_outside_folder", false);
  const int max_images = node.Integer("max_images", 256, 1, 4096);
  const ConfigNode list = node.Child("folders");
  if (!list.IsSequence() || list.Elements().empty()) throw node.MakeError("folders", "expected a list of folders");
  namespace fs = std::filesystem;
  const std::string scene_folder = fs::path(node.file()).parent_path().string();
  auto photos = std::make_shared<RandomPhotos>();
  int i = 0;
  for (const ConfigNode& entry : list.Elements()) {
    const std::string key = "folders[" + std::to_string(i++) + "]";
    const std::string given = entry.yaml().as<std::string>();
    const std::string folder = ResolvePath(node.file(), given);
    std::error_code ec;
    if (!allow_outside && !ResolvesInside(scene_folder, folder)) {
      throw node.MakeError(key, "'" + given + "' resolves outside the folder of " + node.file() +
                                    " (set allow_outside_folder: true to allow it)");
    }
    if (!fs::is_directory(folder, ec)) throw node.MakeError(key, "'" + folder + "' is not a folder");
    std::vector<std::string> found;
    for (const auto& f : fs::directory_iterator(folder, ec)) {
      if (f.is_regular_file(ec) && IsPhotoFile(f.path()) && !excluded(f.path().filename().string())) {
        found.push_back(f.path().string());
      }
    }
    std::sort(found.begin(), found.end());
    if (found.empty()) throw node.MakeError(key, "'" + folder + "' holds no .png, .jpg or .jpeg file");
    for (const std::string& path : found) {
      if (static_cast<int>(photos->paths.size()) >= max_images) {
        throw node.MakeError("max_images", "the folders hold more than " + std::to_string(max_images) +
                                               " images: raise max_images or name fewer folders");
      }
      photos->images.push_back(ReadGreyPhoto(path, node.file(), node.KeyPath(key), kRandomPhotoSidePx));
      photos->paths.push_back(path);
    }
  }
  return photos;
}

// background, distractors (both need images).
void ParsePhotoPlanes(const ConfigNode& node, RandomizeSpec* spec) {
  if (node.Has("images")) spec->photos = ParsePhotos(node.Child("images"));
  for (const char* key : {"background", "distractors"}) {
    if (node.Has(key) && !spec->photos) throw node.MakeError(key, "needs an images section (the photos it shows)");
  }
  if (node.Has("background")) {
    const ConfigNode b = node.Child("background");
    b.CheckKeys({"distance_m", "tilt_deg"});
    RandomBackgroundSpec background;
    if (b.Has("distance_m")) background.distance_m = ParseRange(b, "distance_m", 0.1, 1e4);
    if (b.Has("tilt_deg")) background.tilt_deg = ParseRange(b, "tilt_deg", 0, 60);
    if (background.tilt_deg.log_uniform) throw b.MakeError("tilt_deg", "a cone: [min, max], not log_uniform");
    spec->background = background;
  }
  if (node.Has("distractors")) {
    const ConfigNode d = node.Child("distractors");
    d.CheckKeys({"count", "size_m", "aspect", "distance_m", "tilt_deg", "occluding_fraction"});
    RandomDistractorSpec distractors;
    if (d.Has("count")) distractors.count = ParseCount(d, "count", 0, 100);
    if (d.Has("size_m")) distractors.size_m = ParseRange(d, "size_m", 0.001, 100);
    if (d.Has("aspect")) distractors.aspect = ParseRange(d, "aspect", 0.05, 20);
    if (d.Has("distance_m")) distractors.distance_m = ParseRange(d, "distance_m", 0.02, 1e4);
    if (d.Has("tilt_deg")) distractors.tilt_deg = ParseRange(d, "tilt_deg", 0, 80);
    if (distractors.tilt_deg.log_uniform) throw d.MakeError("tilt_deg", "a cone: [min, max], not log_uniform");
    distractors.occluding_fraction = d.Number("occluding_fraction", distractors.occluding_fraction, 0, 1);
    spec->distractors = distractors;
  }
}

}  // namespace

RandomizeSpec ParseRandomize(const ConfigNode& node, const ConfigNode& scene_root,
                             const std::string& presets_dir, bool scene_has_optics) {
  if (!node.IsMap()) throw node.MakeError("", "expected a map (markers_per_frame, pose, light, ...)");
  node.CheckKeys({"markers_per_frame", "pose", "light", "exposure_us", "defocus", "motion", "camera_presets",
                  "images", "background", "distractors"});
  RandomizeSpec spec;
  spec.file = node.file();
  if (node.Has("markers_per_frame")) spec.markers_per_frame = ParseCount(node, "markers_per_frame", 1, 10000);
  if (node.Has("pose")) ParsePose(node.Child("pose"), &spec.pose);
  ParsePhysicsDraws(node, &spec);
  bool has_optics = scene_has_optics;
  if (node.Has("camera_presets")) has_optics = ParseCameraPresets(node, scene_root, presets_dir, &spec);
  if ((spec.focus_distance_m || spec.f_number) && !has_optics) {
    throw node.MakeError("defocus", "needs an optics section in the scene (the lens it changes)");
  }
  ParsePhotoPlanes(node, &spec);
  return spec;
}

double InViewFraction(const CameraIntrinsics& camera, const Eigen::Matrix3d& rotation,
                      const Eigen::Vector3d& translation_m, const Eigen::Vector2d& half_extent_m) {
  int inside = 0;
  for (int j = 0; j < kInViewGrid; ++j) {
    for (int i = 0; i < kInViewGrid; ++i) {
      const Eigen::Vector3d p_marker(half_extent_m.x() * (2 * (i + 0.5) / kInViewGrid - 1),
                                     half_extent_m.y() * (2 * (j + 0.5) / kInViewGrid - 1), 0);
      const auto px = camera.Project(rotation * p_marker + translation_m);
      if (px && px->x() >= -0.5 && px->y() >= -0.5 && px->x() < camera.width - 0.5 && px->y() < camera.height - 0.5) {
        ++inside;
      }
    }
  }
  return static_cast<double>(inside) / (kInViewGrid * kInViewGrid);
}

namespace {

// Step 1. Camera preset.
void DrawCameraPreset(const RandomizeSpec& spec, Rng& rng, Scene* scene, RandomDraws* draws) {
  if (spec.camera_presets.empty()) return;
  const RandomCameraPreset& preset =
      spec.camera_presets[static_cast<size_t>(rng.UniformInt(0, static_cast<int>(spec.camera_presets.size()) - 1))];
  draws->camera_preset = preset.name;
  scene->camera = preset.camera;
  scene->physics = preset.physics;
}

// Step 2. Light: a key light in the drawn direction and the ambient share.
void DrawLight(const RandomizeSpec& spec, Rng& rng, Scene* scene, RandomDraws* draws) {
  if (!spec.illuminance_lux && !spec.ambient_fraction && !spec.light_direction_deg) return;
  LightSettings light = scene->physics.light.value_or(LightSettings());
  const double e = spec.illuminance_lux ? Draw(*spec.illuminance_lux, rng) : light.illuminance_lux;
  const double a = spec.ambient_fraction ? Draw(*spec.ambient_fraction, rng) : light.ambient_fraction;
  draws->illuminance_lux = e;
  draws->ambient_fraction = a;
  if (spec.light_direction_deg) {
    const double theta = Draw(*spec.light_direction_deg, rng) * kDegToRad;
    const double phi = rng.Uniform(0, 2 * kPi);
    draws->light_direction_deg = theta / kDegToRad;
    draws->light_azimuth_deg = phi / kDegToRad;
    const double mid_m = 0.5 * (spec.pose.distance_m.lo + spec.pose.distance_m.hi);
    PointLight key;
    key.position_m = Eigen::Vector3d(0, 0, mid_m) +
                     kLightDistanceM * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                        std::sin(theta) * std::sin(phi), -std::cos(theta));
    key.intensity_cd = e * (1 - a) * kLightDistanceM * kLightDistanceM;
    light.point_lights.push_back(key);
    light.illuminance_lux = e * a;  // the rest arrives from all directions
    light.ambient_fraction = 1;
  } else {
    light.illuminance_lux = e;
    light.ambient_fraction = a;
  }
  scene->physics.light = light;
}

// Steps 3-5. Exposure, defocus, motion.
void DrawExposureDefocusMotion(const RandomizeSpec& spec, Rng& rng, Scene* scene, RandomDraws* draws) {
  if (spec.exposure_us) {
    draws->exposure_us = Draw(*spec.exposure_us, rng);
    scene->physics.exposure_us = draws->exposure_us;
  }
  if (spec.focus_distance_m || spec.f_number) {
    OpticsSettings optics = *scene->physics.optics;  // ParseRandomize checked it is there
    if (spec.focus_distance_m) optics.focus_distance_m = *(draws->focus_distance_m = Draw(*spec.focus_distance_m, rng));
    if (spec.f_number) optics.f_number = *(draws->f_number = Draw(*spec.f_number, rng));
    optics.focus_distance_m = std::max(optics.focus_distance_m, 1.01e-3 * optics.focal_length_mm);
    scene->physics.optics = optics;
  }
  if (spec.speed_m_per_s || spec.angular_speed_deg_per_s) {
    MotionSettings motion = scene->physics.motion.value_or(MotionSettings());
    if (spec.speed_m_per_s) {
      const double speed = Draw(*spec.speed_m_per_s, rng);
      motion.velocity_m_per_s = speed * UniformOnSphere(rng);
      draws->velocity_m_per_s = motion.velocity_m_per_s;
    }
    if (spec.angular_speed_deg_per_s) {
      const double rate = Draw(*spec.angular_speed_deg_per_s, rng);
      motion.angular_velocity_deg_per_s = rate * UniformOnSphere(rng);
      draws->angular_velocity_deg_per_s = motion.angular_velocity_deg_per_s;
    }
    scene->physics.motion = motion;
  }
}

// Step 6, first part: which markers (uniform, without replacement, in scene order).
std::vector<int> DrawMarkerChoice(const RandomizeSpec& spec, int available, Rng& rng) {
  int count = available;
  if (spec.markers_per_frame) {
    const int lo = std::min(available, static_cast<int>(spec.markers_per_frame->lo));
    const int hi = std::min(available, static_cast<int>(spec.markers_per_frame->hi));
    count = rng.UniformInt(lo, hi);
  }
  std::vector<int> order(static_cast<size_t>(available));
  std::iota(order.begin(), order.end(), 0);
  for (int i = 0; i < count; ++i) std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(rng.UniformInt(i, available - 1))]);
  order.resize(static_cast<size_t>(count));
  std::sort(order.begin(), order.end());
  return order;
}

// The projected outline of a sheet (32 boundary points), or nothing when a point is behind
// the camera or beyond the lens model's valid radius.
std::optional<std::vector<Eigen::Vector2d>> SheetOutline(const CameraIntrinsics& camera, double valid_radius,
                                                          const Eigen::Matrix3d& rotation, const Eigen::Vector3d& t,
                                                          const Eigen::Vector2d& h) {
  std::vector<Eigen::Vector2d> outline;
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < kBoundaryPointsPerSide; ++k) {
      const double s = 2.0 * k / kBoundaryPointsPerSide - 1;
      const Eigen::Vector2d q = side == 0 ? Eigen::Vector2d(s, -1) : side == 1 ? Eigen::Vector2d(1, s)
                              : side == 2 ? Eigen::Vector2d(-s, 1) : Eigen::Vector2d(-1, -s);
      const Eigen::Vector3d p = rotation * Eigen::Vector3d(q.x() * h.x(), q.y() * h.y(), 0) + t;
      const auto px = p.z() > kNearM ? camera.Project(p, valid_radius) : std::nullopt;
      if (!px) return std::nullopt;
      outline.push_back(*px);
    }
  }
  return outline;
}

// Step 6, second part: one marker's pose, redrawn until it is in view, visible enough and
// clear of the markers placed before it (`placed`, their hulls; this one's is appended).
Rigid3d PlaceMarker(const RandomizeSpec& spec, const CameraIntrinsics& camera, const Eigen::Vector2d& h,
                    uint64_t frame_seed, Rng& rng, std::vector<std::vector<Eigen::Vector2d>>* placed,
                    RandomMarkerDraw* d) {
  const RandomPoseSpec& pose = spec.pose;
  const double margin_x = 0.5 * (1 - pose.position_in_view) * camera.width;
  const double margin_y = 0.5 * (1 - pose.position_in_view) * camera.height;
  const double valid_radius = camera.ValidRadius();
  const double cos_lo = std::cos(pose.tilt_deg.lo * kDegToRad), cos_hi = std::cos(pose.tilt_deg.hi * kDegToRad);
  while (true) {
    if (++d->attempts > pose.max_attempts) {
      throw Error(spec.file, "randomize.pose",
                  "frame seed " + std::to_string(frame_seed) + ": marker " + std::to_string(d->scene_marker) +
                      " found no place in " + std::to_string(pose.max_attempts) +
                      " draws (in view, visible fraction, no overlap): widen distance_m or "
                      "position_in_view, lower min_visible_fraction or markers_per_frame");
    }
    d->distance_m = Draw(pose.distance_m, rng);
    d->centre_px = Eigen::Vector2d(rng.Uniform(-0.5 + margin_x, camera.width - 0.5 - margin_x),
                                   rng.Uniform(-0.5 + margin_y, camera.height - 0.5 - margin_y));
    const double cos_tilt = rng.Uniform(cos_hi, cos_lo);
    d->tilt_deg = std::acos(std::clamp(cos_tilt, -1.0, 1.0)) / kDegToRad;
    d->tilt_azimuth_deg = rng.Uniform(0, 360);
    d->roll_deg = Draw(pose.roll_deg, rng);
    const auto ray = camera.UnprojectRay(d->centre_px, valid_radius);
    if (!ray) continue;
    const Eigen::Vector3d t = ray->normalized() * d->distance_m;
    const Eigen::Matrix3d rotation = TiltedRotation(Facing(t), d->tilt_deg, d->tilt_azimuth_deg, d->roll_deg);
    const auto outline = SheetOutline(camera, valid_radius, rotation, t, h);
    if (!outline) continue;
    d->in_view_fraction = InViewFraction(camera, rotation, t, h);
    if (d->in_view_fraction < pose.min_visible_fraction) continue;
    const std::vector<Eigen::Vector2d> hull = ConvexHull(*outline);
    bool clear = true;
    for (const auto& other : *placed) clear = clear && !TooClose(hull, other, pose.min_gap_px);
    if (!clear) continue;
    placed->push_back(hull);
    return Rigid3d(rotation, t);
  }
}

// Step 6. Markers: which, then where.
void DrawMarkers(const Scene& base, uint64_t frame_seed, Rng& rng, Scene* scene, RandomDraws* draws) {
  const RandomizeSpec& spec = *base.randomize;
  const std::vector<int> order = DrawMarkerChoice(spec, static_cast<int>(base.markers.size()), rng);
  std::vector<std::vector<Eigen::Vector2d>> placed;
  scene->markers.clear();
  for (const int index : order) {
    MarkerInstance marker = base.markers[static_cast<size_t>(index)];
    RandomMarkerDraw d;
    d.scene_marker = index;
    marker.cam_from_marker = PlaceMarker(spec, scene->camera, marker.model->HalfExtent_m(), frame_seed, rng, &placed, &d);
    scene->markers.push_back(marker);
    draws->markers.push_back(d);
  }
}

// A crop of `photo` with aspect width / height = `aspect`, its side 50-100 % of the largest
// such crop, at a uniform position.
Eigen::Vector4d DrawCrop(const ImageU8& photo, double aspect, Rng& rng) {
  const double w_full = photo.width(), h_full = photo.height();
  double w = w_full, h = w_full / aspect;
  if (h > h_full) {
    h = h_full;
    w = h_full * aspect;
  }
  const double scale = rng.Uniform(0.5, 1.0);
  w = std::max(1.0, w * scale);
  h = std::max(1.0, h * scale);
  const double x0 = rng.Uniform(0, w_full - w), y0 = rng.Uniform(0, h_full - h);
  return {x0, y0, x0 + w, y0 + h};
}

// The quad's corners: top-left, top-right, bottom-right, bottom-left of the crop, with the
// plane's +x to the photo's right and +y to its top (as a marker's: upright, not mirrored).
std::vector<Eigen::Vector3d> QuadCorners(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& centre,
                                         const Eigen::Vector2d& size_m) {
  const double hx = 0.5 * size_m.x(), hy = 0.5 * size_m.y();
  std::vector<Eigen::Vector3d> corners;
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(-hx, hy), Eigen::Vector2d(hx, hy), Eigen::Vector2d(hx, -hy),
                                  Eigen::Vector2d(-hx, -hy)}) {
    corners.push_back(rotation * Eigen::Vector3d(q.x(), q.y(), 0) + centre);
  }
  return corners;
}

// The marker sheets' largest image travel over the shutter, px: each of their outline points
// at the shutter's open and close poses (PoseAtTime), the longest distance between the two.
// nullopt when an outline leaves the lens model's valid region at either end.
std::optional<double> SheetTravelPx(const Scene& scene) {
  const MotionSettings& motion = *scene.physics.motion;
  const double half_shutter_s = 0.5e-6 * scene.physics.shutter_us();
  const double valid_radius = scene.camera.ValidRadius();
  double travel_px = 0;
  for (const MarkerInstance& marker : scene.markers) {
    std::optional<std::vector<Eigen::Vector2d>> ends[2];
    for (int end = 0; end < 2; ++end) {
      const Rigid3d pose = PoseAtTime(marker.cam_from_marker, motion, end == 0 ? -half_shutter_s : half_shutter_s);
      ends[end] = SheetOutline(scene.camera, valid_radius, pose.RotationMatrix(), pose.translation,
                               marker.model->HalfExtent_m());
      if (!ends[end]) return std::nullopt;
    }
    for (size_t i = 0; i < ends[0]->size(); ++i) travel_px = std::max(travel_px, ((*ends[1])[i] - (*ends[0])[i]).norm());
  }
  return travel_px;
}

// Step 6, last part (with motion.instant_spacing_px): the frame's time_samples. The average of K sharp
// instants at the strata centres has the smeared image's centroid for motion linear in time
// whatever K; the spacing only bounds the staircase it leaves along the smear.
void ChooseTimeSamples(const RandomizeSpec& spec, Scene* scene, RandomDraws* draws) {
  if (!spec.instant_spacing_px || !scene->physics.motion) return;
  MotionSettings& motion = *scene->physics.motion;
  const std::optional<double> travel_px = SheetTravelPx(*scene);
  if (!travel_px) return;  // keep the scene's time_samples
  const double instants = std::ceil(*travel_px / *spec.instant_spacing_px);
  motion.time_samples = static_cast<int>(std::clamp(instants, 1.0, static_cast<double>(motion.time_samples)));
  draws->motion_travel_px = *travel_px;
  draws->time_samples = motion.time_samples;
}

// Step 7. Distractors.
std::vector<RandomPlaneDraw> DrawDistractors(const RandomizeSpec& spec, const Scene& scene, Rng& rng) {
  std::vector<RandomPlaneDraw> out;
  if (!spec.distractors) return out;
  const RandomDistractorSpec& ds = *spec.distractors;
  const CameraIntrinsics& camera = scene.camera;
  const double valid_radius = camera.ValidRadius();
  const int count = rng.UniformInt(static_cast<int>(ds.count.lo), static_cast<int>(ds.count.hi));
  for (int i = 0; i < count; ++i) {
    RandomPlaneDraw d;
    d.photo = rng.UniformInt(0, static_cast<int>(spec.photos->images.size()) - 1);
    const double aspect = std::exp(rng.Uniform(std::log(ds.aspect.lo), std::log(ds.aspect.hi)));
    d.crop_px = DrawCrop(spec.photos->images[static_cast<size_t>(d.photo)], aspect, rng);
    const bool occluding = !scene.markers.empty() && rng.Uniform(0, 1) < ds.occluding_fraction;
    const double side = Draw(ds.size_m, rng);
    d.size_m = aspect >= 1 ? Eigen::Vector2d(side, side / aspect) : Eigen::Vector2d(side * aspect, side);
    for (int attempt = 0; attempt < kDistractorAttempts && d.corners_cam.empty(); ++attempt) {
      Eigen::Vector3d centre;
      if (occluding) {
        d.occludes_marker = rng.UniformInt(0, static_cast<int>(scene.markers.size()) - 1);
        const MarkerInstance& m = scene.markers[static_cast<size_t>(d.occludes_marker)];
        const Eigen::Vector3d origin = m.cam_from_marker.translation;
        const double radius_px = camera.fx * m.model->HalfExtent_m().norm() / std::max(origin.z(), kNearM);
        const auto at = camera.Project(origin, valid_radius);
        if (!at) continue;
        d.centre_px = *at + Eigen::Vector2d(rng.Uniform(-radius_px, radius_px), rng.Uniform(-radius_px, radius_px));
        d.distance_m = rng.Uniform(0.3, 0.9) * origin.norm();
      } else {
        d.centre_px = Eigen::Vector2d(rng.Uniform(-0.5, camera.width - 0.5), rng.Uniform(-0.5, camera.height - 0.5));
        d.distance_m = Draw(ds.distance_m, rng);
      }
      d.tilt_deg = DrawConeDeg(ds.tilt_deg, rng);
      d.tilt_azimuth_deg = rng.Uniform(0, 360);
      d.roll_deg = rng.Uniform(-180, 180);
      const auto ray = camera.UnprojectRay(d.centre_px, valid_radius);
      if (!ray) continue;
      centre = ray->normalized() * d.distance_m;
      const Eigen::Matrix3d rotation = TiltedRotation(Facing(centre), d.tilt_deg, d.tilt_azimuth_deg, d.roll_deg);
      std::vector<Eigen::Vector3d> corners = QuadCorners(rotation, centre, d.size_m);
      bool in_front = true;
      for (const auto& c : corners) in_front = in_front && c.z() > kNearM;
      if (in_front) d.corners_cam = std::move(corners);
    }
    if (!d.corners_cam.empty()) out.push_back(d);
  }
  return out;
}

// The rays of the image's corners and edge midpoints (pinhole rays where the lens model has none).
std::vector<Eigen::Vector3d> ViewRays(const CameraIntrinsics& camera) {
  std::vector<Eigen::Vector3d> rays;
  const double valid_radius = camera.ValidRadius();
  for (const double fx : {0.0, 0.5, 1.0}) {
    for (const double fy : {0.0, 0.5, 1.0}) {
      const Eigen::Vector2d px(-0.5 + fx * camera.width, -0.5 + fy * camera.height);
      const auto ray = camera.UnprojectRay(px, valid_radius);
      rays.push_back(ray ? Eigen::Vector3d(ray->normalized())
                         : Eigen::Vector3d((px.x() - camera.cx) / camera.fx, (px.y() - camera.cy) / camera.fy, 1).normalized());
    }
  }
  return rays;
}

// Step 8. The background plane behind everything drawn so far.
RandomPlaneDraw DrawBackground(const RandomizeSpec& spec, const Scene& scene,
                               const std::vector<RandomPlaneDraw>& distractors, Rng& rng) {
  const RandomBackgroundSpec& bs = *spec.background;
  RandomPlaneDraw d;
  d.photo = rng.UniformInt(0, static_cast<int>(spec.photos->images.size()) - 1);
  d.distance_m = Draw(bs.distance_m, rng);
  d.tilt_deg = DrawConeDeg(bs.tilt_deg, rng);
  d.tilt_azimuth_deg = rng.Uniform(0, 360);
  const Eigen::Matrix3d rotation = TiltedRotation(Facing(Eigen::Vector3d(0, 0, 1)), d.tilt_deg, d.tilt_azimuth_deg, 0);
  const Eigen::Vector3d away = -rotation.col(2);  // the plane's normal, away from the camera
  std::vector<Eigen::Vector3d> points;
  for (const MarkerInstance& m : scene.markers) {
    const Eigen::Vector2d h = m.model->HalfExtent_m();
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) points.push_back(m.cam_from_marker * Eigen::Vector3d(sx * h.x(), sy * h.y(), 0));
    }
  }
  for (const RandomPlaneDraw& p : distractors) points.insert(points.end(), p.corners_cam.begin(), p.corners_cam.end());
  for (const Eigen::Vector3d& p : points) d.distance_m = std::max(d.distance_m, (p.dot(away) + kBackgroundGapM) / away.z());
  const Eigen::Vector3d centre(0, 0, d.distance_m);
  // Where the view's rays meet the plane, in plane coordinates: the quad covers them.
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const Eigen::Vector3d& ray : ViewRays(scene.camera)) {
    // A ray nearly parallel to the plane (a wide view under a steep tilt) is cut at 20 x its
    // distance: the quad stays finite and still covers the view's far corner.
    const double s = centre.dot(away) / std::max(ray.dot(away), 0.05 * away.z());
    const Eigen::Vector2d q = (rotation.transpose() * (s * ray - centre)).head<2>();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  d.size_m = kBackgroundMargin * (hi - lo);
  const Eigen::Vector3d quad_centre = centre + rotation * Eigen::Vector3d(mid.x(), mid.y(), 0);
  d.crop_px = DrawCrop(spec.photos->images[static_cast<size_t>(d.photo)], d.size_m.x() / d.size_m.y(), rng);
  d.corners_cam = QuadCorners(rotation, quad_centre, d.size_m);
  return d;
}

// The photo planes as textured quads, in the world frame of `scene`.
std::shared_ptr<const GltfScene> PhotoPlaneMeshes(const RandomPhotos& photos, const std::vector<RandomPlaneDraw>& planes,
                                                  const Rigid3d& world_from_cam) {
  auto gltf = std::make_shared<GltfScene>();
  gltf->source_file = kRandomPhotoPlanesSource;
  for (const RandomPlaneDraw& p : planes) {
    const ImageU8& photo = photos.images[static_cast<size_t>(p.photo)];
    GltfTexture texture;
    texture.name = photos.paths[static_cast<size_t>(p.photo)];
    const int x0 = static_cast<int>(p.crop_px[0]), y0 = static_cast<int>(p.crop_px[1]);
    texture.width = std::max(1, std::min(photo.width() - x0, static_cast<int>(std::lround(p.crop_px[2] - p.crop_px[0]))));
    texture.height = std::max(1, std::min(photo.height() - y0, static_cast<int>(std::lround(p.crop_px[3] - p.crop_px[1]))));
    texture.wrap_s = texture.wrap_t = GltfTexture::Wrap::kClamp;
    texture.rgba.resize(static_cast<size_t>(texture.width) * texture.height * 4);
    for (int y = 0; y < texture.height; ++y) {
      const uint8_t* src = photo.row(y0 + y) + x0;
      uint8_t* dst = texture.rgba.data() + static_cast<size_t>(y) * texture.width * 4;
      for (int x = 0; x < texture.width; ++x) {
        dst[4 * x] = dst[4 * x + 1] = dst[4 * x + 2] = src[x];
        dst[4 * x + 3] = 255;
      }
    }
    GltfMaterial material;
    material.name = "photo";
    material.base_color_texture = static_cast<int>(gltf->textures.size());
    material.double_sided = true;
    GltfMesh mesh;
    mesh.node_name = mesh.mesh_name = "photo_plane_" + std::to_string(gltf->meshes.size());
    for (const Eigen::Vector3d& c : p.corners_cam) mesh.vertices_world.push_back(world_from_cam * c);
    mesh.uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    mesh.material = static_cast<int>(gltf->materials.size());
    gltf->textures.push_back(std::move(texture));
    gltf->materials.push_back(material);
    gltf->meshes.push_back(std::move(mesh));
  }
  return gltf;
}

}  // namespace

Scene DrawRandomScene(const Scene& base, uint64_t frame_seed, RandomDraws* draws_out) {
  const RandomizeSpec& spec = *base.randomize;
  Scene scene = base;
  RandomDraws draws;
  draws.seed = DeriveSeed(frame_seed, kRandomizeStream);
  Rng rng(draws.seed);
  DrawCameraPreset(spec, rng, &scene, &draws);
  DrawLight(spec, rng, &scene, &draws);
  DrawExposureDefocusMotion(spec, rng, &scene, &draws);
  DrawMarkers(base, frame_seed, rng, &scene, &draws);
  ChooseTimeSamples(spec, &scene, &draws);
  draws.distractors = DrawDistractors(spec, scene, rng);
  if (spec.background) draws.background = DrawBackground(spec, scene, draws.distractors, rng);
  if (spec.photos) {
    draws.photos = spec.photos;
    std::vector<RandomPlaneDraw> planes = draws.distractors;
    if (draws.background) planes.push_back(*draws.background);
    if (!planes.empty()) scene.meshes.push_back(PhotoPlaneMeshes(*spec.photos, planes, scene.cam_from_world.Inverse()));
  }
  if (draws_out) *draws_out = draws;
  return scene;
}

namespace {

nlohmann::json Vec3ToJson(const Eigen::Vector3d& v) { return nlohmann::json({v.x(), v.y(), v.z()}); }

// A photo plane's record: its photo and crop, size and placement, and its corners.
nlohmann::json PlaneDrawToJson(const RandomPlaneDraw& p, const RandomPhotos* photos) {
  nlohmann::json corners = nlohmann::json::array();
  for (const Eigen::Vector3d& c : p.corners_cam) corners.push_back(Vec3ToJson(c));
  nlohmann::json o = {{"image", photos ? photos->paths[static_cast<size_t>(p.photo)] : std::string()},
                      {"crop_px", {p.crop_px[0], p.crop_px[1], p.crop_px[2], p.crop_px[3]}},
                      {"size_m", {p.size_m.x(), p.size_m.y()}},
                      {"distance_m", p.distance_m},
                      {"tilt_deg", p.tilt_deg},
                      {"tilt_azimuth_deg", p.tilt_azimuth_deg},
                      {"corners_cam_m", corners}};
  if (photos) {
    const ImageU8& photo = photos->images[static_cast<size_t>(p.photo)];
    o["image_size_px"] = {photo.width(), photo.height()};
  }
  return o;
}

}  // namespace

nlohmann::json RandomDrawsToJson(const RandomDraws& draws) {
  nlohmann::json j = {{"seed", draws.seed}};
  if (!draws.camera_preset.empty()) j["camera_preset"] = draws.camera_preset;
  nlohmann::json markers = nlohmann::json::array();
  for (const RandomMarkerDraw& m : draws.markers) {
    markers.push_back({{"scene_marker", m.scene_marker},
                       {"distance_m", m.distance_m},
                       {"center_px", {m.centre_px.x(), m.centre_px.y()}},
                       {"tilt_deg", m.tilt_deg},
                       {"tilt_azimuth_deg", m.tilt_azimuth_deg},
                       {"roll_deg", m.roll_deg},
                       {"in_view_fraction", m.in_view_fraction},
                       {"attempts", m.attempts}});
  }
  j["markers"] = markers;
  if (draws.illuminance_lux) {
    nlohmann::json light = {{"illuminance_lux", *draws.illuminance_lux}, {"ambient_fraction", *draws.ambient_fraction}};
    if (draws.light_direction_deg) {
      light["direction_deg"] = *draws.light_direction_deg;
      light["azimuth_deg"] = *draws.light_azimuth_deg;
    }
    j["light"] = light;
  }
  if (draws.exposure_us) j["exposure_us"] = *draws.exposure_us;
  if (draws.focus_distance_m) j["focus_distance_m"] = *draws.focus_distance_m;
  if (draws.f_number) j["f_number"] = *draws.f_number;
  if (draws.velocity_m_per_s) j["velocity_m_per_s"] = Vec3ToJson(*draws.velocity_m_per_s);
  if (draws.angular_velocity_deg_per_s) j["angular_velocity_deg_per_s"] = Vec3ToJson(*draws.angular_velocity_deg_per_s);
  if (draws.time_samples) {
    j["motion_travel_px"] = *draws.motion_travel_px;
    j["time_samples"] = *draws.time_samples;
  }
  if (!draws.distractors.empty() || draws.photos) {
    nlohmann::json list = nlohmann::json::array();
    for (const RandomPlaneDraw& p : draws.distractors) {
      nlohmann::json o = PlaneDrawToJson(p, draws.photos.get());
      o["center_px"] = {p.centre_px.x(), p.centre_px.y()};
      o["roll_deg"] = p.roll_deg;
      o["occludes_marker"] = p.occludes_marker;
      list.push_back(o);
    }
    j["distractors"] = list;
  }
  if (draws.background) j["background"] = PlaneDrawToJson(*draws.background, draws.photos.get());
  return j;
}

}  // namespace ringsim
