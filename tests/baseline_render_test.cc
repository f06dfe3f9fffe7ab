// Every detector on clean rendered frames (ideal optics, 16 spp + edge refinement): the
// right id, each keypoint within a named tolerance of the frame label (DESIGN §5, written
// by render/label.h), and the pose close to the label's. This is what proves each wrapper's
// border conventions: a half-pixel offset, a rotated corner order, a mirrored checkerboard or
// a wrong marker frame each fail it.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/json_io.h"
#include "core/rng.h"
#include "detector/checkerboard_detector.h"
#include "detector/detector.h"
#include "render/label.h"
#include "render/renderer.h"
#include "scene/marker_model.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using testing::FacingPoseDeg;
using testing::PixelNear;
using testing::PoseNear;
using testing::SmallCamera;

struct FamilyCase {
  std::string name;  // test name
  std::string detector;
  MarkerSpec spec;
  double distance_m;         // camera to marker
  double keypoint_tol_px;    // max |detected - label| over keypoints
  double translation_tol_m;  // |t - t_label|
  double rotation_tol_deg;   // angle(R, R_label)
  std::string options_yaml = "";  // --detector-config contents
  double mean_offset_tol_px = 0.1;  // |mean over keypoints of (detected - label)|
  double median_tol_px = 0.1;       // median |detected - label| over all poses' keypoints
};
// gtest prints a case by its name (not its bytes) in failure messages.
void PrintTo(const FamilyCase& c, std::ostream* os) { *os << c.name; }

std::string CaseName(const ::testing::TestParamInfo<FamilyCase>& info) {
  return info.param.name;
}

class BaselineRenderTest : public ::testing::TestWithParam<FamilyCase> {};

TEST_P(BaselineRenderTest, MatchesRenderedLabels) {
  const FamilyCase& c = GetParam();
  const auto model = CreateMarkerModel(c.spec, "test");
  Rng rng(DeriveSeed(7, std::hash<std::string>()(c.detector) % 1000));

  DetectorRequest request;
  request.name = c.detector;
  request.size_m = c.spec.size_m;
  request.preset = "default";
  if (!c.options_yaml.empty()) request.options = ConfigNode::FromString(c.options_yaml, c.name);
  const std::unique_ptr<Detector> detector = CreateDetector(request);
  ASSERT_EQ(detector->name(), c.detector);

  constexpr int kNumPoses = 4;
  std::vector<double> all_errors_px;
  for (int pose_index = 0; pose_index < kNumPoses; ++pose_index) {
    Scene scene;
    scene.source_file = "baseline_render_test";
    scene.camera = SmallCamera();
    // Spin over the full circle (corner order and board orientation must follow it), tilt up
    // to 35 degrees.
    const Rigid3d cam_from_marker =
        FacingPoseDeg(rng.Uniform(0, 35), rng.Uniform(0, 360), 90.0 * pose_index + rng.Uniform(-40, 40),
                   c.distance_m, {rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05)});
    scene.markers.push_back({model, cam_from_marker});
    scene.background.reflectance = 0.5;
    scene.seed = 100 + pose_index;

    RenderOptions render;
    render.samples_per_pixel = 16;
    render.sample_seed = scene.seed;
    render.auxiliary = false;
    const RenderedFrame frame = RenderFrame(scene, render);
    const ImageU8 image = IdealGrey8(frame.radiance);

    FrameLabelInfo info;
    info.image = "frame.png";
    info.seed = scene.seed;
    info.render = render;
    info.visible_fraction = {1.0};
    const nlohmann::json label = MakeFrameLabel(scene, info);
    const nlohmann::json& truth = label.at("markers").at(0);
    std::map<std::string, Eigen::Vector2d> label_px;
    for (const auto& k : truth.at("keypoints")) {
      ASSERT_FALSE(k.at("image_px").is_null());
      label_px[k.at("name").get<std::string>()] = {k.at("image_px")[0].get<double>(),
                                                   k.at("image_px")[1].get<double>()};
    }
    const Rigid3d label_pose = RigidFromJson(truth.at("cam_from_marker"), "label", "cam_from_marker");

    const auto detections = detector->Detect(image, scene.camera);
    ASSERT_EQ(detections.size(), 1u) << c.detector << " pose " << pose_index << " " << cam_from_marker;
    const MarkerDetection& d = detections[0];
    EXPECT_EQ(d.family, c.spec.family);
    EXPECT_EQ(d.id, truth.at("id").get<int>()) << "pose " << pose_index;
    ASSERT_EQ(d.keypoints.size(), label_px.size());
    double worst_px = 0;
    Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();
    for (const auto& k : d.keypoints) {
      ASSERT_TRUE(label_px.count(k.name)) << "unknown keypoint " << k.name;
      mean_offset += (k.image_px - label_px[k.name]) / static_cast<double>(d.keypoints.size());
      const double err = (k.image_px - label_px[k.name]).norm();
      worst_px = std::max(worst_px, err);
      all_errors_px.push_back(err);
      EXPECT_THAT(k.image_px, PixelNear(label_px[k.name], c.keypoint_tol_px))
          << c.detector << " pose " << pose_index << " " << k.name;
    }
    // The pixel-centre convention: a half-pixel error moves every keypoint the same way,
    // while refinement errors scatter around the label.
    EXPECT_LT(mean_offset.norm(), c.mean_offset_tol_px)
        << c.detector << " pose " << pose_index << " mean offset " << mean_offset.transpose();
    ASSERT_TRUE(d.cam_from_marker.has_value());
    const double t_err = (d.cam_from_marker->translation - label_pose.translation).norm();
    const double r_err_deg =
        RotationAngleBetween(d.cam_from_marker->rotation, label_pose.rotation) * 180 / M_PI;
    // The flip report (DESIGN §6 via detector/pose.h): every family carries the other planar
    // solution with an error no smaller than the chosen one's.
    ASSERT_TRUE(d.alternative_cam_from_marker.has_value()) << c.detector << " pose " << pose_index;
    EXPECT_GE(d.alternative_reprojection_error_px, d.reprojection_error_px)
        << c.detector << " pose " << pose_index;
    EXPECT_THAT(*d.cam_from_marker, PoseNear(label_pose, c.translation_tol_m, c.rotation_tol_deg))
        << c.detector << " pose " << pose_index;
    RecordProperty("pose" + std::to_string(pose_index) + "_worst_keypoint_px", std::to_string(worst_px));
    std::printf("%s pose %d: worst keypoint %.4f px, |dt| %.3f mm, dR %.4f deg\n",
                c.detector.c_str(), pose_index, worst_px, t_err * 1e3, r_err_deg);
  }
  std::sort(all_errors_px.begin(), all_errors_px.end());
  const double median_px = all_errors_px[all_errors_px.size() / 2];
  std::printf("%s: median keypoint %.4f px\n", c.name.c_str(), median_px);
  EXPECT_LT(median_px, c.median_tol_px) << c.name;
}

MarkerSpec Spec(const std::string& family, double size_m) {
  MarkerSpec spec;
  spec.family = family;
  spec.size_m = size_m;
  spec.id = family == "checkerboard" || family == "ring" ? 0 : 3;
  return spec;
}

// Tolerances: every keypoint within 0.1 px (the bound for clean renders) where the
// library reaches it: the ring (conic centres) and the checkerboard (saddle points,
// cornerSubPix). The square tags reach it in no setting of their libraries; the measured table
// of every ArUco refinement and the libapriltag settings, and why, is in
// tests/baseline_refinement_test.cc. libapriltag (refine_edges) meets 0.1 px in the median
// (0.04-0.06 px there) but its worst corner is 0.16-0.23 px; OpenCV's SUBPIX (cornerSubPix on
// an L-shaped outer corner, which shrinks the quad by ~0.1 px) is 0.19-0.21 px in the median
// and 0.39-0.48 px in the worst corner of 96: worst bounds 0.25 and 0.45 px on the 4 poses
// here, medians 0.1 and 0.3 px. The mean offset over a
// marker's keypoints is held to 0.1 px for every family, which is what catches a half-pixel
// convention error (0.71 px). Pose: with corners good to ~0.1 px on a ~150 px marker at
// 0.5 m, the four-corner pose is good to about 0.1/150 of the distance in translation along
// the view (0.3 mm) and a few tenths of a degree in rotation; the bounds below allow a factor
// of ~3 over that.
INSTANTIATE_TEST_SUITE_P(
    AllDetectors, BaselineRenderTest,
    ::testing::Values(
        FamilyCase{"ring", "ring", Spec("ring", 0.09), 0.45, 0.1, 0.002, 1.0},
        FamilyCase{"apriltag", "apriltag", Spec("apriltag", 0.09), 0.5, 0.25, 0.002, 1.0},
        FamilyCase{"aruco", "aruco", Spec("aruco", 0.09), 0.5, 0.45, 0.002, 1.0, "", 0.1, 0.3},
        FamilyCase{"checkerboard", "checkerboard", Spec("checkerboard", 0.09), 0.4, 0.1, 0.002,
                   1.0},
        // The other code paths of each wrapper: same conventions, the library's own accuracy.
        FamilyCase{"apriltag_full_resolution", "apriltag", Spec("apriltag", 0.09), 0.5, 0.25,
                   0.002, 1.0, "quad_decimate: 1\n"},
        // quad_sigma 0.8 (blur before the quad fit): the best libapriltag setting measured in
        // tests/baseline_refinement_test.cc, worst corner 0.11-0.17 px there.
        FamilyCase{"apriltag_quad_sigma", "apriltag", Spec("apriltag", 0.09), 0.5, 0.2, 0.002,
                   1.0, "quad_sigma: 0.8\n"},
        // CONTOUR fits lines to the pixel contour of the thresholded quad, which sits up to
        // half a pixel inside the true edge: measured 0.6-0.75 px, a shrunken quad (the mean
        // offset stays small) and ~3 mm of range error at 0.5 m; bounds 1 px and 5 mm.
        FamilyCase{"aruco_contour", "aruco", Spec("aruco", 0.09), 0.5, 1.0, 0.005, 1.0,
                   "corner_refinement: CONTOUR\n", 0.1, 1.0},
        // APRILTAG refinement: OpenCV's port of libapriltag keeps its +0.5 px convention
        // (converted in aruco_detector.cc: +0.42 px measured before, -0.08 after); the rest is
        // the quad fit's own bias toward the tag (~0.1 px, cf. AprilRobotics/apriltag#334),
        // hence a 0.2 px mean-offset bound, still far from an unconverted 0.6 px.
        FamilyCase{"aruco_apriltag", "aruco", Spec("aruco", 0.09), 0.5, 0.45, 0.002, 1.0,
                   "corner_refinement: APRILTAG\n", 0.2, 0.3},
        // findChessboardCornersSB (with CALIB_CB_ACCURACY): measured up to 0.21 px here.
        FamilyCase{"checkerboard_sb", "checkerboard", Spec("checkerboard", 0.09), 0.4, 0.3, 0.002,
                   1.0, "method: sb\n"}),
    CaseName);

// Several boards in one frame (section 5.7.4's pairs): with max_boards the checkerboard
// detector finds each board once, with the same corners (within 0.01 px) as when that board
// is rendered alone, so painting out the boards already found disturbs no other; max_boards
// beyond the count invents none; the default (OpenCV's one search) finds one.
TEST(CheckerboardBoards, EveryBoardOnceWhenAsked) {
  const auto model = CreateMarkerModel(Spec("checkerboard", 0.09), "test");
  const std::vector<Eigen::Vector2d> centres = {{-0.12, -0.05}, {0.0, 0.05}, {0.12, -0.04}};
  Rng rng(31);
  std::vector<Rigid3d> poses;
  for (const auto& c : centres) {
    const Rigid3d pose = FacingPoseDeg(rng.Uniform(0, 25), rng.Uniform(0, 360), rng.Uniform(-20, 20), 0.7, {0, 0});
    poses.push_back(Rigid3d(pose.rotation, pose.translation + Eigen::Vector3d(c.x(), c.y(), 0)));
  }
  auto render = [&](const std::vector<int>& boards) {
    Scene scene;
    scene.source_file = "baseline_render_test";
    scene.camera = SmallCamera();
    for (int b : boards) scene.markers.push_back({model, poses[b]});
    scene.background.reflectance = 0.5;
    RenderOptions options;
    options.samples_per_pixel = 16;
    options.sample_seed = 5;
    options.auxiliary = false;
    return IdealGrey8(RenderFrame(scene, options).radiance);
  };
  auto detect = [&](const ImageU8& image, const std::string& yaml) {
    DetectorRequest request;
    request.name = "checkerboard";
    request.size_m = 0.09;
    if (!yaml.empty()) request.options = ConfigNode::FromString(yaml, "boards.yaml");
    return CreateDetector(request)->Detect(image, SmallCamera());
  };
  std::vector<MarkerDetection> alone;
  for (int b = 0; b < 3; ++b) {
    const auto d = detect(render({b}), "");
    ASSERT_EQ(d.size(), 1u) << "board " << b << " alone";
    alone.push_back(d[0]);
  }
  const ImageU8 all = render({0, 1, 2});
  EXPECT_EQ(detect(all, "").size(), 1u);
  for (const std::string yaml : {"max_boards: 3\n", "max_boards: 5\n"}) {
    const auto detections = detect(all, yaml);
    ASSERT_EQ(detections.size(), 3u) << yaml;
    std::vector<int> matched(3, 0);
    for (const MarkerDetection& d : detections) {
      // The lone-board detection nearest this one; corners in the same order (same names).
      int best = 0;
      for (int b = 1; b < 3; ++b) {
        if ((alone[b].centre_px - d.centre_px).norm() < (alone[best].centre_px - d.centre_px).norm()) best = b;
      }
      ++matched[best];
      ASSERT_EQ(d.keypoints.size(), alone[best].keypoints.size());
      double worst = 0;
      for (size_t k = 0; k < d.keypoints.size(); ++k) {
        ASSERT_EQ(d.keypoints[k].name, alone[best].keypoints[k].name);
        worst = std::max(worst, (d.keypoints[k].image_px - alone[best].keypoints[k].image_px).norm());
      }
      EXPECT_LT(worst, 0.01) << yaml << " board " << best;
    }
    for (int b = 0; b < 3; ++b) EXPECT_EQ(matched[b], 1) << yaml << " board " << b;
  }
}

// The checkerboard's time budget and bounded search. A budget used up by the first
// search stops the search for further boards and is reported (Detector::LastOverBudget); the
// first board is still searched whole. The bounded search (search_max_side_px) finds the
// corners on a shrunk copy and refines them on the full image: within 0.05 px of the
// full-resolution search.
TEST(CheckerboardBudget, BudgetStopsFurtherBoardsAndIsReported) {
  const auto model = CreateMarkerModel(Spec("checkerboard", 0.09), "test");
  Scene scene;
  scene.source_file = "baseline_render_test";
  scene.camera = SmallCamera();
  for (const double x : {-0.1, 0.1}) {
    const Rigid3d pose = FacingPoseDeg(10, 20, 5, 0.7, {0, 0});
    scene.markers.push_back({model, Rigid3d(pose.rotation, pose.translation + Eigen::Vector3d(x, 0, 0))});
  }
  scene.background.reflectance = 0.5;
  RenderOptions options;
  options.samples_per_pixel = 16;
  options.sample_seed = 5;
  options.auxiliary = false;
  const ImageU8 image = IdealGrey8(RenderFrame(scene, options).radiance);
  auto detector = [&](const std::string& yaml) {
    DetectorRequest request;
    request.name = "checkerboard";
    request.size_m = 0.09;
    request.options = ConfigNode::FromString(yaml, "budget.yaml");
    return CreateDetector(request);
  };
  auto within = detector("max_boards: 2\n");
  EXPECT_EQ(within->Detect(image, SmallCamera()).size(), 2u);
  EXPECT_FALSE(within->LastOverBudget());
  auto spent = detector("max_boards: 2\ntime_budget_ms: 0.000001\n");
  EXPECT_EQ(spent->Detect(image, SmallCamera()).size(), 1u);
  EXPECT_TRUE(spent->LastOverBudget());
  // The default budget, 10 s; 0 turns it off.
  EXPECT_EQ(CheckerboardDetectorOptions().time_budget_ms, 10000);
  auto unlimited = detector("max_boards: 2\ntime_budget_ms: 0\n");
  EXPECT_EQ(unlimited->Detect(image, SmallCamera()).size(), 2u);
  EXPECT_FALSE(unlimited->LastOverBudget());
}

TEST(CheckerboardBudget, BoundedSearchKeepsTheCorners) {
  const auto model = CreateMarkerModel(Spec("checkerboard", 0.09), "test");
  Rng rng(8);
  int compared = 0;
  for (int view = 0; view < 4; ++view) {
    Scene scene;
    scene.source_file = "baseline_render_test";
    scene.camera = SmallCamera();
    scene.markers.push_back({model, FacingPoseDeg(rng.Uniform(0, 30), rng.Uniform(0, 360), rng.Uniform(-20, 20), 0.45, {0, 0})});
    scene.background.reflectance = 0.5;
    RenderOptions options;
    options.samples_per_pixel = 16;
    options.sample_seed = 5;
    options.auxiliary = false;
    const ImageU8 image = IdealGrey8(RenderFrame(scene, options).radiance);
    auto detect = [&](const std::string& yaml) {
      DetectorRequest request;
      request.name = "checkerboard";
      request.size_m = 0.09;
      if (!yaml.empty()) request.options = ConfigNode::FromString(yaml, "bounded.yaml");
      return CreateDetector(request)->Detect(image, SmallCamera());
    };
    const auto full = detect("");
    const auto bounded = detect("search_max_side_px: 320\n");
    ASSERT_EQ(full.size(), 1u) << "view " << view;
    ASSERT_EQ(bounded.size(), 1u) << "view " << view;
    ASSERT_EQ(full[0].keypoints.size(), bounded[0].keypoints.size());
    double worst = 0;
    for (size_t k = 0; k < full[0].keypoints.size(); ++k) {
      ASSERT_EQ(full[0].keypoints[k].name, bounded[0].keypoints[k].name);
      worst = std::max(worst, (full[0].keypoints[k].image_px - bounded[0].keypoints[k].image_px).norm());
    }
    EXPECT_LT(worst, 0.05) << "view " << view;
    ++compared;
  }
  EXPECT_EQ(compared, 4);
}

}  // namespace
}  // namespace ringsim
