// ArUco baseline: OpenCV 4.6 contrib cv::aruco::detectMarkers (Garrido-Jurado et al. 2014,
// Romero-Ramirez et al. 2018) with any predefined dictionary. The only file that includes
// opencv2/aruco.hpp in detector/ is aruco_detector.cc.
//
// Conventions (DESIGN §2; tested against rendered labels in tests/baseline_render_test.cc):
// OpenCV's pixel centres are integers already and its corners run clockwise from the
// top-left as printed, which is SquareTagKeypoints' order (top_left, top_right,
// bottom_right, bottom_left); the "center" keypoint is the projected marker centre
// (SquareCentrePx). The pose goes through EstimatePlanarPose (IPPE_SQUARE), not
// cv::aruco::estimatePoseSingleMarkers. Size: the black border's outer edge.
// Exception: with corner_refinement APRILTAG, OpenCV 4.6 returns the corners of its port of
// libapriltag's quad fit in libapriltag's pixel convention (centres at +0.5; measured +0.42
// px in both axes against rendered labels), so kArucoAprilTagRefinementPixelOffset is
// subtracted for that method only.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "detector/detector.h"
#include "detector/pose.h"
#include "core/option_check.h"

namespace ringsim {

constexpr double kArucoAprilTagRefinementPixelOffset = 0.5;

// Every field of cv::aruco::DetectorParameters (4.6), with OpenCV's defaults, except the
// corner refinement, which defaults to SUBPIX (OpenCV's default NONE leaves corners at the
// polygon approximation, pixel-level: no user after pose accuracy keeps it).
struct ArucoDetectorOptions {
  std::string dictionary = "DICT_4X4_50";  // a cv::aruco::PREDEFINED_DICTIONARY_NAME
  double size_m = 0.09;                    // black border's outer edge, m, > 0
  std::string corner_refinement = "SUBPIX";  // NONE | SUBPIX | CONTOUR | APRILTAG
  int adaptive_thresh_win_size_min = 3;    // px, >= 3
  int adaptive_thresh_win_size_max = 23;   // px, >= min
  int adaptive_thresh_win_size_step = 10;  // px, >= 1
  double adaptive_thresh_constant = 7;
  double min_marker_perimeter_rate = 0.03;  // of the larger image side, > 0
  double max_marker_perimeter_rate = 4.0;   // > min
  double polygonal_approx_accuracy_rate = 0.03;  // of the perimeter, > 0
  double min_corner_distance_rate = 0.05;   // >= 0
  int min_distance_to_border = 3;           // px, >= 0
  double min_marker_distance_rate = 0.05;   // >= 0
  int corner_refinement_win_size = 5;       // px, >= 1
  int corner_refinement_max_iterations = 30;  // >= 1
  double corner_refinement_min_accuracy = 0.1;  // px, > 0
  int marker_border_bits = 1;               // modules, >= 1
  int perspective_remove_pixel_per_cell = 4;  // >= 1
  double perspective_remove_ignored_margin_per_cell = 0.13;  // [0, 0.5)
  double max_erroneous_bits_in_border_rate = 0.35;  // [0, 1]
  double min_otsu_std_dev = 5.0;            // >= 0
  double error_correction_rate = 0.6;       // [0, 1]
  double april_tag_quad_decimate = 0.0;     // APRILTAG refinement, >= 0
  double april_tag_quad_sigma = 0.0;
  int april_tag_min_cluster_pixels = 5;     // >= 0
  int april_tag_max_nmaxima = 10;           // >= 1
  double april_tag_critical_rad = 10 * M_PI / 180;  // rad, [0, pi/2)
  double april_tag_max_line_fit_mse = 10.0;  // >= 0
  int april_tag_min_white_black_diff = 5;   // >= 0
  int april_tag_deglitch = 0;               // 0 | 1
  bool detect_inverted_marker = false;
  bool use_aruco3_detection = false;
  int min_side_length_canonical_img = 32;   // px, >= 1
  double min_marker_length_ratio_original_img = 0.0;  // [0, 1]
  bool estimate_pose = true;
  PoseMethod pose_method = PoseMethod::kIppeSquare;

  // The first out-of-range field as (key, reason); the ranges are OpenCV 4.6's (see the .cc).
  void CheckInto(OptionCheck* check) const;
};

// Keys are the field names above (snake_case), flat map; an unknown key or a value out of
// CheckInto's ranges throws Error naming the file and the key.
ArucoDetectorOptions ParseArucoOptions(const ConfigNode& node, ArucoDetectorOptions defaults);
const std::vector<std::string>& ArucoDictionaries();

std::unique_ptr<Detector> MakeArucoDetector(const ArucoDetectorOptions& options);
std::unique_ptr<Detector> CreateArucoDetector(const DetectorRequest& request);

}  // namespace ringsim
