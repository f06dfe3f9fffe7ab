// The report a marker designer reads: bootstrap intervals, plot styles that follow the
// marker, log axes for errors that span decades (validate/report.h, validate/svg_plot.h).
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "core/rng.h"
#include "validate/report.h"
#include "validate/svg_plot.h"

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
  const PlotSeries wide{"ring", {1, 2, 3}, {0.02, 0.5, 30}};
  const std::string log_svg = LinePlotSvg({wide}, o);
  EXPECT_NE(log_svg.find("(log scale)"), std::string::npos);
  const std::vector<double> ticks = TickLabels(log_svg);
  ASSERT_GE(ticks.size(), 4u);  // 0.01 .. 100, whole decades
  for (size_t i = 1; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i] / ticks[i - 1], 10.0, 1e-6);
  EXPECT_LE(ticks.front(), 0.02);
  EXPECT_GE(ticks.back(), 30);
  const PlotSeries narrow{"ring", {1, 2, 3}, {1, 5, 9}};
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
  const PlotSeries ring{"ring", {1, 2}, {1, 2}}, paper{"ring_paper", {1, 2}, {1, 2}}, aruco{"aruco", {1, 2}, {2, 1}};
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

}  // namespace
}  // namespace ringsim
