// What every detector reports (DESIGN §4, §6). Plain data; no ground truth here, ever.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/rigid3d.h"

namespace ringsim {

struct DetectedKeypoint {
  std::string name;          // as in core/marker_geometry.h ("A".."F", "top_left", ...)
  Eigen::Vector2d image_px;  // pixel-centre convention of DESIGN §2 (OpenCV's)
};

// The measured shape of one ring of a ring marker: what the paper plots in section 5.1
// (Fig. 6: h against exposure; Fig. 7: delta-phi against u/v). Filled by the ring detector
// only; the validator reports it.
struct RingShape {
  std::string name;          // "A".."E"
  double h = 0;              // u_outer / u_inner, semi-major axes (rule (4); printed ratio: 2)
  double delta_phi_deg = 0;  // |inclination of outer - inner ellipse|, deg, in [0, 90]
  double u_over_v = 1;       // outer ellipse semi-major / semi-minor axis
};

struct MarkerDetection {
  std::string family;  // "ring", "apriltag", "aruco", "checkerboard"
  int id = -1;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  std::vector<DetectedKeypoint> keypoints;
  std::optional<Rigid3d> cam_from_marker;  // nullopt when the pose could not be solved
  double reprojection_error_px = 0;        // RMS over keypoints used by the pose
  // The other planar pose solution (IPPE) and its RMS error, so flips can be counted.
  std::optional<Rigid3d> alternative_cam_from_marker;
  double alternative_reprojection_error_px = 0;
  double time_ms = 0;
  std::vector<RingShape> ring_shapes;  // ring detector: A..E; empty for other families
  // How far the detection is from being rejected, in [0, 1]: the ring detector's margin to
  // its nearest verification gate (1 - the largest value / threshold); 1 for detectors that
  // do not score their detections.
  double score = 1;
  // The measured values behind `score`, by name (ring: every verification gate).
  std::vector<std::pair<std::string, double>> checks;
};

}  // namespace ringsim
