// summary.json: statistics computed from the rows of frames.csv (never from anything else, so
// a resumed, a merged and a single run give the same summary).
//
// For each detector, overall and per sweep point:
//   frames, truths, detected, detection_rate, wrong_ids, false_positives, flips, flip_rate,
//   translation_mm / rotation_deg (Stats of the Euclidean / geodesic error, over posed rows),
//   translation_axes_mm / rotation_axes_deg ({bias, std, mean_abs} per axis),
//   keypoint_px, relative_error_pct (translation error in % of the true distance, 5.7),
//   relative: the group protocol (metrics.h RelativePoseDeviation; 5.5, 5.6, 5.7.2, 5.7.4):
//     {n, translation_axes_mm, rotation_axes_deg, eq17_translation_mm, eq17_rotation_deg,
//      translation_mm, rotation_deg, translation_pct},
//   arm: the estimate against the arm-reported pose {translation_mm, rotation_deg},
//   time_ms (Stats of the detector's wall time per frame: the only field that differs between
//   runs of the same sweep),
//   ring_shapes (only when the detector reported MarkerDetection::ring_shapes; paper 5.1):
//     {rings: {A..E: {h, delta_phi_deg, u_over_v}}, h (all rings), delta_phi_by_u_over_v:
//      [{u_over_v_from, u_over_v_to, n, delta_phi_mean_deg, delta_phi_max_deg}] in 0.1 bins,
//      rule_u_over_v_above_1_2: {n, delta_phi_below_3_deg, fraction}} (the paper's rule:
//      when u/v > 1.2, delta-phi < 3 deg).
// "overrides" (top level, only when the sweep had any): the command-line replacements of the
// experiment file's keys, e.g. ["--frames-per-point 10"].
// Each point also carries "values" (its sweep values) and "group" (of its first row).
// A sweep with `error_budget: true` adds "error_budget" (validate/error_budget.h).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "validate/frame_rows.h"

namespace ringsim {

struct SummaryInfo {
  std::string experiment;  // name
  std::string config;      // path of the experiment file, "" for a dataset
  uint64_t seed = 0;
  int64_t planned_frames = 0;  // frames of the whole (unsharded) sweep
  // `ringsim sweep`'s overrides of the experiment file (Experiment::overrides); written as
  // "overrides" only when not empty.
  std::vector<std::string> overrides;
};

nlohmann::json StatsToJson(const Stats& s);
// `rows` in any order; they are sorted inside.
nlohmann::json ComputeSummary(std::vector<FrameRow> rows, const SummaryInfo& info);

}  // namespace ringsim
