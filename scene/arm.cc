#include "scene/arm.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/json_io.h"

namespace ringsim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

Eigen::Vector3d ToVector3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

}  // namespace

Rigid3d CheckedPose(const ConfigNode& node, const std::string& rvec_key, const Eigen::Vector3d& rvec,
                    const Eigen::Vector3d& translation_m) {
  // Finite is not enough: rvec_rad [1e308, 0, 0] has an infinite norm and wrote a label
  // with a null rotation. Any rotation is within 2 pi; these bounds only keep
  // the arithmetic finite and exact enough.
  if (!(rvec.cwiseAbs().maxCoeff() <= kMaxRvecComponent)) {
    throw node.MakeError(rvec_key, "components must be within +-1000 rad (57296 deg)");
  }
  if (!(translation_m.cwiseAbs().maxCoeff() <= kMaxTranslationM)) {
    throw node.MakeError("translation_m", "components must be within +-1e6 m");
  }
  return Rigid3d::FromRvecTvec(rvec, translation_m);
}

Rigid3d ReadPoseConfig(const ConfigNode& node) {
  node.CheckKeys({"rvec_deg", "rvec_rad", "translation_m"});
  if (node.Has("rvec_deg") && node.Has("rvec_rad")) {
    throw node.MakeError("rvec_rad", "give rvec_deg or rvec_rad, not both");
  }
  Eigen::Vector3d rvec_rad = Eigen::Vector3d::Zero();
  if (node.Has("rvec_deg")) rvec_rad = ToVector3(node.Numbers("rvec_deg", 3)) * kDegToRad;
  if (node.Has("rvec_rad")) rvec_rad = ToVector3(node.Numbers("rvec_rad", 3));
  const Eigen::Vector3d translation_m =
      ToVector3(node.Numbers("translation_m", 3, std::vector<double>{0, 0, 0}));
  return CheckedPose(node, node.Has("rvec_deg") ? "rvec_deg" : "rvec_rad", rvec_rad, translation_m);
}

const char* MountName(Mount mount) { return mount == Mount::kRail ? "rail" : "arm"; }

Rigid3d ArmModel::WorldFromBase(double rail_position_m) const {
  Rigid3d world_from_base_moved = world_from_base;
  if (rail) world_from_base_moved.translation += rail_position_m * rail->axis_world;
  return world_from_base_moved;
}

Rigid3d ArmModel::CamFromMarker(const JointVector& q_rad, double rail_position_m) const {
  return world_from_cam.Inverse() * WorldFromBase(rail_position_m) *
         BaseFromFlange(chain, q_rad) * flange_from_marker;
}

namespace {

// One row of the DH table, its limits ordered.
DhJoint ParseDhJoint(const ConfigNode& j) {
  j.CheckKeys({"a_m", "d_m", "alpha_deg", "theta_offset_deg", "min_deg", "max_deg"});
  DhJoint joint;
  joint.a_m = j.Number("a_m");
  joint.d_m = j.Number("d_m");
  joint.alpha_rad = j.Number("alpha_deg", std::nullopt, -360, 360) * kDegToRad;
  joint.theta_offset_rad = j.Number("theta_offset_deg", 0.0, -360, 360) * kDegToRad;
  const double min_deg = j.Number("min_deg", std::nullopt, -720, 720);
  const double max_deg = j.Number("max_deg", std::nullopt, -720, 720);
  if (!(min_deg < max_deg)) {
    throw j.MakeError("max_deg", "must be > min_deg (" + std::to_string(min_deg) + ")");
  }
  joint.min_rad = min_deg * kDegToRad;
  joint.max_rad = max_deg * kDegToRad;
  return joint;
}

// The linear rail that carries the board in the rail experiments.
RailModel ParseRail(const ConfigNode& rail) {
  rail.CheckKeys({"axis_world", "min_m", "max_m", "translation_sigma_mm"});
  RailModel model;
  const Eigen::Vector3d axis = ToVector3(rail.Numbers("axis_world", 3));
  if (!(axis.norm() > 1e-9)) throw rail.MakeError("axis_world", "must be a non-zero vector");
  model.axis_world = axis.normalized();
  model.min_m = rail.Number("min_m", std::nullopt, -1000, 0);
  model.max_m = rail.Number("max_m", std::nullopt, 0, 1000);
  model.translation_sigma_mm = rail.Number("translation_sigma_mm", 0.0, 0, 1000);
  return model;
}

}  // namespace

ArmModel ParseArm(const ConfigNode& root) {
  root.CheckKeys({"name", "convention", "joints", "home_joints_deg", "world_from_base",
                  "flange_from_marker", "world_from_cam", "repeatability", "rail"});
  ArmModel arm;
  arm.source_file = root.file();
  arm.name = root.String("name");
  // Only standard DH is implemented; naming it keeps a modified-DH (Craig) table, which
  // has the same four columns, from being read silently with the wrong meaning.
  root.Choice("convention", {"standard_dh"});

  const std::vector<ConfigNode> joints = root.Child("joints").Elements();
  if (joints.size() != static_cast<size_t>(kArmJoints)) {
    throw root.MakeError("joints", "expected " + std::to_string(kArmJoints) + " joints, got " +
                                       std::to_string(joints.size()));
  }
  for (int i = 0; i < kArmJoints; ++i) arm.chain.joints[i] = ParseDhJoint(joints[i]);

  const std::vector<double> home_deg = root.Numbers("home_joints_deg", kArmJoints);
  for (int i = 0; i < kArmJoints; ++i) {
    arm.home_joints_rad[i] = home_deg[i] * kDegToRad;
    const DhJoint& joint = arm.chain.joints[i];
    if (arm.home_joints_rad[i] < joint.min_rad || arm.home_joints_rad[i] > joint.max_rad) {
      throw root.MakeError("home_joints_deg[" + std::to_string(i) + "]",
                           "outside the joint limits of joints[" + std::to_string(i) + "]");
    }
  }

  arm.world_from_base = ReadPoseConfig(root.Child("world_from_base"));
  arm.flange_from_marker = ReadPoseConfig(root.Child("flange_from_marker"));
  arm.world_from_cam = ReadPoseConfig(root.Child("world_from_cam"));

  if (const auto rep = root.FindChild("repeatability")) {
    rep->CheckKeys({"translation_sigma_mm", "rotation_sigma_deg"});
    arm.repeatability.translation_sigma_mm =
        rep->Number("translation_sigma_mm", arm.repeatability.translation_sigma_mm, 0, 1000);
    arm.repeatability.rotation_sigma_deg =
        rep->Number("rotation_sigma_deg", arm.repeatability.rotation_sigma_deg, 0, 180);
  }

  if (const auto rail = root.FindChild("rail")) arm.rail = ParseRail(*rail);
  return arm;
}

ArmModel LoadArmFile(const std::string& path) { return ParseArm(ConfigNode::LoadFile(path)); }

Rigid3d DrawRepeatabilityError(const RepeatabilityModel& model, Rng& rng) {
  const double t_sigma_m = model.translation_sigma_mm * 1e-3;
  const double r_sigma_rad = model.rotation_sigma_deg * kDegToRad;
  Eigen::Vector3d translation_m, rvec_rad;
  for (int i = 0; i < 3; ++i) translation_m[i] = rng.Normal(0.0, 1.0) * t_sigma_m;
  for (int i = 0; i < 3; ++i) rvec_rad[i] = rng.Normal(0.0, 1.0) * r_sigma_rad;
  return Rigid3d::FromRvecTvec(rvec_rad, translation_m);
}

namespace {

// Step 3 of a move. Repeatability: the pose really reached. The arm's draw comes first so that
// an arm with and without a rail sees the same flange error for the same seed.
void FinishMove(const ArmModel& arm, Mount mount, uint64_t noise_seed, ArmMove* move) {
  Rng rng(noise_seed);
  move->base_from_flange_actual =
      move->base_from_flange_commanded * DrawRepeatabilityError(arm.repeatability, rng);
  move->world_from_base_actual = move->world_from_base_commanded;
  if (mount == Mount::kRail && arm.rail && arm.rail->translation_sigma_mm > 0) {
    move->world_from_base_actual.translation +=
        rng.Normal(0.0, arm.rail->translation_sigma_mm * 1e-3) * arm.rail->axis_world;
  }
  const Rigid3d cam_from_world = arm.world_from_cam.Inverse();
  move->cam_from_marker_commanded = cam_from_world * move->world_from_base_commanded *
                                    move->base_from_flange_commanded * arm.flange_from_marker;
  move->cam_from_marker_actual = cam_from_world * move->world_from_base_actual *
                                 move->base_from_flange_actual * arm.flange_from_marker;
}

}  // namespace

ArmMove MoveMarkerTo(const ArmModel& arm, const Rigid3d& cam_from_marker_target, Mount mount,
                     const IkOptions& ik_options, uint64_t noise_seed,
                     const std::optional<JointVector>& initial_joints_rad) {
  ArmMove move;
  move.noise_seed = noise_seed;
  move.ik_seed = ik_options.seed;
  const Rigid3d world_from_marker_target = arm.world_from_cam * cam_from_marker_target;

  // Step 1. The rail: move the carriage so that, along the axis, the target is as far from
  // the base as the marker is at home; the arm then only makes up the rest.
  if (mount == Mount::kRail) {
    if (!arm.rail) {
      throw Error(arm.source_file, "rail", "the trajectory needs a rail and this arm has none");
    }
    const Eigen::Vector3d world_marker_home =
        (arm.world_from_base * BaseFromFlange(arm.chain, arm.home_joints_rad) *
         arm.flange_from_marker)
            .translation;
    const double along_m =
        arm.rail->axis_world.dot(world_from_marker_target.translation - world_marker_home);
    move.rail_position_m = std::clamp(along_m, arm.rail->min_m, arm.rail->max_m);
  }
  move.world_from_base_commanded = arm.WorldFromBase(move.rail_position_m);

  // Step 2. Inverse kinematics to the flange pose that puts the marker on target.
  const Rigid3d base_from_flange_target = move.world_from_base_commanded.Inverse() *
                                          world_from_marker_target *
                                          arm.flange_from_marker.Inverse();
  move.ik = SolveIk(arm.chain, base_from_flange_target, ik_options,
                    initial_joints_rad ? initial_joints_rad : arm.home_joints_rad);
  if (!move.ik.converged) return move;
  move.reached = true;
  move.joints_rad = move.ik.joints_rad;
  move.base_from_flange_commanded = BaseFromFlange(arm.chain, move.joints_rad);

  FinishMove(arm, mount, noise_seed, &move);
  return move;
}

ArmMove MoveJointsTo(const ArmModel& arm, const JointVector& q_rad, uint64_t noise_seed,
                     double rail_position_m) {
  ArmMove move;
  move.noise_seed = noise_seed;
  move.reached = true;
  move.ik.converged = true;
  move.joints_rad = q_rad;
  move.rail_position_m = rail_position_m;
  move.world_from_base_commanded = arm.WorldFromBase(rail_position_m);
  move.base_from_flange_commanded = BaseFromFlange(arm.chain, q_rad);
  FinishMove(arm, arm.rail && rail_position_m != 0.0 ? Mount::kRail : Mount::kArm, noise_seed, &move);
  return move;
}

nlohmann::json ArmMoveToJson(const ArmModel& arm, const ArmMove& move, Mount mount) {
  nlohmann::json j;
  j["name"] = arm.name;
  j["mount"] = MountName(mount);
  j["reached"] = move.reached;
  j["noise_seed"] = move.noise_seed;
  j["ik"] = {{"converged", move.ik.converged},
             {"position_residual_m", move.ik.position_residual_m},
             {"rotation_residual_rad", move.ik.rotation_residual_rad},
             {"starts_tried", move.ik.starts_tried},
             {"seed", move.ik_seed}};
  if (!move.reached) {
    j["ik"]["message"] = move.ik.message;
    return j;
  }
  std::vector<double> joints_deg(kArmJoints);
  for (int i = 0; i < kArmJoints; ++i) joints_deg[i] = move.joints_rad[i] / kDegToRad;
  j["joints_deg"] = joints_deg;
  j["rail_position_m"] = move.rail_position_m;
  j["commanded"] = {{"world_from_base", RigidToJson(move.world_from_base_commanded)},
                    {"base_from_flange", RigidToJson(move.base_from_flange_commanded)},
                    {"cam_from_marker", RigidToJson(move.cam_from_marker_commanded)}};
  j["actual"] = {{"world_from_base", RigidToJson(move.world_from_base_actual)},
                 {"base_from_flange", RigidToJson(move.base_from_flange_actual)},
                 {"cam_from_marker", RigidToJson(move.cam_from_marker_actual)}};
  return j;
}

std::vector<GltfMesh> PoseArmLinks(const ArmModel& arm, const GltfScene& scene,
                                   const JointVector& q_rad, const Rigid3d& world_from_base,
                                   const std::map<int, std::string>& link_nodes) {
  const auto base_from_links = BaseFromLinks(arm.chain, q_rad);
  std::vector<GltfMesh> links;
  for (const auto& [i, name] : link_nodes) {
    RINGSIM_CHECK(i >= 0 && i <= kArmJoints);
    bool found = false;
    for (const GltfMesh& mesh : scene.meshes) {
      if (mesh.node_name != name) continue;
      found = true;
      links.push_back(TransformMesh(mesh, world_from_base * base_from_links[static_cast<size_t>(i)]));
    }
    if (!found) {
      throw Error(scene.source_file, "nodes",
                  "no mesh node named '" + name + "' (arm link " + std::to_string(i) + ")");
    }
  }
  return links;
}

std::vector<GltfMesh> PoseArmLinks(const ArmModel& arm, const GltfScene& scene,
                                   const JointVector& q_rad, const Rigid3d& world_from_base) {
  const auto base_from_links = BaseFromLinks(arm.chain, q_rad);
  std::vector<GltfMesh> links;
  for (int i = 0; i <= kArmJoints; ++i) {
    const std::string name = "link" + std::to_string(i);
    const int m = scene.FindMesh(name);
    if (m < 0) throw Error(scene.source_file, "nodes", "no mesh node named '" + name + "' (arm link)");
    links.push_back(TransformMesh(scene.meshes[m], world_from_base * base_from_links[i]));
  }
  return links;
}

}  // namespace ringsim
