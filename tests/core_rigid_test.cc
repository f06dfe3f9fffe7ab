// Rigid3d: composition, inverse, rvec round trip against OpenCV's Rodrigues.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include "core/rigid3d.h"
#include "core/rng.h"

namespace ringsim {
namespace {

Rigid3d RandomRigid(Rng& rng) {
  const Eigen::Vector3d axis =
      Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
  const double angle = rng.Uniform(0, M_PI);
  return Rigid3d::FromRvecTvec(axis * angle,
                               {rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)});
}

TEST(Rigid3d, ComposeAndInverse) {
  Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Rigid3d b_from_a = RandomRigid(rng), c_from_b = RandomRigid(rng);
    const Eigen::Vector3d x_in_a(rng.Normal(), rng.Normal(), rng.Normal());
    const Rigid3d c_from_a = c_from_b * b_from_a;
    EXPECT_LT((c_from_a * x_in_a - c_from_b * (b_from_a * x_in_a)).norm(), 1e-12);
    EXPECT_LT((b_from_a.Inverse() * (b_from_a * x_in_a) - x_in_a).norm(), 1e-12);
  }
}

TEST(Rigid3d, RvecMatchesOpenCvRodrigues) {
  Rng rng(9);
  for (int trial = 0; trial < 200; ++trial) {
    const Rigid3d t = RandomRigid(rng);
    const Eigen::Vector3d rvec = t.Rvec();
    cv::Mat r;
    cv::Rodrigues(cv::Vec3d(rvec.x(), rvec.y(), rvec.z()), r);
    const Eigen::Matrix3d m = t.RotationMatrix();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(r.at<double>(i, j), m(i, j), 1e-12);
    }
    EXPECT_LT((Rigid3d::FromRvecTvec(rvec, t.translation).Rvec() - rvec).norm(), 1e-9);
  }
}

TEST(Rigid3d, InterpolateEndsAndMiddle) {
  const Rigid3d start = Rigid3d::FromRvecTvec({0, 0, 0}, {0, 0, 1});
  const Rigid3d end = Rigid3d::FromRvecTvec({0, 0, 1.0}, {0.2, 0, 1});
  const Rigid3d mid = Rigid3d::Interpolate(start, end, 0.5);
  EXPECT_NEAR(mid.Rvec().z(), 0.5, 1e-12);
  EXPECT_NEAR(mid.translation.x(), 0.1, 1e-12);
  EXPECT_NEAR(RotationAngleBetween(start.rotation, end.rotation), 1.0, 1e-12);
}

TEST(DeriveSeed, DependsOnBothInputsOnly) {
  EXPECT_EQ(DeriveSeed(1, 2), DeriveSeed(1, 2));
  EXPECT_NE(DeriveSeed(1, 2), DeriveSeed(1, 3));
  EXPECT_NE(DeriveSeed(1, 2), DeriveSeed(2, 2));
}

}  // namespace
}  // namespace ringsim
