#include "core/camera.h"

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace ringsim {

void CameraIntrinsics::Check(const std::string& file) const {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw Error(file, "camera." + key, what);
  };
  if (width <= 0 || width > kMaxSidePx) {
    fail("width", "must be 1.." + std::to_string(kMaxSidePx) + " pixels, got " + std::to_string(width));
  }
  if (height <= 0 || height > kMaxSidePx) {
    fail("height", "must be 1.." + std::to_string(kMaxSidePx) + " pixels, got " + std::to_string(height));
  }
  if (!(fx > 0) || !(fx <= kMaxFocalPx)) fail("fx", "focal length must be in (0, 1e7] px");
  if (!(fy > 0) || !(fy <= kMaxFocalPx)) fail("fy", "focal length must be in (0, 1e7] px");
  // A principal point absurdly far away sees no ray of the image (cx: 1e308 would render an
  // empty frame). Crops of a sensor keep its principal point, far
  // outside a small crop, so the bound is on the largest sensor, not on this image.
  if (!(std::abs(cx) <= kMaxPrincipalOffset * kMaxSidePx)) fail("cx", "must be within +-262144 px");
  if (!(std::abs(cy) <= kMaxPrincipalOffset * kMaxSidePx)) fail("cy", "must be within +-262144 px");
  for (double d : distortion) {
    if (!(std::abs(d) <= kMaxDistortion)) fail("distortion", "coefficients must be finite and within +-1e4");
  }
}

bool CameraIntrinsics::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0) return true;
  }
  return false;
}

Eigen::Vector2d CameraIntrinsics::Distort(const Eigen::Vector2d& n) const {
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2],
               p2 = distortion[3], k3 = distortion[4];
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Matrix2d CameraIntrinsics::DistortJacobian(const Eigen::Vector2d& n) const {
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2],
               p2 = distortion[3], k3 = distortion[4];
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2 * k2 + 3 * k3 * r2);
  Eigen::Matrix2d j;
  j(0, 0) = radial + 2 * x * x * dradial_dr2 + 2 * p1 * y + 6 * p2 * x;
  j(0, 1) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
  j(1, 0) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
  j(1, 1) = radial + 2 * y * y * dradial_dr2 + 6 * p1 * y + 2 * p2 * x;
  return j;
}

double CameraIntrinsics::ValidRadius() const {
  // d/dr [r (1 + k1 r^2 + k2 r^4 + k3 r^6)] = 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3, s = r^2.
  // Find its first positive root in s by scanning then bisection; the cubic is cheap.
  const double k1 = distortion[0], k2 = distortion[1], k3 = distortion[4];
  auto derivative = [&](double s) { return 1 + s * (3 * k1 + s * (5 * k2 + 7 * k3 * s)); };
  if (k1 >= 0 && k2 >= 0 && k3 >= 0) return std::numeric_limits<double>::infinity();
  // Normalised radii beyond ~10 (84 deg off axis) are of no use for a pinhole model.
  constexpr double kMaxS = 100.0;
  constexpr int kSteps = 20000;
  double prev_s = 0;
  for (int i = 1; i <= kSteps; ++i) {
    const double s = kMaxS * i / kSteps;
    if (derivative(s) <= 0) {
      double lo = prev_s, hi = s;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (derivative(mid) > 0 ? lo : hi) = mid;
      }
      return std::sqrt(lo);
    }
    prev_s = s;
  }
  return std::numeric_limits<double>::infinity();
}

std::optional<Eigen::Vector2d> CameraIntrinsics::Project(const Eigen::Vector3d& p) const {
  return Project(p, ValidRadius());
}

std::optional<Eigen::Vector2d> CameraIntrinsics::Project(const Eigen::Vector3d& p,
                                                         double valid_radius) const {
  if (!(p.z() > 0)) return std::nullopt;
  const Eigen::Vector2d n(p.x() / p.z(), p.y() / p.z());
  if (n.squaredNorm() >= valid_radius * valid_radius) return std::nullopt;
  const Eigen::Vector2d d = Distort(n);
  return Eigen::Vector2d(fx * d.x() + cx, fy * d.y() + cy);
}

std::optional<Eigen::Vector2d> CameraIntrinsics::Unproject(const Eigen::Vector2d& pixel,
                                                           double valid_radius,
                                                           double tolerance_px,
                                                           int max_iterations) const {
  const Eigen::Vector2d target((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (!HasDistortion()) return target;
  // Newton's method on Distort(n) = target, started at the distorted point itself.
  // Residuals are measured in pixels so the tolerance means what it says.
  Eigen::Vector2d n = target;
  const double valid_r2 = valid_radius * valid_radius;
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::Vector2d d = Distort(n);
    const Eigen::Vector2d residual_px((d.x() - target.x()) * fx, (d.y() - target.y()) * fy);
    if (std::abs(residual_px.x()) <= tolerance_px && std::abs(residual_px.y()) <= tolerance_px) {
      if (n.squaredNorm() >= valid_r2) return std::nullopt;
      return n;
    }
    const Eigen::Matrix2d j = DistortJacobian(n);
    const double det = j.determinant();
    if (!(std::abs(det) > 1e-12)) return std::nullopt;
    Eigen::Vector2d step = j.inverse() * (d - target);
    n -= step;
    if (!n.allFinite()) return std::nullopt;
    // Keep the iterate inside the valid disc: outside, the map folds back.
    const double r2 = n.squaredNorm();
    if (r2 >= valid_r2) n *= 0.999 * std::sqrt(valid_r2 / r2);
  }
  // Last check after the final step.
  const Eigen::Vector2d d = Distort(n);
  if (std::abs(d.x() - target.x()) * fx <= tolerance_px &&
      std::abs(d.y() - target.y()) * fy <= tolerance_px && n.squaredNorm() < valid_r2) {
    return n;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector3d> CameraIntrinsics::UnprojectRay(const Eigen::Vector2d& pixel,
                                                              double valid_radius) const {
  const auto n = Unproject(pixel, valid_radius);
  if (!n) return std::nullopt;
  return Eigen::Vector3d(n->x(), n->y(), 1.0).normalized();
}

Eigen::Matrix3d CameraIntrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

std::optional<Eigen::Vector2d> CameraIntrinsics::IdealFromPixel(const Eigen::Vector2d& pixel,
                                                                double valid_radius) const {
  const auto n = Unproject(pixel, valid_radius);
  if (!n) return std::nullopt;
  return IdealFromNormalised(*n);
}

Eigen::Vector2d CameraIntrinsics::PixelFromIdeal(const Eigen::Vector2d& ideal) const {
  return IdealFromNormalised(Distort(NormalisedFromIdeal(ideal)));
}

}  // namespace ringsim
