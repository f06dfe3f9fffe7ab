// A rendered keypoint lands where the label says it is.
//
//  - A small dark disk (a test MarkerModel) at random poses through a distorted lens: the
//    centroid of (paper - grey) equals the centroid of the disk's exact projected region,
//    which differs from the label's image_px (the projection of the disk centre) by the
//    perspective / distortion shift. That shift is computed independently, from the
//    projected boundary polygon (Green's theorem), and the test checks
//        rendered centroid == label image_px + shift     within 0.02 px.
//  - OpenCV cornerSubPix on rendered checkerboard corners (the scene's checkerboard model)
//    agrees with the label's image_px within 0.02 px.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "core/rng.h"
#include "render/label.h"
#include "render/renderer.h"
#include "scene/marker_model.h"
#include "scene/scene.h"

namespace ringsim {
namespace {

// A single ink disk of radius r at the marker centre on a square sheet.
class DiskMarker : public MarkerModel {
 public:
  DiskMarker(double radius_m, double half_extent_m) : radius_m_(radius_m), half_(half_extent_m) {}
  std::string family() const override { return "test_disk"; }
  int id() const override { return 7; }
  double size_m() const override { return 2 * radius_m_; }
  Eigen::Vector2d HalfExtent_m() const override { return {half_, half_}; }
  bool IsInk(const Eigen::Vector2d& p) const override { return p.squaredNorm() <= radius_m_ * radius_m_; }
  std::vector<NamedPoint3d> Keypoints() const override { return {{"centre", Eigen::Vector3d::Zero()}}; }
  std::string SvgInk_mm() const override { return ""; }

 private:
  double radius_m_, half_;
};

CameraIntrinsics DistortedCamera(int width, int height) {
  CameraIntrinsics camera;
  camera.width = width;
  camera.height = height;
  camera.fx = 0.5 * width * 1.25;
  camera.fy = camera.fx * 1.002;
  camera.cx = (width - 1) / 2.0 + 3.3;
  camera.cy = (height - 1) / 2.0 - 2.1;
  camera.distortion = {-0.18, 0.06, 0.0012, -0.0008, -0.01};
  return camera;
}

// A rotation whose marker z points back toward the camera, tilted by up to max_tilt_rad.
Eigen::Matrix3d FacingRotation(Rng& rng, double max_tilt_rad) {
  const Eigen::Matrix3d facing = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double spin = rng.Uniform(-M_PI, M_PI);
  const double tilt = rng.Uniform(0, max_tilt_rad);
  const double azimuth = rng.Uniform(-M_PI, M_PI);
  const Eigen::Vector3d axis(std::cos(azimuth), std::sin(azimuth), 0);
  return Eigen::AngleAxisd(tilt, axis).toRotationMatrix() * facing *
         Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Centroid of the projected disk region, from a dense polygon of its projected boundary.
Eigen::Vector2d ProjectedDiskCentroid(const CameraIntrinsics& camera, const Rigid3d& cam_from_marker,
                                      double radius_m) {
  constexpr int kVertices = 8192;
  std::vector<Eigen::Vector2d> polygon;
  for (int i = 0; i < kVertices; ++i) {
    const double a = 2 * M_PI * i / kVertices;
    const auto p = camera.Project(cam_from_marker * Eigen::Vector3d(radius_m * std::cos(a), radius_m * std::sin(a), 0));
    EXPECT_TRUE(p.has_value());
    polygon.push_back(*p);
  }
  double area2 = 0, cx = 0, cy = 0;
  for (int i = 0; i < kVertices; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % kVertices];
    const double cross = a.x() * b.y() - b.x() * a.y();
    area2 += cross;
    cx += (a.x() + b.x()) * cross;
    cy += (a.y() + b.y()) * cross;
  }
  return {cx / (3 * area2), cy / (3 * area2)};
}

TEST(RenderKeypoint, DiskCentroidMatchesLabelThroughDistortion) {
  constexpr int kTrials = 12;
  const CameraIntrinsics camera = DistortedCamera(320, 240);
  Rng rng(20261215);
  double worst_px = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const double distance_m = rng.Uniform(0.5, 0.9);
    const double radius_px = rng.Uniform(4.0, 6.0);
    const double radius_m = radius_px * distance_m / camera.fx;
    // The centre somewhere in the image, away from the border (distortion is strongest
    // toward the corners, so keep the full range of the field).
    const Eigen::Vector2d target_px(rng.Uniform(30, camera.width - 30), rng.Uniform(30, camera.height - 30));
    const Eigen::Vector2d n = *camera.Unproject(target_px);
    Scene scene;
    scene.camera = camera;
    scene.background.reflectance = 0.5;
    MarkerInstance marker;
    marker.model = std::make_shared<DiskMarker>(radius_m, 8 * radius_m);
    marker.cam_from_marker = Rigid3d(FacingRotation(rng, /*max_tilt_rad=*/0.7),
                                     Eigen::Vector3d(n.x(), n.y(), 1.0) * distance_m);
    scene.markers.push_back(marker);

    RenderOptions options;
    options.samples_per_pixel = 16;
    options.edge_samples_per_pixel = 256;
    options.sample_seed = DeriveSeed(99, static_cast<uint64_t>(trial));
    options.threads = 2;
    const RenderedFrame frame = RenderFrame(scene, options);
    const ImageU8 grey = IdealGrey8(frame.radiance);

    const auto label = MakeFrameLabel(scene, {"x.png", 0, std::nullopt, {1.0}, options});
    const auto& image_px = label["markers"][0]["keypoints"][0]["image_px"];
    const Eigen::Vector2d label_px(image_px[0].get<double>(), image_px[1].get<double>());
    const Eigen::Vector2d shift = ProjectedDiskCentroid(camera, marker.cam_from_marker, radius_m) - label_px;
    // The shift must stay a small correction, or the test would check the polygon, not us.
    EXPECT_LT(shift.norm(), 0.1) << "trial " << trial;

    const double paper = std::lround(0.9 * 255);
    double sum_w = 0, sum_x = 0, sum_y = 0;
    const int window = static_cast<int>(std::ceil(radius_px * 1.6 + 3));
    const int x0 = static_cast<int>(std::lround(label_px.x())), y0 = static_cast<int>(std::lround(label_px.y()));
    for (int y = y0 - window; y <= y0 + window; ++y) {
      for (int x = x0 - window; x <= x0 + window; ++x) {
        ASSERT_EQ(frame.marker_index(x, y), 0) << "window leaves the sheet";
        const double w = paper - grey(x, y);
        sum_w += w;
        sum_x += w * x;
        sum_y += w * y;
      }
    }
    // The border of the window is plain paper: nothing of the disk was cut off.
    for (int d = -window; d <= window; ++d) {
      ASSERT_EQ(grey(x0 + d, y0 - window), paper);
      ASSERT_EQ(grey(x0 + d, y0 + window), paper);
      ASSERT_EQ(grey(x0 - window, y0 + d), paper);
      ASSERT_EQ(grey(x0 + window, y0 + d), paper);
    }
    const Eigen::Vector2d centroid(sum_x / sum_w, sum_y / sum_w);
    const double error_px = (centroid - (label_px + shift)).norm();
    worst_px = std::max(worst_px, error_px);
    EXPECT_LT(error_px, /*centroid_tol_px=*/0.02)
        << "trial " << trial << " centroid " << centroid.transpose() << " label " << label_px.transpose()
        << " shift " << shift.transpose();
  }
  RecordProperty("worst_disk_centroid_error_px", std::to_string(worst_px));
  std::printf("worst disk centroid error: %.4f px\n", worst_px);
}

TEST(RenderKeypoint, CornerSubPixMatchesLabelOnCheckerboard) {
  // cornerSubPix has a scatter of its own on sharp edges (about 0.04 px mean with a 5 x 5
  // window on an unblurred image, and it does not shrink with 4x more edge samples, so it is
  // the estimator's and not the renderer's). A Gaussian blur of 1.5 px and a 7 x 7 window
  // bring it to ~0.014 px. The test then checks that the median corner is within 0.02 px of
  // the label and that the errors average out (no bias > 0.01 px), which a pixel-convention
  // or geometry error (>= 0.05 px, the same for every corner) would break.
  constexpr int kTrials = 6;
  const CameraIntrinsics camera = DistortedCamera(640, 480);
  MarkerSpec spec;
  spec.family = "checkerboard";
  spec.squares_x = 7;
  spec.squares_y = 6;
  spec.size_m = 7 * 0.02;
  const auto model = CreateMarkerModel(spec, "render_keypoint_test");
  Rng rng(777);
  std::vector<double> errors;
  Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();
  for (int trial = 0; trial < kTrials; ++trial) {
    Scene scene;
    scene.camera = camera;
    MarkerInstance marker;
    marker.model = model;
    const double distance_m = rng.Uniform(0.32, 0.4);
    const Eigen::Vector2d target_px(rng.Uniform(250, 390), rng.Uniform(190, 290));
    const Eigen::Vector2d n = *camera.Unproject(target_px);
    marker.cam_from_marker = Rigid3d(FacingRotation(rng, /*max_tilt_rad=*/0.6),
                                     Eigen::Vector3d(n.x(), n.y(), 1.0) * distance_m);
    scene.markers.push_back(marker);
    RenderOptions options;
    options.sample_seed = static_cast<uint64_t>(trial);
    options.threads = 2;
    const RenderedFrame frame = RenderFrame(scene, options);
    const ImageU8 grey = IdealGrey8(frame.radiance);
    const cv::Mat sharp(grey.height(), grey.width(), CV_8UC1, const_cast<uint8_t*>(grey.data()));
    cv::Mat image;
    cv::GaussianBlur(sharp, image, cv::Size(0, 0), /*sigma=*/1.5);

    const auto label = MakeFrameLabel(scene, {"x.png", 0, std::nullopt, {1.0}, options});
    std::vector<cv::Point2f> guesses;
    std::vector<Eigen::Vector2d> truths;
    for (const auto& k : label["markers"][0]["keypoints"]) {
      ASSERT_FALSE(k["image_px"].is_null());
      const Eigen::Vector2d truth(k["image_px"][0].get<double>(), k["image_px"][1].get<double>());
      if (truth.x() < 12 || truth.y() < 12 || truth.x() > camera.width - 13 || truth.y() > camera.height - 13) continue;
      truths.push_back(truth);
      guesses.emplace_back(static_cast<float>(truth.x() + rng.Uniform(-1, 1)),
                           static_cast<float>(truth.y() + rng.Uniform(-1, 1)));
    }
    ASSERT_GE(truths.size(), 20u);
    cv::cornerSubPix(image, guesses, cv::Size(7, 7), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 200, 1e-5));
    for (size_t i = 0; i < truths.size(); ++i) {
      const Eigen::Vector2d offset = Eigen::Vector2d(guesses[i].x, guesses[i].y) - truths[i];
      errors.push_back(offset.norm());
      mean_offset += offset;
      EXPECT_LT(offset.norm(), /*corner_outlier_tol_px=*/0.08) << "trial " << trial << " corner " << i;
    }
  }
  mean_offset /= static_cast<double>(errors.size());
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  std::printf("cornerSubPix vs label over %zu corners: median %.4f px, worst %.4f px, mean offset (%.4f, %.4f)\n",
              errors.size(), median, errors.back(), mean_offset.x(), mean_offset.y());
  EXPECT_LT(median, /*corner_tol_px=*/0.02);
  EXPECT_LT(mean_offset.norm(), /*corner_bias_tol_px=*/0.01);
}

}  // namespace
}  // namespace ringsim
