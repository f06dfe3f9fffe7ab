#include "validate/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.h"

namespace ringsim {
namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

double ApparentSizePx(const TruthMarker& truth) {
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x;
  double lo_y = lo_x, hi_y = -lo_x;
  for (const auto& kp : truth.keypoints) {
    if (!kp.image_px) continue;
    lo_x = std::min(lo_x, kp.image_px->x());
    hi_x = std::max(hi_x, kp.image_px->x());
    lo_y = std::min(lo_y, kp.image_px->y());
    hi_y = std::max(hi_y, kp.image_px->y());
  }
  if (!(hi_x >= lo_x)) return 0;
  return std::max(hi_x - lo_x, hi_y - lo_y);
}
}  // namespace

Eigen::Vector3d RotationVectorDeg(const Eigen::Quaterniond& rotation) {
  Eigen::AngleAxisd aa(rotation.normalized());
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {  // Eigen returns [0, 2 pi); take the short way round
    angle = 2 * M_PI - angle;
    axis = -axis;
  }
  return axis * angle * kRadToDeg;
}

PoseError ComputePoseError(const Rigid3d& estimate, const Rigid3d& truth) {
  PoseError e;
  e.translation_mm = (estimate.translation - truth.translation) * 1e3;
  e.translation_norm_mm = e.translation_mm.norm();
  e.rotation_deg = RotationVectorDeg(estimate.rotation * truth.rotation.inverse());
  e.rotation_geodesic_deg = RotationAngleBetween(estimate.rotation, truth.rotation) * kRadToDeg;
  return e;
}

std::optional<double> KeypointErrorPx(const MarkerDetection& detection, const TruthMarker& truth) {
  double sum = 0;
  int n = 0;
  for (const auto& kp : detection.keypoints) {
    for (const auto& t : truth.keypoints) {
      if (t.name == kp.name && t.image_px) {
        sum += (kp.image_px - *t.image_px).norm();
        ++n;
        break;
      }
    }
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

FrameMatch MatchDetections(const std::vector<TruthMarker>& truths,
                           const std::vector<MarkerDetection>& detections,
                           const CameraIntrinsics& camera, const MatchOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  FrameMatch match;
  const int nt = static_cast<int>(truths.size());
  const int nd = static_cast<int>(detections.size());
  std::vector<std::optional<Eigen::Vector2d>> centres(nt);
  std::vector<double> gates(nt);
  for (int t = 0; t < nt; ++t) {
    centres[t] = TruthCentrePx(truths[t], camera);
    gates[t] = std::max(options.min_gate_px, options.gate_size_fraction * ApparentSizePx(truths[t]));
    match.truths.push_back({t, -1, false, -1});
  }
  struct Candidate {
    double distance_px;
    int truth, detection;
  };
  auto near = [&](int t, int d, double* distance) {
    if (!centres[t]) return false;
    *distance = (detections[d].centre_px - *centres[t]).norm();
    return *distance <= gates[t];
  };
  // Same family and id, nearest first.
  std::vector<Candidate> candidates;
  for (int t = 0; t < nt; ++t) {
    for (int d = 0; d < nd; ++d) {
      double distance = 0;
      if (detections[d].family == truths[t].family && detections[d].id == truths[t].id &&
          near(t, d, &distance)) {
        candidates.push_back({distance, t, d});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.distance_px != b.distance_px ? a.distance_px < b.distance_px
                                          : (a.truth != b.truth ? a.truth < b.truth
                                                                : a.detection < b.detection);
  });
  std::vector<bool> used(nd, false);
  for (const auto& c : candidates) {
    if (match.truths[c.truth].detection_index >= 0 || used[c.detection]) continue;
    match.truths[c.truth].detection_index = c.detection;
    used[c.detection] = true;
  }
  // Wrong ids: an unused detection of the family sitting on a missed truth marker.
  for (int d = 0; d < nd; ++d) {
    if (used[d]) continue;
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    for (int t = 0; t < nt; ++t) {
      double distance = 0;
      if (match.truths[t].detection_index < 0 && !match.truths[t].wrong_id &&
          detections[d].family == truths[t].family && near(t, d, &distance) &&
          distance < best_distance) {
        best = t;
        best_distance = distance;
      }
    }
    if (best >= 0) {
      match.truths[best].wrong_id = true;
      match.truths[best].wrong_detection_index = d;
      used[d] = true;
      ++match.wrong_ids;
    } else {
      match.false_positive_indices.push_back(d);
    }
  }
  return match;
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * (values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - lo) * (values[hi] - values[lo]);
}

Stats ComputeStats(std::vector<double> values) {
  Stats s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.mean = s.median = s.rms = s.p95 = s.min = s.max = s.std = nan;
    return s;
  }
  std::sort(values.begin(), values.end());
  double sum = 0, sum_sq = 0;
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
  }
  s.mean = sum / s.n;
  s.rms = std::sqrt(sum_sq / s.n);
  double var = 0;
  for (double v : values) var += (v - s.mean) * (v - s.mean);
  s.std = s.n > 1 ? std::sqrt(var / (s.n - 1)) : 0.0;
  s.median = Percentile(values, 50);
  s.p95 = Percentile(values, 95);
  s.min = values.front();
  s.max = values.back();
  return s;
}

BiasSpread ComputeBiasSpread(const std::vector<Eigen::Vector3d>& values) {
  BiasSpread b;
  b.n = static_cast<int>(values.size());
  if (values.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    b.bias.setConstant(nan);
    b.std.setConstant(nan);
    b.mean_abs.setConstant(nan);
    return b;
  }
  for (const auto& v : values) {
    b.bias += v;
    b.mean_abs += v.cwiseAbs();
  }
  b.bias /= b.n;
  b.mean_abs /= b.n;
  if (b.n > 1) {
    for (const auto& v : values) b.std += (v - b.bias).cwiseAbs2();
    b.std = (b.std / (b.n - 1)).cwiseSqrt();
  }
  return b;
}

PoseError RelativePoseDeviation(const Rigid3d& estimate, const Rigid3d& estimate_reference,
                                const Rigid3d& truth, const Rigid3d& truth_reference) {
  PoseError e;
  const Eigen::Vector3d moved_est = estimate.translation - estimate_reference.translation;
  const Eigen::Vector3d moved_true = truth.translation - truth_reference.translation;
  e.translation_mm = (moved_est - moved_true) * 1e3;
  e.translation_norm_mm = e.translation_mm.norm();
  const Eigen::Quaterniond rel_est = estimate.rotation * estimate_reference.rotation.inverse();
  const Eigen::Quaterniond rel_true = truth.rotation * truth_reference.rotation.inverse();
  e.rotation_deg = RotationVectorDeg(rel_est * rel_true.inverse());
  e.rotation_geodesic_deg = RotationAngleBetween(rel_est, rel_true) * kRadToDeg;
  return e;
}

double Eq17Euclidean(const Eigen::Vector3d& mean_abs_per_axis) {
  return mean_abs_per_axis.norm();
}

}  // namespace ringsim
