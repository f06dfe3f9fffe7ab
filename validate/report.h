// report.md and report.html (same content) from a summary.json: per detector the headline
// figures, per sweep point tables, SVG plots (plots/*.svg: error and recognition rate vs
// distance, error vs angle, recognition rate vs exposure; one line per detector), and, when
// the experiment names paper tables, the paper's figures (configs/experiments/paper_tables.yaml)
// beside ringsim's with a plain sentence wherever they disagree.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ringsim {

// `experiment_file`: the experiment YAML (for its paper tables), "" for a dataset run.
void WriteReport(const std::string& out_dir, const nlohmann::json& summary,
                 const std::string& experiment_file);

// The markdown of the report (WriteReport also writes plots and the HTML page).
std::string ReportMarkdown(const nlohmann::json& summary, const nlohmann::json& paper_tables,
                           const std::vector<int>& tables, const std::vector<std::string>& plots);

// Paper table comparison metric on a summary's detector entry, over the points whose values
// match `select` (an object of axis -> value); NaN when nothing matches. Metrics:
// detection_range_m (returns min and max distance with detection rate >= 0.9 as a string),
// exposure_low_us / exposure_high_us, time_s, eq17_translation_max_mm, eq17_rotation_max_deg,
// relative_pct_avg / relative_pct_max, translation_mean_mm / translation_max_mm,
// rotation_mean_deg / rotation_max_deg, relative_translation_mean_mm.
std::string PaperMetric(const nlohmann::json& detector, const std::string& metric,
                        const nlohmann::json& select);

}  // namespace ringsim
