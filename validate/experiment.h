// Experiment configs (configs/experiments/*.yaml) and the frames they expand to.
//
//   name: quickstart                    # required, [a-z0-9_]+
//   description: "..."                  # free text for the report
//   paper: {section: "5.2", tables: [2]}  # where the paper's figures are (paper_tables.yaml)
//   scene: ../scenes/default.yaml       # base scene: camera, render, light/optics/sensor;
//                                       # its markers are replaced by `markers` below
//   markers:                            # the marker entries of a scene file (family, id,
//     - {family: ring, size_mm: 90}     # size_mm, dictionary, ...) plus offset_mm: [x, y]
//                                       # or [x, y, z] (z: along the board normal, toward
//                                       # the camera)
//   layout: separate                    # separate: one marker per frame; together: all
//   detectors: [ring, ring_paper, {name: apriltag, label: tag, options: {...}}]
//                                       # names as `--detector` spells them (ring_paper: the
//                                       # ring with the paper preset); a map entry may give
//                                       # {name, preset, label} instead
//                                       # an entry may hold options: {...} inline or
//                                       # config: ../detectors/apriltag.yaml (a --detector-config
//                                       # file, relative to this file; its detector: key names it)
//   sweep:                              # axes; each a list or {from, to, step}; the product
//     distance_m: [1, 2]                # is the set of sweep points (last axis fastest)
//     yaw_deg: [0, 30]                  # rotation about the camera's y axis (and pitch_deg: x,
//                                       # roll_deg: z), applied to a marker facing the camera
//     exposure_us: [1000]  size_mm: [90]  offset_x_mm / offset_y_mm: [0]
//     camera: [jhsm130bs_640x480]       # camera presets (resolution): names in
//                                       # configs/cameras/ or paths relative to this file
//   A sweep axis that changes no image (exposure_us without a sensor, or with motion whose
//   shutter_us is fixed) is not an error; Experiment::warnings says so.
//   frames_per_point: 3                 # >= 1
//   seed: 1                             # the sweep seed; frame i renders with DeriveSeed(seed, i)
//   save_images: false                  # true: the output holds a labelled dataset (images/)
//   save_exr: false                     # true (with save_images): also NNNNNN.exr beside each
//                                       # image, as `render --exr`, so `ringsim export` takes it
//   randomize: {pose: ..., light: ...}  # each frame draws its scene (scene/randomize.h): the
//                                       # poses of the frame's markers and more; over the scene's
//                                       # own randomize:. Pose axes, arm and trajectory refused.
//   groups: point                       # relative protocol groups: point | frame | none |
//                                       # [axis, ...] (frames sharing those axes' values)
//   flip_threshold_deg: 30
//   arm_repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
//                                       # optional: the true pose scatters around the commanded
//                                       # one (which the label records as arm_cam_from_marker);
//                                       # with `arm:` it replaces the arm file's repeatability
//   trajectory: ../trajectories/paper_xy.yaml
//                                       # optional: the poses come from a trajectory file
//                                       # (scene/trajectory.h) instead of the geometric axes
//                                       # (distance, angles, offsets); the sweep may still hold
//                                       # exposure_us, size_mm and camera. One sweep point per
//                                       # (pose, other axes), the pose slowest. frames_per_point
//                                       # defaults to the poses' `frames` (which must then agree).
//                                       # Groups default to the trajectory's groups.
//   arm:                                # optional: every pose is reached by the arm
//     file: ../arms/ur5e.yaml           #   (scene/arm.h): IK, then the arm's repeatability
//     mount: rail                       #   arm | rail; default: each pose's mount, or rail
//     world_from_base: {rvec_deg: [..], translation_m: [..]}   # optional overrides
//     world_from_cam: {...}
//                                       # The frame's Scene::arm and the label's markers'
//                                       # arm_cam_from_marker hold the commanded pose (what the
//                                       # controller reports); the renderer draws the actual one.
//
//   lab: ../lab/paper_lab.yaml         # optional: the lab's error sources (scene/lab.h), a
//                                       # map of sources or a file holding `lab:`; absent: none
//   error_budget: true                  # optional (needs lab): the sweep runs once per lab
//                                       # condition: ideal (no source), lab (every source),
//                                       # without_<source> and only_<source> for each source on;
//                                       # the condition is the slowest part of the sweep point
//                                       # and each row's group starts "budget=<condition>/";
//                                       # summary.json gets error_budget (validate/summary.h);
//                                       # the conditions share frame seeds (frame k of every
//                                       # condition draws the same noise and arm scatter), so
//                                       # their frames pair
//   error_budget_marginals: false       # optional, default true: false leaves out the
//                                       # without_<source> conditions (half the frames)
//
// Frame numbering: frame = ((point * markers + marker) * frames_per_point + repeat) for the
// separate layout; markers = 1 for together. Everything is checked when the file is loaded,
// before any frame is rendered; errors name the file and key.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/config.h"
#include "scene/arm.h"
#include "scene/lab.h"
#include "scene/marker_model.h"
#include "scene/scene.h"
#include "scene/trajectory.h"
#include "validate/frame_detector.h"
#include "validate/frame_rows.h"
#include "validate/paper_tables.h"

namespace ringsim {

struct ExperimentMarker {
  MarkerSpec spec;
  // In the board frame: x, y in its plane, z along its normal (toward the camera when the
  // board faces it), so markers can sit at different depths (section 5.7.4's vertical case).
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  std::string key;  // config key path, for messages
};

struct ExperimentDetector {
  std::string label;   // column value in frames.csv; default: the name (+ "_" + preset if not default)
  std::string name;    // registry name; a user's detector: its name (= label)
  std::string preset = "default";
  std::optional<ConfigNode> options;
  // A user's detector (a command, a Python callable, a detection file): makes its
  // FrameDetector per worker. Empty for the registry's detectors, which CreateDetector makes.
  FrameDetectorFactory make;
  // The family its detections are matched against; "" means `name` (a registry name is its
  // family). A user's detector names the family it finds.
  std::string family;
  // Where the detections come from, as the report says it ("" for the built-ins):
  // "command: python3 my_detector.py", "file: dets.jsonl (ringsim detection lines)", ...
  std::string source;

  const std::string& Family() const { return family.empty() ? name : family; }
  bool BuiltIn() const { return !make; }
};

struct SweepAxis {
  std::string name;            // distance_m, yaw_deg, ..., camera
  std::vector<double> values;  // numbers (camera: indices into camera_presets)
};

// One run of the sweep's points under a set of lab sources.
struct LabCondition {
  std::string name;  // "" (no error budget), ideal, lab, without_<source>, only_<source>
  LabOptions lab;
};

// The error budget's conditions for the sources on in `lab`, in their order: ideal, lab, then
// without_<s> for each source s, then only_<s> for each.
std::vector<LabCondition> ErrorBudgetConditions(const LabOptions& lab, bool marginals = true);

struct Experiment {
  std::string file;
  std::string name;
  std::string description;
  std::string paper_section;
  ExperimentPaperTables paper_tables;  // `paper: {tables:}` and their transcriptions
  std::string scene_file;
  Scene base_scene;
  std::vector<ExperimentMarker> markers;
  bool together = false;
  std::vector<ExperimentDetector> detectors;
  std::vector<SweepAxis> axes;
  std::vector<std::string> camera_presets;      // names for the camera axis
  std::vector<CameraIntrinsics> camera_values;  // resolved presets
  int frames_per_point = 1;
  uint64_t seed = 0;
  bool save_images = false;
  bool save_exr = false;  // images/ also holds the EXRs (needs save_images)
  std::string groups_mode = "point";  // point | frame | none | axes
  std::vector<std::string> group_axes;
  double flip_threshold_deg = 30;
  std::optional<double> arm_translation_sigma_mm, arm_rotation_sigma_deg;
  std::optional<Trajectory> trajectory;  // `trajectory:`; the poses are its poses
  std::optional<ArmModel> arm;           // `arm:`
  std::optional<Mount> arm_mount;        // `arm: mount:`; nullopt: the pose's own mount
  LabOptions lab;                        // `lab:`; every source off without it
  bool error_budget = false;             // `error_budget:`
  bool error_budget_marginals = true;    // `error_budget_marginals:` (without_<source> conditions)
  // The conditions the sweep points run under (slowest): one {"", lab} without an error
  // budget; empty means the same (an Experiment built in code).
  std::vector<LabCondition> conditions;
  // FNV-1a of every file read while loading (FileReadRecorder: experiment, scene, camera
  // presets, detector configs, arm, trajectory, glTF and its buffers) and the seed.
  std::string fingerprint;
  // The `ringsim sweep` overrides this run was loaded with (ExperimentOverrides), one entry
  // each as the command line spells it ("--frames-per-point 10", "--detectors [...]"), in a
  // fixed order; empty: the file as written. They are part of the fingerprint, and the
  // summary and report list them, so a run that is not the file as written says so.
  std::vector<std::string> overrides;
  // Things that are not errors but are probably not what the author meant, one line each as
  // `file:key: what` (an old spelling of a detector; a sweep axis that changes no image, e.g.
  // exposure_us on an ideal camera). `ringsim sweep` prints them as warnings.
  std::vector<std::string> warnings;

  int64_t NumPoints() const;
  int64_t NumFrames() const;
  // The commanded pose differs from the true one (an arm, arm_repeatability or the lab's
  // hand-eye error).
  bool HasArm() const {
    return arm.has_value() || arm_translation_sigma_mm.has_value() || lab.hand_eye.has_value();
  }
  int NumConditions() const { return conditions.empty() ? 1 : static_cast<int>(conditions.size()); }
  // The lab sources of condition `condition` (FramePlan::condition).
  const LabOptions& LabOf(int condition) const;
};

// `ringsim sweep`'s replacements for keys of an experiment file, so a cut-down file runs at
// full size without a copy of it. Unset fields leave the file's value.
struct ExperimentOverrides {
  // `--frames-per-point N`: replaces frames_per_point (and a trajectory's per-pose frames);
  // 1 to 100000, as the file's key.
  std::optional<int64_t> frames_per_point;
  // `--detectors LIST`: replaces detectors:. The YAML list of the file's `detectors:` key
  // (`[ring, {name: checkerboard, options: {time_budget_ms: 2000}}]`) or, without the
  // brackets, a comma list of names (`ring,apriltag`). A `config:` path is relative to the
  // working directory. "" leaves the file's list.
  std::string detectors;
};

// Loads and checks an experiment (including the base scene, every marker, every detector name
// and camera preset). `source_dir` is the repository root used for configs/cameras.
// `lab_file` (`ringsim sweep --lab`), when not empty, is a file holding `lab:` that replaces
// the experiment's own `lab:` (so one preset runs every experiment unchanged); it is part of
// the fingerprint. `overrides` replace keys of the file (Experiment::overrides records them);
// a bad override throws Error("", "--frames-per-point" or "--detectors...", what).
Experiment LoadExperiment(const std::string& path, const std::string& lab_file = "",
                          const ExperimentOverrides& overrides = {});

// Hex FNV-1a over the bytes of `paths` (in an order that does not depend on their names)
// and `extra`.
std::string FingerprintFiles(const std::set<std::string>& paths, const std::string& extra);

// What frame i is.
struct FramePlan {
  int64_t frame = 0;
  int point = 0;
  int marker = -1;  // index into markers for the separate layout, -1: all (together)
  int repeat = 0;
  uint64_t seed = 0;
  SweepValues values;
  std::string group;
  int pose = -1;  // index into trajectory->poses, -1 without a trajectory
  int condition = 0;  // index into conditions (the error budget's), 0 without one
  // Index into camera_values (the `camera` axis), -1: the base scene's camera. The camera is
  // carried by index, not found again by its resolution: two presets of one size with
  // different lenses are two cameras.
  int camera = -1;
};
FramePlan PlanFrame(const Experiment& experiment, int64_t frame);

// The camera of a frame: camera_values[plan.camera], or the base scene's camera.
const CameraIntrinsics& FrameCamera(const Experiment& experiment, const FramePlan& plan);

// The scene of a frame: base scene, the frame's camera (plan.camera) and exposure, its markers
// posed.
// `commanded` receives the commanded (arm-reported) cam_from_marker of each marker. With an
// arm, the scene's `arm` holds the joints and both poses of the (first) carried marker.
Scene BuildFrameScene(const Experiment& experiment, const FramePlan& plan,
                      std::vector<Rigid3d>* commanded);

// The target cam_from_board of a frame (board = the marker, or the board of the together
// layout): the trajectory pose, or the geometric axes' pose facing the camera.
Rigid3d TargetCamFromBoard(const Experiment& experiment, const FramePlan& plan);

// Axis names accepted under `sweep:`.
const std::vector<std::string>& SweepAxisNames();

}  // namespace ringsim
