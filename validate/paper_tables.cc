#include "validate/paper_tables.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "validate/report_text.h"

namespace ringsim {
namespace {

std::string Fmt(double v, int digits = 3) { return ReportNumber(v, digits); }

// ---- Reading paper_tables.yaml ----

PaperFigure ParseFigure(const ConfigNode& node) {
  PaperFigure f;
  f.text = node.Text("a number or a text");
  // A number is the whole scalar read as one; anything else ("1.7–5.8") stays text.
  char* end = nullptr;
  const double v = std::strtod(f.text.c_str(), &end);
  if (!f.text.empty() && end && *end == '\0' && std::isfinite(v)) f.number = v;
  return f;
}

std::map<std::string, double> ParseSelect(const ConfigNode& row) {
  std::map<std::string, double> select;
  if (auto node = row.FindChild("select")) {
    for (const std::string& axis : node->Keys()) select[axis] = node->Number(axis);
  }
  return select;
}

PaperRow ParseRow(const ConfigNode& node) {
  node.CheckKeys({"label", "metric", "select", "experiment", "paper"});
  PaperRow row;
  row.label = node.String("label");
  row.metric = node.String("metric");
  const auto& known = PaperMetricNames();
  if (std::find(known.begin(), known.end(), row.metric) == known.end()) {
    throw node.MakeError("metric", "unknown metric '" + row.metric + "' (validate/paper_tables.h PaperMetric)");
  }
  row.select = ParseSelect(node);
  row.experiment = node.String("experiment", "");
  if (auto paper = node.FindChild("paper")) {
    std::vector<std::string> families;
    for (const auto& [family, title] : PaperFamilies()) families.push_back(family);
    paper->CheckKeys(families);
    for (const std::string& family : paper->Keys()) row.paper[family] = ParseFigure(paper->Child(family));
  }
  return row;
}

PaperConditions ParseConditions(const ConfigNode& node) {
  node.CheckKeys({"size_mm", "camera", "distance_m"});
  PaperConditions c;
  if (node.Has("size_mm")) c.size_mm = node.Number("size_mm", std::nullopt, 0, INFINITY, true);
  if (node.Has("camera")) {
    const std::vector<double> wh = node.Numbers("camera", 2);
    for (double v : wh) {
      if (!(v >= 1 && v <= 1e6 && v == std::floor(v))) throw node.MakeError("camera", "expected [width, height] in px");
    }
    c.camera = std::make_pair(static_cast<int>(wh[0]), static_cast<int>(wh[1]));
  }
  if (node.Has("distance_m")) {
    const std::vector<double> range = node.Numbers("distance_m", 2);
    if (!(range[0] >= 0 && range[0] <= range[1])) throw node.MakeError("distance_m", "expected [nearest, farthest]");
    c.distance_m = std::make_pair(range[0], range[1]);
  }
  return c;
}

PaperTable ParseTable(const ConfigNode& node) {
  node.CheckKeys({"id", "title", "conditions", "rows"});
  PaperTable table;
  table.id = node.Integer("id", std::nullopt, 1, 99);
  table.title = node.String("title");
  if (auto conditions = node.FindChild("conditions")) table.conditions = ParseConditions(*conditions);
  for (const ConfigNode& row : node.Child("rows").Elements()) table.rows.push_back(ParseRow(row));
  return table;
}

// The file's bytes without a FileReadRecorder seeing them: the paper's figures change no
// frame, so a corrected transcription must not change the sweep's fingerprint (and force a
// re-run of every folder).
std::string ReadUnrecorded(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "", "cannot open file");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& PaperFamilies() {
  static const std::vector<std::pair<std::string, std::string>> families = {
      {"ring", "Circular ring"}, {"apriltag", "AprilTag"}, {"aruco", "ArUco"}, {"checkerboard", "Checkerboard"}};
  return families;
}

const PaperTable* PaperTables::Find(int id) const {
  for (const PaperTable& t : tables) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

PaperTables ParsePaperTables(const ConfigNode& root) {
  root.CheckKeys({"tables"});
  PaperTables out;
  for (const ConfigNode& node : root.Child("tables").Elements()) {
    PaperTable table = ParseTable(node);
    if (out.Find(table.id)) throw node.MakeError("id", "table " + std::to_string(table.id) + " is given twice");
    out.tables.push_back(std::move(table));
  }
  return out;
}

PaperTables LoadPaperTables(const std::string& path) {
  return ParsePaperTables(ConfigNode::FromString(ReadUnrecorded(path), path));
}

ExperimentPaperTables ParseExperimentPaperTables(const ConfigNode& paper, const std::string& experiment_file) {
  ExperimentPaperTables out;
  if (!paper.Has("tables")) return out;
  // The paper's tables are numbered 1-11; a number is checked before it becomes an int
  // (a fuzzed 6.7e13 overflowed the conversion: tests/fuzz/experiment_yaml/).
  for (double t : paper.Numbers("tables")) {
    if (!(t >= 1 && t <= 99 && t == std::floor(t))) {
      char text[32];
      std::snprintf(text, sizeof text, "%g", t);
      throw paper.MakeError("tables", std::string("expected table numbers 1-99, got ") + text);
    }
    out.numbers.push_back(static_cast<int>(t));
  }
  const std::string file = ResolvePath(experiment_file, "paper_tables.yaml");
  if (!out.numbers.empty() && FileExists(file)) out.transcribed = LoadPaperTables(file);
  return out;
}

// ---- Metrics ----

namespace {

using PointFigure = double (*)(const SummaryBucket&);

// A metric that is the mean (or the largest) of one figure over the matching points.
struct PointMetric {
  std::string name;
  bool max;
  PointFigure figure;
  double divisor = 1;  // the figure's unit over the metric's (time_s: ms -> s)
};

const std::vector<PointMetric>& PointMetrics() {
  using B = SummaryBucket;
  static const std::vector<PointMetric> metrics = {
      {"time_s", false, [](const B& b) { return b.time_ms.mean; }, 1000.0},
      {"eq17_translation_max_mm", true, [](const B& b) { return b.relative.eq17_translation_mm; }},
      {"eq17_rotation_max_deg", true, [](const B& b) { return b.relative.eq17_rotation_deg; }},
      {"relative_pct_avg", false, [](const B& b) { return b.relative_error_pct.mean; }},
      {"relative_pct_max", true, [](const B& b) { return b.relative_error_pct.max; }},
      {"translation_mean_mm", false, [](const B& b) { return b.translation_mm.mean; }},
      {"translation_max_mm", true, [](const B& b) { return b.translation_mm.max; }},
      {"rotation_mean_deg", false, [](const B& b) { return b.rotation_deg.mean; }},
      {"rotation_max_deg", true, [](const B& b) { return b.rotation_deg.max; }},
      // Per-axis relative deviations (mean |.| per point, max over points): paper Figs. 13-14.
      {"relative_tx_max_mm", true, [](const B& b) { return b.relative.translation_axes_mm.mean_abs[0]; }},
      {"relative_ty_max_mm", true, [](const B& b) { return b.relative.translation_axes_mm.mean_abs[1]; }},
      {"relative_tz_max_mm", true, [](const B& b) { return b.relative.translation_axes_mm.mean_abs[2]; }},
      {"relative_rx_max_deg", true, [](const B& b) { return b.relative.rotation_axes_deg.mean_abs[0]; }},
      {"relative_ry_max_deg", true, [](const B& b) { return b.relative.rotation_axes_deg.mean_abs[1]; }},
      {"relative_rz_max_deg", true, [](const B& b) { return b.relative.rotation_axes_deg.mean_abs[2]; }},
      {"relative_rotation_mean_deg", false, [](const B& b) { return b.relative.rotation_deg.mean; }},
      {"ring_h_mean", false, [](const B& b) { return b.ring_shapes ? b.ring_shapes->h.mean : NAN; }},
      {"relative_translation_mean_mm", false, [](const B& b) { return b.relative.translation_mm.mean; }},
      {"relative_translation_pct_avg", false, [](const B& b) { return b.relative.translation_pct.mean; }},
      {"relative_translation_pct_max", true, [](const B& b) { return b.relative.translation_pct.max; }},
  };
  return metrics;
}

bool Matches(const SweepValues& values, const std::map<std::string, double>& select) {
  for (const auto& [axis, value] : select) {
    if (!(std::abs(SweepAxisValue(values, axis) - value) < 1e-9)) return false;
  }
  return true;
}

// The mean (or the largest) of one figure over the points that have it; NaN when none has.
double Over(const std::vector<const SummaryPoint*>& points, const PointMetric& metric) {
  double acc = metric.max ? -INFINITY : 0;
  int n = 0;
  for (const SummaryPoint* p : points) {
    const double v = metric.figure(p->stats);
    if (!std::isfinite(v)) continue;
    acc = metric.max ? std::max(acc, v) : acc + v;
    ++n;
  }
  if (n == 0) return NAN;
  return (metric.max ? acc : acc / n) / metric.divisor;
}

// The smallest and largest value of `axis` over the points detected at a rate >= 0.9
// (infinite when none is).
std::pair<double, double> DetectedRange(const std::vector<const SummaryPoint*>& points, const char* axis) {
  double lo = INFINITY, hi = -INFINITY;
  for (const SummaryPoint* p : points) {
    if (p->stats.detection_rate >= 0.9) {
      const double v = SweepAxisValue(p->values, axis);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  return {lo, hi};
}

}  // namespace

const std::vector<std::string>& PaperMetricNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out = {"detection_range_m", "exposure_low_us", "exposure_high_us"};
    for (const PointMetric& m : PointMetrics()) out.push_back(m.name);
    return out;
  }();
  return names;
}

PaperMetricValue PaperMetric(const DetectorSummary& d, const std::string& metric,
                             const std::map<std::string, double>& select) {
  using Kind = PaperMetricValue::Kind;
  std::vector<const SummaryPoint*> points;
  for (const SummaryPoint& p : d.points) {
    if (Matches(p.values, select)) points.push_back(&p);
  }
  if (points.empty()) return PaperMetricValue{Kind::kNoPoints, NAN, NAN, NAN};
  if (metric == "detection_range_m") {
    const auto [lo, hi] = DetectedRange(points, "distance_m");
    return PaperMetricValue{Kind::kRange, NAN, lo, hi};  // infinite: no point reaches 0.9
  }
  if (metric == "exposure_low_us") return PaperMetricValue{Kind::kNumber, DetectedRange(points, "exposure_us").first, NAN, NAN};
  if (metric == "exposure_high_us") return PaperMetricValue{Kind::kNumber, DetectedRange(points, "exposure_us").second, NAN, NAN};
  for (const PointMetric& m : PointMetrics()) {
    if (m.name == metric) return PaperMetricValue{Kind::kNumber, Over(points, m), NAN, NAN};
  }
  return PaperMetricValue{Kind::kUnknown, NAN, NAN, NAN};
}

std::string FormatPaperMetric(const std::string& metric, const PaperMetricValue& v) {
  using Kind = PaperMetricValue::Kind;
  switch (v.kind) {
    case Kind::kNoPoints:
      return "-";
    case Kind::kUnknown:
      return "?";
    case Kind::kRange:
      if (!std::isfinite(v.low)) return "none";
      return Fmt(v.low) + "–" + Fmt(v.high);
    case Kind::kNumber:
      break;
  }
  // Exposures are whole microseconds up to 6600 (paper Table 4): four digits keep them.
  const bool exposure = metric == "exposure_low_us" || metric == "exposure_high_us";
  return Fmt(v.value, exposure ? 4 : 3);
}

// ---- Conditions ----

namespace {

// One difference between the paper's conditions and the sweep's, in words.
struct ConditionDifference {
  std::string paper, ours;
};

std::optional<ConditionDifference> SizeDifference(double size, const SweepConditions& sweep) {
  bool all = !sweep.sizes_mm.empty();
  std::string list;
  for (double v : sweep.sizes_mm) {
    all &= std::abs(v - size) < 1e-6;
    list += (list.empty() ? "" : ", ") + Fmt(v, 4);
  }
  if (all) return std::nullopt;
  return ConditionDifference{Fmt(size, 4) + " mm markers", (list.empty() ? std::string("unknown") : list) + " mm markers"};
}

std::optional<ConditionDifference> CameraDifference(std::pair<int, int> camera, const SweepConditions& sweep) {
  const auto [w, h] = camera;
  bool all = !sweep.cameras.empty();
  std::string list;
  for (const auto& [cw, ch] : sweep.cameras) {
    all &= cw == w && ch == h;
    list += (list.empty() ? "" : ", ") + std::to_string(cw) + " x " + std::to_string(ch);
  }
  if (all) return std::nullopt;
  return ConditionDifference{"a " + std::to_string(w) + " x " + std::to_string(h) + " camera",
                             list.empty() ? std::string("an unknown camera") : "a " + list + " camera"};
}

std::optional<ConditionDifference> DistanceDifference(std::pair<double, double> range, const SweepConditions& sweep) {
  const auto [lo, hi] = range;
  // The true distances scatter a little about the nominal ones (offsets on a board).
  constexpr double kDistanceTolerance = 0.02;  // relative
  const bool covers =
      sweep.distance_lo_m <= lo * (1 + kDistanceTolerance) && sweep.distance_hi_m >= hi * (1 - kDistanceTolerance);
  if (covers) return std::nullopt;
  return ConditionDifference{Fmt(lo) + "–" + Fmt(hi) + " m",
                             std::isfinite(sweep.distance_lo_m)
                                 ? Fmt(sweep.distance_lo_m) + "–" + Fmt(sweep.distance_hi_m) + " m"
                                 : std::string("unknown distances")};
}

std::string JoinWords(const std::vector<std::string>& v) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i == 0 ? "" : i + 1 == v.size() ? " and " : ", ") + v[i];
  return out;
}

}  // namespace

std::string PaperConditionsMismatch(const PaperTable& table, const SweepConditions& sweep) {
  const PaperConditions& c = table.conditions;
  std::vector<std::string> paper, ours;
  for (const std::optional<ConditionDifference>& d :
       {c.size_mm ? SizeDifference(*c.size_mm, sweep) : std::nullopt,
        c.camera ? CameraDifference(*c.camera, sweep) : std::nullopt,
        c.distance_m ? DistanceDifference(*c.distance_m, sweep) : std::nullopt}) {
    if (!d) continue;
    paper.push_back(d->paper);
    ours.push_back(d->ours);
  }
  if (paper.empty()) return "";
  return "the paper measured it with " + JoinWords(paper) + ", this sweep has " + JoinWords(ours);
}

// ---- The report's paper-table section ----

namespace {

// What comparing the figures of the tables found.
struct PaperComparison {
  int compared = 0;
  std::vector<std::string> disagreements;
};

// The paper's figure as the table prints it ("-" when the paper gives none).
std::string PaperFigureText(const PaperRow& row, const std::string& family) {
  const auto it = row.paper.find(family);
  if (it == row.paper.end()) return "-";
  return it->second.IsNumber() ? Fmt(it->second.number, 4) : it->second.text;
}

// One cell pair (paper, ringsim) of a row, counted and checked in `comparison`.
std::string FigureCells(const Summary& summary, int table, const PaperRow& row, const std::string& family,
                        const std::string& title, PaperComparison* comparison) {
  const std::string paper = PaperFigureText(row, family);
  // ringsim's figure: the detector whose family matches and whose label is the family name
  // (default preset); else the first detector of that family.
  PaperMetricValue value;  // kNoPoints: "-"
  if (const DetectorSummary* det = DetectorOfFamily(summary, family)) value = PaperMetric(*det, row.metric, row.select);
  const std::string ours = FormatPaperMetric(row.metric, value);
  // The factor is taken from the paper's figure as printed (4 significant digits).
  char* end = nullptr;
  const double a = std::strtod(paper.c_str(), &end);
  const bool paper_numeric = end && *end == '\0' && paper != "-";
  const double b = value.value;
  const bool ours_numeric = value.IsNumber();
  if ((paper_numeric && ours_numeric) || (paper != "-" && ours != "-")) ++comparison->compared;
  const std::string where = "Table " + std::to_string(table) + ", " + row.label + ", " + title + ": ringsim gives " +
                            ours + " where the paper reports " + paper;
  if (paper_numeric && ours_numeric && a > 0 && b > 0 && (b / a > 2 || a / b > 2)) {
    comparison->disagreements.push_back(where + " (a factor of " + Fmt(std::max(a / b, b / a), 2) + ").");
  } else if (!paper_numeric && paper != "-" && ours != "-" && ours != paper) {
    comparison->disagreements.push_back(
        where + " (ringsim's range covers only the distances or exposures this sweep visits).");
  }
  return " " + paper + " | " + ours + " |";
}

std::string TableMarkdown(const Summary& summary, const PaperTable& t, PaperComparison* comparison) {
  std::string md = "## Paper Table " + std::to_string(t.id) + ": " + t.title + "\n\n";
  md += "| row | figure |";
  std::string sep = "|---|---|";
  for (const auto& [family, title] : PaperFamilies()) {
    md += " paper " + title + " | ringsim " + title + " |";
    sep += "---|---|";
  }
  md += "\n" + sep + "\n";
  for (const PaperRow& row : t.rows) {
    // A row may belong to one experiment of several that share the table (Table 9:
    // horizontal pairs in sec5_7_4_distances, vertical ones in sec5_7_4_vertical).
    if (!row.experiment.empty() && row.experiment != summary.experiment) continue;
    md += "| " + row.label + " | " + row.metric + " |";
    for (const auto& [family, title] : PaperFamilies()) md += FigureCells(summary, t.id, row, family, title, comparison);
    md += "\n";
  }
  return md + "\n";
}

std::string DisagreementsMarkdown(const PaperComparison& comparison) {
  std::string md = "## Where ringsim disagrees with the paper\n\n";
  if (comparison.compared == 0) return md + "No figure of the paper could be compared: this run has no matching sweep points.\n\n";
  if (comparison.disagreements.empty()) {
    return md + "Within a factor of 2 on every figure compared above (" + std::to_string(comparison.compared) + ").\n\n";
  }
  for (const auto& d : comparison.disagreements) md += "- " + d + "\n";
  return md + "\n";
}

}  // namespace

std::string PaperTablesMarkdown(const Summary& summary, const ExperimentPaperTables& paper,
                                const SweepConditions* conditions) {
  std::string md;
  PaperComparison comparison;
  int tables_shown = 0;
  for (int number : paper.numbers) {
    const PaperTable* t = paper.transcribed.Find(number);
    if (!t) {
      md += "Paper Table " + std::to_string(number) + ": not transcribed in paper_tables.yaml.\n\n";
      continue;
    }
    const std::string mismatch = conditions ? PaperConditionsMismatch(*t, *conditions) : "";
    if (!mismatch.empty()) {
      md += "Paper Table " + std::to_string(number) + " (" + t->title + ") is not compared: " + mismatch + ".\n\n";
      continue;
    }
    ++tables_shown;
    md += TableMarkdown(summary, *t, &comparison);
  }
  if (tables_shown > 0) md += DisagreementsMarkdown(comparison);
  return md;
}

// ---- Table 11 ----

namespace {

// The disagreement of one Table 11 ratio with the paper's, "" when they agree.
std::string RatioDisagreement(const std::string& label, const std::string& title, double paper, double ours) {
  if ((paper > 1) != (ours > 1) && std::abs(paper - 1) > 0.1) {
    return label + ", " + title + ": ringsim's ratio is " + Fmt(ours, 2) + ", the paper's " + Fmt(paper, 2) +
           " (ringsim ranks it " + (ours > 1 ? "worse" : "better") + " than the ring, the paper " +
           (paper > 1 ? "worse" : "better") + ").";
  }
  if (paper > 0 && ours > 0 && (ours / paper > 2 || paper / ours > 2)) {
    return label + ", " + title + ": ringsim's ratio is " + Fmt(ours, 2) + ", the paper's " + Fmt(paper, 2) +
           " (a factor of " + Fmt(std::max(ours / paper, paper / ours), 2) + " apart).";
  }
  return "";
}

// A detector's metric over the ring's in `summary`; NaN when either is missing.
double RatioToRing(const Summary& summary, const PaperRow& row, const std::string& family) {
  const DetectorSummary* ring = DetectorOfFamily(summary, "ring");
  const DetectorSummary* det = DetectorOfFamily(summary, family);
  if (!ring || !det) return NAN;
  const PaperMetricValue r = PaperMetric(*ring, row.metric, row.select);
  if (!r.IsNumber() || !(r.value > 0)) return NAN;
  const PaperMetricValue v = PaperMetric(*det, row.metric, row.select);
  return v.IsNumber() ? v.value / r.value : NAN;
}

std::string Table11Row(const std::map<std::string, Summary>& summaries, const PaperRow& row,
                       std::vector<std::string>* disagreements, std::vector<std::string>* missing) {
  std::string md = "| " + row.label + " | " + row.experiment + " | " + row.metric + " |";
  const auto it = summaries.find(row.experiment);
  if (it == summaries.end()) missing->push_back(row.experiment);
  for (const auto& [family, title] : PaperFamilies()) {
    const auto figure = row.paper.find(family);
    const double paper = figure == row.paper.end() ? NAN : figure->second.number;
    const double ours = it == summaries.end() ? NAN : RatioToRing(it->second, row, family);
    md += " " + Fmt(paper, 2) + " | " + Fmt(ours, 2) + " |";
    if (family != "ring" && std::isfinite(paper) && std::isfinite(ours)) {
      const std::string d = RatioDisagreement(row.label, title, paper, ours);
      if (!d.empty()) disagreements->push_back(d);
    }
  }
  return md + "\n";
}

}  // namespace

std::string Table11Markdown(const std::map<std::string, Summary>& summaries, const PaperTables& paper_tables) {
  const PaperTable* table = paper_tables.Find(11);
  if (!table) return "Table 11 is not transcribed in paper_tables.yaml.\n";
  std::string md = "# Table 11: ratio of each marker's mean error to the Circular ring's\n\n";
  md += "Each ratio is a marker's mean error divided by the ring's, under the same condition, "
        "computed from the experiments' summary.json (paper / ringsim side by side).\n\n";
  md += "| condition | experiment | metric |";
  std::string sep = "|---|---|---|";
  for (const auto& [f, title] : PaperFamilies()) {
    md += " paper " + title + " | ringsim " + title + " |";
    sep += "---|---|";
  }
  md += "\n" + sep + "\n";
  std::vector<std::string> disagreements, missing;
  for (const PaperRow& row : table->rows) md += Table11Row(summaries, row, &disagreements, &missing);
  md += "\n## Where ringsim disagrees with the paper\n\n";
  if (disagreements.empty()) {
    md += "Every ratio that could be computed lies on the same side of 1 as the paper's and within a factor of 2.\n";
  } else {
    for (const auto& d : disagreements) md += "- " + d + "\n";
  }
  std::sort(missing.begin(), missing.end());
  missing.erase(std::unique(missing.begin(), missing.end()), missing.end());
  if (!missing.empty()) {
    md += "\nNo summary was found for: ";
    for (size_t i = 0; i < missing.size(); ++i) md += (i ? ", " : "") + missing[i];
    md += " (those rows show '-').\n";
  }
  return md;
}

}  // namespace ringsim
