// The shared test fixtures: the matchers accept what is within tolerance and refuse what is
// not, and FacingPoseDeg puts the marker where its arguments say.
#include "tests/test_util.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"

namespace ringsim {
namespace {

using ::testing::Not;
using testing::FacingPoseDeg;
using testing::Median;
using testing::PixelNear;
using testing::PoseNear;
using testing::RotationErrorDeg;
using testing::SmallCamera;

TEST(TestUtil, PixelNearAcceptsInsideAndRefusesOutsideTheRadius) {
  Rng rng(31);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d expected(rng.Uniform(-1e3, 1e3), rng.Uniform(-1e3, 1e3));
    const double angle = rng.Uniform(0, 2 * M_PI), tol = rng.Uniform(0.01, 2);
    const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
    EXPECT_THAT(Eigen::Vector2d(expected + 0.99 * tol * dir), PixelNear(expected, tol));
    EXPECT_THAT(Eigen::Vector2d(expected + 1.01 * tol * dir), Not(PixelNear(expected, tol)));
  }
}

TEST(TestUtil, PoseNearChecksTranslationAndRotationSeparately) {
  Rng rng(32);
  for (int i = 0; i < 200; ++i) {
    const Rigid3d expected = FacingPoseDeg(rng.Uniform(0, 60), rng.Uniform(0, 360), rng.Uniform(0, 360),
                                           rng.Uniform(0.5, 5), {rng.Uniform(-0.2, 0.2), 0});
    const double tol_m = rng.Uniform(1e-4, 1e-2), tol_deg = rng.Uniform(0.01, 2);
    const Eigen::Vector3d axis = Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), 1).normalized();
    const auto turned = [&](double deg) {
      Rigid3d p = expected;
      p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180, axis)) * expected.rotation;
      return p;
    };
    const auto moved = [&](double m) {
      Rigid3d p = expected;
      p.translation += m * axis;
      return p;
    };
    EXPECT_THAT(turned(0.99 * tol_deg), PoseNear(expected, tol_m, tol_deg));
    EXPECT_THAT(turned(1.01 * tol_deg), Not(PoseNear(expected, tol_m, tol_deg)));
    EXPECT_THAT(moved(0.99 * tol_m), PoseNear(expected, tol_m, tol_deg));
    EXPECT_THAT(moved(1.01 * tol_m), Not(PoseNear(expected, tol_m, tol_deg)));
    EXPECT_NEAR(RotationErrorDeg(turned(0.5), expected), 0.5, 1e-9);
  }
}

TEST(TestUtil, FacingPoseDegLooksAtTheCameraAndProjectsItsCentreWhereOffsetSays) {
  const CameraIntrinsics camera = SmallCamera();
  EXPECT_EQ(camera.width, 640);
  EXPECT_EQ(camera.height, 480);
  const Rigid3d frontal = FacingPoseDeg(0, 0, 0, 2.0, {0.1, -0.05});
  // Marker z (its normal) points back at the camera; its centre sits at offset * distance.
  EXPECT_NEAR((frontal.RotationMatrix() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1e-12);
  EXPECT_NEAR(frontal.translation.x(), 0.2, 1e-12);
  EXPECT_NEAR(frontal.translation.y(), -0.1, 1e-12);
  // A tilt of T degrees turns the normal T degrees away from the optical axis.
  for (double tilt : {10.0, 35.0, 60.0}) {
    const Rigid3d p = FacingPoseDeg(tilt, 40, 75, 1.0, {0, 0});
    const double cos_angle = -(p.RotationMatrix() * Eigen::Vector3d::UnitZ()).z();
    EXPECT_NEAR(std::acos(cos_angle) * 180 / M_PI, tilt, 1e-9);
  }
}

TEST(TestUtil, MedianIsTheUpperMiddleAndNanWhenEmpty) {
  EXPECT_EQ(Median({3, 1, 2}), 2);
  EXPECT_EQ(Median({4, 1, 3, 2}), 3);
  EXPECT_TRUE(std::isnan(Median({})));
}

}  // namespace
}  // namespace ringsim
