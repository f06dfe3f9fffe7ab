// Step 9 of `ringsim camera fit` (calib/camera_fit.h): the photographed board's shape
// (scene/board_shape.h) from the corners the detector found in the photos.
//
// The calibration (the user's, fixed) projects each photo's corners; their residuals at the
// pose solved on the nominal flat board are what the board's departure from that board
// leaves (and the detector's noise). On OpenCV's left01-14 they are smooth over the board
// and the same board shape, fitted on some photos, lowers the RMS of others, while a smooth
// field in image coordinates (a lens term) fitted the same way does not (docs/camera_model.md).
//
// The fit: every view's pose (angle-axis, translation) and the shape's coefficients together,
// Levenberg-Marquardt (Ceres, dense QR) on the pixel residuals through the calibration's
// distortion model, from the flat poses and a flat shape. The degrees are chosen by
// leave-one-photo-out cross-validation over the fit's photos: for each (height, in-plane)
// degree pair, the shape fitted on all photos but one, the left-out photo's pose solved on
// it, its corners' residuals pooled; the pair of fewest terms whose cross-validated RMS is
// within `parsimony` of the lowest wins (the flat board is the pair (0, 0)). The chosen shape is
// then fitted on every photo (a degenerate fit, coefficients beyond +-50 mm, keeps the flat
// board). Corners are matched by name: a board symmetric under a half turn (squares_x +
// squares_y even) can be found turned in some photos, and the fit would then mix the two
// orientations; use an asymmetric board (OpenCV's 10 x 7 is).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/camera.h"
#include "core/marker_geometry.h"
#include "core/option_check.h"
#include "core/rigid3d.h"
#include "detector/detection.h"
#include "scene/board_shape.h"

namespace ringsim {

// One photo's corners.
struct BoardCornerView {
  std::vector<Eigen::Vector2d> image_px;   // detected, DESIGN §2 pixel convention
  std::vector<Eigen::Vector2d> printed_m;  // the same corners' nominal board coordinates
  Rigid3d cam_from_board;                  // the pose on the flat board (the start)
};

// The corners of a checkerboard detection (all of `layout`'s inner corners, with a pose).
BoardCornerView CornerViewOf(const MarkerDetection& board, const CheckerboardLayout& layout);
// Half the corner grid's width: the normalisation of the fitted shape.
double CornerGridHalfWidth(const CheckerboardLayout& layout);

struct BoardShapeFitOptions {
  int max_height_degree = 4;   // degrees tried: height 0, 2..this; [0, 6]
  int max_inplane_degree = 4;  // in-plane 0..this; [0, 6]
  // A pair with fewer terms wins when its cross-validated RMS is within (1 + parsimony) of the
  // lowest, [0, 1]. 0.01: a shape must lower the left-out photos' RMS by more than 1 % per
  // step to be worth its terms.
  double parsimony = 0.01;
  int min_views = 3;           // fewer photos: the flat board (cross-validation needs 2 to fit), >= 3

  void CheckInto(OptionCheck* c) const;  // a bug when violated: RINGSIM_CHECK_OPTIONS
};

struct BoardShapeCandidate {
  int height_degree = 0, inplane_degree = 0;
  int terms = 0;
  double cv_rms_px = 0;  // leave-one-photo-out corner RMS
};

struct BoardShapeFitSummary {
  BoardShape shape;                           // flat when too few photos
  std::vector<BoardShapeCandidate> candidates;  // every pair tried (empty: too few photos)
  double flat_cv_rms_px = 0;                  // the (0, 0) pair's
  double cv_rms_px = 0;                       // the chosen pair's
  std::vector<double> flat_rms_px;            // per photo, at its pose on the flat board
  std::vector<double> shaped_rms_px;          // per photo, on the fitted shape (in sample)
};

BoardShapeFitSummary FitBoardShape(const std::vector<BoardCornerView>& views,
                                   const CameraIntrinsics& camera, double half_extent_m,
                                   const BoardShapeFitOptions& options = {});

// The pose of a view on a shaped board (LM from view.cam_from_board); its corner RMS in
// `rms_px`.
Rigid3d SolveShapedBoardPose(const BoardCornerView& view, const BoardShape& shape,
                             const CameraIntrinsics& camera, double* rms_px = nullptr);

}  // namespace ringsim
