// Rigid transform x_in_b = b_from_a * x_in_a (COLMAP's Rigid3d, names b_from_a).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ostream>

namespace ringsim {

struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // metres

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& rotation_in, const Eigen::Vector3d& translation_in)
      : rotation(rotation_in.normalized()), translation(translation_in) {}
  Rigid3d(const Eigen::Matrix3d& rotation_in, const Eigen::Vector3d& translation_in)
      : Rigid3d(Eigen::Quaterniond(rotation_in), translation_in) {}

  // An OpenCV rotation vector (axis * angle, radians) and a translation.
  static Rigid3d FromRvecTvec(const Eigen::Vector3d& rvec_rad, const Eigen::Vector3d& tvec_m);
  Eigen::Vector3d Rvec() const;  // axis * angle, angle in [0, pi]

  Eigen::Matrix3d RotationMatrix() const { return rotation.toRotationMatrix(); }
  Eigen::Matrix<double, 3, 4> Matrix3x4() const;
  Rigid3d Inverse() const;

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const {
    return rotation * x + translation;
  }
  Rigid3d operator*(const Rigid3d& a_from_c) const {
    return Rigid3d(rotation * a_from_c.rotation, rotation * a_from_c.translation + translation);
  }

  // Linear interpolation of translation and slerp of rotation, t in [0, 1].
  static Rigid3d Interpolate(const Rigid3d& start, const Rigid3d& end, double t);
};

// Geodesic angle between two rotations, radians, in [0, pi].
double RotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

std::ostream& operator<<(std::ostream& out, const Rigid3d& t);

}  // namespace ringsim
