// Pinhole camera with OpenCV's Brown-Conrady distortion [k1, k2, p1, p2, k3].
//
// Frames (DESIGN §2): camera x right, y down, z forward. Pixel centres at integer
// coordinates, so a point on the optical axis lands at (cx, cy) exactly as in OpenCV's
// projectPoints. Normalised coordinates are (x/z, y/z) before distortion.
//
// The distortion map  n -> d(n) = n * (1 + k1 r^2 + k2 r^4 + k3 r^6) + tangential(n)
// is applied exactly, never approximated. Its inverse (Unproject) is found by Newton's
// method on the 2x2 Jacobian; it is only a function where r * radial(r) increases, so
// both directions refuse points beyond ValidRadius() rather than return a point on the
// folded branch, where a real lens would not put it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

namespace ringsim {

struct CameraIntrinsics {
  static constexpr int kMaxSidePx = 1 << 16;            // width and height limit
  static constexpr double kMaxFocalPx = 1e7;            // fx, fy limit
  static constexpr double kMaxPrincipalOffset = 4;      // |cx|, |cy| <= this * kMaxSidePx
  static constexpr double kMaxDistortion = 1e4;         // |coefficient| limit

  int width = 0;   // px, 1..kMaxSidePx
  int height = 0;  // px, 1..kMaxSidePx
  double fx = 0;   // px, (0, kMaxFocalPx]
  double fy = 0;   // px, (0, kMaxFocalPx]
  double cx = 0;   // px, principal point, pixel-centre convention; |cx| <= 4 * kMaxSidePx
  double cy = 0;   // px; |cy| <= 4 * kMaxSidePx
  // k1, k2, p1, p2, k3 (OpenCV order), each within +-kMaxDistortion
  std::array<double, 5> distortion = {0, 0, 0, 0, 0};

  // Throws ringsim::Error naming `file` and the offending key when a value is out of range.
  void Check(const std::string& file = "") const;

  bool HasDistortion() const;

  // Normalised undistorted -> normalised distorted (exact model).
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  // d(Distort)/d(undistorted), 2x2.
  Eigen::Matrix2d DistortJacobian(const Eigen::Vector2d& undistorted) const;

  // Largest undistorted radius r (normalised) for which r * radial(r) is increasing;
  // +inf when the radial polynomial never folds back. Tangential terms are ignored here:
  // they are orders of magnitude smaller in any real lens.
  double ValidRadius() const;

  // Camera-frame point -> pixel. nullopt behind the camera (z <= 0) or beyond ValidRadius().
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_cam) const;
  // Same, with the validity radius passed in (hot loops compute it once).
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_cam,
                                         double valid_radius) const;

  // Pixel -> normalised undistorted coordinates (x/z, y/z), converged so that
  // Project of the result is within tolerance_px of `pixel`. nullopt when Newton's
  // method does not converge in max_iterations or leaves the valid radius.
  std::optional<Eigen::Vector2d> Unproject(const Eigen::Vector2d& pixel,
                                           double valid_radius,
                                           double tolerance_px = 1e-10,
                                           int max_iterations = 50) const;
  std::optional<Eigen::Vector2d> Unproject(const Eigen::Vector2d& pixel) const {
    return Unproject(pixel, ValidRadius());
  }

  // Unit ray direction in the camera frame through `pixel`, or nullopt (see Unproject).
  std::optional<Eigen::Vector3d> UnprojectRay(const Eigen::Vector2d& pixel,
                                              double valid_radius) const;

  Eigen::Matrix3d K() const;

  // Ideal pixels: where a camera with the same K and no distortion images the same ray (the
  // plane in which the image of a circle is a conic). IdealFromPixel is nullopt as Unproject.
  std::optional<Eigen::Vector2d> IdealFromPixel(const Eigen::Vector2d& pixel, double valid_radius) const;
  Eigen::Vector2d PixelFromIdeal(const Eigen::Vector2d& ideal) const;
  // Normalised undistorted coordinates of an ideal pixel, and back.
  Eigen::Vector2d NormalisedFromIdeal(const Eigen::Vector2d& ideal) const {
    return Eigen::Vector2d((ideal.x() - cx) / fx, (ideal.y() - cy) / fy);
  }
  Eigen::Vector2d IdealFromNormalised(const Eigen::Vector2d& n) const {
    return Eigen::Vector2d(fx * n.x() + cx, fy * n.y() + cy);
  }
};

}  // namespace ringsim
