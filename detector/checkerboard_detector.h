// Checkerboard baseline through OpenCV 4.6 calib3d. The paper's method (section 5.1):
// cv::findChessboardCorners with an adaptive threshold, then cv::cornerSubPix; and, as an
// option, cv::findChessboardCornersSB (Duda & Frese 2018). The only file that includes
// OpenCV's calib3d for the board is checkerboard_detector.cc.
//
// The board (core/marker_geometry.h CheckerboardLayout, DESIGN §3): squares_x by squares_y
// squares of side square_m, centred on the marker origin; square (row, col) is black when
// row + col is even (scene/marker_model.h: the top-left square is black), row 0 at the top
// (largest marker y), col 0 at the left. Inner corners "corner_<row>_<col>", (squares_y - 1) rows of (squares_x - 1).
//
// Conventions converted at the border (tested against rendered labels):
//  - OpenCV's pixel centres are integers: no offset.
//  - OpenCV returns the inner corners row by row but its start corner and row direction
//    depend on the view. We map them onto our (row, col): of the grid's symmetries that keep
//    the pattern size, keep those whose axes form the right-handed image of the marker frame
//    (the board is seen from the front, z toward the camera), then pick between the two
//    left by the colour of square (0, 0): black. With squares_x + squares_y odd (the 7 x 6
//    default) the colour decides uniquely; with both even or both odd the board is
//    symmetric under a half turn and the colour cannot tell (the id is still 0; the pose may
//    be off by 180 degrees about z, which the detection reports as it finds it).
//  - Pose through EstimatePlanarPose (IPPE + LM by default) in the marker frame above.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/marker_geometry.h"
#include "core/option_check.h"
#include "detector/detector.h"
#include "detector/pose.h"

namespace ringsim {

struct CheckerboardDetectorOptions {
  CheckerboardLayout layout;  // squares (>= 4 each: OpenCV needs 3 x 3 inner corners), square_m
  std::string method = "classic";  // classic: findChessboardCorners + cornerSubPix; sb
  // classic: flags of findChessboardCorners (the paper: adaptive threshold).
  bool adaptive_thresh = true;
  bool normalize_image = true;
  bool filter_quads = false;
  bool fast_check = false;
  // cornerSubPix half window, px; 0: automatic, 0.4 x the smallest distance between
  // neighbouring corners clamped to [2, 11] (a window reaching past the neighbouring
  // corners biases the fit; OpenCV's sample uses 11).
  int subpix_half_window_px = 0;
  int subpix_max_iterations = 100;   // >= 1
  double subpix_epsilon_px = 1e-3;   // > 0
  // sb: flags of findChessboardCornersSB.
  bool sb_exhaustive = false;
  bool sb_accuracy = true;
  bool estimate_pose = true;
  // Boards to look for in one image (OpenCV finds one per call; each found board is painted
  // over and the search repeats). 1: OpenCV's own behaviour, one search.
  int max_boards = 1;
  PoseMethod pose_method = PoseMethod::kIppeLm;
  // Largest image searched, width * height px, >= 1. 2^24 (4096^2): OpenCV's classic search
  // took over 300 s on 20000^2; a larger image is refused with an Error naming
  // this key, not searched for minutes.
  int64_t max_image_pixels = int64_t{1} << 24;
  // Time budget of one Detect call, ms of wall time, >= 0 (0: none). Default 10000. OpenCV's
  // search cannot be interrupted, so the budget is checked between its calls: a call that
  // has used it up searches no further board (max_boards > 1) and no full-resolution retry
  // (search_max_side_px), and reports it (Detector::LastOverBudget: `ringsim detect` prints
  // "over_budget": true, `ringsim bench` counts the frames).
  double time_budget_ms = 10000;
  // Bounded search (classic method), px, 0 or >= 64 (0: off, the default, the paper's
  // search at full resolution). When the image's longer side exceeds it, the corners are
  // found on a copy shrunk (area average) to that side, then refined by cornerSubPix on the
  // full image. This is cheaper where the board is found, but it is not a bound: the classic
  // search's time depends on how it fails, not on the image's size (on a physical 2048 x 2048
  // frame at 4.4 m it took 30 s on the 1024 copy and found nothing; docs/decisions.md,
  // "Checkerboard search time"). When the shrunk search finds no board, the full image is
  // searched while the time budget lasts. Of the searches measured there only `sb` took the
  // same time on every frame.
  int search_max_side_px = 0;

  void CheckInto(OptionCheck* check) const;  // the first out-of-range field as (key, reason)
};

// Keys: squares [x, y] | inner_corners [cols, rows] (one of them), square_mm, method, and the
// flags above by name. Without square_mm the square is request.size_m / squares_x (DESIGN §3).
CheckerboardDetectorOptions ParseCheckerboardOptions(const ConfigNode& node,
                                                     CheckerboardDetectorOptions defaults);

std::unique_ptr<Detector> MakeCheckerboardDetector(const CheckerboardDetectorOptions& options);
std::unique_ptr<Detector> CreateCheckerboardDetector(const DetectorRequest& request);

}  // namespace ringsim
