// report.md and report.html (same content; the HTML page is self-contained, its plots inline
// SVG) from a run's Summary (validate/summary.h): the render conditions in one sentence, per detector the headline
// figures, per sweep point tables, SVG plots (plots/*.svg: error and recognition rate vs
// distance, error vs angle, recognition rate vs exposure; one line per detector), and, when
// the experiment names paper tables, the paper's figures (validate/paper_tables.h) beside
// ringsim's with a plain sentence wherever they disagree.
#pragma once

#include <nlohmann/json.hpp>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "validate/frame_rows.h"
#include "validate/paper_tables.h"
#include "validate/summary.h"

namespace ringsim {

struct Experiment;

// `experiment`: the sweep's experiment (its paper tables, description, conditions), nullptr
// for a dataset run. The file form loads the experiment once ("" for a dataset run).
// The report opens on its answer: the headline (ReportHeadline), the main plot (mean
// translation error against the swept axis, 95 % intervals), then the summary table in the
// headline's ranking with its columns grouped (accuracy, detection, time).
void WriteReport(const std::string& out_dir, const Summary& summary, const Experiment* experiment);
void WriteReport(const std::string& out_dir, const Summary& summary,
                 const std::string& experiment_file);

// A plot of the report: its path (plots/NAME.svg) and the caption that says what it shows.
// The report draws the first plot whose `main` is set right under the headline.
struct ReportPlot {
  std::string path, caption;
  bool main = false;
};

// The markdown of the report (WriteReport also writes plots and the HTML page). `rows`
// (frames.csv) give the headline's and main plot's intervals; without them the ranking uses
// the summary's means. `conditions`: the sweep's, nullptr: not known (every table is shown).
std::string ReportMarkdown(const Summary& summary, const ExperimentPaperTables& paper,
                           const std::vector<ReportPlot>& plots,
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

// The report's table of mean translation error per detector and value of the swept `axis`
// (distance_m, yaw_deg, ...), each cell with its 95 % percentile-bootstrap interval and n.
std::string BootstrapTableMarkdown(const std::vector<FrameRow>& rows, const std::string& axis);
// The ring code-book study's section (how many ids the cross ratio carries) when the rows show more than one ring id:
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


}  // namespace ringsim
