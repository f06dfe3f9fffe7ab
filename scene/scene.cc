#include "scene/scene.h"

#include <cmath>
#include <filesystem>
#include <map>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/rng.h"
#include "scene/arm.h"
#include "scene/gltf_scene.h"
#include "scene/randomize.h"

namespace ringsim {
namespace {

// The scene file's `render:` keys read without ranges: RenderOptions::CheckInto holds them.
RenderOptions ParseRender(const ConfigNode& node) {
  node.CheckKeys(
      {"samples_per_pixel", "bit_depth", "paper_reflectance", "ink_reflectance", "threads",
       "max_pixels", "max_markers"});
  RenderOptions r;
  r.samples_per_pixel = node.Integer("samples_per_pixel", r.samples_per_pixel);
  r.bit_depth = node.Integer("bit_depth", r.bit_depth);
  r.paper_reflectance = node.Number("paper_reflectance", r.paper_reflectance);
  r.ink_reflectance = node.Number("ink_reflectance", r.ink_reflectance);
  r.threads = node.Integer("threads", r.threads);
  r.max_pixels = node.Integer64("max_pixels", r.max_pixels);
  r.max_markers = node.Integer("max_markers", r.max_markers);
  ThrowIfInvalid(r, node.file());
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

// A file named in the scene: relative to the scene file; when nothing is there but the path
// exists from the working directory, that one (so `configs/arms/ur5e.yaml` works from the
// repository root, as on the command line). Missing in both: the scene-relative path, so
// the error names where it was looked for first.
std::string SceneRelativePath(const ConfigNode& node, const std::string& key) {
  const std::string given = node.String(key);
  const std::string beside = ResolvePath(node.file(), given);
  if (FileExists(beside) || given.empty() || given[0] == '/' || !FileExists(given)) return beside;
  return given;
}

// Loads a glTF file named by `node`'s key `file_key` (SceneRelativePath), rethrowing
// its errors under the scene's file:key so the message names both files.
GltfScene LoadGltfAt(const ConfigNode& node, const std::string& file_key,
                     const GltfLoadOptions& options) {
  const std::string path = SceneRelativePath(node, file_key);
  try {
    return LoadGltfScene(path, options);
  } catch (const Error& e) {
    throw node.MakeError(file_key, e.what());
  }
}

std::vector<std::string> StringList(const ConfigNode& node, const std::string& key) {
  std::vector<std::string> out;
  for (const ConfigNode& e : node.Child(key).Elements()) {
    if (!e.IsScalar()) throw Error(e.file(), e.key_path(), "expected a node name");
    out.push_back(e.yaml().Scalar());
  }
  return out;
}

// `gltf:` entry: {file, world_from_gltf, nodes: [names], allow_outside_folder}.
std::shared_ptr<const GltfScene> ParseGltfEntry(const ConfigNode& node) {
  if (!node.IsMap()) throw node.MakeError("", "expected {file: X.gltf, world_from_gltf: {...}, nodes: [...]}");
  node.CheckKeys({"file", "world_from_gltf", "nodes", "allow_outside_folder"});
  GltfLoadOptions options;
  options.allow_outside_folder = node.Boolean("allow_outside_folder", false);
  if (node.Has("world_from_gltf")) options.world_from_gltf = ReadPoseConfig(node.Child("world_from_gltf"));
  if (node.Has("nodes")) options.node_names = StringList(node, "nodes");
  return std::make_shared<const GltfScene>(LoadGltfAt(node, "file", options));
}

constexpr double kDegToRad = M_PI / 180.0;

// What an `arm:` section gives the scene loader.
struct ParsedArm {
  ArmState state;
  Rigid3d world_from_cam;
  std::shared_ptr<const GltfScene> links;  // posed link meshes, or null
};

// The arm file of an `arm:` section with the section's pose overrides; the camera pose is
// the section's or the scene's top-level one, not both.
ArmModel LoadSectionArm(const ConfigNode& node, const std::string& arm_path,
                        const std::optional<Rigid3d>& scene_world_from_cam) {
  if (!FileExists(arm_path)) throw node.MakeError("file", "arm file '" + arm_path + "' not found");
  ArmModel arm;
  try {
    arm = LoadArmFile(arm_path);
  } catch (const Error& e) {
    throw node.MakeError("file", e.what());
  }
  if (node.Has("world_from_base")) arm.world_from_base = ReadPoseConfig(node.Child("world_from_base"));
  if (node.Has("flange_from_marker")) arm.flange_from_marker = ReadPoseConfig(node.Child("flange_from_marker"));
  if (node.Has("world_from_cam")) {
    if (scene_world_from_cam) {
      throw node.MakeError("world_from_cam", "the camera pose is also given at the top level; give it once");
    }
    arm.world_from_cam = ReadPoseConfig(node.Child("world_from_cam"));
  } else if (scene_world_from_cam) {
    arm.world_from_cam = *scene_world_from_cam;
  }
  return arm;
}

// The joints given in degrees, each within its joint's limits.
JointVector ReadJointsDeg(const ConfigNode& node, const ArmModel& arm, const std::string& arm_path) {
  JointVector q = arm.home_joints_rad;
  const std::vector<double> q_deg = node.Numbers("joints_deg", kArmJoints);
  for (int i = 0; i < kArmJoints; ++i) {
    const DhJoint& joint = arm.chain.joints[static_cast<size_t>(i)];
    q[i] = q_deg[static_cast<size_t>(i)] * kDegToRad;
    if (q[i] < joint.min_rad || q[i] > joint.max_rad) {
      throw node.MakeError("joints_deg[" + std::to_string(i) + "]",
                           std::to_string(q_deg[static_cast<size_t>(i)]) + " deg is outside the limits [" +
                               std::to_string(joint.min_rad / kDegToRad) + ", " +
                               std::to_string(joint.max_rad / kDegToRad) + "] deg of joints[" + std::to_string(i) +
                               "] in " + arm_path);
    }
  }
  return q;
}

// The arm's move: to the joints given (the home joints by default), or to a marker pose
// solved by IK.
ArmMove MoveSectionArm(const ConfigNode& node, const ArmModel& arm, const std::string& arm_path, uint64_t seed) {
  if (node.Has("joints_deg") && node.Has("target")) {
    throw node.MakeError("target", "give joints_deg or target, not both");
  }
  if (node.Has("target")) {
    const Rigid3d cam_from_marker_target = ReadPoseConfig(node.Child("target"));
    ArmMove move = MoveMarkerTo(arm, cam_from_marker_target, Mount::kArm, IkOptions(), seed);
    if (!move.reached) {
      throw node.MakeError("target", "unreachable by the " + arm.name + " of " + arm_path + ": " + move.ik.message);
    }
    return move;
  }
  const JointVector q = node.Has("joints_deg") ? ReadJointsDeg(node, arm, arm_path) : arm.home_joints_rad;
  return MoveJointsTo(arm, q, seed);
}

// The links' glTF node names by link index: the section's map, else link0 .. link6.
std::map<int, std::string> ReadLinkNames(const ConfigNode& links) {
  std::map<int, std::string> names;
  if (!links.Has("nodes")) {
    for (int i = 0; i <= kArmJoints; ++i) names[i] = "link" + std::to_string(i);
    return names;
  }
  const ConfigNode nodes = links.Child("nodes");
  if (!nodes.IsMap()) throw nodes.MakeError("", "expected a map {link index: node name}");
  for (const std::string& key : nodes.Keys()) {
    int index = -1;
    try {
      size_t used = 0;
      index = std::stoi(key, &used);
      if (used != key.size()) index = -1;
    } catch (const std::exception&) {
      index = -1;
    }
    if (index < 0 || index > kArmJoints) throw nodes.MakeError(key, "link index must be 0 (base) .. 6 (flange)");
    names[index] = nodes.String(key);
  }
  return names;
}

// Links: glTF nodes posed at the commanded joints (the repeatability error is modelled at
// the flange only; 0.03 mm does not move an occluding edge measurably).
std::shared_ptr<const GltfScene> LoadArmLinks(const ConfigNode& links, const ArmModel& arm, const ArmMove& move) {
  links.CheckKeys({"file", "nodes", "allow_outside_folder"});
  const std::map<int, std::string> names = ReadLinkNames(links);
  GltfLoadOptions options;
  options.allow_outside_folder = links.Boolean("allow_outside_folder", false);
  for (const auto& kv : names) options.node_names.push_back(kv.second);
  GltfScene scene = LoadGltfAt(links, "file", options);
  try {
    scene.meshes = PoseArmLinks(arm, scene, move.joints_rad, move.world_from_base_commanded, names);
  } catch (const Error& e) {
    throw links.MakeError("nodes", e.what());
  }
  return std::make_shared<const GltfScene>(std::move(scene));
}

// `arm:` section (see configs/scenes/lab.yaml for every key). `num_markers` bounds `marker`.
ParsedArm ParseArmSection(const ConfigNode& node, size_t num_markers, uint64_t scene_seed,
                          const std::optional<Rigid3d>& scene_world_from_cam) {
  node.CheckKeys({"file", "joints_deg", "target", "world_from_base", "world_from_cam",
                  "flange_from_marker", "marker", "links", "repeatability"});
  const std::string arm_path = SceneRelativePath(node, "file");
  ArmModel arm = LoadSectionArm(node, arm_path, scene_world_from_cam);

  ParsedArm out;
  ArmState& state = out.state;
  state.arm_name = arm.name;
  state.arm_file = arm_path;
  state.marker_index = node.Integer("marker", 0, 0);
  if (static_cast<size_t>(state.marker_index) >= num_markers) {
    throw node.MakeError("marker", "index " + std::to_string(state.marker_index) + " but the scene has " +
                                       std::to_string(num_markers) + " marker(s)");
  }

  // Repeatability: the arm file's accuracy unless overridden; seeded.
  state.noise_seed = DeriveSeed(scene_seed, 0x61726dull);  // "arm"
  if (const auto rep = node.FindChild("repeatability")) {
    rep->CheckKeys({"seed", "translation_sigma_mm", "rotation_sigma_deg"});
    state.noise_seed = static_cast<uint64_t>(rep->Integer64("seed", static_cast<int64_t>(state.noise_seed), 0));
    arm.repeatability.translation_sigma_mm =
        rep->Number("translation_sigma_mm", arm.repeatability.translation_sigma_mm, 0, 1000);
    arm.repeatability.rotation_sigma_deg =
        rep->Number("rotation_sigma_deg", arm.repeatability.rotation_sigma_deg, 0, 180);
  }

  const ArmMove move = MoveSectionArm(node, arm, arm_path, state.noise_seed);
  state.joints_rad.assign(move.joints_rad.data(), move.joints_rad.data() + kArmJoints);
  state.cam_from_marker_commanded = move.cam_from_marker_commanded;
  state.cam_from_marker_actual = move.cam_from_marker_actual;
  if (!(state.cam_from_marker_actual.translation.z() > 0)) {
    throw node.MakeError(node.Has("target") ? "target" : "joints_deg",
                         "the carried marker ends up behind the camera (z <= 0)");
  }
  out.world_from_cam = arm.world_from_cam;
  if (const auto links = node.FindChild("links")) out.links = LoadArmLinks(*links, arm, move);
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Allowed top-level keys of a scene file. Modules that read their own section from the
// scene file add its name here (one line each); the loader rejects everything else.
const std::vector<std::string>& SceneTopLevelKeys() {
  static const std::vector<std::string> kKeys = {
      "camera",      // scene: explicit intrinsics or {preset: NAME}
      "render",      // scene: RenderOptions
      "markers",     // scene: list of markers with cam_from_marker
      "background",  // scene: Background
      "seed",        // scene: uint64
      // optics: PhysicsSettings (scene/physics_config.h)
      "light", "optics", "sensor", "exposure_us", "motion",
      // gltf / arm: meshes in the world and the arm that carries a marker (scene.h).
      "gltf", "arm", "world_from_cam",
      "camera_model",  // a fitted camera model file (scene/camera_model.h)
      "randomize",     // a new scene per frame (scene/randomize.h)
  };
  return kKeys;
}

// DESIGN §2: {rvec_rad | rvec_deg: [3], translation_m: [3]}, the rotation vector in radians
// or in degrees (exactly one of the two).
Rigid3d ParsePose(const ConfigNode& node) {
  if (!node.IsMap()) {
    throw node.MakeError("", "expected {rvec_rad | rvec_deg: [rx, ry, rz], translation_m: [x, y, z]}");
  }
  node.CheckKeys({"rvec_rad", "rvec_deg", "translation_m"});
  const bool deg = node.Has("rvec_deg");
  if (deg && node.Has("rvec_rad")) throw node.MakeError("rvec_deg", "give rvec_rad or rvec_deg, not both");
  const char* key = deg ? "rvec_deg" : "rvec_rad";
  const auto r = node.Numbers(key, 3);
  const auto t = node.Numbers("translation_m", 3);
  const double to_rad = deg ? kDegToRad : 1.0;
  return CheckedPose(node, key, Eigen::Vector3d(r[0], r[1], r[2]) * to_rad, Eigen::Vector3d(t[0], t[1], t[2]));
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

void CheckRenderSize(const CameraIntrinsics& camera, const RenderOptions& render, const std::string& file,
                     const std::string& key) {
  const int64_t pixels = static_cast<int64_t>(camera.width) * camera.height;
  if (pixels > render.max_pixels) {
    throw Error(file, key, std::to_string(camera.width) + "x" + std::to_string(camera.height) + " = " +
                               std::to_string(pixels) + " pixels is above render.max_pixels (" +
                               std::to_string(render.max_pixels) + "); raise it in the scene to allow it");
  }
}

Scene LoadSceneFile(const std::string& path, const std::string& presets_dir_in) {
  return LoadScene(ConfigNode::LoadFile(path), presets_dir_in);
}

Scene LoadScene(const ConfigNode& root, const std::string& presets_dir_in) {
  const std::string& path = root.file();
  if (!root.IsMap()) throw Error(path, "", "expected a scene (YAML map with camera, markers, ...)");
  root.CheckKeys(SceneTopLevelKeys());
  const std::string presets_dir =
      presets_dir_in.empty() ? DefaultPresetsDir(path, "") : presets_dir_in;

  Scene scene;
  scene.source_file = path;
  scene.camera = ParseCameraSection(root.Child("camera"), presets_dir);
  if (root.Has("render")) scene.render = ParseRender(root.Child("render"));
  CheckRenderSize(scene.camera, scene.render, path, "camera");
  if (root.Has("background")) scene.background = ParseBackground(root.Child("background"));
  {
    // optics: a scene's optics/sensor sections start from the camera preset's (if any).
    PhysicsSettings preset_physics;
    const ConfigNode camera = root.Child("camera");
    if (camera.Has("preset")) {
      preset_physics = LoadCameraPresetPhysics(
          ResolveCameraPreset(camera.String("preset"), presets_dir, camera.file()));
    }
    scene.physics = ParsePhysicsSections(root, preset_physics);
  }
  if (root.Has("camera_model")) {
    for (const std::string& key : PhysicsSceneKeys()) {
      if (root.Has(key)) {
        throw root.MakeError("camera_model", "a fitted camera model replaces the physical "
                                             "sections; remove `" + key + "` or `camera_model`");
      }
    }
    const std::string path = SceneRelativePath(root, "camera_model");
    try {
      scene.camera_model = LoadCameraModelFile(path);
    } catch (const Error& e) {
      throw root.MakeError("camera_model", e.what());
    }
  }
  scene.seed = static_cast<uint64_t>(root.Integer64("seed", 0, 0));
  if (root.Has("randomize")) {
    if (root.Has("arm")) throw root.MakeError("randomize", "an arm poses its marker itself: remove `arm` or `randomize`");
    scene.randomize = std::make_shared<const RandomizeSpec>(
        ParseRandomize(root.Child("randomize"), root, presets_dir, scene.physics.optics.has_value()));
  }

  // The world (scene.h): the camera's pose in it, from the top level or the arm section.
  std::optional<Rigid3d> world_from_cam;
  if (root.Has("world_from_cam")) world_from_cam = ReadPoseConfig(root.Child("world_from_cam"));

  const ConfigNode markers_node = root.Child("markers");
  if (markers_node.IsSequence() && static_cast<int64_t>(markers_node.yaml().size()) > scene.render.max_markers) {
    throw root.MakeError("markers", std::to_string(markers_node.yaml().size()) + " markers is above render.max_markers (" +
                                        std::to_string(scene.render.max_markers) + "); raise it in the scene to allow it");
  }
  const std::vector<ConfigNode> markers = markers_node.Elements();
  std::optional<ParsedArm> arm;
  if (root.Has("arm")) {
    arm = ParseArmSection(root.Child("arm"), markers.size(), scene.seed, world_from_cam);
    world_from_cam = arm->world_from_cam;
  }
  if (world_from_cam) scene.cam_from_world = world_from_cam->Inverse();

  for (size_t i = 0; i < markers.size(); ++i) {
    const ConfigNode& m = markers[i];
    MarkerInstance instance;
    instance.model = CreateMarkerModel(m, {"cam_from_marker"});
    if (arm && static_cast<size_t>(arm->state.marker_index) == i) {
      // Carried by the arm: drawn where it really is (with the repeatability error).
      if (m.Has("cam_from_marker")) {
        throw m.MakeError("cam_from_marker", "this marker is carried by the arm (arm.marker = " +
                                                 std::to_string(i) + "): its pose comes from the joints");
      }
      instance.cam_from_marker = arm->state.cam_from_marker_actual;
    } else if (scene.randomize && !m.Has("cam_from_marker")) {
      // Drawn for each frame (DrawRandomScene); facing the camera at 1 m until then.
      instance.cam_from_marker = Rigid3d::FromRvecTvec(Eigen::Vector3d(3.14159265358979323846, 0, 0),
                                                       Eigen::Vector3d(0, 0, 1));
    } else {
      // Given directly: relative to the camera, whatever the world is.
      instance.cam_from_marker = ParsePose(m.Child("cam_from_marker"));
      if (!(instance.cam_from_marker.translation.z() > 0)) {
        throw m.MakeError("cam_from_marker.translation_m",
                          "the marker centre must be in front of the camera (z > 0)");
      }
    }
    scene.markers.push_back(std::move(instance));
  }

  if (root.Has("gltf")) {
    for (const ConfigNode& entry : root.Child("gltf").Elements()) scene.meshes.push_back(ParseGltfEntry(entry));
  }
  if (arm) {
    if (arm->links) scene.meshes.push_back(arm->links);
    scene.arm = arm->state;
  }
  return scene;
}

}  // namespace ringsim
