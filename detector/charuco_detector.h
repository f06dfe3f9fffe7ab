// ChArUco baseline: OpenCV 4.6 cv::aruco (Garrido-Jurado et al. 2014) behind our types:
// detectMarkers finds the board's ArUco markers, interpolateCornersCharuco finds the
// chessboard corners between them (a local homography from each corner's adjacent markers,
// then cornerSubPix), and the board is posed through detector/pose.h from those corners.
//
// The board is the scene's `charuco` family (scene/marker_model.h): squares_x x squares_y
// squares, the top-left one black, the dictionary's markers 0, 1, ... in the white squares.
// Keypoints: corner_<row>_<col> for OpenCV's charuco id row * (squares_x - 1) + col, only the
// corners OpenCV interpolated (a partly hidden board is reported with the corners it shows).
// Pixel centres are integers, as in OpenCV (no offset; tests/charuco_test.cc measures it).
#pragma once

#include <memory>
#include <string>

#include "core/config.h"
#include "core/option_check.h"
#include "detector/detector.h"
#include "detector/pose.h"

namespace ringsim {

struct CharucoDetectorOptions {
  int squares_x = 7;                      // squares across, [2, 1000] (the scene's `squares`)
  int squares_y = 6;                      // squares down, [2, 1000]
  double size_m = 0.09;                   // board width = square side x squares_x, m, > 0
  double marker_ratio = 0.75;             // marker side / square side, (0, 1)
  std::string dictionary = "DICT_4X4_50";  // OpenCV 4.6's predefined dictionary name
  // A corner is interpolated only with at least this many of its adjacent markers found
  // (interpolateCornersCharuco's minMarkers), [1, 2].
  int min_markers = 2;
  // A board with fewer corners than this is not reported, [4, 1000000] (4: the pose's minimum).
  int min_corners = 4;
  // interpolateCornersCharuco refines its corners with cornerSubPix only to OpenCV's default
  // marker accuracy (0.1 px); they are refined again to this accuracy, px, (0, 1].
  double subpix_epsilon_px = 0.001;
  int subpix_max_iterations = 100;        // [1, 10000]
  bool estimate_pose = true;
  PoseMethod pose_method = PoseMethod::kIppeLm;

  // The first out-of-range field as (key, reason).
  void CheckInto(OptionCheck* check) const;
};

// Reads squares, marker_ratio, dictionary, min_markers, min_corners, subpix_epsilon_px,
// subpix_max_iterations, estimate_pose and pose_method from a flat map onto `defaults`; unknown keys and bad values throw Error
// naming file and key.
CharucoDetectorOptions ParseCharucoOptions(const ConfigNode& node, CharucoDetectorOptions defaults);

std::unique_ptr<Detector> MakeCharucoDetector(const CharucoDetectorOptions& options);
std::unique_ptr<Detector> CreateCharucoDetector(const DetectorRequest& request);

}  // namespace ringsim
