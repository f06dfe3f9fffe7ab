// The camera fit (calib/camera_fit.h) against ground truth: board views rendered through a
// known camera model stand in for photographs; the fit must recover the model's observable
// behaviour (levels, noise, edge width on its own twins) and its parameters, and JPEG
// quality exactly. Also the board statistics on ideal renders, where the edge width is the
// pixel's box filter alone.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calib/board_stats.h"
#include "calib/camera_fit.h"
#include "core/rng.h"
#include "detector/checkerboard_detector.h"
#include "render/camera_response.h"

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
  camera.distortion = {-0.266, -0.039, 0, 0, 0};
  return camera;
}

CheckerboardLayout Layout() {
  CheckerboardLayout layout;
  layout.squares_x = 10;
  layout.squares_y = 7;
  layout.square_m = 0.025;
  return layout;
}

std::unique_ptr<Detector> BoardDetectorFor(const CheckerboardLayout& layout) {
  CheckerboardDetectorOptions options;
  options.layout = layout;
  return MakeCheckerboardDetector(options);
}

// A board 0.35-0.5 m away, turned up to 25 degrees, shifted so that it stays in view.
Rigid3d RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double deg = M_PI / 180;
  const Eigen::Vector3d rvec(25 * deg * u(rng), 25 * deg * u(rng), 20 * deg * u(rng));
  const double z = 0.425 + 0.075 * u(rng);
  return Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0) + rvec,
                               Eigen::Vector3d(0.03 * u(rng), 0.02 * u(rng), z));
}

// Synthetic photographs: ideal views through `truth`, located by the detector as real ones are.
// Each photo's light is drawn in [1 - exposure_spread, 1] (a scene's, not the camera's).
std::vector<BoardPhoto> SyntheticPhotos(const CameraModel& truth, int count, double exposure_spread,
                                        uint64_t seed) {
  std::mt19937_64 rng(seed);
  const CameraIntrinsics camera = Camera();
  const CheckerboardLayout layout = Layout();
  auto detector = BoardDetectorFor(layout);
  std::vector<BoardPhoto> photos;
  while (static_cast<int>(photos.size()) < count) {
    const BoardView truth_view = RenderBoardView(camera, layout, RandomPose(rng), rng(), {});
    BoardPhoto photo;
    photo.path = "synthetic" + std::to_string(photos.size());
    const double exposure = 1 - exposure_spread * std::uniform_real_distribution<double>(0, 1)(rng);
    photo.image = ApplyCameraModel(truth_view.reflectance, camera, truth, rng(), exposure);
    const auto board = FindBoard(photo.image, camera, layout, *detector);
    if (!board) continue;  // the pose left the board partly out of view
    photo.board = *board;
    photo.view = RenderBoardView(camera, layout, *board->cam_from_marker, rng(), {});
    if (truth.jpeg_quality > 0) {
      photo.jpeg = JpegQualityFromBytes(EncodeJpeg(photo.image, truth.jpeg_quality));
    }
    photos.push_back(std::move(photo));
  }
  return photos;
}

TEST(BoardStats, IdealRenderEdgesRiseOverThePixelBox) {
  std::mt19937_64 rng(21);
  const CameraIntrinsics camera = Camera();
  const CheckerboardLayout layout = Layout();
  for (int trial = 0; trial < 2; ++trial) {
    const BoardView view = RenderBoardView(camera, layout, RandomPose(rng), trial, {});
    ImageU8 ideal(camera.width, camera.height);
    for (size_t i = 0; i < ideal.size(); ++i) {
      ideal.data()[i] = static_cast<uint8_t>(std::lround(255 * view.reflectance.data()[i]));
    }
    const BoardImageStats stats = MeasureBoardImage(ideal, view, layout);
    EXPECT_GE(stats.squares.size(), 60u);
    EXPECT_GE(stats.edges.size(), 100u);
    EXPECT_NEAR(stats.paper_dn, 0.9 * 255, 1.0);
    EXPECT_NEAR(stats.ink_dn, 0.05 * 255, 1.0);
    EXPECT_LT(stats.noise_paper_dn, 0.6);  // rounding only
    // A box of one pixel rises over 0.8 px along its normal; edges at an angle to the pixel
    // grid rise over up to 0.8 (|cos| + |sin|) px, ~1.13 px at 45 degrees.
    EXPECT_GT(stats.edge_width_px, 0.6);
    EXPECT_LT(stats.edge_width_px, 1.2);
  }
}

// Seeded round trip: models drawn at random, the fit sees only their images.
TEST(CameraFit, RecoversAKnownModelFromItsImages) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 2; ++trial) {
    CameraModel truth;
    truth.psf_sigma_px = truth.psf_sigma_edge_px = 0.7 + 0.6 * u(rng);
    truth.black_level_dn = 5 + 15 * u(rng);
    // Paper (0.9) below the clipping level of the fit (240 DN), as the photos' level line needs.
    truth.white_level_dn = truth.black_level_dn + 200 + 20 * u(rng);
    truth.gamma = 1.0 + 1.0 * u(rng);
    truth.vignetting_k2 = -0.3 * u(rng);
    truth.read_noise_dn = 0.8 + 1.2 * u(rng);
    truth.shot_noise_gain_dn = 0.02 * u(rng);
    // JPEG on the photos of one light only: with lights that differ, JPEG's smoothing of the
    // brightest squares can pass for saturation (step 5; docs/camera_model.md, limitations).
    truth.jpeg_quality = trial == 0 ? 50 + static_cast<int>(45 * u(rng)) : 0;
    // Trial 0: one light for all photos (gamma from the edge profile); then lights that differ
    // (gamma and black from the photos' paper/ink levels).
    const std::vector<BoardPhoto> photos =
        SyntheticPhotos(truth, /*count=*/4, /*exposure_spread=*/trial == 0 ? 0.0 : 0.3, rng());
    const CameraFitSummary fit = FitCameraModel(photos, Layout(), CameraFitOptions());
    const CameraModel& m = fit.model;
    SCOPED_TRACE("trial " + std::to_string(trial) + " truth " + CameraModelToYaml(truth) + " fit " + CameraModelToYaml(m) + " profile gamma " + std::to_string(fit.profile_gamma));
    EXPECT_EQ(m.jpeg_quality, truth.jpeg_quality);
    EXPECT_EQ(fit.levels_from_exposures, trial > 0);
    // What the model is for: its twins measure like the photos.
    EXPECT_NEAR(fit.twin.paper_dn, fit.photo.paper_dn, /*level_tol_dn=*/2.0);
    EXPECT_NEAR(fit.twin.ink_dn, fit.photo.ink_dn, /*level_tol_dn=*/2.0);
    EXPECT_NEAR(fit.twin.noise_paper_dn / fit.photo.noise_paper_dn, 1.0, /*noise_rel_tol=*/0.1);
    EXPECT_NEAR(fit.twin.noise_ink_dn / fit.photo.noise_ink_dn, 1.0, /*noise_rel_tol=*/0.1);
    EXPECT_NEAR(fit.twin.edge_width_px / fit.photo.edge_width_px, 1.0, /*width_rel_tol=*/0.08);
    // And the parameters themselves.
    EXPECT_NEAR(m.psf_sigma_px, truth.psf_sigma_px, /*sigma_tol_px=*/0.15);
    EXPECT_NEAR(m.gamma, truth.gamma, /*gamma_tol=*/0.3);
    EXPECT_NEAR(m.read_noise_dn, truth.read_noise_dn, /*read_tol_dn=*/0.4);
  }
}


// The fit's options and their nested board-statistics and board-shape options report the
// first key out of range with its reason, as every options struct does (core/option_check.h).
TEST(CameraFitOptions, CheckIntoNamesTheFirstKeyOutOfRange) {
  const auto first_violation = [](const CameraFitOptions& o) {
    OptionCheck check;
    o.CheckInto(&check);
    return check.ok() ? std::string("ok") : check.key() + ": " + check.reason();
  };
  EXPECT_EQ(first_violation(CameraFitOptions()), "ok");
  CameraFitOptions o;
  o.stats.edge_window_px = 20;
  EXPECT_EQ(first_violation(o), "edge_window_px: must be <= 16, got 20");
  o = CameraFitOptions();
  o.board_shape.min_views = 2;
  EXPECT_EQ(first_violation(o), "min_views: must be >= 3, got 2");
  o.iterations = CameraFitOptions::kMaxIterations + 1;  // the fit's own key comes first
  EXPECT_EQ(first_violation(o), "iterations: must be in [0, 50], got 51");
  try {
    o.CheckUserOptions();
    ADD_FAILURE() << "no error for iterations 51";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--iterations: must be in [0, 50], got 51"), std::string::npos) << e.what();
  }
  BoardViewOptions view;
  view.edge_samples_per_pixel = view.samples_per_pixel - 1;
  OptionCheck check;
  view.CheckInto(&check);
  EXPECT_EQ(check.key(), "edge_samples_per_pixel");
}

}  // namespace
}  // namespace ringsim
