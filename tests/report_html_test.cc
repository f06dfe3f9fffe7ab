// The report a marker designer reads: bootstrap intervals, plot styles that follow the
// marker, log axes for errors that span decades (validate/report.h, validate/svg_plot.h).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>

#include "core/file_io.h"
#include "core/rng.h"
#include "validate/frame_rows.h"
#include "validate/report.h"
#include "validate/summary.h"
#include "validate/svg_plot.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

// Normal samples: the 95 % interval holds the true mean in about 95 % of trials, and its
// width is about 2 * 1.96 sigma / sqrt(n).
TEST(Bootstrap, IntervalCoversTheTrueMeanAtItsNominalRate) {
  Rng rng(2026);
  constexpr int kTrials = 200, kSamples = 40;
  constexpr double kMean = 3.0, kSigma = 0.7;
  int covered = 0;
  double width_sum = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::vector<double> v;
    for (int i = 0; i < kSamples; ++i) v.push_back(rng.Normal(kMean, kSigma));
    const BootstrapInterval ci = BootstrapMeanInterval(v, /*resamples=*/500, /*seed=*/trial);
    EXPECT_LE(ci.lo, ci.mean);
    EXPECT_GE(ci.hi, ci.mean);
    covered += ci.lo <= kMean && kMean <= ci.hi;
    width_sum += ci.hi - ci.lo;
  }
  // Binomial(200, 0.95) lies in [180, 198] with probability > 0.999; the percentile
  // bootstrap runs a little narrow at n = 40, so the floor is lower.
  EXPECT_GE(covered, 176);
  EXPECT_LE(covered, 199);
  const double expected_width = 2 * 1.96 * kSigma / std::sqrt(kSamples);
  EXPECT_NEAR(width_sum / kTrials, expected_width, 0.15 * expected_width);
}

TEST(Bootstrap, SameSeedSameInterval) {
  const std::vector<double> v = {1, 2, 3, 5, 8, 13};
  const BootstrapInterval a = BootstrapMeanInterval(v, 300, 9), b = BootstrapMeanInterval(v, 300, 9);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_DOUBLE_EQ(a.mean, 32.0 / 6);
}

std::vector<double> TickLabels(const std::string& svg) {
  // y tick labels: text-anchor="end" (x labels are centred).
  std::vector<double> out;
  const std::regex tick("text-anchor=\"end\">([-0-9.e+]+)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tick); it != std::sregex_iterator(); ++it) {
    out.push_back(std::stod((*it)[1]));
  }
  return out;
}

TEST(SvgPlot, LogAxisOnlyWhenValuesSpanTheDecadesAsked) {
  PlotOptions o;
  o.y_label = "error [mm]";
  o.log_y_min_decades = 2;
  const PlotSeries wide{"ring", {1, 2, 3}, {0.02, 0.5, 30}, {}, {}};
  const std::string log_svg = LinePlotSvg({wide}, o);
  EXPECT_NE(log_svg.find("(log scale)"), std::string::npos);
  const std::vector<double> ticks = TickLabels(log_svg);
  ASSERT_GE(ticks.size(), 4u);  // 0.01 .. 100, whole decades
  for (size_t i = 1; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i] / ticks[i - 1], 10.0, 1e-6);
  EXPECT_LE(ticks.front(), 0.02);
  EXPECT_GE(ticks.back(), 30);
  const PlotSeries narrow{"ring", {1, 2, 3}, {1, 5, 9}, {}, {}};
  EXPECT_EQ(LinePlotSvg({narrow}, o).find("(log scale)"), std::string::npos);
  o.log_y_min_decades = 0;
  EXPECT_EQ(LinePlotSvg({wide}, o).find("(log scale)"), std::string::npos);
}

std::string SeriesPath(const std::string& svg, const std::string& name) {
  const size_t at = svg.find("data-name=\"" + name + "\"");
  if (at == std::string::npos) return "";
  return svg.substr(at, svg.find("/>", at) - at);
}

TEST(SvgPlot, ColourFollowsTheMarkerAndVariantsAreDashed) {
  EXPECT_EQ(SeriesColour("ring"), SeriesColour("ring_paper"));
  const std::vector<std::string> families = {"ring", "apriltag", "aruco", "checkerboard"};
  for (size_t i = 0; i < families.size(); ++i) {
    for (size_t j = i + 1; j < families.size(); ++j) EXPECT_NE(SeriesColour(families[i]), SeriesColour(families[j]));
  }
  // The same colour whatever the series order or the other series.
  const PlotSeries ring{"ring", {1, 2}, {1, 2}, {}, {}}, paper{"ring_paper", {1, 2}, {1, 2}, {}, {}}, aruco{"aruco", {1, 2}, {2, 1}, {}, {}};
  const std::string a = LinePlotSvg({ring, aruco, paper}, PlotOptions());
  const std::string b = LinePlotSvg({aruco, ring}, PlotOptions());
  for (const std::string& svg : {a, b}) {
    EXPECT_NE(SeriesPath(svg, "ring").find("stroke=\"" + SeriesColour("ring") + "\""), std::string::npos);
    EXPECT_NE(SeriesPath(svg, "aruco").find("stroke=\"" + SeriesColour("aruco") + "\""), std::string::npos);
    EXPECT_EQ(SeriesPath(svg, "ring").find("stroke-dasharray"), std::string::npos);
  }
  // ring and ring_paper overlap exactly here; the variant is dashed so both stay visible.
  EXPECT_NE(SeriesPath(a, "ring_paper").find("stroke-dasharray"), std::string::npos);
}

// Each finite interval is drawn as one bar, and the axis holds it.
TEST(SvgPlot, IntervalsAreDrawnWhereTheyAreAndStayInsideTheAxis) {
  PlotSeries s{"ring", {1, 2, 3}, {1.0, 2.0, 3.0}, {0.5, NAN, 2.0}, {1.5, NAN, 9.0}};
  PlotOptions o;
  o.height_px = 400;
  const std::string svg = LinePlotSvg({s}, o);
  const std::regex bar("class=\"interval\" data-name=\"ring\" d=\"M([-0-9.e+]+) ([-0-9.e+]+) L([-0-9.e+]+) ([-0-9.e+]+) ");
  std::vector<std::pair<double, double>> bars;  // (y of the low end, y of the high end), px
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), bar); it != std::sregex_iterator(); ++it) {
    bars.emplace_back(std::stod((*it)[2]), std::stod((*it)[4]));
  }
  ASSERT_EQ(bars.size(), 2u) << svg;  // the NaN interval draws nothing
  // SVG y grows downwards: the low end lies below the high end, and both inside the frame
  // (top 36 px, bottom 50 px of svg_plot.cc's margins).
  for (const auto& [lo_px, hi_px] : bars) {
    EXPECT_GT(lo_px, hi_px);
    EXPECT_GE(hi_px, 36 - 1e-6);
    EXPECT_LE(lo_px, o.height_px - 50 + 1e-6);
  }
  // (The interval reaching 9 sets the axis: without it, 9 would lie above the frame's top.)
}

// Frames of a detector whose translation errors are |N(mean, sigma)| and which finds each
// marker with probability `rate`.
void AddDetectorRows(const std::string& detector, const std::string& family, double mean_mm, double sigma_mm,
                     double rate, int frames, Rng& rng, std::vector<FrameRow>* rows) {
  for (int i = 0; i < frames; ++i) {
    FrameRow r;
    r.frame = i;
    r.detector = detector;
    r.family = family;
    r.marker = 0;
    r.id = 0;
    r.sweep.point = i % 2;
    r.sweep.distance_m = 1.0 + i % 2;
    r.truth.translation = Eigen::Vector3d(0, 0, r.sweep.distance_m);
    r.detected = rng.Uniform(0, 1) < rate;
    r.has_pose = r.detected;
    r.error.translation_norm_mm = std::abs(rng.Normal(mean_mm, sigma_mm));
    r.frame_rows = 1;
    rows->push_back(r);
  }
}

// Seeded cases: the ranking puts the detectors that detect (nearly) as often as the best in
// order of their true mean error, then the rest; the headline names the first with an
// interval that holds its sample mean.
TEST(ReportRanking, BestDetectorFirstAndRateGateHolds) {
  Rng rng(28);
  constexpr int kTrials = 20, kFrames = 200;
  for (int trial = 0; trial < kTrials; ++trial) {
    // Means far apart against their standard error (sigma / sqrt(200) = 0.007 mm), so the
    // true order is the sample order.
    const double a = rng.Uniform(0.2, 1.0), b = a + rng.Uniform(0.3, 1.0), c = rng.Uniform(0.01, 0.1);
    std::vector<FrameRow> rows;
    AddDetectorRows("aruco", "aruco", b, 0.1, 1.0, kFrames, rng, &rows);
    AddDetectorRows("ring", "ring", a, 0.1, 1.0, kFrames, rng, &rows);
    // The lowest error, but it finds only half the markers: ranked after both.
    AddDetectorRows("checkerboard", "checkerboard", c, 0.01, 0.5, kFrames, rng, &rows);
    SummaryInfo info;
    info.experiment = "t";
    const Summary summary = ComputeSummary(rows, info);
    const std::vector<DetectorRanking> ranking = RankDetectors(summary, rows);
    ASSERT_EQ(ranking.size(), 3u);
    EXPECT_EQ(ranking[0].detector, "ring");
    EXPECT_EQ(ranking[1].detector, "aruco");
    EXPECT_EQ(ranking[2].detector, "checkerboard");
    EXPECT_TRUE(ranking[0].ranked_by_error && ranking[1].ranked_by_error);
    EXPECT_FALSE(ranking[2].ranked_by_error);
    EXPECT_LT(ranking[0].lo_mm, ranking[0].mean_mm);
    EXPECT_GT(ranking[0].hi_mm, ranking[0].mean_mm);
    EXPECT_NEAR(ranking[0].mean_mm, summary.detectors.at("ring").overall.translation_mm.mean, 1e-9);
    const std::string headline = ReportHeadline(summary, rows);
    EXPECT_EQ(headline.rfind("**Answer:**", 0), 0u) << headline;
    EXPECT_NE(headline.find("detector **ring**"), std::string::npos) << headline;
    EXPECT_NE(headline.find("95 % interval"), std::string::npos) << headline;
    EXPECT_NE(headline.find("do not overlap"), std::string::npos) << headline;
    EXPECT_NE(headline.find("checkerboard ("), std::string::npos) << headline;
    // The report opens on the headline, then the ranked table (ring on its first row).
    const std::string md = ReportMarkdown(summary, ExperimentPaperTables(), {}, rows);
    const size_t answer = md.find("**Answer:**"), table = md.find("| 1 | ring |"), about = md.find("## About this run");
    EXPECT_LT(answer, table);
    EXPECT_LT(table, about);
    EXPECT_LT(md.find("| 2 | aruco |"), md.find("| 3 | checkerboard |"));
  }
}

TEST(ReportRanking, OverlappingIntervalsAreSaidToOverlap) {
  Rng rng(7);
  std::vector<FrameRow> rows;
  AddDetectorRows("ring", "ring", 1.0, 0.5, 1.0, 6, rng, &rows);
  AddDetectorRows("aruco", "aruco", 1.0, 0.5, 1.0, 6, rng, &rows);
  const Summary summary = ComputeSummary(rows, SummaryInfo{});
  const std::vector<DetectorRanking> ranking = RankDetectors(summary, rows);
  ASSERT_EQ(ranking.size(), 2u);
  const bool overlap = !(ranking[0].hi_mm < ranking[1].lo_mm);
  const std::string headline = ReportHeadline(summary, rows);
  EXPECT_EQ(headline.find("intervals overlap") != std::string::npos, overlap) << headline;
}

TEST(PaperConditions, ComparedOnlyOnTheSweepThePaperRan) {
  ExperimentPaperTables tables;
  tables.numbers = {2};
  tables.transcribed = ParsePaperTables(ConfigNode::FromString(
      R"({"tables": [{"id": 2, "title": "", "rows": [],
          "conditions": {"size_mm": 67.5, "camera": [2048, 2048], "distance_m": [0.9, 6.1]}}]})",
      "paper_tables.yaml"));
  const PaperTable& table = tables.transcribed.tables.at(0);
  SweepConditions paper_like{{67.5}, {{2048, 2048}}, 0.5, 7.2};
  EXPECT_EQ(PaperConditionsMismatch(table, paper_like), "");
  SweepConditions quickstart{{90}, {{1280, 1024}}, 1.0, 3.0};
  const std::string why = PaperConditionsMismatch(table, quickstart);
  EXPECT_NE(why.find("67.5 mm markers"), std::string::npos) << why;
  EXPECT_NE(why.find("90 mm markers"), std::string::npos) << why;
  EXPECT_NE(why.find("1280 x 1024"), std::string::npos) << why;
  EXPECT_NE(why.find("1–3 m"), std::string::npos) << why;
  SweepConditions short_range = paper_like;
  short_range.distance_hi_m = 5.0;
  EXPECT_NE(PaperConditionsMismatch(table, short_range), "");
  // A table without conditions is always compared.
  EXPECT_EQ(PaperConditionsMismatch(PaperTable{}, quickstart), "");
  // The report says so in one line instead of the table.
  Summary summary;
  summary.experiment = "quickstart";
  const std::string md = ReportMarkdown(summary, tables, {}, {}, &quickstart);
  EXPECT_NE(md.find("Paper Table 2 () is not compared: the paper measured it with"), std::string::npos) << md;
  EXPECT_EQ(md.find("## Paper Table 2"), std::string::npos) << md;
  EXPECT_EQ(md.find("disagrees with the paper"), std::string::npos) << md;
  EXPECT_NE(ReportMarkdown(summary, tables, {}, {}, &paper_like).find("## Paper Table 2"), std::string::npos);
}

// The report opens on the headline and the main plot, with intervals from frames.csv and
// without them from a summary alone; the HTML marks the headline and groups the columns.
TEST(ReportLayout, HeadlineThenMainPlotThenRankedTable) {
  Rng rng(11);
  std::vector<FrameRow> rows;
  AddDetectorRows("ring", "ring", 0.3, 0.1, 1.0, 40, rng, &rows);
  AddDetectorRows("aruco", "aruco", 1.5, 0.3, 1.0, 40, rng, &rows);
  SummaryInfo info;
  info.experiment = "layout";
  const Summary summary = ComputeSummary(rows, info);
  for (const bool with_rows : {true, false}) {
    const std::string dir = testing::MakeTempDir(with_rows ? "report_rows" : "report_summary");
    if (with_rows) {
      std::string csv = FramesCsvHeader();
      for (const FrameRow& r : rows) csv += FormatRowLine(r);
      WriteFileAtomic(dir + "/frames.csv", csv);
    }
    WriteReport(dir, summary, "");
    const std::string md = ReadFileBytes(dir + "/report.md"), html = ReadFileBytes(dir + "/report.html");
    const size_t answer = md.find("**Answer:**"), plot = md.find("](plots/error_vs_distance.svg)"),
                 table = md.find("| 1 | ring |");
    ASSERT_NE(answer, std::string::npos) << md;
    ASSERT_NE(plot, std::string::npos) << md;
    EXPECT_LT(answer, plot);
    EXPECT_LT(plot, table);
    EXPECT_NE(html.find("<p class=\"headline\">"), std::string::npos);
    EXPECT_NE(html.find("<th colspan=\"9\" class=\"group\">accuracy</th>"), std::string::npos);
    const std::string svg = ReadFileBytes(dir + "/plots/error_vs_distance.svg");
    EXPECT_EQ(svg.find("class=\"interval\"") != std::string::npos, with_rows);
    // Every detector has a rate of 1 at both distances: that plot is a sentence instead.
    EXPECT_FALSE(FileExists(dir + "/plots/recognition_vs_distance.svg"));
    EXPECT_NE(md.find("Recognition rate vs distance is not drawn"), std::string::npos);
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace ringsim
