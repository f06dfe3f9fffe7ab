// The simulated 6-DoF arm that holds a marker in front of a fixed camera (paper §5.5: the
// marker at the end of the arm, the camera fixed on the platform).
//
// Frames (all b_from_a, metres): world; base (the arm's DH base, at rail position 0);
// flange (DH link 6); marker (DESIGN §2, rigidly mounted on the flange); cam (OpenCV).
//   cam_from_marker = cam_from_world * world_from_base * base_from_flange(q) * flange_from_marker
// An optional linear rail carries the base along a world axis, for distances beyond the
// arm's reach (paper §5.3 moves the marker from 0.5 to 7.2 m).
//
// Repeatability: the pose the arm really reaches differs from the commanded one by a seeded
// random rigid error, applied in the flange frame (the arm's accuracy is stated at the
// flange). Both poses are kept: the commanded one is what the robot controller reports, the
// actual one is what the renderer draws.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/config.h"
#include "core/rigid3d.h"
#include "core/rng.h"
#include "scene/gltf_scene.h"
#include "scene/kinematics.h"

namespace ringsim {

struct RepeatabilityModel {
  // Standard deviation of each of the three flange-frame translation components, mm, >= 0
  // (the paper's arm: 0.03 mm).
  double translation_sigma_mm = 0.03;
  // Standard deviation of each of the three rotation-vector components, deg, >= 0 (the
  // paper's arm: 0.003 deg).
  double rotation_sigma_deg = 0.003;
};

struct RailModel {
  Eigen::Vector3d axis_world = Eigen::Vector3d::UnitX();  // unit direction of travel
  double min_m = 0.0;  // travel range of the carriage, min_m <= 0 <= max_m
  double max_m = 0.0;
  double translation_sigma_mm = 0.0;  // carriage repeatability along the axis, >= 0
};

struct ArmModel {
  std::string name;         // "UR5e"
  std::string source_file;  // for messages
  KinematicChain chain;
  JointVector home_joints_rad = JointVector::Zero();  // within the limits
  Rigid3d world_from_base;     // at rail position 0
  Rigid3d flange_from_marker;  // the mount
  Rigid3d world_from_cam;      // the fixed camera
  RepeatabilityModel repeatability;
  std::optional<RailModel> rail;

  Rigid3d CamFromMarker(const JointVector& q_rad, double rail_position_m = 0.0) const;
  Rigid3d WorldFromBase(double rail_position_m) const;
};

// Loads an arm YAML (configs/arms/ur5e.yaml shows every key). Throws Error("file:key: ...")
// on unknown keys, missing keys, bad values, limits that do not bracket home_joints_deg.
ArmModel LoadArmFile(const std::string& path);
ArmModel ParseArm(const ConfigNode& root);

// A rigid pose in a config: {rvec_deg: [x, y, z]} or {rvec_rad: [...]} (OpenCV rotation
// vector; exactly one of the two, default no rotation) and translation_m: [x, y, z]
// (default 0). Throws Error naming file and key.
Rigid3d ReadPoseConfig(const ConfigNode& node);

// Rigid3d::FromRvecTvec after a range check naming `node`'s `rvec_key` or translation_m:
// each rvec component within +-kMaxRvecComponent rad, each translation within
// +-kMaxTranslationM. Every pose read from a config goes through it.
constexpr double kMaxRvecComponent = 1000;  // rad
constexpr double kMaxTranslationM = 1e6;    // m
Rigid3d CheckedPose(const ConfigNode& node, const std::string& rvec_key, const Eigen::Vector3d& rvec_rad,
                    const Eigen::Vector3d& translation_m);

// How the marker is brought to a target: the arm alone (base fixed at rail position 0) or
// the rail first (the carriage moves the base so that the target lies, along the rail axis,
// where the marker is at home_joints), then the arm.
enum class Mount { kArm, kRail };
const char* MountName(Mount mount);

struct ArmMove {
  bool reached = false;  // false: IK failed, `ik.message` says why; nothing below is valid
  IkResult ik;
  JointVector joints_rad = JointVector::Zero();  // commanded joints
  double rail_position_m = 0.0;                  // commanded carriage position
  Rigid3d base_from_flange_commanded;
  Rigid3d base_from_flange_actual;  // commanded * repeatability error
  Rigid3d world_from_base_commanded;
  Rigid3d world_from_base_actual;   // with the rail's error
  Rigid3d cam_from_marker_commanded;
  Rigid3d cam_from_marker_actual;
  uint64_t noise_seed = 0;
  uint64_t ik_seed = 0;  // IkOptions::seed of the restarts, recorded with the label
};

// A seeded draw of the arm's pose error, flange_commanded_from_flange_actual.
Rigid3d DrawRepeatabilityError(const RepeatabilityModel& model, Rng& rng);

// Commands the marker to `cam_from_marker_target`: rail (for Mount::kRail), IK, then the
// repeatability error drawn from `noise_seed`. `initial_joints_rad` seeds the IK (default
// home_joints).
ArmMove MoveMarkerTo(const ArmModel& arm, const Rigid3d& cam_from_marker_target, Mount mount,
                     const IkOptions& ik_options, uint64_t noise_seed,
                     const std::optional<JointVector>& initial_joints_rad = std::nullopt);

// Commands the joints directly (no IK): forward kinematics at rail position
// `rail_position_m`, then the repeatability error drawn from `noise_seed` exactly as in
// MoveMarkerTo's last step (so the same joints and seed give the same actual pose either
// way). `reached` is true; ik is left empty. Throws nothing: the caller checks the limits.
ArmMove MoveJointsTo(const ArmModel& arm, const JointVector& q_rad, uint64_t noise_seed,
                     double rail_position_m = 0.0);

// The `arm` section of a frame label: {"name", "mount", "reached", "joints_deg",
// "rail_position_m", "noise_seed", "ik": {"converged", residuals, "starts_tried", "seed"},
// "commanded": {"world_from_base", "base_from_flange", "cam_from_marker"}, "actual": {...}},
// poses as in DESIGN §5.
nlohmann::json ArmMoveToJson(const ArmModel& arm, const ArmMove& move, Mount mount);

// The arm's link meshes posed for drawing: nodes "link0".."link6" of `scene` (vertices in
// each link's DH frame, as in assets/lab/lab_scene.gltf) moved to
// world_from_base * base_from_link_i(q_rad). Pass the move's world_from_base_actual so the
// links follow the rail. Throws Error naming the scene file when a link node is missing.
std::vector<GltfMesh> PoseArmLinks(const ArmModel& arm, const GltfScene& scene,
                                   const JointVector& q_rad, const Rigid3d& world_from_base);

// Same, with the link nodes named by `link_nodes` (link index 0..6 -> node name; links not
// in the map are not drawn). Every mesh (glTF primitive) instanced by a named node is moved.
// Throws Error naming the scene file when a node has no mesh.
std::vector<GltfMesh> PoseArmLinks(const ArmModel& arm, const GltfScene& scene,
                                   const JointVector& q_rad, const Rigid3d& world_from_base,
                                   const std::map<int, std::string>& link_nodes);

}  // namespace ringsim
