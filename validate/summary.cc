#include "validate/summary.h"

#include <array>
#include <cmath>
#include <map>
#include <set>

#include "validate/error_budget.h"

namespace ringsim {
namespace {

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json BiasSpreadToJson(const BiasSpread& b) {
  return {{"n", b.n}, {"bias", Vec(b.bias)}, {"std", Vec(b.std)}, {"mean_abs", Vec(b.mean_abs)}};
}

nlohmann::json SweepValuesToJson(const SweepValues& s) {
  nlohmann::json j = {{"point", s.point}};
  auto put = [&](const char* key, double v) {
    if (!std::isnan(v)) j[key] = v;
  };
  put("distance_m", s.distance_m);
  put("yaw_deg", s.yaw_deg);
  put("pitch_deg", s.pitch_deg);
  put("roll_deg", s.roll_deg);
  put("exposure_us", s.exposure_us);
  put("size_mm", s.size_mm);
  put("offset_x_mm", s.offset_x_mm);
  put("offset_y_mm", s.offset_y_mm);
  put("width_px", s.width_px);
  put("height_px", s.height_px);
  return j;
}

// Relative deviations of every posed row from its group's reference (the first posed row of
// the group in (frame, marker) order), keyed by the row's position in `rows`.
std::map<size_t, PoseError> RelativeDeviations(const std::vector<FrameRow>& rows) {
  std::map<std::pair<std::string, std::string>, size_t> reference;
  std::map<size_t, PoseError> out;
  for (size_t i = 0; i < rows.size(); ++i) {
    const FrameRow& r = rows[i];
    if (r.group.empty() || !r.has_pose) continue;
    const auto key = std::make_pair(r.detector, r.group);
    auto it = reference.find(key);
    if (it == reference.end()) {
      reference[key] = i;
      continue;
    }
    const FrameRow& ref = rows[it->second];
    out[i] = RelativePoseDeviation(r.estimate, ref.estimate, r.truth, ref.truth);
  }
  return out;
}

nlohmann::json Bucket(const std::vector<FrameRow>& rows, const std::vector<size_t>& indices,
                      const std::map<size_t, PoseError>& relative) {
  std::set<int64_t> frames;
  int truths = 0, detected = 0, wrong_ids = 0, false_positives = 0, flips = 0, posed = 0;
  std::vector<double> t_err, r_err, kp_err, rel_pct, times, arm_t, arm_r;
  std::vector<Eigen::Vector3d> t_axes, r_axes;
  std::vector<double> rel_t, rel_r, rel_t_pct;
  std::array<std::vector<double>, 5> ring_h, ring_dphi, ring_uv;
  std::map<int, std::vector<double>> dphi_by_uv_bin;  // bin k: u/v in [1 + 0.1 k, 1 + 0.1 (k + 1))
  int rule_n = 0, rule_ok = 0;                         // rings with u/v > 1.2; of them dphi < 3 deg
  std::vector<Eigen::Vector3d> rel_t_axes, rel_r_axes;
  for (size_t i : indices) {
    const FrameRow& r = rows[i];
    frames.insert(r.frame);
    false_positives += r.false_positives;
    if (!std::isnan(r.time_ms)) times.push_back(r.time_ms);
    if (r.marker < 0) continue;
    ++truths;
    detected += r.detected;
    wrong_ids += r.wrong_id;
    if (!std::isnan(r.keypoint_error_px)) kp_err.push_back(r.keypoint_error_px);
    for (size_t k = 0; k < 5; ++k) {
      if (std::isfinite(r.ring_h[k])) ring_h[k].push_back(r.ring_h[k]);
      const double dphi = r.ring_delta_phi_deg[k], uv = r.ring_u_over_v[k];
      if (std::isfinite(dphi)) ring_dphi[k].push_back(dphi);
      if (std::isfinite(uv)) ring_uv[k].push_back(uv);
      if (std::isfinite(dphi) && std::isfinite(uv)) {
        dphi_by_uv_bin[static_cast<int>(std::floor(std::max(0.0, uv - 1.0) / 0.1))].push_back(dphi);
        if (uv > 1.2) {
          ++rule_n;
          rule_ok += dphi < 3.0;
        }
      }
    }
    if (!r.has_pose) continue;
    ++posed;
    flips += r.flip;
    t_err.push_back(r.error.translation_norm_mm);
    r_err.push_back(r.error.rotation_geodesic_deg);
    t_axes.push_back(r.error.translation_mm);
    r_axes.push_back(r.error.rotation_deg);
    rel_pct.push_back(r.error.translation_norm_mm / (r.distance_m() * 1e3) * 100.0);
    if (r.has_arm) {
      const PoseError a = ComputePoseError(r.estimate, r.arm);
      arm_t.push_back(a.translation_norm_mm);
      arm_r.push_back(a.rotation_geodesic_deg);
    }
    auto it = relative.find(i);
    if (it != relative.end()) {
      rel_t.push_back(it->second.translation_norm_mm);
      rel_r.push_back(it->second.rotation_geodesic_deg);
      rel_t_axes.push_back(it->second.translation_mm);
      rel_r_axes.push_back(it->second.rotation_deg);
      rel_t_pct.push_back(it->second.translation_norm_mm / (r.distance_m() * 1e3) * 100.0);
    }
  }
  nlohmann::json j;
  j["frames"] = frames.size();
  j["truths"] = truths;
  j["detected"] = detected;
  j["detection_rate"] = truths ? static_cast<double>(detected) / truths : NAN;
  j["posed"] = posed;
  j["wrong_ids"] = wrong_ids;
  j["false_positives"] = false_positives;
  j["flips"] = flips;
  j["flip_rate"] = posed ? static_cast<double>(flips) / posed : NAN;
  j["translation_mm"] = StatsToJson(ComputeStats(t_err));
  j["rotation_deg"] = StatsToJson(ComputeStats(r_err));
  j["translation_axes_mm"] = BiasSpreadToJson(ComputeBiasSpread(t_axes));
  j["rotation_axes_deg"] = BiasSpreadToJson(ComputeBiasSpread(r_axes));
  j["keypoint_px"] = StatsToJson(ComputeStats(kp_err));
  j["relative_error_pct"] = StatsToJson(ComputeStats(rel_pct));
  const BiasSpread rel_tb = ComputeBiasSpread(rel_t_axes);
  const BiasSpread rel_rb = ComputeBiasSpread(rel_r_axes);
  j["relative"] = {{"n", rel_t.size()},
                   {"translation_axes_mm", BiasSpreadToJson(rel_tb)},
                   {"rotation_axes_deg", BiasSpreadToJson(rel_rb)},
                   {"eq17_translation_mm", rel_t.empty() ? NAN : Eq17Euclidean(rel_tb.mean_abs)},
                   {"eq17_rotation_deg", rel_r.empty() ? NAN : Eq17Euclidean(rel_rb.mean_abs)},
                   {"translation_mm", StatsToJson(ComputeStats(rel_t))},
                   {"rotation_deg", StatsToJson(ComputeStats(rel_r))},
                   {"translation_pct", StatsToJson(ComputeStats(rel_t_pct))}};
  j["arm"] = {{"translation_mm", StatsToJson(ComputeStats(arm_t))},
              {"rotation_deg", StatsToJson(ComputeStats(arm_r))}};
  j["time_ms"] = StatsToJson(ComputeStats(times));
  // Paper 5.1 (Figs. 6, 7): the ring detector's ring shapes, only when it measured them.
  bool any_shape = false;
  for (size_t k = 0; k < 5; ++k) any_shape |= !ring_h[k].empty() || !ring_dphi[k].empty();
  if (any_shape) {
    nlohmann::json shapes = nlohmann::json::object();
    std::vector<double> all_h;
    for (size_t k = 0; k < 5; ++k) {
      const std::string name(1, static_cast<char>('A' + k));
      shapes[name] = {{"h", StatsToJson(ComputeStats(ring_h[k]))},
                      {"delta_phi_deg", StatsToJson(ComputeStats(ring_dphi[k]))},
                      {"u_over_v", StatsToJson(ComputeStats(ring_uv[k]))}};
      all_h.insert(all_h.end(), ring_h[k].begin(), ring_h[k].end());
    }
    nlohmann::json bins = nlohmann::json::array();
    for (const auto& [bin, values] : dphi_by_uv_bin) {
      const Stats st = ComputeStats(values);
      bins.push_back({{"u_over_v_from", 1.0 + 0.1 * bin}, {"u_over_v_to", 1.0 + 0.1 * (bin + 1)},
                      {"n", st.n}, {"delta_phi_mean_deg", st.mean}, {"delta_phi_max_deg", st.max}});
    }
    j["ring_shapes"] = {{"rings", shapes},
                        {"h", StatsToJson(ComputeStats(all_h))},
                        {"delta_phi_by_u_over_v", bins},
                        {"rule_u_over_v_above_1_2", {{"n", rule_n},
                                                     {"delta_phi_below_3_deg", rule_ok},
                                                     {"fraction", rule_n ? static_cast<double>(rule_ok) / rule_n : NAN}}}};
  }
  return j;
}

}  // namespace

nlohmann::json StatsToJson(const Stats& s) {
  return {{"n", s.n},       {"mean", s.mean}, {"median", s.median}, {"rms", s.rms},
          {"p95", s.p95},   {"min", s.min},   {"max", s.max},       {"std", s.std}};
}

nlohmann::json ComputeSummary(std::vector<FrameRow> rows, const SummaryInfo& info) {
  SortRows(&rows);
  const auto relative = RelativeDeviations(rows);
  std::map<std::string, std::vector<size_t>> by_detector;
  std::map<std::string, std::map<int, std::vector<size_t>>> by_point;
  std::set<int64_t> frames;
  for (size_t i = 0; i < rows.size(); ++i) {
    by_detector[rows[i].detector].push_back(i);
    by_point[rows[i].detector][rows[i].sweep.point].push_back(i);
    frames.insert(rows[i].frame);
  }
  nlohmann::json j;
  j["schema"] = "ringsim.summary/1";
  j["experiment"] = info.experiment;
  j["config"] = info.config;
  j["seed"] = info.seed;
  j["planned_frames"] = info.planned_frames;
  if (!info.overrides.empty()) j["overrides"] = info.overrides;
  j["frames"] = frames.size();
  j["rows"] = rows.size();
  j["detectors"] = nlohmann::json::object();
  for (const auto& [detector, indices] : by_detector) {
    nlohmann::json d;
    d["family"] = rows[indices.front()].family;
    d["overall"] = Bucket(rows, indices, relative);
    d["points"] = nlohmann::json::array();
    for (const auto& [point, point_indices] : by_point[detector]) {
      nlohmann::json p = Bucket(rows, point_indices, relative);
      p["values"] = SweepValuesToJson(rows[point_indices.front()].sweep);
      p["group"] = rows[point_indices.front()].group;
      d["points"].push_back(p);
    }
    j["detectors"][detector] = d;
  }
  // Sweeps with `error_budget: true` (validate/error_budget.h).
  nlohmann::json budget = ComputeErrorBudget(rows);
  if (!budget.is_null()) j["error_budget"] = std::move(budget);
  return j;
}

}  // namespace ringsim
