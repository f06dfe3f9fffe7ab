// `ringsim arm fk|ik`: the simulated arm's forward and inverse kinematics, poses as JSON.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/json_io.h"
#include "core/rng.h"
#include "scene/arm.h"
#include "scene/trajectory.h"
#include "tools/commands.h"

namespace ringsim::tools {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// "a,b,c" -> numbers; throws Error("--flag: ...") unless there are exactly `count`.
std::vector<double> ParseNumberList(const std::string& text, size_t count,
                                    const std::string& flag) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && item[used] == ' ') ++used;
    if (item.empty() || used != item.size() || !std::isfinite(v)) {
      throw Error("", flag, "expected a number, got '" + item + "'");
    }
    values.push_back(v);
  }
  if (values.size() != count) {
    throw Error("", flag, "expected " + std::to_string(count) + " comma-separated numbers, got " +
                              std::to_string(values.size()));
  }
  return values;
}

// A pose as in labels, plus the mm/deg rotation-vector form that --target takes.
nlohmann::json PoseJson(const Rigid3d& b_from_a) {
  nlohmann::json j = RigidToJson(b_from_a);
  const Eigen::Vector3d rvec = b_from_a.Rvec();
  j["rvec_deg"] = {rvec.x() / kDegToRad, rvec.y() / kDegToRad, rvec.z() / kDegToRad};
  j["translation_mm"] = {b_from_a.translation.x() * 1e3, b_from_a.translation.y() * 1e3,
                         b_from_a.translation.z() * 1e3};
  return j;
}

std::vector<double> JointsDeg(const JointVector& q_rad) {
  std::vector<double> deg(kArmJoints);
  for (int i = 0; i < kArmJoints; ++i) deg[i] = q_rad[i] / kDegToRad;
  return deg;
}

nlohmann::json PosesJson(const ArmModel& arm, const JointVector& q_rad) {
  const Rigid3d base_from_flange = BaseFromFlange(arm.chain, q_rad);
  const Rigid3d base_from_marker = base_from_flange * arm.flange_from_marker;
  return {{"base_from_flange", PoseJson(base_from_flange)},
          {"base_from_marker", PoseJson(base_from_marker)},
          {"world_from_marker", PoseJson(arm.world_from_base * base_from_marker)},
          {"cam_from_marker", PoseJson(arm.CamFromMarker(q_rad))}};
}

struct FkArgs {
  std::string arm_file;
  std::string joints_deg;
};

struct IkArgs {
  std::string arm_file;
  std::string target;
  std::string frame = "flange";
  std::string relative_to = "base";
  int seeds = IkOptions().num_random_seeds;
  uint64_t seed = IkOptions().seed;
  std::string initial_deg;
};

struct PlanArgs {
  std::string arm_file;
  std::string trajectory_file;
  uint64_t seed = 1;
};

void RunFk(const FkArgs& args) {
  const ArmModel arm = LoadArmFile(args.arm_file);
  const std::vector<double> deg = ParseNumberList(args.joints_deg, kArmJoints, "--joints-deg");
  JointVector q;
  for (int i = 0; i < kArmJoints; ++i) q[i] = deg[i] * kDegToRad;
  if (!arm.chain.WithinLimits(q)) {
    throw Error("", "--joints-deg", "outside the joint limits of " + args.arm_file);
  }
  nlohmann::json out = {{"arm", arm.name}, {"joints_deg", JointsDeg(q)}};
  out.update(PosesJson(arm, q));
  std::printf("%s\n", out.dump(2).c_str());
}

void RunIk(const IkArgs& args) {
  const ArmModel arm = LoadArmFile(args.arm_file);
  const std::vector<double> t = ParseNumberList(args.target, 6, "--target");
  const Rigid3d target = Rigid3d::FromRvecTvec(
      Eigen::Vector3d(t[3], t[4], t[5]) * kDegToRad, Eigen::Vector3d(t[0], t[1], t[2]) * 1e-3);
  // The target as base_from_<frame>.
  Rigid3d base_from_target = target;
  if (args.relative_to == "world") base_from_target = arm.world_from_base.Inverse() * target;
  if (args.relative_to == "cam") {
    base_from_target = arm.world_from_base.Inverse() * arm.world_from_cam * target;
  }
  const Rigid3d base_from_flange_target =
      args.frame == "marker" ? base_from_target * arm.flange_from_marker.Inverse()
                             : base_from_target;
  IkOptions options;
  options.num_random_seeds = args.seeds;
  options.seed = args.seed;
  std::optional<JointVector> initial = arm.home_joints_rad;
  if (!args.initial_deg.empty()) {
    const std::vector<double> deg = ParseNumberList(args.initial_deg, kArmJoints, "--initial-deg");
    JointVector q;
    for (int i = 0; i < kArmJoints; ++i) q[i] = deg[i] * kDegToRad;
    initial = q;
  }
  const IkResult ik = SolveIk(arm.chain, base_from_flange_target, options, initial);
  if (!ik.converged) throw Error("", "--target", ik.message);
  nlohmann::json out = {{"arm", arm.name},
                        {"converged", true},
                        {"joints_deg", JointsDeg(ik.joints_rad)},
                        {"position_residual_m", ik.position_residual_m},
                        {"rotation_residual_rad", ik.rotation_residual_rad},
                        {"starts_tried", ik.starts_tried}};
  out.update(PosesJson(arm, ik.joints_rad));
  std::printf("%s\n", out.dump(2).c_str());
}

// Every pose of a trajectory through the arm (rail, IK, repeatability), as one JSON object;
// an error after it when any pose is unreachable.
void RunPlan(const PlanArgs& args) {
  const ArmModel arm = LoadArmFile(args.arm_file);
  const Trajectory trajectory = LoadTrajectoryFile(args.trajectory_file);
  nlohmann::json poses = nlohmann::json::array();
  std::optional<JointVector> previous;
  int unreachable = 0;
  std::string first_failure;
  for (size_t i = 0; i < trajectory.poses.size(); ++i) {
    const TrajectoryPose& pose = trajectory.poses[i];
    const ArmMove move = MoveMarkerTo(arm, pose.cam_from_marker, pose.mount, IkOptions(),
                                      DeriveSeed(args.seed, i), previous);
    nlohmann::json j = {{"name", pose.name},         {"group", pose.group},
                        {"group_id", pose.group_id}, {"frames", pose.frames},
                        {"target_cam_from_marker", PoseJson(pose.cam_from_marker)},
                        {"arm", ArmMoveToJson(arm, move, pose.mount)}};
    poses.push_back(j);
    if (move.reached) {
      previous = move.joints_rad;
    } else if (unreachable++ == 0) {
      first_failure = pose.name + ": " + move.ik.message;
    }
  }
  const nlohmann::json out = {{"trajectory", trajectory.name},
                              {"arm", arm.name},
                              {"seed", args.seed},
                              {"poses", poses},
                              {"reached", static_cast<int>(trajectory.poses.size()) - unreachable},
                              {"total", trajectory.poses.size()}};
  std::printf("%s\n", out.dump(2).c_str());
  if (unreachable > 0) {
    throw Error(args.trajectory_file, "", std::to_string(unreachable) + " of " +
                                              std::to_string(trajectory.poses.size()) +
                                              " poses unreachable, first " + first_failure);
  }
}

}  // namespace

void AddArmCommand(CLI::App& app) {
  CLI::App* arm = app.add_subcommand("arm", "Simulated 6-DoF arm: forward and inverse kinematics");
  arm->require_subcommand(1);

  auto fk_args = std::make_shared<FkArgs>();
  CLI::App* fk = arm->add_subcommand("fk", "Poses of the flange and marker at given joints (JSON)");
  fk->add_option("--arm", fk_args->arm_file, "Arm YAML (configs/arms/ur5e.yaml)")->required();
  fk->add_option("--joints-deg", fk_args->joints_deg,
                 "Six joint values in degrees, q1,..,q6 (use --joints-deg=-10,... when the "
                 "first is negative)")
      ->required();
  fk->callback([fk_args] { RunFk(*fk_args); });

  auto ik_args = std::make_shared<IkArgs>();
  CLI::App* ik = arm->add_subcommand(
      "ik", "Joints that put the flange or marker at a target pose (JSON); exits non-zero when "
            "the target is unreachable");
  ik->add_option("--arm", ik_args->arm_file, "Arm YAML (configs/arms/ur5e.yaml)")->required();
  ik->add_option("--target", ik_args->target,
                 "x,y,z (mm), rx,ry,rz (deg, OpenCV rotation vector) of <frame> in the "
                 "--relative-to frame")
      ->required();
  ik->add_option("--frame", ik_args->frame, "Which body the target is for")
      ->check(CLI::IsMember({"flange", "marker"}))
      ->capture_default_str();
  ik->add_option("--relative-to", ik_args->relative_to, "Frame the target is given in")
      ->check(CLI::IsMember({"base", "world", "cam"}))
      ->capture_default_str();
  ik->add_option("--seeds", ik_args->seeds, "Random restarts after the home pose")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  ik->add_option("--seed", ik_args->seed, "Seed of the restarts")->capture_default_str();
  ik->add_option("--initial-deg", ik_args->initial_deg,
                 "First guess q1,..,q6 in degrees (default: the arm's home_joints_deg)");
  ik->callback([ik_args] { RunIk(*ik_args); });

  auto plan_args = std::make_shared<PlanArgs>();
  CLI::App* plan = arm->add_subcommand(
      "plan", "Moves the arm through every pose of a trajectory (JSON); exits non-zero when a "
              "pose is unreachable");
  plan->add_option("--arm", plan_args->arm_file, "Arm YAML (configs/arms/ur5e.yaml)")->required();
  plan->add_option("--trajectory", plan_args->trajectory_file,
                   "Trajectory YAML (configs/trajectories/*.yaml)")
      ->required();
  plan->add_option("--seed", plan_args->seed,
                   "Seed of the repeatability noise (pose i uses DeriveSeed(seed, i))")
      ->capture_default_str();
  plan->callback([plan_args] { RunPlan(*plan_args); });
}

}  // namespace ringsim::tools
