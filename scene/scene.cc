#include "scene/scene.h"

#include <cmath>
#include <filesystem>

#include "core/camera_io.h"
#include "core/error.h"

namespace ringsim {
namespace {

RenderSettings ParseRender(const ConfigNode& node) {
  node.CheckKeys(
      {"samples_per_pixel", "bit_depth", "paper_reflectance", "ink_reflectance", "threads"});
  RenderSettings r;
  r.samples_per_pixel = node.Integer("samples_per_pixel", r.samples_per_pixel, 1, 1024);
  const int root = static_cast<int>(std::lround(std::sqrt(r.samples_per_pixel)));
  if (root * root != r.samples_per_pixel) {
    throw node.MakeError("samples_per_pixel", "must be a perfect square (1, 4, 9, 16, ...), got " +
                                                  std::to_string(r.samples_per_pixel));
  }
  r.bit_depth = node.Integer("bit_depth", r.bit_depth);
  if (r.bit_depth != 8 && r.bit_depth != 16) {
    throw node.MakeError("bit_depth", "must be 8 or 16, got " + std::to_string(r.bit_depth));
  }
  r.paper_reflectance = node.Number("paper_reflectance", r.paper_reflectance, 0, 1, true);
  r.ink_reflectance = node.Number("ink_reflectance", r.ink_reflectance, 0, 1);
  if (!(r.ink_reflectance < r.paper_reflectance)) {
    throw node.MakeError("ink_reflectance", "must be < paper_reflectance (" +
                                                std::to_string(r.paper_reflectance) + ")");
  }
  r.threads = node.Integer("threads", r.threads, 0, 1024);
  return r;
}

Background ParseBackground(const ConfigNode& node) {
  node.CheckKeys({"reflectance", "cam_from_plane", "distance_m"});
  Background b;
  b.reflectance = node.Number("reflectance", b.reflectance, 0, 1);
  if (node.Has("cam_from_plane") && node.Has("distance_m")) {
    throw node.MakeError("distance_m", "give either cam_from_plane or distance_m, not both");
  }
  if (node.Has("cam_from_plane")) b.cam_from_plane = ParsePose(node.Child("cam_from_plane"));
  if (node.Has("distance_m")) {
    const double d = node.Number("distance_m", std::nullopt, 0, 1e6, /*min_exclusive=*/true);
    // A plane facing the camera: its z axis points back along -z_cam (rvec (pi, 0, 0)).
    b.cam_from_plane = Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0, 0, d));
  }
  return b;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Allowed top-level keys of a scene file. Modules that read their own section from the
// scene file add its name here (one line each); the loader rejects everything else.
const std::vector<std::string>& SceneTopLevelKeys() {
  static const std::vector<std::string> kKeys = {
      "camera",      // scene: explicit intrinsics or {preset: NAME}
      "render",      // scene: RenderSettings
      "markers",     // scene: list of markers with cam_from_marker
      "background",  // scene: Background
      "seed",        // scene: uint64
      // optics: PhysicsSettings (scene/physics_config.h)
      "light", "optics", "sensor", "exposure_us", "motion",
  };
  return kKeys;
}

Rigid3d ParsePose(const ConfigNode& node) {
  if (!node.IsMap()) {
    throw node.MakeError("", "expected {rvec_rad: [rx, ry, rz], translation_m: [x, y, z]}");
  }
  node.CheckKeys({"rvec_rad", "translation_m"});
  const auto r = node.Numbers("rvec_rad", 3);
  const auto t = node.Numbers("translation_m", 3);
  return Rigid3d::FromRvecTvec(Eigen::Vector3d(r[0], r[1], r[2]),
                               Eigen::Vector3d(t[0], t[1], t[2]));
}

std::string DefaultPresetsDir(const std::string& scene_path, const std::string& fallback_dir) {
  const std::string dir = ParentDirectory(scene_path);
  const std::string beside = (dir.empty() ? std::string("..") : dir + "/..") + "/cameras";
  std::error_code ec;
  if (std::filesystem::is_directory(beside, ec)) return beside;
  if (!fallback_dir.empty()) return fallback_dir;
  // Run from the repository root (DESIGN §6 examples): configs/cameras.
  if (std::filesystem::is_directory("configs/cameras", ec)) return "configs/cameras";
  return beside;  // missing: the preset error then names this folder
}

Scene LoadSceneFile(const std::string& path, const std::string& presets_dir_in) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  if (!root.IsMap()) throw Error(path, "", "expected a scene (YAML map with camera, markers, ...)");
  root.CheckKeys(SceneTopLevelKeys());
  const std::string presets_dir =
      presets_dir_in.empty() ? DefaultPresetsDir(path, "") : presets_dir_in;

  Scene scene;
  scene.source_file = path;
  scene.camera = ParseCameraSection(root.Child("camera"), presets_dir);
  if (root.Has("render")) scene.render = ParseRender(root.Child("render"));
  if (root.Has("background")) scene.background = ParseBackground(root.Child("background"));
  {
    // optics: a scene's optics/sensor sections start from the camera preset's (if any).
    PhysicsSettings preset_physics;
    const ConfigNode camera = root.Child("camera");
    if (camera.Has("preset")) {
      preset_physics =
          LoadCameraPresetPhysics(presets_dir + "/" + camera.String("preset") + ".yaml");
    }
    scene.physics = ParsePhysicsSections(root, preset_physics);
  }
  scene.seed = static_cast<uint64_t>(root.Integer64("seed", 0, 0));

  const ConfigNode markers = root.Child("markers");
  for (const ConfigNode& m : markers.Elements()) {
    MarkerInstance instance;
    instance.model = CreateMarkerModel(m, {"cam_from_marker"});
    instance.cam_from_marker = ParsePose(m.Child("cam_from_marker"));
    if (!(instance.cam_from_marker.translation.z() > 0)) {
      throw m.MakeError("cam_from_marker.translation_m",
                        "the marker centre must be in front of the camera (z > 0)");
    }
    scene.markers.push_back(std::move(instance));
  }
  return scene;
}

}  // namespace ringsim
