// Ground truth of a rendered frame as typed data: what render/ returns (MakeFrameTruth) and
// validate/ consumes. JSON appears only at the file edge: FrameTruthToJson writes the frame
// label of DESIGN §5 (schema ringsim.frame/1, `NNNNNN.json` and the PNG's tEXt chunk),
// FrameTruthFromJson reads one. Inside a process the truth is never printed and parsed back.
//
// image_px of every keypoint is the exact projection (CameraIntrinsics::Project, with
// distortion) of its 3D point, not an ellipse or blob centre; nullopt ("image_px": null) for
// points behind the camera or beyond the lens model's valid radius.
//
// The reader fills the keys the validator and the exports use (the contract, plus the
// optional keys below: in_image, cam_from_marker_open/_close, arm_cam_from_marker, variant,
// sheet_half_extent_m, group, sweep, experiment, lab_condition). The provenance sections
// (FrameRecord: render, background, scene_file, camera_physics, camera_model, arm, meshes,
// cam_from_world, lab) are written, not read back: a FrameTruth read from a file has none.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/camera.h"
#include "core/rigid3d.h"
#include "render/renderer.h"
#include "render/sensor.h"
#include "scene/camera_model.h"
#include "scene/lab.h"
#include "scene/physics_config.h"
#include "scene/scene.h"

namespace ringsim {

// A pose as a label records it (DESIGN §2): the rotation matrix and the translation. The
// truth keeps the matrix, not a quaternion made from it, so that the label written from a
// FrameTruth holds the scene's pose exactly and every consumer (ToRigid) sees the Rigid3d a
// reader of that label sees. A quaternion -> matrix -> quaternion trip moves the last bits of
// most poses, which would make a sweep's rows differ from `ringsim validate` of the images
// it saved.
struct TruthPose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();

  TruthPose() = default;
  // Implicit: assigning a Rigid3d records it.
  TruthPose(const Rigid3d& pose)  // NOLINT(google-explicit-constructor)
      : rotation(pose.RotationMatrix()), translation_m(pose.translation) {}
  Rigid3d ToRigid() const { return Rigid3d(rotation, translation_m); }
};

struct TruthKeypoint {
  std::string name;
  Eigen::Vector3d marker_m = Eigen::Vector3d::Zero();  // marker frame, m
  std::optional<Eigen::Vector2d> image_px;  // nullopt when the point does not project
  bool in_image = false;  // image_px inside [-0.5, width - 0.5) x [-0.5, height - 0.5)
};

struct TruthMarker {
  std::string family;
  int id = 0;
  double size_m = 0;
  TruthPose cam_from_marker;  // at mid-exposure
  // At shutter open (first row) and close (last row): renders with light, optics, sensor or
  // motion (render/physical_camera.h); nullopt otherwise.
  std::optional<TruthPose> cam_from_marker_open, cam_from_marker_close;
  std::vector<TruthKeypoint> keypoints;
  double visible_fraction = 1.0;  // VisibleFractions (render/label.h), [0, 1]
  std::optional<TruthPose> arm_cam_from_marker;  // arm-reported (commanded) pose, when simulated
  // The code book ("variant": AprilTag family, ArUco dictionary, checkerboard "7x6"; "" for the
  // ring or when the label predates the key) and the printed sheet's half extents, m. The
  // writer also puts the code book under the scene file's key (tag_family, dictionary,
  // squares), derived from these two.
  std::string variant;
  std::optional<Eigen::Vector2d> sheet_half_extent_m;
};

// What the physical camera did (render/physical_camera.h), the label's "camera_physics".
struct CameraPhysicsRecord {
  double exposure_us = 0;  // us
  LightSettings light;     // the light used (the scene's, or the default)
  bool light_from_scene = false;
  OpticsSettings optics;   // the lens used
  bool optics_from_scene = false;
  std::optional<SensorSettings> sensor;  // nullopt: no sensor section
  SensorCounters sensor_stats;              // clipping counts of this frame
  MotionSettings motion;                 // the scene's motion, or the default (static)
  int time_samples = 1;                  // motion.time_samples with a motion section, else 1
  double shutter_us = 0;                 // time the shutter was open, us
  // Shutter open and close relative to mid-exposure, s (of the first marker); nullopt
  // without markers.
  std::optional<double> open_s, close_s;
};

// The arm that carried a marker (Scene::arm), the label's "arm".
struct ArmRecord {
  std::string name, file;
  int marker_index = 0;
  std::vector<double> joints_deg;  // commanded joints, deg
  uint64_t noise_seed = 0;
  Rigid3d cam_from_marker_commanded, cam_from_marker_actual;
};

struct MeshRecord {
  std::string file;   // glTF file
  size_t meshes = 0;  // meshes it holds
};

// Provenance: how the frame was made. Written, not read back (see the file comment).
struct FrameRecord {
  RenderOptions render;  // samples_per_pixel, edge_samples_per_pixel, jitter, reflectances
  Background background;
  std::string scene_file;
  std::optional<CameraPhysicsRecord> camera_physics;  // renders with physics only
  std::optional<CameraModel> camera_model;            // scenes with a fitted camera model
  std::optional<ArmRecord> arm;                       // scenes with an arm
  std::vector<MeshRecord> meshes;                     // scenes with glTF meshes
  Rigid3d cam_from_world;                             // written with meshes only
  std::optional<LabOptions> lab;                      // sweeps with a lab source on
};

struct FrameTruth {
  std::string file;   // the label's path (for messages), "" when rendered in memory
  std::string image;  // image file name, relative to the label's folder
  uint64_t seed = 0;  // the frame's seed
  CameraIntrinsics camera;
  std::optional<double> exposure_us;  // us; nullopt ("exposure_us": null): the ideal render
  std::vector<TruthMarker> markers;
  // Keys a sweep adds (validate/pipeline.h AddSweepKeys); written when `experiment` is set.
  std::string experiment;                // the experiment's name, "" when not from a sweep
  std::string group;                     // relative-protocol group, "" when absent
  std::map<std::string, double> sweep;   // "point" and the swept axes' values (no NaN)
  std::string lab_condition;             // the error budget's condition, "" without one
  // The draws of a `randomize:` section (scene/randomize.h RandomDrawsToJson), written as
  // the label's "randomize"; null: none.
  nlohmann::json randomize;
  FrameRecord record;
};

// The frame label of DESIGN §5. Keys are never renamed; the object's keys are sorted
// (nlohmann::json), so the bytes depend on the values only.
nlohmann::json FrameTruthToJson(const FrameTruth& truth);

// Throws Error(file, key, ...) on a missing or malformed key of the contract.
FrameTruth FrameTruthFromJson(const nlohmann::json& j, const std::string& file);
FrameTruth LoadFrameTruth(const std::string& path);

}  // namespace ringsim
