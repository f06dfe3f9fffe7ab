// CameraIntrinsics: the exact distortion model, its inverse, and agreement with OpenCV.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "core/rng.h"

namespace ringsim {
namespace {

CameraIntrinsics DistortedCamera() {
  CameraIntrinsics c;
  c.width = 1280;
  c.height = 1024;
  c.fx = 1800;
  c.fy = 1790;
  c.cx = 641.3;
  c.cy = 509.8;
  c.distortion = {-0.21, 0.09, 0.0012, -0.0008, -0.015};
  return c;
}

TEST(CameraIntrinsics, ProjectMatchesOpenCvProjectPoints) {
  const CameraIntrinsics camera = DistortedCamera();
  Rng rng(7);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 500; ++i) {
    points.emplace_back(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.5, 0.5), rng.Uniform(1.0, 3.0));
  }
  cv::Mat k = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(i) = camera.distortion[i];
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d, expected);
  for (size_t i = 0; i < points.size(); ++i) {
    const auto p = camera.Project({points[i].x, points[i].y, points[i].z});
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x(), expected[i].x, /*tol_px=*/1e-9);
    EXPECT_NEAR(p->y(), expected[i].y, /*tol_px=*/1e-9);
  }
}

TEST(CameraIntrinsics, UnprojectInvertsProjectOverTheWholeImage) {
  const CameraIntrinsics camera = DistortedCamera();
  const double valid_radius = camera.ValidRadius();
  Rng rng(11);
  constexpr int kNumTrials = 20000;
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Eigen::Vector2d pixel(rng.Uniform(-0.5, camera.width - 0.5),
                                rng.Uniform(-0.5, camera.height - 0.5));
    const auto n = camera.Unproject(pixel, valid_radius);
    ASSERT_TRUE(n.has_value()) << pixel.transpose();
    const auto back = camera.Project(Eigen::Vector3d(n->x(), n->y(), 1.0), valid_radius);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(back->x(), pixel.x(), /*tol_px=*/1e-9);
    EXPECT_NEAR(back->y(), pixel.y(), /*tol_px=*/1e-9);
  }
}

TEST(CameraIntrinsics, UnprojectAgreesWithOpenCvUndistortPoints) {
  const CameraIntrinsics camera = DistortedCamera();
  cv::Mat k = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(i) = camera.distortion[i];
  Rng rng(3);
  std::vector<cv::Point2d> pixels;
  for (int i = 0; i < 200; ++i) {
    pixels.emplace_back(rng.Uniform(0, camera.width - 1), rng.Uniform(0, camera.height - 1));
  }
  std::vector<cv::Point2d> normalized;
  // OpenCV iterates a fixed-point scheme; with many iterations it converges to the same point.
  cv::undistortPoints(pixels, normalized, k, d, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-15));
  for (size_t i = 0; i < pixels.size(); ++i) {
    const auto n = camera.Unproject({pixels[i].x, pixels[i].y});
    ASSERT_TRUE(n.has_value());
    EXPECT_NEAR(n->x(), normalized[i].x, /*tol=*/1e-7);
    EXPECT_NEAR(n->y(), normalized[i].y, /*tol=*/1e-7);
  }
}

TEST(CameraIntrinsics, ValidRadiusIsWhereTheRadialMapFolds) {
  CameraIntrinsics camera = DistortedCamera();
  camera.distortion = {-0.3, 0, 0, 0, 0};
  // r (1 + k1 r^2) has derivative 1 + 3 k1 r^2 = 0 at r = 1 / sqrt(-3 k1).
  EXPECT_NEAR(camera.ValidRadius(), 1.0 / std::sqrt(0.9), 1e-9);
  camera.distortion = {0.1, 0.01, 0, 0, 0};
  EXPECT_TRUE(std::isinf(camera.ValidRadius()));
}

TEST(CameraIntrinsics, RefusesPointsOnTheFoldedBranch) {
  CameraIntrinsics camera = DistortedCamera();
  camera.distortion = {-0.3, 0, 0, 0, 0};
  const double r_max = camera.ValidRadius();
  // Beyond the fold, the point would project back inside the image: Project must refuse.
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(1.2 * r_max, 0, 1)).has_value());
  EXPECT_TRUE(camera.Project(Eigen::Vector3d(0.9 * r_max, 0, 1)).has_value());
  // Behind the camera.
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(0, 0, -1)).has_value());
  // The largest distorted radius is reached at r_max; a pixel farther out has no preimage.
  const double d_max = r_max * (1 - 0.3 * r_max * r_max);
  EXPECT_FALSE(camera.Unproject({camera.cx + 1.05 * d_max * camera.fx, camera.cy}).has_value());
}

TEST(CameraIntrinsics, CheckRejectsBadValues) {
  CameraIntrinsics camera = DistortedCamera();
  camera.fx = -5;
  try {
    camera.Check("cam.yaml");
    FAIL() << "negative focal length accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cam.yaml:camera.fx:"), std::string::npos) << e.what();
  }
}

// Ideal pixels are OpenCV's undistortPoints with P = K; PixelFromIdeal is its inverse.
TEST(CameraIntrinsics, IdealPixelsAreOpenCvUndistortPointsWithK) {
  const CameraIntrinsics camera = DistortedCamera();
  cv::Mat k = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(i) = camera.distortion[i];
  Rng rng(11);
  std::vector<cv::Point2d> pixels, ideal;
  for (int i = 0; i < 200; ++i) {
    pixels.emplace_back(rng.Uniform(0, camera.width - 1), rng.Uniform(0, camera.height - 1));
  }
  cv::undistortPoints(pixels, ideal, k, d, cv::noArray(), k,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-15));
  for (size_t i = 0; i < pixels.size(); ++i) {
    const auto p = camera.IdealFromPixel({pixels[i].x, pixels[i].y}, camera.ValidRadius());
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x(), ideal[i].x, /*tol_px=*/1e-4);
    EXPECT_NEAR(p->y(), ideal[i].y, /*tol_px=*/1e-4);
    const Eigen::Vector2d back = camera.PixelFromIdeal(*p);
    EXPECT_NEAR(back.x(), pixels[i].x, /*tol_px=*/1e-8);
    EXPECT_NEAR(back.y(), pixels[i].y, /*tol_px=*/1e-8);
  }
}

}  // namespace
}  // namespace ringsim
