// AprilTag baseline: libapriltag 3.3 (Olson 2011; Wang & Olson 2016; Krogius et al. 2019)
// behind our types. The only file that includes libapriltag in detector/ is
// apriltag_detector.cc.
//
// Conventions converted at the border (DESIGN §2, tested against rendered labels in
// tests/baseline_render_test.cc):
//  - libapriltag's pixel (x, y) covers [x, x+1] x [y, y+1] (its corners of a pixel-centred
//    point read k + 0.5); we subtract kAprilTagPixelOffset = 0.5 so centres are integers.
//  - libapriltag's p[0..3] wrap counter-clockwise in the image from the bottom-left corner
//    (tag frame y down): p[0] bottom_left, p[1] bottom_right, p[2] top_right, p[3] top_left.
//    We report SquareTagKeypoints' order: top_left, top_right, bottom_right, bottom_left,
//    center (the centre is the projected marker centre, see SquareCentrePx).
//  - The pose uses the marker frame of DESIGN §2 (x right, y up, z toward the viewer), not
//    apriltag_pose.h's (y down, z into the tag), through EstimatePlanarPose (IPPE_SQUARE).
// Size: `size_m` is the detection square's edge (the black border's outer edge for classic
// families), which is what libapriltag's corners outline.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/option_check.h"
#include "detector/detector.h"
#include "detector/pose.h"

namespace ringsim {

constexpr double kAprilTagPixelOffset = 0.5;

// Defaults are libapriltag's own (apriltag_detector_create, apriltag_detector_add_family).
struct AprilTagDetectorOptions {
  std::string tag_family = "tag36h11";  // any libapriltag 3.3 family (AprilTagFamilies())
  double size_m = 0.09;                 // detection-square edge, m, > 0
  double quad_decimate = 2.0;           // >= 1; quad detection on a decimated image
  double quad_sigma = 0.0;              // px, Gaussian blur before quad detection (< 0: sharpen)
  bool refine_edges = true;             // snap quad edges to strong gradients (full resolution)
  int nthreads = 1;                     // [1, 64]
  double decode_sharpening = 0.25;      // >= 0
  int max_hamming = 2;                  // bits corrected, [0, 3]
  // libapriltag's decode table for max_hamming h holds codes * (1 + n + n(n-1) + ...) entries
  // (h + 1 terms, n bits; 3 slots of 16 bytes each): tag36h11 is 36 MB at 2 and 1.2 GB at 3
  // (measured: 1.2 GB RSS), tagStandard52h13 6 GB at 2. A table estimated above this many
  // MB is refused (a huge table exhausts memory; fuzz_detector_config found it); >= 1.
  int max_decode_table_mb = 1024;
  // quad threshold parameters (apriltag_quad_thresh_params)
  int min_cluster_pixels = 5;           // >= 0
  int max_nmaxima = 10;                 // >= 1
  double critical_angle_deg = 10;       // [0, 90)
  double max_line_fit_mse = 10;         // px^2, >= 0
  int min_white_black_diff = 5;         // grey levels, >= 0
  bool deglitch = false;
  double min_decision_margin = 0;       // drop detections below this margin, >= 0
  bool estimate_pose = true;
  PoseMethod pose_method = PoseMethod::kIppeSquare;

  // The first out-of-range field as (key, reason).
  void CheckInto(OptionCheck* check) const;
};

// Reads the keys above (tag_family, quad_decimate, ..., pose_method) from a flat map onto
// `defaults`; unknown keys and out-of-range values throw Error naming file and key.
AprilTagDetectorOptions ParseAprilTagOptions(const ConfigNode& node,
                                             AprilTagDetectorOptions defaults);
const std::vector<std::string>& AprilTagFamilies();

std::unique_ptr<Detector> MakeAprilTagDetector(const AprilTagDetectorOptions& options);
std::unique_ptr<Detector> CreateAprilTagDetector(const DetectorRequest& request);

}  // namespace ringsim
