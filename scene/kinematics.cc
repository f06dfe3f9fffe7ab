#include "scene/kinematics.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <limits>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/rng.h"

namespace ringsim {
namespace {

// One standard DH link transform, link_{i-1}_from_link_i, as a 4x4 matrix in scalar T
// (double or a Ceres Jet).
template <typename T>
Eigen::Matrix<T, 4, 4> DhMatrix(const DhJoint& joint, const T& q) {
  using std::cos;
  using std::sin;
  const T theta = q + T(joint.theta_offset_rad);
  const T ct = cos(theta), st = sin(theta);
  const double ca = std::cos(joint.alpha_rad), sa = std::sin(joint.alpha_rad);
  Eigen::Matrix<T, 4, 4> m;
  m << ct, -st * ca, st * sa, T(joint.a_m) * ct,  //
      st, ct * ca, -ct * sa, T(joint.a_m) * st,   //
      T(0), T(sa), T(ca), T(joint.d_m),           //
      T(0), T(0), T(0), T(1);
  return m;
}

template <typename T>
Eigen::Matrix<T, 4, 4> BaseFromFlangeMatrix(const KinematicChain& chain, const T* q) {
  Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
  for (int i = 0; i < kArmJoints; ++i) m = m * DhMatrix(chain.joints[i], q[i]);
  return m;
}

Rigid3d RigidFromMatrix(const Eigen::Matrix4d& m) {
  return Rigid3d(Eigen::Matrix3d(m.topLeftCorner<3, 3>()), Eigen::Vector3d(m.topRightCorner<3, 1>()));
}

// Residuals: 3 of position (metres) and 9 of rotation, (R(q) - R_target) * weight. The
// Frobenius form ||R - R_t||^2 = 4 (1 - cos angle) has its only minimum at angle 0; the
// rejected alternative, the skew part of R_t^T R, also vanishes at angle pi and lets a
// start converge to the flange turned half a turn.
struct FlangePoseResidual {
  FlangePoseResidual(const KinematicChain& chain, const Rigid3d& target, double weight_m)
      : chain(chain),
        target_rotation(target.RotationMatrix()),
        target_translation(target.translation),
        weight_m(weight_m) {}

  template <typename T>
  bool operator()(const T* q, T* residuals) const {
    const Eigen::Matrix<T, 4, 4> m = BaseFromFlangeMatrix(chain, q);
    for (int r = 0; r < 3; ++r) residuals[r] = m(r, 3) - T(target_translation[r]);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        residuals[3 + 3 * r + c] = (m(r, c) - T(target_rotation(r, c))) * T(weight_m);
      }
    }
    return true;
  }

  const KinematicChain& chain;
  Eigen::Matrix3d target_rotation;
  Eigen::Vector3d target_translation;
  double weight_m;
};

JointVector ClampToLimits(const KinematicChain& chain, JointVector q) {
  for (int i = 0; i < kArmJoints; ++i) {
    q[i] = std::clamp(q[i], chain.joints[i].min_rad, chain.joints[i].max_rad);
  }
  return q;
}

}  // namespace

bool KinematicChain::WithinLimits(const JointVector& q_rad, double tolerance_rad) const {
  for (int i = 0; i < kArmJoints; ++i) {
    if (!(q_rad[i] >= joints[i].min_rad - tolerance_rad) ||
        !(q_rad[i] <= joints[i].max_rad + tolerance_rad)) {
      return false;
    }
  }
  return true;
}

Rigid3d BaseFromFlange(const KinematicChain& chain, const JointVector& q_rad) {
  return RigidFromMatrix(BaseFromFlangeMatrix(chain, q_rad.data()));
}

std::array<Rigid3d, kArmJoints + 1> BaseFromLinks(const KinematicChain& chain,
                                                  const JointVector& q_rad) {
  std::array<Rigid3d, kArmJoints + 1> links;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  links[0] = Rigid3d();
  for (int i = 0; i < kArmJoints; ++i) {
    m = m * DhMatrix(chain.joints[i], q_rad[i]);
    links[i + 1] = RigidFromMatrix(m);
  }
  return links;
}

void IkOptions::CheckInto(OptionCheck* c) const {
  c->AtLeast("num_random_seeds", num_random_seeds, 0);
  c->Above("position_tolerance_m", position_tolerance_m, 0.0);
  c->Above("rotation_tolerance_rad", rotation_tolerance_rad, 0.0);
  c->AtLeast("max_iterations", max_iterations, 1);
  c->Above("rotation_weight_m", rotation_weight_m, 0.0);
}

IkResult SolveIk(const KinematicChain& chain, const Rigid3d& base_from_flange_target,
                 const IkOptions& options, const std::optional<JointVector>& initial_joints_rad) {
  RINGSIM_CHECK_OPTIONS(options);
  for (const DhJoint& joint : chain.joints) RINGSIM_CHECK_LT(joint.min_rad, joint.max_rad);

  // The starts: the caller's guess, then seeded uniform draws within the limits.
  std::vector<JointVector> starts;
  if (initial_joints_rad) starts.push_back(ClampToLimits(chain, *initial_joints_rad));
  Rng rng(options.seed);
  for (int s = 0; s < options.num_random_seeds; ++s) {
    JointVector q;
    for (int i = 0; i < kArmJoints; ++i) {
      double lo = std::max(chain.joints[i].min_rad, -M_PI);
      double hi = std::min(chain.joints[i].max_rad, M_PI);
      if (!(lo < hi)) {
        lo = chain.joints[i].min_rad;
        hi = chain.joints[i].max_rad;
      }
      q[i] = rng.Uniform(lo, hi);
    }
    starts.push_back(q);
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.max_num_iterations = options.max_iterations;
  // Run to machine precision; convergence is judged below on the pose itself, not on
  // Ceres' relative decrease, which stops early far from a 1e-9 m target.
  solver_options.function_tolerance = 1e-20;
  solver_options.gradient_tolerance = 1e-20;
  solver_options.parameter_tolerance = 1e-16;
  solver_options.logging_type = ceres::SILENT;
  solver_options.num_threads = 1;

  IkResult result;
  double best_score = std::numeric_limits<double>::infinity();
  const Eigen::Quaterniond target_rotation = base_from_flange_target.rotation;
  for (const JointVector& start : starts) {
    JointVector q = start;
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<FlangePoseResidual, 12, kArmJoints>(
            new FlangePoseResidual(chain, base_from_flange_target, options.rotation_weight_m)),
        nullptr, q.data());
    for (int i = 0; i < kArmJoints; ++i) {
      problem.SetParameterLowerBound(q.data(), i, chain.joints[i].min_rad);
      problem.SetParameterUpperBound(q.data(), i, chain.joints[i].max_rad);
    }
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    ++result.starts_tried;
    result.total_iterations += static_cast<int>(summary.iterations.size());

    const Rigid3d reached = BaseFromFlange(chain, q);
    const double position_m = (reached.translation - base_from_flange_target.translation).norm();
    const double rotation_rad = RotationAngleBetween(reached.rotation, target_rotation);
    const double score = position_m + options.rotation_weight_m * rotation_rad;
    if (score < best_score) {
      best_score = score;
      result.joints_rad = q;
      result.position_residual_m = position_m;
      result.rotation_residual_rad = rotation_rad;
    }
    if (position_m <= options.position_tolerance_m &&
        rotation_rad <= options.rotation_tolerance_rad && chain.WithinLimits(q, 1e-12)) {
      result.converged = true;
      result.joints_rad = q;
      result.position_residual_m = position_m;
      result.rotation_residual_rad = rotation_rad;
      result.message.clear();
      return result;
    }
  }
  std::ostringstream message;
  message << "unreachable within the joint limits: best of " << result.starts_tried
          << " starts misses by " << result.position_residual_m * 1e3 << " mm and "
          << result.rotation_residual_rad * 180.0 / M_PI << " deg (tolerances "
          << options.position_tolerance_m * 1e3 << " mm, "
          << options.rotation_tolerance_rad * 180.0 / M_PI << " deg)";
  result.message = message.str();
  return result;
}

}  // namespace ringsim
