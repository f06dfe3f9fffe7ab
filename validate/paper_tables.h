// The paper's tables (configs/experiments/paper_tables.yaml), typed: each row names the ringsim
// metric compared with the paper's figure and the sweep points it is computed over. They are
// read once, with the experiment that names them (Experiment::paper_tables), and every problem
// in the file is one `file:key: problem` at load. The report's paper-table section and Table 11
// are drawn from them here.
#pragma once

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/config.h"
#include "validate/summary.h"

namespace ringsim {

// The paper's figure in one cell: a number, or text (a range such as "1.7–5.8").
struct PaperFigure {
  double number = NAN;  // NaN when the figure is text
  std::string text;     // the YAML scalar as written
  bool IsNumber() const { return std::isfinite(number); }
};

// The marker families a paper table has columns for, with their column titles.
const std::vector<std::pair<std::string, std::string>>& PaperFamilies();

struct PaperRow {
  std::string label;
  std::string metric;                    // one of PaperMetricNames()
  std::map<std::string, double> select;  // sweep axis -> value; empty: every point
  std::string experiment;                // "": the row belongs to every experiment naming the table
  std::map<std::string, PaperFigure> paper;  // family -> the paper's figure
};

// The conditions under which the paper measured a table; a sweep is compared with it only
// when it matches them (PaperConditionsMismatch). Each is optional.
struct PaperConditions {
  std::optional<double> size_mm;
  std::optional<std::pair<int, int>> camera;             // width, height [px]
  std::optional<std::pair<double, double>> distance_m;   // the nearest and farthest distance
};

struct PaperTable {
  int id = 0;
  std::string title;
  PaperConditions conditions;
  std::vector<PaperRow> rows;
};

struct PaperTables {
  std::vector<PaperTable> tables;
  const PaperTable* Find(int id) const;  // nullptr when not transcribed
};

// paper_tables.yaml; throws `file:key: problem` for a malformed one (an unknown key or metric,
// a select value that is not a number, a table id twice, ...).
PaperTables LoadPaperTables(const std::string& path);
PaperTables ParsePaperTables(const ConfigNode& root);

// The paper tables an experiment names (`paper: {tables: [2]}`) and their transcriptions from
// the paper_tables.yaml beside the experiment file (none when it has no such file).
struct ExperimentPaperTables {
  std::vector<int> numbers;
  PaperTables transcribed;
};
// `paper`: the experiment's `paper:` section. The one place the experiment loader reads them.
ExperimentPaperTables ParseExperimentPaperTables(const ConfigNode& paper, const std::string& experiment_file);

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

// The metrics PaperMetric knows (paper_tables.yaml's rows may name only these).
const std::vector<std::string>& PaperMetricNames();

// Paper table comparison metric on a summary's detector, over the points whose values
// match `select` (axis -> value). Metrics:
// detection_range_m (the min and max distance with detection rate >= 0.9, a kRange),
// exposure_low_us / exposure_high_us, time_s, eq17_translation_max_mm, eq17_rotation_max_deg,
// relative_pct_avg / relative_pct_max, translation_mean_mm / translation_max_mm,
// rotation_mean_deg / rotation_max_deg, relative_translation_mean_mm,
// relative_translation_pct_avg / relative_translation_pct_max, relative_rotation_mean_deg,
// ring_h_mean, relative_t{x,y,z}_max_mm / relative_r{x,y,z}_max_deg (the largest per-point
// mean |deviation| of one axis from the group reference).
PaperMetricValue PaperMetric(const DetectorSummary& detector, const std::string& metric,
                             const std::map<std::string, double>& select);

// The one place a metric is printed (the report's paper tables, tests): 3 significant digits,
// exposures 4; a range "low–high" or "none"; "-" for no matching point or no value; "?" for
// an unknown metric. Table 11's ratios are computed from the numbers, never from this text.
std::string FormatPaperMetric(const std::string& metric, const PaperMetricValue& value);

// What a sweep covered, for the paper-table check: a table with conditions is compared only
// when every marker is its size, every camera its width x height and the sweep's true
// distances reach from its nearest or nearer to its farthest or farther.
struct SweepConditions {
  std::vector<double> sizes_mm;                   // distinct marker sizes
  std::vector<std::pair<int, int>> cameras;       // distinct (width, height), px
  double distance_lo_m = NAN, distance_hi_m = NAN;  // the nearest and farthest true distance
};
// "" when `sweep` meets the table's conditions (or it has none), else the sentence saying
// where they differ.
std::string PaperConditionsMismatch(const PaperTable& table, const SweepConditions& sweep);

// The report's paper-table section: each named table beside ringsim's figures (or one line
// saying why it is not compared), then the list of disagreements. `conditions`: the sweep's,
// nullptr: not known (every table is shown).
std::string PaperTablesMarkdown(const Summary& summary, const ExperimentPaperTables& paper,
                                const SweepConditions* conditions);

// Table 11 of the paper (each marker's mean error over the ring's, per condition) from the
// summaries of several experiments, keyed by experiment name; the rows (condition,
// experiment, metric, select, paper ratios) are paper_tables.yaml's table 11. Markdown, with
// a plain list of the ratios that disagree (other side of 1, or more than a factor 2 apart).
std::string Table11Markdown(const std::map<std::string, Summary>& summaries, const PaperTables& paper_tables);

}  // namespace ringsim
