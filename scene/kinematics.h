// Kinematics of a 6-joint serial arm: standard Denavit-Hartenberg chain, forward kinematics,
// and inverse kinematics by bounded nonlinear least squares (Ceres).
//
// Standard (distal) DH, the convention of Universal Robots' published tables: the frame of
// link i follows from that of link i-1 by
//   link_{i-1}_from_link_i = RotZ(theta_i) * TransZ(d_i) * TransX(a_i) * RotX(alpha_i),
//   theta_i = q_i + theta_offset_i,
// link 0 is the base and link 6 the tool flange, so base_from_flange(q) is the product of
// the six. Units: metres and radians.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "core/option_check.h"
#include "core/rigid3d.h"

namespace ringsim {

constexpr int kArmJoints = 6;
using JointVector = Eigen::Matrix<double, kArmJoints, 1>;  // radians

struct DhJoint {
  double a_m = 0.0;               // link length along x_i
  double d_m = 0.0;               // link offset along z_{i-1}
  double alpha_rad = 0.0;         // link twist about x_i
  double theta_offset_rad = 0.0;  // added to the joint value q_i
  double min_rad = -M_PI;         // joint limits, min < max
  double max_rad = M_PI;
};

struct KinematicChain {
  std::array<DhJoint, kArmJoints> joints;

  // True when every q_i lies in [min_i - tolerance, max_i + tolerance].
  bool WithinLimits(const JointVector& q_rad, double tolerance_rad = 0.0) const;
};

// base_from_flange(q): the flange pose in the base frame.
Rigid3d BaseFromFlange(const KinematicChain& chain, const JointVector& q_rad);

// base_from_link_i for i = 0..6 (index 0 is the identity, index 6 is the flange): where each
// link's DH frame sits, e.g. to place link meshes so that the arm occludes what it should.
std::array<Rigid3d, kArmJoints + 1> BaseFromLinks(const KinematicChain& chain,
                                                  const JointVector& q_rad);

struct IkOptions {
  // Random restarts after the initial guess (uniform within the joint limits, clipped to
  // [-pi, pi] since joints repeat every 2 pi). >= 0. The first converged start wins, so a
  // good initial guess (the previous pose of a trajectory) keeps the arm's configuration.
  int num_random_seeds = 32;
  // Seed of the restarts' random draws; the result is a pure function of (target, options,
  // initial guess).
  uint64_t seed = 1;
  // A start has converged when the reached flange is within both tolerances of the target.
  double position_tolerance_m = 1e-9;     // > 0
  double rotation_tolerance_rad = 1e-9;   // > 0
  // Levenberg-Marquardt iterations per start, >= 1.
  int max_iterations = 200;
  // The rotation residual is the 9 entries of (R(q) - R_target) times this length, so one
  // radian weighs about as much as this many metres of position error. > 0.
  double rotation_weight_m = 0.3;

  void CheckInto(OptionCheck* c) const;  // RINGSIM_CHECK_OPTIONS: a bug when violated
};

struct IkResult {
  // True when some start reached the target within the tolerances and the joint limits.
  // When false, `joints_rad` is the best attempt, for diagnostics only: never use it as a
  // pose the arm reached.
  bool converged = false;
  JointVector joints_rad = JointVector::Zero();
  double position_residual_m = 0.0;    // |t(q) - t_target| of joints_rad
  double rotation_residual_rad = 0.0;  // angle between R(q) and R_target of joints_rad
  int starts_tried = 0;
  int total_iterations = 0;
  std::string message;  // why it failed ("" when converged)
};

// Joint values that put the flange at `base_from_flange_target`, within the joint limits.
// `initial_joints_rad` (clamped into the limits) is tried first when given.
IkResult SolveIk(const KinematicChain& chain, const Rigid3d& base_from_flange_target,
                 const IkOptions& options,
                 const std::optional<JointVector>& initial_joints_rad = std::nullopt);

}  // namespace ringsim
