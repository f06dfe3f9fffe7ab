// OpenCV's own calibrateCamera, fed rendered checkerboard views of a known distorted
// camera, recovers that camera: fx, fy within 0.2 %, cx, cy within 1.5 px, k1 within 0.005.
// Corners come from findChessboardCorners + cornerSubPix, as a user would calibrate; the
// label is used only to pair each detected corner with its board point (nearest label
// image_px), never for the corner positions.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/rng.h"
#include "render/label.h"
#include "render/renderer.h"
#include "scene/marker_model.h"

namespace ringsim {
namespace {

TEST(RenderCalibration, CalibrateCameraRecoversTheRenderingCamera) {
  CameraIntrinsics camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 610.0;
  camera.fy = 612.5;
  camera.cx = 323.4;
  camera.cy = 236.8;
  camera.distortion = {-0.24, 0.09, 0.0008, -0.0006, 0.0};

  MarkerSpec spec;
  spec.family = "checkerboard";
  spec.squares_x = 7;
  spec.squares_y = 6;
  spec.size_m = 7 * 0.025;
  const auto model = CreateMarkerModel(spec, "render_calibration_test");
  const cv::Size pattern(spec.squares_x - 1, spec.squares_y - 1);

  Rng rng(1815);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  constexpr int kViews = 20;
  int attempts = 0;
  while (static_cast<int>(image_points.size()) < kViews && attempts < 3 * kViews) {
    ++attempts;
    Scene scene;
    scene.camera = camera;
    MarkerInstance marker;
    marker.model = model;
    // Boards spread over the field (distortion is observable only off-centre), tilted up
    // to ~45 degrees so that the focal length is separable from the distance.
    const Eigen::Vector2d target(rng.Uniform(170, 470), rng.Uniform(130, 350));
    const Eigen::Vector2d n = *camera.Unproject(target);
    const double tilt = rng.Uniform(0.35, 0.9), azimuth = rng.Uniform(-M_PI, M_PI);
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0)).toRotationMatrix() *
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
        Eigen::AngleAxisd(rng.Uniform(-0.4, 0.4), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    marker.cam_from_marker = Rigid3d(rotation, Eigen::Vector3d(n.x(), n.y(), 1) * rng.Uniform(0.4, 0.6));
    scene.markers.push_back(marker);
    scene.background.reflectance = 0.5;
    RenderOptions options;
    options.sample_seed = static_cast<uint64_t>(attempts);
    options.threads = 2;
    options.auxiliary = false;
    const ImageU8 grey = IdealGrey8(RenderFrame(scene, options).radiance);
    const cv::Mat image(grey.height(), grey.width(), CV_8UC1, const_cast<uint8_t*>(grey.data()));

    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(image, pattern, corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      continue;  // e.g. part of the board left the image
    }
    cv::cornerSubPix(image, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
    const auto label = MakeFrameLabel(scene, {"x.png", 0, std::nullopt, {1.0}, options});
    std::vector<cv::Point3f> board;
    bool paired = true;
    for (const cv::Point2f& c : corners) {
      double best = 1e9;
      Eigen::Vector3d best_point = Eigen::Vector3d::Zero();
      for (const auto& k : label["markers"][0]["keypoints"]) {
        const double d = std::hypot(k["image_px"][0].get<double>() - c.x, k["image_px"][1].get<double>() - c.y);
        if (d < best) {
          best = d;
          best_point = Eigen::Vector3d(k["marker_m"][0].get<double>(), k["marker_m"][1].get<double>(), 0);
        }
      }
      paired = paired && best < 0.5;
      board.emplace_back(static_cast<float>(best_point.x()), static_cast<float>(best_point.y()), 0.0f);
    }
    ASSERT_TRUE(paired) << "a detected corner is > 0.5 px from every label corner";
    object_points.push_back(board);
    image_points.push_back(corners);
  }
  ASSERT_GE(static_cast<int>(image_points.size()), 15) << "too few boards detected";

  cv::Mat k, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms = cv::calibrateCamera(object_points, image_points, cv::Size(camera.width, camera.height),
                                         k, dist, rvecs, tvecs, cv::CALIB_FIX_K3);
  const double fx = k.at<double>(0, 0), fy = k.at<double>(1, 1), cx = k.at<double>(0, 2), cy = k.at<double>(1, 2);
  std::printf("calibrateCamera on %zu views: rms %.4f px, fx %.3f (%.3f), fy %.3f (%.3f), cx %.3f (%.3f), "
              "cy %.3f (%.3f), k1 %.5f (%.5f), k2 %.5f (%.5f)\n",
              image_points.size(), rms, fx, camera.fx, fy, camera.fy, cx, camera.cx, cy, camera.cy,
              dist.at<double>(0), camera.distortion[0], dist.at<double>(1), camera.distortion[1]);
  EXPECT_LT(rms, 0.1);
  EXPECT_NEAR(fx / camera.fx, 1.0, /*focal_tol=*/0.002);
  EXPECT_NEAR(fy / camera.fy, 1.0, /*focal_tol=*/0.002);
  EXPECT_NEAR(cx, camera.cx, /*principal_tol_px=*/1.5);
  EXPECT_NEAR(cy, camera.cy, /*principal_tol_px=*/1.5);
  EXPECT_NEAR(dist.at<double>(0), camera.distortion[0], /*k1_tol=*/0.005);
}

}  // namespace
}  // namespace ringsim
