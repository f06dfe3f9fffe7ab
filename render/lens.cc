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

Eigen::Vector2d ConcentricSampleDisk(const Eigen::Vector2d& u) {
  constexpr double kPiOver4 = 0.78539816339744831;
  const Eigen::Vector2d o = 2.0 * u - Eigen::Vector2d::Ones();
  if (o.x() == 0 && o.y() == 0) return Eigen::Vector2d::Zero();
  double r, theta;
  if (std::abs(o.x()) > std::abs(o.y())) {
    r = o.x();
    theta = kPiOver4 * (o.y() / o.x());
  } else {
    r = o.y();
    theta = 2 * kPiOver4 - kPiOver4 * (o.x() / o.y());
  }
  return r * Eigen::Vector2d(std::cos(theta), std::sin(theta));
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
