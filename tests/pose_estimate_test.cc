// The pose backend: synthetic planar targets at random poses, with and without distortion
// and noise. Ground truth round trips, both IPPE solutions, and the Ceres covariance against
// a Monte-Carlo spread.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <ostream>

#include "core/marker_geometry.h"
#include "core/rng.h"
#include "detector/pose.h"

namespace ringsim {
namespace {

CameraIntrinsics TestCamera(bool distorted) {
  CameraIntrinsics camera;
  camera.width = 1280;
  camera.height = 1024;
  camera.fx = 2000;
  camera.fy = 2010;
  camera.cx = 639.5;
  camera.cy = 511.5;
  if (distorted) camera.distortion = {-0.2, 0.1, 0.001, -0.0005, 0.01};
  return camera;
}

// A marker facing the camera (its z axis points back at it, DESIGN §6) tilted by up to
// max_tilt_rad about a random in-plane axis, spun about its normal, at 0.4-2.5 m.
Rigid3d RandomFacingPose(Rng& rng, double max_tilt_rad) {
  const Eigen::Matrix3d facing = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double spin = rng.Uniform(-M_PI, M_PI);
  const double tilt_axis_angle = rng.Uniform(-M_PI, M_PI);
  const Eigen::Vector3d tilt_axis(std::cos(tilt_axis_angle), std::sin(tilt_axis_angle), 0);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(rng.Uniform(0, max_tilt_rad), tilt_axis) *
                            facing * Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ());
  const double z = rng.Uniform(0.4, 2.5);
  return Rigid3d(r, Eigen::Vector3d(rng.Uniform(-0.1, 0.1) * z, rng.Uniform(-0.1, 0.1) * z, z));
}

std::vector<Eigen::Vector3d> GridPoints(int n, double size_m) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      points.emplace_back((i / (n - 1.0) - 0.5) * size_m, (j / (n - 1.0) - 0.5) * size_m, 0);
    }
  }
  return points;
}

std::vector<Eigen::Vector3d> SquareCorners(double size_m) {
  std::vector<Eigen::Vector3d> corners;
  for (const auto& k : SquareTagKeypoints(size_m)) {
    if (k.name != "center") corners.push_back(k.marker_m);
  }
  return corners;
}

std::vector<Eigen::Vector2d> ProjectAll(const std::vector<Eigen::Vector3d>& points,
                                        const CameraIntrinsics& camera, const Rigid3d& pose,
                                        double sigma_px, Rng& rng) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : points) {
    const auto px = camera.Project(pose * p);
    EXPECT_TRUE(px.has_value());
    out.push_back(*px + Eigen::Vector2d(rng.Normal(0, sigma_px), rng.Normal(0, sigma_px)));
  }
  return out;
}

struct MethodCase {
  PoseMethod method;
  bool distorted;
};
// gtest prints a case by its name (not its bytes) in failure messages.
void PrintTo(const MethodCase& c, std::ostream* os) {
  *os << PoseMethodName(c.method) << (c.distorted ? " distorted" : " pinhole");
}

class PoseMethodTest : public ::testing::TestWithParam<MethodCase> {};

TEST_P(PoseMethodTest, RecoversNoiseFreePose) {
  const auto [method, distorted] = GetParam();
  const CameraIntrinsics camera = TestCamera(distorted);
  Rng rng(distorted ? 11 : 12);
  PoseOptions options;
  options.method = method;
  constexpr int kNumTrials = 200;
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Rigid3d truth = RandomFacingPose(rng, /*max_tilt_rad=*/1.2);
    const double size_m = rng.Uniform(0.05, 0.3);
    const auto points = method == PoseMethod::kIppeSquare ? SquareCorners(size_m)
                                                          : GridPoints(4, size_m);
    const auto image = ProjectAll(points, camera, truth, 0, rng);
    const auto estimate = EstimatePlanarPose(image, points, camera, options);
    ASSERT_TRUE(estimate.has_value()) << "trial " << trial;
    EXPECT_LT(RotationAngleBetween(estimate->best.cam_from_marker.rotation, truth.rotation),
              /*rotation_tol_rad=*/1e-6) << "trial " << trial;
    EXPECT_LT((estimate->best.cam_from_marker.translation - truth.translation).norm(),
              /*translation_tol_m=*/1e-6 * truth.translation.norm()) << "trial " << trial;
    EXPECT_LT(estimate->best.rms_reprojection_px, /*rms_tol_px=*/1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllMethods, PoseMethodTest,
    ::testing::Values(MethodCase{PoseMethod::kEpnpLm, false}, MethodCase{PoseMethod::kEpnpLm, true},
                      MethodCase{PoseMethod::kIppeLm, false}, MethodCase{PoseMethod::kIppeLm, true},
                      MethodCase{PoseMethod::kIppeSquare, false},
                      MethodCase{PoseMethod::kIppeSquare, true}),
    [](const auto& info) {
      return PoseMethodName(info.param.method) + (info.param.distorted ? "_distorted" : "_pinhole");
    });

// IPPE's two solutions: both are reported, the best one is the truth, the other is a
// distinct pose in front of the camera whose error is not smaller; and with noise on a small,
// far, frontal tag the two errors come close (the flip ambiguity the validator counts).
TEST(EstimatePlanarPose, IppeReportsBothSolutions) {
  const CameraIntrinsics camera = TestCamera(true);
  Rng rng(21);
  for (PoseMethod method : {PoseMethod::kIppeLm, PoseMethod::kIppeSquare}) {
    PoseOptions options;
    options.method = method;
    int num_with_alternative = 0;
    constexpr int kNumTrials = 100;
    for (int trial = 0; trial < kNumTrials; ++trial) {
      const Rigid3d truth = RandomFacingPose(rng, /*max_tilt_rad=*/0.8);
      const auto points = SquareCorners(0.09);
      const auto image = ProjectAll(points, camera, truth, 0, rng);
      const auto estimate = EstimatePlanarPose(image, points, camera, options);
      ASSERT_TRUE(estimate.has_value());
      EXPECT_LT(RotationAngleBetween(estimate->best.cam_from_marker.rotation, truth.rotation),
                1e-6);
      if (!estimate->alternative) continue;
      ++num_with_alternative;
      const Rigid3d& alt = estimate->alternative->cam_from_marker;
      EXPECT_GE(estimate->alternative->rms_reprojection_px, estimate->best.rms_reprojection_px);
      EXPECT_GT(alt.translation.z(), 0);
      EXPECT_GT(RotationAngleBetween(alt.rotation, truth.rotation), /*distinct_rad=*/1e-6);
      EXPECT_NEAR(estimate->alternative->rms_reprojection_px,
                  RmsReprojectionPx(image, points, camera, alt), 1e-9);
    }
    EXPECT_EQ(num_with_alternative, kNumTrials) << PoseMethodName(method);
  }

  // Far and frontal: the alternative explains noisy corners almost as well.
  PoseOptions options;
  options.method = PoseMethod::kIppeSquare;
  const Rigid3d far(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
                    Eigen::Vector3d(0, 0, 6.0));
  const auto points = SquareCorners(0.05);
  const auto image = ProjectAll(points, camera, far, 0.3, rng);
  const auto estimate = EstimatePlanarPose(image, points, camera, options);
  ASSERT_TRUE(estimate.has_value());
  ASSERT_TRUE(estimate->alternative.has_value());
  EXPECT_LT(estimate->alternative->rms_reprojection_px, /*ambiguous_rms_px=*/1.0);
}

// Exactly fronto-parallel and centred: IPPE's two solutions coincide and OpenCV's rot2vec can
// divide by sin(pi); the backend must still return the pose (not NaN).
TEST(EstimatePlanarPose, ExactlyFrontoParallel) {
  const CameraIntrinsics camera = TestCamera(false);
  Rng rng(5);
  for (PoseMethod method : {PoseMethod::kEpnpLm, PoseMethod::kIppeLm, PoseMethod::kIppeSquare}) {
    const Rigid3d truth(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
                        Eigen::Vector3d(0, 0, 1.5));
    const auto points = method == PoseMethod::kIppeSquare ? SquareCorners(0.09)
                                                          : GridPoints(3, 0.09);
    PoseOptions options;
    options.method = method;
    const auto estimate =
        EstimatePlanarPose(ProjectAll(points, camera, truth, 0, rng), points, camera, options);
    ASSERT_TRUE(estimate.has_value()) << PoseMethodName(method);
    EXPECT_LT(RotationAngleBetween(estimate->best.cam_from_marker.rotation, truth.rotation), 1e-6)
        << PoseMethodName(method);
    EXPECT_LT((estimate->best.cam_from_marker.translation - truth.translation).norm(), 1e-6);
  }
}

TEST(EstimatePlanarPose, RejectsDegenerateInput) {
  const CameraIntrinsics camera = TestCamera(false);
  const Rigid3d pose(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
                     Eigen::Vector3d(0, 0, 1));
  Rng rng(3);
  // Three points: too few.
  std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  EXPECT_FALSE(EstimatePlanarPose(ProjectAll(three, camera, pose, 0, rng), three, camera, {}));
  // Collinear points.
  std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}, {0.3, 0, 0}};
  EXPECT_FALSE(EstimatePlanarPose(ProjectAll(line, camera, pose, 0, rng), line, camera, {}));
}

// Ceres covariance vs the spread of estimates over many noisy draws at one pose. The error
// (omega, dt) is defined by truth = (Exp(omega) R_est, t_est + dt) as in pose.h.
TEST(EstimatePlanarPose, CeresCovarianceMatchesMonteCarlo) {
  const CameraIntrinsics camera = TestCamera(true);
  Rng rng(31);
  const Rigid3d truth =
      Rigid3d(Eigen::Matrix3d(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()) *
                              Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
              Eigen::Vector3d(0.05, -0.03, 1.2));
  const auto points = GridPoints(5, 0.2);
  constexpr double kSigmaPx = 0.5;
  for (bool known_sigma : {true, false}) {
    PoseOptions options;
    options.method = PoseMethod::kIppeLm;
    options.refine_ceres = true;
    options.image_noise_sigma_px = known_sigma ? kSigmaPx : 0;
    constexpr int kNumTrials = 400;
    Eigen::Matrix<double, 6, 6> empirical = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 6> predicted_mean = Eigen::Matrix<double, 6, 6>::Zero();
    double nees_sum = 0, sigma_sum = 0;
    for (int trial = 0; trial < kNumTrials; ++trial) {
      const auto image = ProjectAll(points, camera, truth, kSigmaPx, rng);
      const auto estimate = EstimatePlanarPose(image, points, camera, options);
      ASSERT_TRUE(estimate.has_value());
      ASSERT_TRUE(estimate->covariance.has_value());
      const Rigid3d& est = estimate->best.cam_from_marker;
      const Eigen::AngleAxisd omega(truth.rotation * est.rotation.conjugate());
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = omega.axis() * omega.angle();
      e.tail<3>() = truth.translation - est.translation;
      empirical += e * e.transpose();
      predicted_mean += *estimate->covariance;
      nees_sum += e.dot(estimate->covariance->ldlt().solve(e));
      sigma_sum += estimate->noise_sigma_px;
    }
    empirical /= kNumTrials;
    predicted_mean /= kNumTrials;
    // Variance estimates from 400 draws scatter by sqrt(2/400) ~ 7%: allow 25%.
    for (int i = 0; i < 6; ++i) {
      const double ratio = empirical(i, i) / predicted_mean(i, i);
      EXPECT_GT(ratio, 0.75) << "component " << i << " known_sigma " << known_sigma;
      EXPECT_LT(ratio, 1.33) << "component " << i << " known_sigma " << known_sigma;
    }
    // Normalised estimation error squared: chi^2 with 6 dof, mean 6, sd of the mean 0.17.
    // With the estimated sigma (44 dof) the mean rises slightly (Student-like), so allow more.
    const double nees = nees_sum / kNumTrials;
    EXPECT_GT(nees, 5.2) << known_sigma;
    EXPECT_LT(nees, known_sigma ? 6.8 : 7.2) << known_sigma;
    EXPECT_NEAR(sigma_sum / kNumTrials, kSigmaPx, /*sigma_tol_px=*/0.05) << known_sigma;
  }
}

// LM in distorted pixels is the maximum-likelihood estimate: with noise, the Ceres and
// OpenCV LM answers agree, and both beat the closed form alone.
TEST(EstimatePlanarPose, RefinementLowersReprojectionError) {
  const CameraIntrinsics camera = TestCamera(true);
  Rng rng(41);
  for (int trial = 0; trial < 50; ++trial) {
    const Rigid3d truth = RandomFacingPose(rng, 1.0);
    const auto points = GridPoints(4, 0.15);
    const auto image = ProjectAll(points, camera, truth, 0.5, rng);
    PoseOptions closed;
    closed.method = PoseMethod::kEpnpLm;
    closed.refine_lm = false;
    PoseOptions lm = closed;
    lm.refine_lm = true;
    PoseOptions ceres = lm;
    ceres.refine_ceres = true;
    const auto a = EstimatePlanarPose(image, points, camera, closed);
    const auto b = EstimatePlanarPose(image, points, camera, lm);
    const auto c = EstimatePlanarPose(image, points, camera, ceres);
    ASSERT_TRUE(a && b && c);
    EXPECT_LE(b->best.rms_reprojection_px, a->best.rms_reprojection_px + 1e-12);
    EXPECT_NEAR(c->best.rms_reprojection_px, b->best.rms_reprojection_px, 1e-6);
    EXPECT_LT(RotationAngleBetween(c->best.cam_from_marker.rotation,
                                   b->best.cam_from_marker.rotation), 1e-6);
  }
}

}  // namespace
}  // namespace ringsim
