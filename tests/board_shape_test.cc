// The photographed board's shape (scene/board_shape.h, calib/board_shape_fit.h): the file
// section, the fit against a known shape from noisy projected corners (seeded), and the
// rendered round trip: a board rendered with a known shape, its corners found by the
// checkerboard detector, the shape fitted back (what `ringsim camera fit` step 9 and
// `ringsim twin` do with photographs).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "calib/board_shape_fit.h"
#include "calib/board_view.h"
#include "core/error.h"
#include "detector/checkerboard_detector.h"
#include "render/camera_response.h"
#include "scene/board_shape.h"
#include "scene/camera_model.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

CameraIntrinsics Camera() {
  // OpenCV's left01-14 calibration (opencv-doc's left_intrinsics.yml), rounded.
  CameraIntrinsics camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 536;
  camera.cx = 342;
  camera.cy = 236;
  camera.distortion = {-0.266, -0.039, 0, 0, 0.238};
  return camera;
}

CheckerboardLayout Layout() {
  CheckerboardLayout layout;
  layout.squares_x = 10;
  layout.squares_y = 7;
  layout.square_m = 0.025;
  return layout;
}

// A board 0.33-0.45 m away, turned up to 30 degrees, kept in view.
Rigid3d RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double deg = M_PI / 180;
  const Eigen::Vector3d rvec(30 * deg * u(rng), 30 * deg * u(rng), 20 * deg * u(rng));
  return Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0) + rvec,
                               Eigen::Vector3d(0.03 * u(rng), 0.02 * u(rng), 0.39 + 0.06 * u(rng)));
}

// A bow and twist of up to ~0.6 mm and an in-plane print distortion of up to ~0.3 mm.
BoardShape RandomShape(std::mt19937_64& rng, int height_degree, int inplane_degree) {
  std::uniform_real_distribution<double> u(-1, 1);
  BoardShape s;
  s.half_extent_m = CornerGridHalfWidth(Layout());
  s.height_degree = height_degree;
  s.inplane_degree = inplane_degree;
  for (int i = 0; i < BoardShapeHeightTerms(height_degree); ++i) s.height_mm.push_back(0.6 * u(rng));
  for (int i = 0; i < BoardShapeInplaneTerms(inplane_degree); ++i) s.inplane_mm.push_back(0.15 * u(rng));
  s.Check();
  return s;
}

std::vector<Eigen::Vector2d> Printed() {
  std::vector<Eigen::Vector2d> out;
  for (const NamedPoint3d& c : Layout().InnerCorners()) out.push_back(c.marker_m.head<2>());
  return out;
}

// The corners of `shape` at `cam_from_board`, with N(0, sigma) pixel noise on each axis (a
// corner RMS of sqrt(2) sigma).
BoardCornerView ProjectedView(const BoardShape& shape, const Rigid3d& cam_from_board, double sigma_px,
                              std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0, sigma_px);
  BoardCornerView v;
  v.printed_m = Printed();
  for (const auto& p : v.printed_m) {
    const auto px = Camera().Project(cam_from_board * BoardShapePoint(shape, p));
    EXPECT_TRUE(px.has_value());
    v.image_px.push_back(*px + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  v.cam_from_board = cam_from_board;
  return v;
}

// How far `fitted` is from `truth` where it matters: noise-free corners of `truth` at fresh
// poses, reprojected at their pose solved on `fitted`, RMS px.
double PredictionRmsPx(const BoardShape& truth, const BoardShape& fitted, std::mt19937_64& rng) {
  double ss = 0;
  const int kPoses = 8;
  for (int i = 0; i < kPoses; ++i) {
    const BoardCornerView view = ProjectedView(truth, RandomPose(rng), 0, rng);
    double rms = 0;
    SolveShapedBoardPose(view, fitted, Camera(), &rms);
    ss += rms * rms;
  }
  return std::sqrt(ss / kPoses);
}

TEST(BoardShape, FileSectionRoundTripsAndBadValuesNameTheirKey) {
  std::mt19937_64 rng(3);
  const BoardShape shape = RandomShape(rng, 3, 2);
  const std::string dir = testing::MakeTempDir("board_shape");
  const std::string path = dir + "/model.yaml";
  {
    std::ofstream out(path);
    out << CameraModelToYaml(CameraModel()) << BoardShapeToYaml(shape) << "fit: {}\n";
  }
  EXPECT_NO_THROW(LoadCameraModelFile(path));  // the camera model loader accepts the section
  const BoardShape back = LoadBoardShapeFile(path);
  EXPECT_EQ(back.height_degree, 3);
  EXPECT_EQ(back.inplane_degree, 2);
  ASSERT_EQ(back.height_mm.size(), shape.height_mm.size());
  ASSERT_EQ(back.inplane_mm.size(), shape.inplane_mm.size());
  for (size_t i = 0; i < shape.height_mm.size(); ++i) EXPECT_EQ(back.height_mm[i], shape.height_mm[i]);
  for (size_t i = 0; i < shape.inplane_mm.size(); ++i) EXPECT_EQ(back.inplane_mm[i], shape.inplane_mm[i]);
  {
    std::ofstream out(path);
    out << CameraModelToYaml(CameraModel());
  }
  EXPECT_TRUE(LoadBoardShapeFile(path).IsFlat());  // no section: the nominal board
  {
    std::ofstream out(path);
    out << "board_shape: {height_degree: 2, height_mm: [0.1, 0.2]}\n";
  }
  try {
    LoadBoardShapeFile(path);
    ADD_FAILURE() << "a wrong number of height terms was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("board_shape.height_mm"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// Seeded: shapes drawn at random, six views of noisy corners; the fit must predict fresh
// views' corners far better than the flat board does.
TEST(BoardShapeFit, RecoversARandomShapeFromNoisyCorners) {
  std::mt19937_64 rng(11);
  // The detector's corner RMS on the twins of OpenCV's photos, 0.05 px: sigma per axis.
  constexpr double kCornerRmsPx = 0.05;
  const double sigma_px = kCornerRmsPx / std::sqrt(2.0);
  for (int trial = 0; trial < 4; ++trial) {
    const BoardShape truth = RandomShape(rng, /*height_degree=*/2 + trial % 2, /*inplane_degree=*/trial % 3 + 1);
    std::vector<BoardCornerView> views;
    for (int i = 0; i < 6; ++i) views.push_back(ProjectedView(truth, RandomPose(rng), sigma_px, rng));
    BoardShapeFitOptions options;
    options.max_height_degree = 3;
    options.max_inplane_degree = 3;
    const BoardShapeFitSummary fit = FitBoardShape(views, Camera(), truth.half_extent_m, options);
    SCOPED_TRACE("trial " + std::to_string(trial) + " truth " + BoardShapeToYaml(truth) + " fit " +
                 BoardShapeToYaml(fit.shape));
    const double flat_px = PredictionRmsPx(truth, BoardShape(), rng);
    const double fitted_px = PredictionRmsPx(truth, fit.shape, rng);
    EXPECT_GT(flat_px, 0.1);  // the shape is visible at all
    // Six views of 54 corners at 0.05 px RMS fix ~20 coefficients to ~0.05 / sqrt(324 / 20) px.
    EXPECT_LT(fitted_px, /*prediction_tol_px=*/0.03) << "flat " << flat_px;
    EXPECT_LT(fit.cv_rms_px, fit.flat_cv_rms_px);
    // In sample, the shaped board leaves the noise.
    for (double rms : fit.shaped_rms_px) EXPECT_LT(rms, /*noise_tol_px=*/1.3 * kCornerRmsPx);
  }
}

TEST(BoardShapeFit, AFlatBoardStaysFlatWithinTheNoise) {
  std::mt19937_64 rng(12);
  BoardShape flat;
  flat.half_extent_m = CornerGridHalfWidth(Layout());
  std::vector<BoardCornerView> views;
  for (int i = 0; i < 5; ++i) views.push_back(ProjectedView(flat, RandomPose(rng), /*sigma_px=*/0.035, rng));
  const BoardShapeFitSummary fit = FitBoardShape(views, Camera(), flat.half_extent_m);
  EXPECT_LT(PredictionRmsPx(flat, fit.shape, rng), /*prediction_tol_px=*/0.02) << BoardShapeToYaml(fit.shape);
}

TEST(BoardShapeFit, TooFewPhotosGiveTheFlatBoard) {
  std::mt19937_64 rng(13);
  const BoardShape truth = RandomShape(rng, 2, 1);
  std::vector<BoardCornerView> views;
  for (int i = 0; i < 2; ++i) views.push_back(ProjectedView(truth, RandomPose(rng), /*sigma_px=*/0.035, rng));
  const BoardShapeFitSummary fit = FitBoardShape(views, Camera(), truth.half_extent_m);
  EXPECT_TRUE(fit.shape.IsFlat());
  EXPECT_TRUE(fit.candidates.empty());
  EXPECT_EQ(fit.flat_rms_px.size(), 2u);
}

// The rendered round trip: the renderer draws the shaped board (MakeShapedMarker), the
// checkerboard detector finds its corners through blur, noise and JPEG like the twins', and
// the fit recovers the shape.
TEST(BoardShapeFit, ARenderedShapeIsFoundByTheDetectorAndFittedBack) {
  std::mt19937_64 rng(14);
  const CameraIntrinsics camera = Camera();
  const CheckerboardLayout layout = Layout();
  CheckerboardDetectorOptions detector_options;
  detector_options.layout = layout;
  const auto detector = MakeCheckerboardDetector(detector_options);
  CameraModel model;  // the twins' of OpenCV's photos, rounded
  model.psf_sigma_px = model.psf_sigma_edge_px = 0.7;
  model.white_level_dn = 260;
  model.read_noise_dn = 1.0;
  model.jpeg_quality = 90;
  BoardShape truth;
  truth.half_extent_m = CornerGridHalfWidth(layout);
  truth.height_degree = 2;
  truth.inplane_degree = 1;
  truth.height_mm = {0.1, -0.2, -0.8};   // a bow along y and a twist
  truth.inplane_mm = {0.15, -0.1};       // x printed 0.15 % longer than y, and shear
  std::vector<BoardCornerView> views;
  double flat_ss = 0;
  while (views.size() < 5) {
    const BoardView view = RenderBoardView(camera, layout, RandomPose(rng), rng(), {}, truth);
    const ImageU8 image = ApplyCameraModel(view.reflectance, camera, model, rng());
    const auto board = FindBoard(image, camera, layout, *detector);
    if (!board) continue;  // partly out of view
    views.push_back(CornerViewOf(*board, layout));
    flat_ss += board->reprojection_error_px * board->reprojection_error_px;
  }
  BoardShapeFitOptions options;
  options.max_height_degree = 2;
  options.max_inplane_degree = 2;
  const BoardShapeFitSummary fit = FitBoardShape(views, camera, truth.half_extent_m, options);
  SCOPED_TRACE("fit " + BoardShapeToYaml(fit.shape));
  EXPECT_GT(std::sqrt(flat_ss / views.size()), 0.12);  // the shape shows at a flat-board pose
  EXPECT_LT(PredictionRmsPx(truth, fit.shape, rng), /*prediction_tol_px=*/0.04);
  ASSERT_EQ(fit.shape.height_degree, 2);
  EXPECT_NEAR(fit.shape.height_mm[2], truth.height_mm[2], /*bow_tol_mm=*/0.15);
  // On the fitted shape the rendered corners are back at the detector's noise.
  for (double rms : fit.shaped_rms_px) EXPECT_LT(rms, /*noise_tol_px=*/0.08);
}

}  // namespace
}  // namespace ringsim
