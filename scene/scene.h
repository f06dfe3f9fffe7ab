// A scene: camera, render settings, markers with their poses, the background, and optional
// triangle meshes (glTF files, an arm's links) and the arm that carries a marker.
//
// Frames. The simple scene file (DESIGN §6) places markers relative to the camera
// (cam_from_marker); the camera frame is then the world frame and cam_from_world is the
// identity. With a `gltf:` or `arm:` section the world is the glTF / arm world (the lab of
// configs/arms/ur5e.yaml: z up, floor z = 0): meshes live in it, the camera sits at
// world_from_cam in it, and the marker an arm carries gets its cam_from_marker from the
// kinematics. Markers given directly (with cam_from_marker) stay camera-relative, and so
// does the background plane (cam_from_plane).
//
// Sections of the world (configs/scenes/lab.yaml uses each key):
//   world_from_cam: {rvec_deg | rvec_rad, translation_m}   the camera in the world (default:
//                   the arm file's when there is an arm, else the identity)
//   gltf: [{file, world_from_gltf: pose, nodes: [names]}]  meshes (LoadGltfScene; nodes:
//                   only these and their descendants)
//   arm: {file (arm YAML), joints_deg: [6] | target: cam_from_marker pose (solved by IK, an
//         error when unreachable), world_from_base, world_from_cam, flange_from_marker
//         (overrides of the arm file's), marker: index into markers (its entry has no
//         cam_from_marker), links: {file, nodes: {link index: node name}} (default link0 ..
//         link6; posed at the commanded joints by PoseArmLinks), repeatability: {seed,
//         translation_sigma_mm, rotation_sigma_deg} (default: the arm file's sigmas and a
//         seed derived from the scene seed)}
// File paths are relative to the scene file (or, when nothing is there, to the working
// directory).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/rigid3d.h"
#include "scene/camera_model.h"
#include "scene/gltf_scene.h"
#include "scene/lab.h"
#include "scene/marker_model.h"
#include "scene/physics_config.h"
#include "scene/render_options.h"

namespace ringsim {

struct RandomizeSpec;  // scene/randomize.h

struct MarkerInstance {
  std::shared_ptr<const MarkerModel> model;
  Rigid3d cam_from_marker;
};

// An infinite-extent matte plane behind the markers (or none: then rays that miss
// everything return `reflectance` as a uniform backdrop).
struct Background {
  double reflectance = 0.5;              // [0, 1]
  std::optional<Rigid3d> cam_from_plane;  // plane z = 0 of this frame; nullopt: no plane
};


// Throws Error(file, key, ...) when `camera` has more pixels than `render.max_pixels`.
void CheckRenderSize(const CameraIntrinsics& camera, const RenderOptions& render, const std::string& file,
                     const std::string& key);

// What an arm did to reach this frame (scenes and sweeps with an arm): written to the
// label's "arm" section (DESIGN §5: joints, commanded and actual poses).
// The marker it carries is rendered at cam_from_marker_actual (= markers[marker_index]).
struct ArmState {
  std::string arm_name;                // the arm file's `name`
  std::vector<double> joints_rad;      // commanded joints, as many as the arm has
  int marker_index = 0;                // index into Scene::markers of the carried marker
  Rigid3d cam_from_marker_commanded;   // what the controller reports (FK of the joints)
  Rigid3d cam_from_marker_actual;      // with the repeatability noise: where it really is
  uint64_t noise_seed = 0;             // seed of the repeatability draw (the label records it)
  std::string arm_file;                // the arm YAML, for the label ("" when unknown)
};

struct Scene {
  std::string source_file;  // for messages and provenance
  CameraIntrinsics camera;
  RenderOptions render;  // the `render:` section (scene/render_options.h)
  std::vector<MarkerInstance> markers;
  Background background;
  uint64_t seed = 0;
  // light / optics / sensor / exposure_us / motion (scene/physics_config.h); absent: ideal.
  PhysicsSettings physics;
  // `camera_model: FILE` (scene/camera_model.h, relative to the scene file): a camera fitted
  // to photographs, applied to the ideal render instead of the physical sections (a scene
  // gives one or the other).
  std::optional<CameraModel> camera_model;
  std::optional<ArmState> arm;  // set by an `arm:` section or by a sweep that moves an arm
  // Triangle meshes the renderer draws (render/embree_scene.h), vertices in the world frame:
  // one entry per `gltf:` file, plus the arm's posed links. Shared, so that copying a Scene
  // (one per motion instant) does not copy vertices. Meshes stay still during the exposure:
  // a `motion:` section moves the markers only (also the arm's, whose links do not follow).
  std::vector<std::shared_ptr<const GltfScene>> meshes;
  Rigid3d cam_from_world;  // where the world sits in the camera frame; identity: camera = world
  // The lab's light (scene/lab.h; set by an experiment's `lab:`): factors on the rendered
  // radiance per pixel, before the lens, the sensor or the camera model. nullopt: none.
  std::optional<LabIllumination> lab_illumination;
  std::optional<LabVignetting> lab_vignetting;
  // `randomize:` (scene/randomize.h): each frame draws its scene with DrawRandomScene.
  std::shared_ptr<const RandomizeSpec> randomize;
};

// Loads a scene YAML (DESIGN §6). `camera: {preset: NAME}` is looked up in `presets_dir`
// (configs/cameras by default, relative to the scene file's repository); `{preset: PATH}`
// (a '/' or a .yaml ending) is a file relative to the scene (ResolveCameraPreset).
// Throws Error naming file and key on anything malformed, unknown or out of range.
// An empty `presets_dir` means DefaultPresetsDir(path, "").
Scene LoadSceneFile(const std::string& path, const std::string& presets_dir);
// The same from a parsed YAML/JSON document (the Python module's scene dicts); its file()
// names the source in messages and anchors relative paths.
Scene LoadScene(const ConfigNode& root, const std::string& presets_dir);

// Where a scene file's camera presets live: "<scene folder>/../cameras" when that folder
// exists (a scene in configs/scenes/), else `fallback_dir` when not empty (a caller may pass
// <source dir>/configs/cameras), else "configs/cameras" under the working directory when it
// exists, else "<scene folder>/../cameras" (so the missing-preset error names it).
std::string DefaultPresetsDir(const std::string& scene_path, const std::string& fallback_dir);

// The top-level keys a scene file may hold (anything else is rejected). Sections that other
// modules parse themselves from the same file are listed here too.
const std::vector<std::string>& SceneTopLevelKeys();

// Parses a `{rvec_rad: [3], translation_m: [3]}` pose (OpenCV rvec); throws naming the key.
Rigid3d ParsePose(const ConfigNode& node);

}  // namespace ringsim
