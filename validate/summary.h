// The summary of a run (summary.json): statistics computed from the rows of frames.csv (never
// from anything else, so a resumed, a merged and a single run give the same summary).
//
// `Summary` is plain data: ComputeSummary returns it, the report (validate/report.h) and Table
// 11 read it. JSON exists only at the file edge: SummaryToJson writes summary.json (keys as
// below, objects in key order, NaN as null), SummaryFromJson reads it back (table11 --results,
// merge); SummaryFromJson(SummaryToJson(s)) == s, and a summary.json this program wrote
// re-serialises to the same bytes (tests/validate_summary_test.cc).
//
// For each detector, overall and per sweep point (`SummaryBucket`):
//   frames, truths, detected, detection_rate, wrong_ids, false_positives, flips, flip_rate,
//   translation_mm / rotation_deg (Stats of the Euclidean / geodesic error, over posed rows),
//   translation_axes_mm / rotation_axes_deg ({bias, std, mean_abs} per axis),
//   keypoint_px, relative_error_pct (translation error in % of the true distance, 5.7),
//   relative: the group protocol (metrics.h RelativePoseDeviation; 5.5, 5.6, 5.7.2, 5.7.4),
//   arm: the estimate against the arm-reported pose {translation_mm, rotation_deg},
//   time_ms (Stats of the detector's wall time per frame: the only field that differs between
//   runs of the same sweep),
//   over_budget (frames on which the detector used up its time budget, frames.csv
//   over_budget; always computed; summaries written before the column lack it and are read
//   and written back without it),
//   ring_shapes (only when the detector reported MarkerDetection::ring_shapes; paper 5.1).
// "source" (per detector, only for a user's detector): where its detections came from.
// "overrides" (top level, only when the sweep had any): the command-line replacements of the
// experiment file's keys, e.g. ["--frames-per-point 10"].
// Each point also carries "values" (its sweep values) and "group" (of its first row).
// A sweep with `error_budget: true` adds "error_budget" (validate/error_budget.h).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "validate/error_budget.h"
#include "validate/frame_rows.h"
#include "validate/metrics.h"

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

// The group protocol's deviations from each group's reference pose (metrics.h).
struct RelativeSummary {
  int n = 0;  // rows with a deviation (posed rows of a group, its reference excluded)
  BiasSpread translation_axes_mm, rotation_axes_deg;
  double eq17_translation_mm = NAN, eq17_rotation_deg = NAN;  // paper eq. 17 of the mean |.|
  Stats translation_mm, rotation_deg;
  Stats translation_pct;  // translation deviation in % of the true distance
};

// The estimate against the arm-reported pose (rows that have one).
struct ArmSummary {
  Stats translation_mm, rotation_deg;
};

// Paper 5.1 (Figs. 6, 7): the ring detector's ring shapes.
struct RingShapeStats {
  Stats h, delta_phi_deg, u_over_v;
};
struct DeltaPhiBin {  // rings with u/v in [u_over_v_from, u_over_v_to)
  double u_over_v_from = NAN, u_over_v_to = NAN;
  int n = 0;
  double delta_phi_mean_deg = NAN, delta_phi_max_deg = NAN;
};
struct RingShapesSummary {
  std::array<RingShapeStats, 5> rings;  // A..E
  Stats h;                              // all rings
  std::vector<DeltaPhiBin> delta_phi_by_u_over_v;  // bins of 0.1 from u/v = 1, in order
  // The paper's rule: when u/v > 1.2, delta-phi < 3 deg.
  int rule_n = 0;                      // rings with u/v > 1.2
  int rule_delta_phi_below_3_deg = 0;  // of them, delta-phi < 3 deg
  double rule_fraction = NAN;          // their ratio, NaN for none
};

// The statistics of a set of rows (a detector's whole run, or one sweep point).
struct SummaryBucket {
  int64_t frames = 0;  // distinct frames
  int truths = 0, detected = 0;
  double detection_rate = NAN;  // detected / truths
  int posed = 0, wrong_ids = 0, false_positives = 0, flips = 0;
  double flip_rate = NAN;  // flips / posed
  Stats translation_mm, rotation_deg;
  BiasSpread translation_axes_mm, rotation_axes_deg;
  Stats keypoint_px, relative_error_pct;
  RelativeSummary relative;
  ArmSummary arm;
  Stats time_ms;
  std::optional<int> over_budget;  // frames over the detector's time budget; absent: not recorded
  std::optional<RingShapesSummary> ring_shapes;
};

struct SummaryPoint {
  SummaryBucket stats;
  SweepValues values;  // the sweep values of the point (NaN: not swept)
  std::string group;   // of the point's first row
};

struct DetectorSummary {
  std::string family;
  // A user's detector: where its detections came from ("file: dets.jsonl (ringsim detection
  // lines)"); "" for the built-ins, and summaries written before the key lack it.
  std::string source;
  SummaryBucket overall;
  std::vector<SummaryPoint> points;  // by point index
};

struct Summary {
  std::string schema = "ringsim.summary/1";
  std::string experiment, config;
  uint64_t seed = 0;
  int64_t planned_frames = 0;
  std::vector<std::string> overrides;  // SummaryInfo::overrides; "overrides" only when not empty
  int64_t frames = 0;  // distinct frames in the rows
  int64_t rows = 0;
  std::map<std::string, DetectorSummary> detectors;  // by detector label
  std::optional<ErrorBudget> error_budget;
};

// `rows` in any order; they are sorted inside.
Summary ComputeSummary(std::vector<FrameRow> rows, const SummaryInfo& info);

// The detector of a family whose figures stand for it: label == family (default preset),
// else the first detector of that family in label order; nullptr when none.
const DetectorSummary* DetectorOfFamily(const Summary& summary, const std::string& family);

// A sweep axis of `values` by its summary.json key (distance_m, yaw_deg, ..., width_px,
// height_px); NaN when not swept or unknown.
double SweepAxisValue(const SweepValues& values, const std::string& axis);
// The swept axes of `values` (not "point"), in summary.json's key order.
std::vector<std::pair<std::string, double>> SweptAxes(const SweepValues& values);

// summary.json's document (written with dump(2) and a newline by SummaryJsonText).
nlohmann::json StatsToJson(const Stats& s);
nlohmann::json SummaryToJson(const Summary& summary);
std::string SummaryJsonText(const Summary& summary);
// Throws Error(file, key, ...) naming the first missing or malformed key.
Summary SummaryFromJson(const nlohmann::json& j, const std::string& file);
Summary LoadSummaryFile(const std::string& path);

bool operator==(const Summary& a, const Summary& b);
inline bool operator!=(const Summary& a, const Summary& b) { return !(a == b); }

}  // namespace ringsim
