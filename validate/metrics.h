// Matching detections to ground truth and the per-frame errors of DESIGN §4.
//
// Conventions (all in the camera frame of DESIGN §2, estimate minus truth):
//  - translation error: t_est - t_true, mm, per axis and Euclidean;
//  - rotation error: the rotation vector of R_est * R_true^T, deg, per axis (rx, ry, rz about
//    the camera's x, y, z) and its norm, the geodesic angle. A pose rotated by exactly 1 deg
//    about the camera's x axis has geodesic error 1 deg and rx = 1 deg, ry = rz = 0. For small
//    errors the per-axis values equal differences of Euler angles, which is what the paper's
//    r_x, r_y, r_z are; unlike Euler differences they have no gimbal lock;
//  - keypoint error: mean over keypoints matched by name of |detected - truth image_px|, px;
//  - pose flip: geodesic error above a threshold (the planar pose ambiguity picks the mirror
//    solution, typically tens of degrees away).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/camera.h"
#include "core/option_check.h"
#include "core/rigid3d.h"
#include "detector/detection.h"
#include "validate/frame_label.h"

namespace ringsim {

struct PoseError {
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();  // estimate - truth
  double translation_norm_mm = 0;
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();  // rotvec(R_est R_true^T)
  double rotation_geodesic_deg = 0;
};

PoseError ComputePoseError(const Rigid3d& estimate, const Rigid3d& truth);

// Rotation vector of R in degrees (axis * angle, angle in [0, 180]).
Eigen::Vector3d RotationVectorDeg(const Eigen::Quaterniond& rotation);

// Mean keypoint error over keypoints present in both (by name), px; nullopt when none match.
std::optional<double> KeypointErrorPx(const MarkerDetection& detection, const TruthMarker& truth);

struct MatchOptions {
  // A detection is matched to a truth marker only if its centre lies within this many times
  // the truth marker's apparent size (px, the largest keypoint spread) of the truth centre;
  // farther detections with the right id are false positives, not hits. (0, inf).
  double gate_size_fraction = 0.75;
  double min_gate_px = 10;  // floor of the gate for tiny markers, px, >= 0
  void CheckInto(OptionCheck* c) const {
    c->Above("gate_size_fraction", gate_size_fraction, 0.0);
    c->AtLeast("min_gate_px", min_gate_px, 0.0);
  }
};

struct TruthMatch {
  int truth_index = -1;      // into the truth list given
  int detection_index = -1;  // into the detections, -1 when missed
  bool wrong_id = false;     // missed, but a detection of this family with another id sat on it
  int wrong_detection_index = -1;  // that detection (when wrong_id), -1 otherwise
};

struct FrameMatch {
  std::vector<TruthMatch> truths;         // one per truth marker of the family, in order
  std::vector<int> false_positive_indices;  // detections matched to nothing (wrong ids excluded)
  int wrong_ids = 0;
};

// Matches the detections of one family to the truth markers of that family (the caller
// filters both by family). Same id first, nearest centre first (greedy); then detections
// with a wrong id that sit within the gate of a missed truth marker count as wrong ids;
// all other unmatched detections are false positives.
FrameMatch MatchDetections(const std::vector<TruthMarker>& truths,
                           const std::vector<MarkerDetection>& detections,
                           const CameraIntrinsics& camera, const MatchOptions& options = {});

// -------------------------------------------------------------------------------------------
// Statistics of a sample. Percentiles interpolate linearly between order statistics (numpy's
// default). Empty input gives n = 0 and NaN elsewhere.
struct Stats {
  int n = 0;
  double mean = 0, median = 0, rms = 0, p95 = 0, min = 0, max = 0;
  double std = 0;  // sample standard deviation (n - 1), 0 for n = 1
};
Stats ComputeStats(std::vector<double> values);
double Percentile(std::vector<double> values, double p);  // p in [0, 100]

// Signed per-axis errors: bias (the mean) and spread (standard deviation about the bias)
// kept apart, since a biased detector and a noisy one call for different fixes.
struct BiasSpread {
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d std = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_abs = Eigen::Vector3d::Zero();
  int n = 0;
};
BiasSpread ComputeBiasSpread(const std::vector<Eigen::Vector3d>& values);

// -------------------------------------------------------------------------------------------
// The paper's relative protocols. A pose is compared to a reference pose of the same group
// (the first frame of a repeatability group, section 5.5; the start of a move, 5.6; the other
// marker of a pair, 5.7.4): the relative motion estimated by the detector against the true one.
//   deviation_t = (t_i - t_ref)_est - (t_i - t_ref)_true           (camera frame, mm)
//   deviation_r = rotvec(Rrel_est * Rrel_true^T), Rrel = R_i R_ref^T  (camera frame, deg)
// With a static marker (repeatability) the true motion is zero and this is the paper's
// "deviation from the first frame".
PoseError RelativePoseDeviation(const Rigid3d& estimate, const Rigid3d& estimate_reference,
                                const Rigid3d& truth, const Rigid3d& truth_reference);

// Paper eq. 17: the Euclidean norm of per-DoF mean absolute deviations.
double Eq17Euclidean(const Eigen::Vector3d& mean_abs_per_axis);

}  // namespace ringsim
