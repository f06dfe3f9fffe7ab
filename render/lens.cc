#include "render/lens.h"

#include <cmath>

#include "core/error.h"

namespace ringsim {

double CircleOfConfusionPx(const CameraIntrinsics& camera, const OpticsSettings& optics,
                           double depth_m) {
  RINGSIM_CHECK_GT(depth_m, 0.0);
  const double s = optics.focus_distance_m;
  return camera.fx * optics.aperture_diameter_m() * std::abs(depth_m - s) / (depth_m * s);
}

namespace {

// sin and cos of x in [-pi/4, pi/4] by their Taylor series to x^15 and x^16 (the first
// omitted terms are below 5e-17 there: within an ulp or two of std::sin and std::cos, at a
// fraction of glibc's sincos; docs/performance.md has the share it took).
void SinCosQuarter(double x, double* s, double* c) {
  const double x2 = x * x;
  *s = x * (1 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 +
           x2 * (1.0 / 6227020800 + x2 * (-1.0 / 1307674368000))))))));
  *c = 1 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 +
           x2 * (1.0 / 479001600 + x2 * (-1.0 / 87178291200 + x2 * (1.0 / 20922789888000))))))));
}

}  // namespace

Eigen::Vector2d ConcentricSampleDisk(const Eigen::Vector2d& u) {
  constexpr double kPiOver4 = 0.78539816339744831;
  const Eigen::Vector2d o = 2.0 * u - Eigen::Vector2d::Ones();
  if (o.x() == 0 && o.y() == 0) return Eigen::Vector2d::Zero();
  double s, c;
  if (std::abs(o.x()) > std::abs(o.y())) {
    // theta = pi/4 (o.y / o.x): (cos theta, sin theta).
    SinCosQuarter(kPiOver4 * (o.y() / o.x()), &s, &c);
    return o.x() * Eigen::Vector2d(c, s);
  }
  // theta = pi/2 - phi, phi = pi/4 (o.x / o.y): (cos theta, sin theta) = (sin phi, cos phi).
  SinCosQuarter(kPiOver4 * (o.x() / o.y()), &s, &c);
  return o.y() * Eigen::Vector2d(s, c);
}

LensRay ThinLensRay(const Eigen::Vector3d& pinhole_direction, const OpticsSettings& optics,
                    const Eigen::Vector2d& u) {
  RINGSIM_CHECK_GT(pinhole_direction.z(), 0.0);
  const double s = optics.focus_distance_m;
  const Eigen::Vector3d focus_point = pinhole_direction * (s / pinhole_direction.z());
  const Eigen::Vector2d lens = 0.5 * optics.aperture_diameter_m() * ConcentricSampleDisk(u);
  LensRay ray;
  ray.origin_m = Eigen::Vector3d(lens.x(), lens.y(), 0.0);
  ray.direction = (focus_point - ray.origin_m).normalized();
  return ray;
}

}  // namespace ringsim
