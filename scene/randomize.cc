#include "scene/randomize.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <Eigen/Geometry>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/rng.h"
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

}  // namespace

RandomizeSpec ParseRandomize(const ConfigNode& node, const ConfigNode& scene_root,
                             const std::string& presets_dir, bool scene_has_optics) {
  if (!node.IsMap()) throw node.MakeError("", "expected a map (markers_per_frame, pose, light, ...)");
  node.CheckKeys({"markers_per_frame", "pose", "light", "exposure_us", "defocus", "motion", "camera_presets"});
  RandomizeSpec spec;
  spec.file = node.file();
  if (node.Has("markers_per_frame")) {
    RandomRange r = ParseRange(node, "markers_per_frame", 1, 10000);
    if (r.log_uniform || r.lo != std::floor(r.lo) || r.hi != std::floor(r.hi)) {
      throw node.MakeError("markers_per_frame", "expected whole numbers: N or [min, max]");
    }
    spec.markers_per_frame = r;
  }
  if (node.Has("pose")) {
    const ConfigNode p = node.Child("pose");
    p.CheckKeys({"distance_m", "position_in_view", "tilt_deg", "roll_deg", "min_visible_fraction",
                 "min_gap_px", "max_attempts"});
    RandomPoseSpec& pose = spec.pose;
    if (p.Has("distance_m")) pose.distance_m = ParseRange(p, "distance_m", 0.02, 1e4);
    pose.position_in_view = p.Number("position_in_view", pose.position_in_view, 1e-6, 1.0);
    if (p.Has("tilt_deg")) pose.tilt_deg = ParseRange(p, "tilt_deg", 0, 89);
    if (p.Has("roll_deg")) pose.roll_deg = ParseRange(p, "roll_deg", -360, 360);
    pose.min_visible_fraction = p.Number("min_visible_fraction", pose.min_visible_fraction, 0, 1);
    pose.min_gap_px = p.Number("min_gap_px", pose.min_gap_px, 0, 1e4);
    pose.max_attempts = p.Integer("max_attempts", pose.max_attempts, 1, 1000000);
    if (pose.tilt_deg.log_uniform) throw p.MakeError("tilt_deg", "a cone: [min, max], not log_uniform");
  }
  if (node.Has("light")) {
    const ConfigNode l = node.Child("light");
    l.CheckKeys({"illuminance_lux", "ambient_fraction", "direction_deg"});
    if (l.Has("illuminance_lux")) spec.illuminance_lux = ParseRange(l, "illuminance_lux", 0, 1e7);
    if (l.Has("ambient_fraction")) spec.ambient_fraction = ParseRange(l, "ambient_fraction", 0, 1);
    if (l.Has("direction_deg")) spec.light_direction_deg = ParseRange(l, "direction_deg", 0, 89);
  }
  if (node.Has("exposure_us")) spec.exposure_us = ParseRange(node, "exposure_us", 0, 1e8);
  if (node.Has("defocus")) {
    const ConfigNode d = node.Child("defocus");
    d.CheckKeys({"focus_distance_m", "f_number"});
    if (d.Has("focus_distance_m")) spec.focus_distance_m = ParseRange(d, "focus_distance_m", 0.05, 1e6);
    if (d.Has("f_number")) spec.f_number = ParseRange(d, "f_number", 0.5, 128);
  }
  if (node.Has("motion")) {
    const ConfigNode m = node.Child("motion");
    m.CheckKeys({"speed_m_per_s", "angular_speed_deg_per_s"});
    if (m.Has("speed_m_per_s")) spec.speed_m_per_s = ParseRange(m, "speed_m_per_s", 0, 1e3);
    if (m.Has("angular_speed_deg_per_s")) {
      spec.angular_speed_deg_per_s = ParseRange(m, "angular_speed_deg_per_s", 0, 1e5);
    }
  }
  bool every_preset_has_optics = true;
  if (node.Has("camera_presets")) {
    const ConfigNode list = node.Child("camera_presets");
    if (!list.IsSequence() || list.Elements().empty()) {
      throw node.MakeError("camera_presets", "expected a list of camera preset names or paths");
    }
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
      spec.camera_presets.push_back(std::move(preset));
    }
  }
  const bool has_optics = spec.camera_presets.empty() ? scene_has_optics : every_preset_has_optics;
  if ((spec.focus_distance_m || spec.f_number) && !has_optics) {
    throw node.MakeError("defocus", "needs an optics section in the scene (the lens it changes)");
  }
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

Scene DrawRandomScene(const Scene& base, uint64_t frame_seed, RandomDraws* draws_out) {
  const RandomizeSpec& spec = *base.randomize;
  Scene scene = base;
  RandomDraws draws;
  draws.seed = DeriveSeed(frame_seed, kRandomizeStream);
  Rng rng(draws.seed);
  // Step 1. Camera preset.
  if (!spec.camera_presets.empty()) {
    const RandomCameraPreset& preset =
        spec.camera_presets[static_cast<size_t>(rng.UniformInt(0, static_cast<int>(spec.camera_presets.size()) - 1))];
    draws.camera_preset = preset.name;
    scene.camera = preset.camera;
    scene.physics = preset.physics;
  }
  // Step 2. Light.
  if (spec.illuminance_lux || spec.ambient_fraction || spec.light_direction_deg) {
    LightSettings light = scene.physics.light.value_or(LightSettings());
    const double e = spec.illuminance_lux ? Draw(*spec.illuminance_lux, rng) : light.illuminance_lux;
    const double a = spec.ambient_fraction ? Draw(*spec.ambient_fraction, rng) : light.ambient_fraction;
    draws.illuminance_lux = e;
    draws.ambient_fraction = a;
    if (spec.light_direction_deg) {
      const double theta = Draw(*spec.light_direction_deg, rng) * kDegToRad;
      const double phi = rng.Uniform(0, 2 * kPi);
      draws.light_direction_deg = theta / kDegToRad;
      draws.light_azimuth_deg = phi / kDegToRad;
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
    scene.physics.light = light;
  }
  // Step 3. Exposure.
  if (spec.exposure_us) {
    draws.exposure_us = Draw(*spec.exposure_us, rng);
    scene.physics.exposure_us = draws.exposure_us;
  }
  // Step 4. Defocus.
  if (spec.focus_distance_m || spec.f_number) {
    OpticsSettings optics = *scene.physics.optics;  // ParseRandomize checked it is there
    if (spec.focus_distance_m) optics.focus_distance_m = *(draws.focus_distance_m = Draw(*spec.focus_distance_m, rng));
    if (spec.f_number) optics.f_number = *(draws.f_number = Draw(*spec.f_number, rng));
    optics.focus_distance_m = std::max(optics.focus_distance_m, 1.01e-3 * optics.focal_length_mm);
    scene.physics.optics = optics;
  }
  // Step 5. Motion.
  if (spec.speed_m_per_s || spec.angular_speed_deg_per_s) {
    MotionSettings motion = scene.physics.motion.value_or(MotionSettings());
    if (spec.speed_m_per_s) {
      const double speed = Draw(*spec.speed_m_per_s, rng);
      motion.velocity_m_per_s = speed * UniformOnSphere(rng);
      draws.velocity_m_per_s = motion.velocity_m_per_s;
    }
    if (spec.angular_speed_deg_per_s) {
      const double rate = Draw(*spec.angular_speed_deg_per_s, rng);
      motion.angular_velocity_deg_per_s = rate * UniformOnSphere(rng);
      draws.angular_velocity_deg_per_s = motion.angular_velocity_deg_per_s;
    }
    scene.physics.motion = motion;
  }
  // Step 6. Markers: which, then where.
  const int available = static_cast<int>(base.markers.size());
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

  const CameraIntrinsics& camera = scene.camera;
  const RandomPoseSpec& pose = spec.pose;
  const double margin_x = 0.5 * (1 - pose.position_in_view) * camera.width;
  const double margin_y = 0.5 * (1 - pose.position_in_view) * camera.height;
  const double valid_radius = camera.ValidRadius();
  const double cos_lo = std::cos(pose.tilt_deg.lo * kDegToRad), cos_hi = std::cos(pose.tilt_deg.hi * kDegToRad);
  std::vector<std::vector<Eigen::Vector2d>> placed;
  scene.markers.clear();
  for (const int index : order) {
    MarkerInstance marker = base.markers[static_cast<size_t>(index)];
    const Eigen::Vector2d h = marker.model->HalfExtent_m();
    RandomMarkerDraw d;
    d.scene_marker = index;
    bool accepted = false;
    while (!accepted) {
      if (++d.attempts > pose.max_attempts) {
        throw Error(spec.file, "randomize.pose",
                    "frame seed " + std::to_string(frame_seed) + ": marker " + std::to_string(index) +
                        " found no place in " + std::to_string(pose.max_attempts) +
                        " draws (in view, visible fraction, no overlap): widen distance_m or "
                        "position_in_view, lower min_visible_fraction or markers_per_frame");
      }
      d.distance_m = Draw(pose.distance_m, rng);
      d.center_px = Eigen::Vector2d(rng.Uniform(-0.5 + margin_x, camera.width - 0.5 - margin_x),
                                    rng.Uniform(-0.5 + margin_y, camera.height - 0.5 - margin_y));
      const double cos_tilt = rng.Uniform(cos_hi, cos_lo);
      d.tilt_deg = std::acos(std::clamp(cos_tilt, -1.0, 1.0)) / kDegToRad;
      d.tilt_azimuth_deg = rng.Uniform(0, 360);
      d.roll_deg = Draw(pose.roll_deg, rng);
      const auto ray = camera.UnprojectRay(d.center_px, valid_radius);
      if (!ray) continue;
      const Eigen::Vector3d t = ray->normalized() * d.distance_m;
      const Eigen::Matrix3d facing = Facing(t);
      const double az = d.tilt_azimuth_deg * kDegToRad;
      const Eigen::Vector3d axis = std::cos(az) * facing.col(0) + std::sin(az) * facing.col(1);
      const Eigen::Matrix3d rotation = Eigen::AngleAxisd(d.tilt_deg * kDegToRad, axis).toRotationMatrix() * facing *
                                       Eigen::AngleAxisd(d.roll_deg * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      // Every corner in front of the camera; the sheet's outline projected.
      std::vector<Eigen::Vector2d> outline;
      bool in_front = true;
      for (int side = 0; side < 4 && in_front; ++side) {
        for (int k = 0; k < kBoundaryPointsPerSide; ++k) {
          const double s = 2.0 * k / kBoundaryPointsPerSide - 1;
          const Eigen::Vector2d q = side == 0 ? Eigen::Vector2d(s, -1) : side == 1 ? Eigen::Vector2d(1, s)
                                  : side == 2 ? Eigen::Vector2d(-s, 1) : Eigen::Vector2d(-1, -s);
          const Eigen::Vector3d p = rotation * Eigen::Vector3d(q.x() * h.x(), q.y() * h.y(), 0) + t;
          const auto px = p.z() > kNearM ? camera.Project(p, valid_radius) : std::nullopt;
          if (!px) {
            in_front = false;
            break;
          }
          outline.push_back(*px);
        }
      }
      if (!in_front) continue;
      d.in_view_fraction = InViewFraction(camera, rotation, t, h);
      if (d.in_view_fraction < pose.min_visible_fraction) continue;
      const std::vector<Eigen::Vector2d> hull = ConvexHull(outline);
      bool clear = true;
      for (const auto& other : placed) clear = clear && !TooClose(hull, other, pose.min_gap_px);
      if (!clear) continue;
      placed.push_back(hull);
      marker.cam_from_marker = Rigid3d(rotation, t);
      accepted = true;
    }
    scene.markers.push_back(marker);
    draws.markers.push_back(d);
  }
  if (draws_out) *draws_out = draws;
  return scene;
}

nlohmann::json RandomDrawsToJson(const RandomDraws& draws) {
  nlohmann::json j = {{"seed", draws.seed}};
  if (!draws.camera_preset.empty()) j["camera_preset"] = draws.camera_preset;
  nlohmann::json markers = nlohmann::json::array();
  for (const RandomMarkerDraw& m : draws.markers) {
    markers.push_back({{"scene_marker", m.scene_marker},
                       {"distance_m", m.distance_m},
                       {"center_px", {m.center_px.x(), m.center_px.y()}},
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
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json({v.x(), v.y(), v.z()}); };
  if (draws.velocity_m_per_s) j["velocity_m_per_s"] = vec(*draws.velocity_m_per_s);
  if (draws.angular_velocity_deg_per_s) j["angular_velocity_deg_per_s"] = vec(*draws.angular_velocity_deg_per_s);
  return j;
}

}  // namespace ringsim
