#include "core/rigid3d.h"

#include <cmath>

namespace ringsim {

Rigid3d Rigid3d::FromRvecTvec(const Eigen::Vector3d& rvec_rad, const Eigen::Vector3d& tvec_m) {
  const double angle = rvec_rad.norm();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (angle > 0) q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, rvec_rad / angle));
  return Rigid3d(q, tvec_m);
}

Eigen::Vector3d Rigid3d::Rvec() const {
  Eigen::AngleAxisd aa(rotation.normalized());
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {
    angle = 2 * M_PI - angle;
    axis = -axis;
  }
  return axis * angle;
}

Eigen::Matrix<double, 3, 4> Rigid3d::Matrix3x4() const {
  Eigen::Matrix<double, 3, 4> m;
  m.leftCols<3>() = RotationMatrix();
  m.col(3) = translation;
  return m;
}

Rigid3d Rigid3d::Inverse() const {
  const Eigen::Quaterniond inv = rotation.conjugate();
  return Rigid3d(inv, -(inv * translation));
}

Rigid3d Rigid3d::Interpolate(const Rigid3d& start, const Rigid3d& end, double t) {
  return Rigid3d(start.rotation.slerp(t, end.rotation),
                 (1 - t) * start.translation + t * end.translation);
}

double RotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.normalized().angularDistance(b.normalized());
}

std::ostream& operator<<(std::ostream& out, const Rigid3d& t) {
  const Eigen::Vector3d r = t.Rvec();
  out << "Rigid3d(rvec=[" << r.x() << ", " << r.y() << ", " << r.z() << "], t=["
      << t.translation.x() << ", " << t.translation.y() << ", " << t.translation.z() << "])";
  return out;
}

}  // namespace ringsim
