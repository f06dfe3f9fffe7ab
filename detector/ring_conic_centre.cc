#include "detector/ring_conic_centre.h"

#include <cmath>

#include <Eigen/Dense>

namespace ringsim {

std::optional<Eigen::Vector2d> ConcentricConicsCentre(const Eigen::Matrix3d& conic_a,
                                                      const Eigen::Matrix3d& conic_b) {
  // Scale both to unit norm so the eigenvalues are of order one.
  const double na = conic_a.norm(), nb = conic_b.norm();
  if (!(na > 0) || !(nb > 0)) return std::nullopt;
  const Eigen::Matrix3d a = conic_a / na, b = conic_b / nb;
  Eigen::FullPivLU<Eigen::Matrix3d> lu(b);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Matrix3d m = lu.solve(a);
  Eigen::EigenSolver<Eigen::Matrix3d> eig(m, /*computeEigenvectors=*/false);
  if (eig.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3cd ev = eig.eigenvalues();
  // The isolated root: largest distance to the mean of the other two, and (nearly) real.
  int best = -1;
  double best_gap = -1;
  for (int k = 0; k < 3; ++k) {
    const std::complex<double> others = 0.5 * (ev((k + 1) % 3) + ev((k + 2) % 3));
    const double gap = std::abs(ev(k) - others);
    if (gap > best_gap) {
      best_gap = gap;
      best = k;
    }
  }
  const std::complex<double> lambda = ev(best);
  if (std::abs(lambda.imag()) > 1e-6 * std::max(1.0, std::abs(lambda))) return std::nullopt;
  const Eigen::Matrix3d degenerate = a - lambda.real() * b;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(degenerate, Eigen::ComputeFullV);
  const Eigen::Vector3d vertex = svd.matrixV().col(2);
  if (!(std::abs(vertex.z()) > 1e-12 * vertex.norm())) return std::nullopt;
  const Eigen::Vector2d centre = vertex.head<2>() / vertex.z();
  if (!centre.allFinite()) return std::nullopt;
  return centre;
}

}  // namespace ringsim
