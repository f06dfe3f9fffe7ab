// report.md and report.html (same content; the HTML page is self-contained, its plots inline
// SVG) from a run's Summary (validate/summary.h): the render conditions in one sentence, per detector the headline
// figures, per sweep point tables, SVG plots (plots/*.svg: error and recognition rate vs
// distance, error vs angle, recognition rate vs exposure; one line per detector), and, when
// the experiment names paper tables, the paper's figures (configs/experiments/paper_tables.yaml)
// beside ringsim's with a plain sentence wherever they disagree.
#pragma once

#include <nlohmann/json.hpp>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "validate/frame_rows.h"
#include "validate/summary.h"

namespace ringsim {

// `experiment_file`: the experiment YAML (for its paper tables), "" for a dataset run.
// The report opens on its answer: the headline (ReportHeadline), the main plot (mean
// translation error against the swept axis, 95 % intervals), then the summary table in the
// headline's ranking with its columns grouped (accuracy, detection, time).
void WriteReport(const std::string& out_dir, const Summary& summary,
                 const std::string& experiment_file);

// A plot of the report: its path (plots/NAME.svg) and the caption that says what it shows.
// The report draws the first plot whose `main` is set right under the headline.
struct ReportPlot {
  std::string path, caption;
  bool main = false;
};

// What a sweep covered, for the paper-table check: a paper table whose paper_tables.yaml entry
// has `conditions: {size_mm: S, camera: [W, H], distance_m: [LO, HI]}` (each key optional) is
// compared only when every marker is S mm, every camera W x H and the sweep's true distances
// reach from LO or nearer to HI or farther; otherwise the report says in one line why not.
struct SweepConditions {
  std::vector<double> sizes_mm;                   // distinct marker sizes
  std::vector<std::pair<int, int>> cameras;       // distinct (width, height), px
  double distance_lo_m = NAN, distance_hi_m = NAN;  // the nearest and farthest true distance
};
// "" when `sweep` meets the table's `conditions` (or it has none), else the sentence saying
// where they differ.
std::string PaperConditionsMismatch(const nlohmann::json& table, const SweepConditions& sweep);

// The markdown of the report (WriteReport also writes plots and the HTML page). `rows`
// (frames.csv) give the headline's and main plot's intervals; without them the ranking uses
// the summary's means. `conditions`: the sweep's, nullptr: not known (every table is shown).
std::string ReportMarkdown(const Summary& summary, const nlohmann::json& paper_tables,
                           const std::vector<int>& tables, const std::vector<ReportPlot>& plots,
                           const std::vector<FrameRow>& rows = {},
                           const SweepConditions* conditions = nullptr);

// The report's ranking of the detectors. Detectors that detect at least
// kRankMinRateFraction of the best detection rate come first, by mean translation error over
// their posed frames (a detector that finds only the easy frames is not ranked on their
// error); the rest follow by detection rate. Ties go by name.
constexpr double kRankMinRateFraction = 0.9;
struct DetectorRanking {
  std::string detector, family;
  int posed = 0;                 // rows with a pose
  double mean_mm = NAN;          // mean translation error over them
  double lo_mm = NAN, hi_mm = NAN;  // its 95 % bootstrap interval (NaN: fewer than 2 or no rows)
  double detection_rate = NAN;
  bool ranked_by_error = false;  // false: ranked after, by detection rate
};
std::vector<DetectorRanking> RankDetectors(const Summary& summary, const std::vector<FrameRow>& rows);

// One or two sentences (markdown, starting "**Answer:**"): which marker and detector did best
// on this sweep, its mean error with its interval, by how much it beat the next, and whether
// the intervals separate them. `ringsim sweep` prints it when it finishes.
std::string ReportHeadline(const Summary& summary, const std::vector<FrameRow>& rows);

// Table 11 of the paper (each marker's mean error over the ring's, per condition) from the
// summaries of several experiments, keyed by experiment name; the rows (condition,
// experiment, metric, select, paper ratios) are paper_tables.yaml's table 11. Markdown, with
// a plain list of the ratios that disagree (other side of 1, or more than a factor 2 apart).
std::string Table11Markdown(const std::map<std::string, Summary>& summaries,
                            const nlohmann::json& paper_tables);

// The report's table of mean translation error per detector and value of the swept `axis`
// (distance_m, yaw_deg, ...), each cell with its 95 % percentile-bootstrap interval and n.
std::string BootstrapTableMarkdown(const std::vector<FrameRow>& rows, const std::string& axis);
// The ring code-book study's section (issue 17) when the rows show more than one ring id:
// per ring-family detector the id-confusion matrix (true x decoded id over every frame), the
// t error (frames.csv ring_t minus the printed t) per sweep point and per id, and which nested
// code books (5, 17, 33 ids, spacing s) keep 6 sigma of the worst sweep point (largest
// |bias| + 6 sigma among points with >= 10 readings) inside the confusion distance 0.7 s
// that max_t_error = 0.3 s leaves, sigma the one-sided 95 % upper bound from that point's
// readings. "" otherwise.
std::string RingCodeBookMarkdown(const std::vector<FrameRow>& rows);
constexpr int kBootstrapResamples = 2000;
constexpr uint64_t kBootstrapSeed = 1;

struct BootstrapInterval {
  double mean = NAN, lo = NAN, hi = NAN;  // the sample mean and the 2.5 / 97.5 % percentiles
};
// Percentile bootstrap of the mean: `resamples` draws with replacement from `values`, seeded.
BootstrapInterval BootstrapMeanInterval(const std::vector<double>& values, int resamples, uint64_t seed);

// One sentence for a marker designer: ideal, physical or lab camera, what is and is not
// simulated (from the experiment's base scene sections); "" experiment: a dataset run.
// `lab_json`: the sweep's lab.json (scene/lab.h sources), "" when it has none.
std::string RenderConditionsSentence(const std::string& experiment_file, const std::string& lab_json = "");

// paper_tables.yaml as JSON (numbers where the YAML scalar is one).
nlohmann::json LoadPaperTables(const std::string& path);

// A paper-table comparison metric's value: numbers, printed only by FormatPaperMetric.
struct PaperMetricValue {
  enum class Kind {
    kNoPoints,  // no sweep point matches the selection
    kNumber,    // `value`; NaN when the matching points hold no finite value
    kRange,     // detection_range_m: [low, high], m; infinite when no point reaches the rate
    kUnknown,   // a metric name PaperMetric does not know
  };
  Kind kind = Kind::kNoPoints;
  double value = NAN;
  double low = NAN, high = NAN;
  bool IsNumber() const { return kind == Kind::kNumber && std::isfinite(value); }
};

// Paper table comparison metric on a summary's detector, over the points whose values
// match `select` (an object of axis -> value). Metrics:
// detection_range_m (the min and max distance with detection rate >= 0.9, a kRange),
// exposure_low_us / exposure_high_us, time_s, eq17_translation_max_mm, eq17_rotation_max_deg,
// relative_pct_avg / relative_pct_max, translation_mean_mm / translation_max_mm,
// rotation_mean_deg / rotation_max_deg, relative_translation_mean_mm,
// relative_rotation_mean_deg, ring_h_mean, relative_t{x,y,z}_max_mm / relative_r{x,y,z}_max_deg
// (the largest per-point mean |deviation| of one axis from the group reference).
PaperMetricValue PaperMetric(const DetectorSummary& detector, const std::string& metric,
                             const nlohmann::json& select);

// The one place a metric is printed (the report's paper tables, tests): 3 significant digits,
// exposures 4; a range "low–high" or "none"; "-" for no matching point or no value; "?" for
// an unknown metric. Table 11's ratios are computed from the numbers, never from this text.
std::string FormatPaperMetric(const std::string& metric, const PaperMetricValue& value);

}  // namespace ringsim
