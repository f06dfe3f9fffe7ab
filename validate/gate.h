// Accuracy gates: floors on the figures of a summary.json (`ringsim gate`, the accuracy CI).
//
// A floors file (YAML):
//   experiment: configs/experiments/accuracy_ci.yaml   # optional: the sweep the floors were
//                                                      # set on (the accuracy test runs it)
//   floors:
//     - {detector: ring, metric: translation_mean_mm, distance_m: 2.0, max: 1.5}
//     - {detector: ring, metric: detection_rate, from_m: 1.7, to_m: 5.8, min: 0.95}
//     - {detector: ring, metric: false_positives, max: 0}
// Each floor names a detector label of the summary, a metric, where it is measured and a
// bound (`max`, `min` or both). Where:
//   distance_m: D          the sweep point whose distance_m is D (within 1e-9 m);
//   at: {yaw_deg: 30, ...} the points with these sweep values (any axis of summary.json's
//                          point `values`: distance_m, yaw_deg, pitch_deg, roll_deg,
//                          exposure_us, size_mm, offset_x_mm, offset_y_mm, width_px,
//                          height_px; within 1e-9 relative); distance_m: D is at: {distance_m: D};
//   from_m: A, to_m: B     the points with distance_m in [A, B] (and `at`, when given);
//   none of these          the detector's overall figures.
// Over several points, detection_rate is detected / truths summed over them and any other
// metric the worst point's value (the largest for a `max`, the smallest for a `min`).
// Metrics (summary.json's fields, validate/summary.h):
//   translation_mean_mm, translation_median_mm, translation_p95_mm, rotation_mean_deg,
//   rotation_median_deg, rotation_p95_deg, keypoint_mean_px, keypoint_p95_px,
//   detection_rate, flip_rate, false_positives, wrong_ids, time_median_ms.
// A floor holds when the value exists and is within its bounds. A floor whose detector is not
// in the summary, whose point does not exist, or whose value is undefined (no posed row) does
// not hold: the gate cannot vouch for what it did not measure.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "validate/summary.h"

namespace ringsim {

struct Floor {
  std::string detector;  // the detector's label in the summary
  std::string metric;    // one of GateMetrics()
  std::map<std::string, double> at;             // sweep values the points must have (distance_m: D too)
  std::optional<double> from_m, to_m;           // a range of distances (both or neither)
  std::optional<double> max, min;               // at least one
  std::string where;     // file:key of the floor, for messages
};

struct GateFile {
  std::string experiment;  // `experiment:`, relative to the repository or the file; "" none
  std::vector<Floor> floors;
};

// The metric names a floor may use.
const std::vector<std::string>& GateMetrics();

// Reads and checks a floors file; throws Error(file, key, ...) naming the bad key.
GateFile LoadGateFile(const std::string& path);

struct FloorVerdict {
  Floor floor;
  std::string point;     // "overall", "distance_m=2", "distance_m=1.7..5.8", "distance_m=2,yaw_deg=30"
  double measured = NAN;  // NaN: no value
  std::string note;      // why there is no value ("" when there is one)
  bool holds = false;
};

std::vector<FloorVerdict> EvaluateGate(const Summary& summary, const std::vector<Floor>& floors);

// One line per floor (and a header): detector, metric, point, measured, floor, verdict.
std::string GateTable(const std::vector<FloorVerdict>& verdicts);

// JUnit XML: one testsuite "ringsim gate", one testcase per floor (classname the detector,
// name "metric point"), a <failure> element for each floor that does not hold.
std::string GateJUnitXml(const std::vector<FloorVerdict>& verdicts, const std::string& summary_file);

}  // namespace ringsim
