// Randomised scenes: a scene's (or an experiment's) `randomize:` section draws a new scene
// for every frame from the frame's seed (DESIGN §6, "Randomised scenes").
//
//   randomize:
//     markers_per_frame: [1, 3]     # how many of the scene's markers a frame shows (default all)
//     pose:
//       distance_m: [0.5, 3.0]      # camera centre to marker origin, m
//       position_in_view: 0.8       # marker origin's pixel uniform in the central 0.8 of the
//                                   # image, per axis, (0, 1]
//       tilt_deg: [0, 60]           # angle between the marker normal and the line to the
//                                   # camera: a cone, uniform over its solid angle, [0, 89]
//       roll_deg: [-180, 180]       # turn about the marker normal
//       min_visible_fraction: 0.9   # of a 16 x 16 grid of sheet points inside the image
//       min_gap_px: 2               # between the projected sheets of two markers: no overlap
//       max_attempts: 1000          # draws per marker before the frame is an error
//     light: {illuminance_lux: {log_uniform: [200, 5000]}, ambient_fraction: [0.1, 0.5],
//             direction_deg: [0, 60]}
//     exposure_us: {log_uniform: [200, 5000]}
//     defocus: {focus_distance_m: [1, 5], f_number: [2.8, 11]}     # needs an optics section
//     motion: {speed_m_per_s: [0, 0.5], angular_speed_deg_per_s: [0, 20],
//              instant_spacing_px: 0.5}  # shutter instants at most 0.5 px of travel apart
//     camera_presets: [jhsm130bs_1280x1024, jhsm130bs_640x480]
//     images:                       # photographs for the background and the distractors
//       folders: [/usr/share/backgrounds]  # relative to the scene file (exclude: [fnmatch patterns])
//       allow_outside_folder: true         # outside its folder (absolute, ../) only with this
//       max_images: 256               # all folders together, [1, 4096]: the input budget
//     background: {distance_m: [4, 8], tilt_deg: [0, 30]}   # a photo plane behind the markers
//     distractors: {count: [0, 3], size_m: [0.05, 0.3], aspect: [0.5, 2], distance_m: [0.3, 3],
//                   tilt_deg: [0, 60], occluding_fraction: 0.5}
//
// Every value is a number (fixed), [lo, hi] (uniform) or {log_uniform: [lo, hi]} (lo > 0;
// uniform in log: for scale quantities such as light and exposure). Every key is optional;
// a section not given leaves that part of the scene as the file has it.
//
// The draw (DrawRandomScene), in this order, from Rng(DeriveSeed(frame seed, "rand")), so
// it depends on the frame's seed alone (never on the thread count or the other frames):
//   1. camera preset (uniform among camera_presets): intrinsics and the preset's optics and
//      sensor, under the scene's own sections as when the scene names that preset;
//   2. light: illuminance E, ambient share a, direction theta from the optical axis and an
//      azimuth uniform in [0, 360): the key light becomes E a from all directions plus a point
//      light 10 m from the scene centre (z = mid distance) in that direction, giving
//      E (1 - a) to a surface facing it (scene/physics_config.h LightSettings, PointLight);
//   3. exposure_us; 4. focus_distance_m and f_number; 5. motion: a velocity of the drawn
//      speed and an angular velocity of the drawn rate, each about a direction uniform on
//      the sphere;
//   6. markers: the count, then which markers (uniform, without replacement, in scene
//      order), then each marker's pose: distance, pixel in view, tilt, tilt azimuth
//      (uniform), roll. A pose is redrawn until every sheet corner is in front of the camera,
//      the visible fraction is reached and its projected sheet (convex hull of 32 boundary
//      points) keeps min_gap_px from every marker placed before it. With
//      motion.instant_spacing_px, the frame's motion.time_samples then follows from the
//      placed sheets' image travel over the shutter (no random number is drawn for it);
//   7. distractors: the count, then each one: image, crop, occluding or not (occluding_fraction,
//      when markers were placed), size (size_m the longer side, aspect its width / height,
//      log-uniform), where: an occluding one over a drawn marker (the marker first, then a pixel
//      within the marker's projected radius of its centre, then a depth of 0.3-0.9 of the
//      marker's), a free one at a pixel uniform in the image and a drawn distance; tilt,
//      tilt azimuth and roll as the markers'. Redrawn (up to 100 times, then dropped) until
//      every corner is in front of the camera;
//   8. background: image, distance (along the optical axis to the plane's centre), tilt,
//      tilt azimuth; the plane is pushed back until every marker and distractor corner is
//      at least 0.05 m in front of it, and sized to cover the image (its corner and edge-midpoint
//      rays, 10 % margin); the photo crop has the quad's aspect, 50-100 % of the photo's side.
// Photo planes are textured meshes (render/: the photo's grey as sRGB, nearest texel; the
// edge pass refines their silhouettes, not their texture). They hide markers behind them,
// so the label's masks and keypoint visibility see the occlusion.
// RandomDraws records every value drawn; the label holds it as "randomize" (DESIGN §5).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/camera.h"
#include "core/config.h"
#include "core/image.h"
#include "scene/physics_config.h"

namespace ringsim {

struct Scene;
struct GltfScene;

// The source_file of the GltfScene that holds a frame's photo planes (the renderer keys
// their edges by silhouette alone).
inline constexpr const char* kRandomPhotoPlanesSource = "randomize:photo_planes";

// A drawn value: fixed (lo == hi), uniform in [lo, hi], or uniform in log.
struct RandomRange {
  double lo = 0, hi = 0;
  bool log_uniform = false;
};

struct RandomPoseSpec {
  RandomRange distance_m{1.0, 3.0};
  double position_in_view = 0.8;     // (0, 1]
  RandomRange tilt_deg{0, 60};       // [0, 89]
  RandomRange roll_deg{-180, 180};
  double min_visible_fraction = 0.9; // [0, 1]
  double min_gap_px = 2;             // >= 0
  int max_attempts = 1000;           // [1, 1000000]
};

struct RandomCameraPreset {
  std::string name;  // as written
  CameraIntrinsics camera;
  PhysicsSettings physics;  // the scene's sections over the preset's
};

// Photographs (`images:`), sorted by path, each as grey with its longer side reduced to
// [kRandomPhotoSidePx, 2 kRandomPhotoSidePx) when larger (ReadGreyPhoto).
inline constexpr int kRandomPhotoSidePx = 1024;
struct RandomPhotos {
  std::vector<std::string> paths;
  std::vector<ImageU8> images;
};

struct RandomBackgroundSpec {
  RandomRange distance_m{4, 8};  // [0.1, 1e4]
  RandomRange tilt_deg{0, 30};   // [0, 60]
};

struct RandomDistractorSpec {
  RandomRange count{0, 3};       // whole numbers, [0, 100]
  RandomRange size_m{0.05, 0.3}; // the longer side, [0.001, 100]
  RandomRange aspect{0.5, 2};    // width / height, [0.05, 20]
  RandomRange distance_m{0.3, 3};  // free distractors, [0.02, 1e4]
  RandomRange tilt_deg{0, 60};   // [0, 80]
  double occluding_fraction = 0.5;  // [0, 1]
};

struct RandomizeSpec {
  std::string file;  // for messages
  std::optional<RandomRange> markers_per_frame;  // integer bounds; nullopt: every marker
  RandomPoseSpec pose;
  std::optional<RandomRange> illuminance_lux, ambient_fraction, light_direction_deg;
  std::optional<RandomRange> exposure_us;
  std::optional<RandomRange> focus_distance_m, f_number;
  std::optional<RandomRange> speed_m_per_s, angular_speed_deg_per_s;
  // motion.instant_spacing_px: each frame renders as few shutter instants as keep consecutive
  // ones at most this far apart on the image (the farthest-travelling point of a marker's
  // sheet outline), at least 1 and at most the scene's motion.time_samples. nullopt: always
  // the scene's time_samples.
  std::optional<double> instant_spacing_px;
  std::vector<RandomCameraPreset> camera_presets;
  std::shared_ptr<const RandomPhotos> photos;  // null without `images:`
  std::optional<RandomBackgroundSpec> background;    // needs photos
  std::optional<RandomDistractorSpec> distractors;   // needs photos
};

// Parses a `randomize:` section. `scene_root` is the scene file's root (its physics sections
// go over each camera preset's), `presets_dir` where bare preset names live.
// `scene_has_optics`: the scene has an optics section, which defocus needs (with
// camera_presets: every preset's physics must have one). Throws
// Error(file, "randomize.<key>", ...) on unknown keys and out-of-range values.
RandomizeSpec ParseRandomize(const ConfigNode& node, const ConfigNode& scene_root,
                             const std::string& presets_dir, bool scene_has_optics);

struct RandomMarkerDraw {
  int scene_marker = 0;  // index into the scene's markers before the draw
  double distance_m = 0;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // where the origin was put
  double tilt_deg = 0, tilt_azimuth_deg = 0, roll_deg = 0;
  double in_view_fraction = 0;  // of the 16 x 16 sheet grid
  int attempts = 0;             // draws until this pose was accepted
};

// A photo plane: a crop of a photo on a quad of size_m, corners in the camera frame (top-left,
// top-right, bottom-right, bottom-left of the crop).
struct RandomPlaneDraw {
  int photo = 0;                 // index into RandomPhotos (the label gives its path)
  Eigen::Vector4d crop_px = Eigen::Vector4d::Zero();  // x0, y0, x1, y1 in the reduced photo
  Eigen::Vector2d size_m = Eigen::Vector2d::Zero();    // width, height
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero(); // distractors: where its centre was put
  double distance_m = 0;         // camera to the centre (background: along the optical axis)
  double tilt_deg = 0, tilt_azimuth_deg = 0, roll_deg = 0;
  int occludes_marker = -1;      // distractors: index into the frame's markers, -1: free
  std::vector<Eigen::Vector3d> corners_cam;
};

struct RandomDraws {
  uint64_t seed = 0;  // the stream: DeriveSeed(frame seed, "rand")
  std::string camera_preset;  // "" without camera_presets
  std::vector<RandomMarkerDraw> markers;
  std::optional<double> illuminance_lux, ambient_fraction, light_direction_deg, light_azimuth_deg;
  std::optional<double> exposure_us, focus_distance_m, f_number;
  std::optional<Eigen::Vector3d> velocity_m_per_s, angular_velocity_deg_per_s;
  // With instant_spacing_px: the sheets' largest image travel over the shutter, px, and the
  // time_samples it chose.
  std::optional<double> motion_travel_px;
  std::optional<int> time_samples;
  std::vector<RandomPlaneDraw> distractors;
  std::optional<RandomPlaneDraw> background;
  std::shared_ptr<const RandomPhotos> photos;  // for the label's image paths
};

// The frame's scene: `base` with its markers, camera and physics drawn by `base.randomize`
// (which must be set). Throws Error(spec.file, "randomize.pose", ...) when a marker cannot be
// placed in max_attempts draws.
Scene DrawRandomScene(const Scene& base, uint64_t frame_seed, RandomDraws* draws);

// The label's "randomize" object (DESIGN §5).
nlohmann::json RandomDrawsToJson(const RandomDraws& draws);

// The fraction of a 16 x 16 grid of points of the sheet [-hx, hx] x [-hy, hy] (cell centres)
// that project inside the image [-0.5, w - 0.5) x [-0.5, h - 0.5).
double InViewFraction(const CameraIntrinsics& camera, const Eigen::Matrix3d& rotation,
                      const Eigen::Vector3d& translation_m, const Eigen::Vector2d& half_extent_m);

}  // namespace ringsim
