// Independent detectors find the rendered tags, with the right ids, where the label says.
//
// libapriltag 3.3 (tag36h11) and OpenCV 4.6 cv::aruco (DICT_4X4_50) on ideal renders at
// random poses (no lens distortion: both detectors fit straight edges).
//
// Pixel-centre conventions, measured here (the mean corner offset over all tags, which
// would be (0.5, 0.5) for a library that puts pixel centres at half-integers):
//  - cv::aruco: pixel centres at integer coordinates, like ringsim (offset ~0).
//  - libapriltag 3.3: pixel centres at HALF-integer coordinates: its corners are ringsim's
//    (and OpenCV's) plus (0.5, 0.5), measured here as (0.508, 0.498) over 32 corners with
//    quad_decimate = 1. Its sources agree: decimated corners are mapped back with
//    (p - 0.5) * decimate + 0.5, i.e. pixel (x, y) covers [x, x+1) x [y, y+1).
//    So: ringsim_px = apriltag_px - 0.5 on both axes.
// kAprilTagOffsetPx / kArucoOffsetPx below hold that finding; the test fails if it changes.
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/aruco.hpp>

#include "core/rng.h"
#include "render/label.h"
#include "render/renderer.h"
#include "scene/marker_model.h"

namespace ringsim {
namespace {

constexpr double kAprilTagOffsetPx = 0.5;  // libapriltag corner - ringsim corner, each axis
constexpr double kArucoOffsetPx = 0.0;     // cv::aruco corner - ringsim corner, each axis

CameraIntrinsics TestCamera() {
  CameraIntrinsics camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 700;
  camera.cx = 321.7;
  camera.cy = 238.2;
  return camera;
}

Eigen::Matrix3d FacingRotation(Rng& rng, double max_tilt_rad) {
  const Eigen::Matrix3d facing = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double tilt = rng.Uniform(0, max_tilt_rad), azimuth = rng.Uniform(-M_PI, M_PI);
  return Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0)).toRotationMatrix() *
         facing * Eigen::AngleAxisd(rng.Uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

struct RenderedTag {
  ImageU8 grey;
  std::vector<Eigen::Vector2d> corners;  // label image_px of the four border corners
  int id = 0;
};

RenderedTag RenderTag(const MarkerSpec& spec, Rng& rng, uint64_t seed) {
  Scene scene;
  scene.camera = TestCamera();
  MarkerInstance marker;
  marker.model = CreateMarkerModel(spec, "render_tags_test");
  const Eigen::Vector2d target(rng.Uniform(200, 440), rng.Uniform(160, 320));
  const Eigen::Vector2d n = *scene.camera.Unproject(target);
  marker.cam_from_marker = Rigid3d(FacingRotation(rng, 0.8), Eigen::Vector3d(n.x(), n.y(), 1) * rng.Uniform(0.4, 0.7));
  scene.markers.push_back(marker);
  scene.background.reflectance = 0.6;
  RenderOptions options;
  options.sample_seed = seed;
  options.threads = 2;
  RenderedTag out;
  out.grey = IdealGrey8(RenderFrame(scene, options).radiance);
  const auto label = MakeFrameLabel(scene, {"x.png", seed, std::nullopt, {1.0}, options});
  for (const auto& k : label["markers"][0]["keypoints"]) {
    if (k["name"] == "center") continue;
    out.corners.emplace_back(k["image_px"][0].get<double>(), k["image_px"][1].get<double>());
  }
  out.id = spec.id;
  return out;
}

// Matches detected corners to label corners; returns per-corner offsets (detected - label).
std::vector<Eigen::Vector2d> MatchCorners(const std::vector<Eigen::Vector2d>& detected,
                                          const std::vector<Eigen::Vector2d>& truth) {
  std::vector<Eigen::Vector2d> offsets;
  for (const auto& t : truth) {
    double best = 1e9;
    Eigen::Vector2d best_offset = Eigen::Vector2d::Constant(1e9);
    for (const auto& d : detected) {
      if ((d - t).norm() < best) {
        best = (d - t).norm();
        best_offset = d - t;
      }
    }
    offsets.push_back(best_offset);
  }
  return offsets;
}

TEST(RenderTags, AprilTagFindsRenderedTagsWhereTheLabelSays) {
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* detector = apriltag_detector_create();
  apriltag_detector_add_family(detector, family);
  detector->quad_decimate = 1.0;
  detector->quad_sigma = 0.0;
  detector->refine_edges = 1;
  detector->nthreads = 1;
  Rng rng(36);
  Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();
  double worst_px = 0;
  int corners = 0;
  constexpr int kTrials = 8;
  for (int trial = 0; trial < kTrials; ++trial) {
    MarkerSpec spec;
    spec.family = "apriltag";
    spec.tag_family = "tag36h11";
    spec.id = rng.UniformInt(0, 586);
    spec.size_m = 0.08;
    const RenderedTag tag = RenderTag(spec, rng, static_cast<uint64_t>(trial));
    image_u8_t image = {tag.grey.width(), tag.grey.height(), tag.grey.width(),
                        const_cast<uint8_t*>(tag.grey.data())};
    zarray_t* detections = apriltag_detector_detect(detector, &image);
    ASSERT_EQ(zarray_size(detections), 1) << "trial " << trial;
    apriltag_detection_t* det = nullptr;
    zarray_get(detections, 0, &det);
    EXPECT_EQ(det->id, tag.id);
    std::vector<Eigen::Vector2d> detected;
    for (int i = 0; i < 4; ++i) detected.emplace_back(det->p[i][0], det->p[i][1]);
    for (const auto& offset : MatchCorners(detected, tag.corners)) {
      const Eigen::Vector2d corrected = offset - Eigen::Vector2d::Constant(kAprilTagOffsetPx);
      EXPECT_LT(corrected.norm(), /*corner_tol_px=*/0.3) << "trial " << trial;
      worst_px = std::max(worst_px, corrected.norm());
      mean_offset += offset;
      ++corners;
    }
    apriltag_detections_destroy(detections);
  }
  mean_offset /= corners;
  std::printf("libapriltag: mean corner offset (%.4f, %.4f) px, worst %.4f px\n", mean_offset.x(),
              mean_offset.y(), worst_px);
  EXPECT_NEAR(mean_offset.x(), kAprilTagOffsetPx, /*convention_tol_px=*/0.06);
  EXPECT_NEAR(mean_offset.y(), kAprilTagOffsetPx, /*convention_tol_px=*/0.06);
  apriltag_detector_destroy(detector);
  tag36h11_destroy(family);
}

TEST(RenderTags, ArucoFindsRenderedTagsWhereTheLabelSays) {
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  auto parameters = cv::aruco::DetectorParameters::create();
  parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  // The defaults stop refining at 0.1 px; ask for what the images can give.
  parameters->cornerRefinementMinAccuracy = 0.001;
  parameters->cornerRefinementMaxIterations = 100;
  Rng rng(44);
  Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();
  double worst_px = 0;
  int corners = 0;
  constexpr int kTrials = 8;
  for (int trial = 0; trial < kTrials; ++trial) {
    MarkerSpec spec;
    spec.family = "aruco";
    spec.dictionary = "DICT_4X4_50";
    spec.id = rng.UniformInt(0, 49);
    spec.size_m = 0.08;
    const RenderedTag tag = RenderTag(spec, rng, static_cast<uint64_t>(100 + trial));
    const cv::Mat image(tag.grey.height(), tag.grey.width(), CV_8UC1, const_cast<uint8_t*>(tag.grey.data()));
    std::vector<std::vector<cv::Point2f>> found;
    std::vector<int> ids;
    cv::aruco::detectMarkers(image, dictionary, found, ids, parameters);
    ASSERT_EQ(ids.size(), 1u) << "trial " << trial;
    EXPECT_EQ(ids[0], tag.id);
    // cv::aruco returns the corners in the label's order (top-left, top-right,
    // bottom-right, bottom-left of the printed tag): compare one to one.
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d offset = Eigen::Vector2d(found[0][i].x, found[0][i].y) - tag.corners[i];
      const Eigen::Vector2d corrected = offset - Eigen::Vector2d::Constant(kArucoOffsetPx);
      // cv::aruco's SUBPIX refinement (cornerSubPix on an L corner, 5 px window) scatters
      // by up to ~0.35 px on foreshortened tags while staying unbiased (the mean check
      // below holds to 0.02 px): the per-corner bound is the detector's, not the renderer's.
      EXPECT_LT(corrected.norm(), /*corner_tol_px=*/0.45) << "trial " << trial << " corner " << i;
      worst_px = std::max(worst_px, corrected.norm());
      mean_offset += offset;
      ++corners;
    }
  }
  mean_offset /= corners;
  std::printf("cv::aruco: mean corner offset (%.4f, %.4f) px, worst %.4f px\n", mean_offset.x(),
              mean_offset.y(), worst_px);
  EXPECT_NEAR(mean_offset.x(), kArucoOffsetPx, /*convention_tol_px=*/0.06);
  EXPECT_NEAR(mean_offset.y(), kArucoOffsetPx, /*convention_tol_px=*/0.06);
}

}  // namespace
}  // namespace ringsim
