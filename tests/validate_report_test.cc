// Ring shapes (paper 5.1) from detections to rows to summary, and Table 11 from hand-made
// summaries: every figure is known in advance from the inputs built here.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "tests/test_util.h"
#include "validate/frame_rows.h"
#include "validate/report.h"
#include "validate/summary.h"

namespace ringsim {
namespace {

FrameTruth OneRingLabel() {
  FrameTruth label;
  label.camera.width = 640;
  label.camera.height = 480;
  label.camera.fx = label.camera.fy = 1000;
  label.camera.cx = 319.5;
  label.camera.cy = 239.5;
  TruthMarker m;
  m.family = "ring";
  m.id = 0;
  m.size_m = 0.09;
  m.cam_from_marker = Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0, 0, 2));
  m.keypoints.push_back({"A", Eigen::Vector3d::Zero(), Eigen::Vector2d(319.5, 239.5)});
  m.keypoints.push_back({"B", Eigen::Vector3d(0.03, 0, 0), Eigen::Vector2d(334.5, 239.5)});
  label.markers.push_back(m);
  return label;
}

MarkerDetection RingDetection(double h_base, double dphi, double uv) {
  MarkerDetection d;
  d.family = "ring";
  d.id = 0;
  d.centre_px = Eigen::Vector2d(319.6, 239.5);
  d.keypoints.push_back({"A", Eigen::Vector2d(319.6, 239.5)});
  for (int k = 0; k < 5; ++k) {
    RingShape s;
    s.name = std::string(1, static_cast<char>('A' + k));
    s.h = h_base + 0.01 * k;
    s.delta_phi_deg = dphi + k;
    s.u_over_v = uv;
    d.ring_shapes.push_back(s);
  }
  return d;
}

TEST(RingShapes, RowsCarryThemAndTheCsvRoundTripIsExact) {
  const FrameTruth label = OneRingLabel();
  RowOptions options;
  const auto rows = MakeFrameRows(3, "ring", "ring", label, {RingDetection(1.9, 0.5, 1.3)}, 1.0, SweepValues(), options);
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_TRUE(rows[0].detected);
  for (int k = 0; k < 5; ++k) {
    EXPECT_DOUBLE_EQ(rows[0].ring_h[k], 1.9 + 0.01 * k);
    EXPECT_DOUBLE_EQ(rows[0].ring_delta_phi_deg[k], 0.5 + k);
    EXPECT_DOUBLE_EQ(rows[0].ring_u_over_v[k], 1.3);
  }
  const FrameRow back = ParseRowLine(FormatRowLine(rows[0]), "frames.csv", 2);
  EXPECT_EQ(FormatRowLine(back), FormatRowLine(rows[0]));
  EXPECT_EQ(back.ring_h, rows[0].ring_h);
  // A missed marker, or a detector that measures no shapes, leaves NaN (not 0).
  const auto missed = MakeFrameRows(3, "ring", "ring", label, {}, 1.0, SweepValues(), options);
  EXPECT_TRUE(std::isnan(missed[0].ring_h[0]));
  MarkerDetection bare = RingDetection(1.9, 0.5, 1.3);
  bare.ring_shapes.clear();
  const auto no_shapes = MakeFrameRows(3, "ring", "ring", label, {bare}, 1.0, SweepValues(), options);
  EXPECT_TRUE(no_shapes[0].detected);
  EXPECT_TRUE(std::isnan(no_shapes[0].ring_u_over_v[4]));
}

TEST(RingShapes, SummaryAggregatesHPerExposureAndDeltaPhiAgainstUv) {
  const FrameTruth label = OneRingLabel();
  RowOptions options;
  std::vector<FrameRow> rows;
  // Point 0 (exposure 1000): h_A = 1.9, 2.0 -> mean 1.95. Point 1 (exposure 5000): h_A = 1.6.
  // u/v 1.05 with delta-phi 0.5..4.5 (bin 0), u/v 1.35 (bin 3) with 0.5..4.5: of the five
  // rings with u/v > 1.2 per frame, delta-phi < 3 holds for A, B, C (0.5, 1.5, 2.5).
  struct F {
    int point;
    double exposure, h, uv;
  };
  const std::vector<F> frames = {{0, 1000, 1.9, 1.05}, {0, 1000, 2.0, 1.05}, {1, 5000, 1.6, 1.35}};
  for (size_t i = 0; i < frames.size(); ++i) {
    SweepValues v;
    v.point = frames[i].point;
    v.exposure_us = frames[i].exposure;
    auto r = MakeFrameRows(static_cast<int64_t>(i), "ring", "ring", label,
                           {RingDetection(frames[i].h, 0.5, frames[i].uv)}, 1.0, v, options);
    rows.insert(rows.end(), r.begin(), r.end());
  }
  // Another detector without shapes: its summary has no ring_shapes at all.
  auto other = MakeFrameRows(0, "apriltag", "apriltag", label, {}, 1.0, SweepValues(), options);
  rows.insert(rows.end(), other.begin(), other.end());
  const Summary s = ComputeSummary(rows, SummaryInfo{"t", "", 1, 3, {}});
  const DetectorSummary& ring = s.detectors.at("ring");
  EXPECT_FALSE(s.detectors.at("apriltag").overall.ring_shapes.has_value());
  ASSERT_EQ(ring.points.size(), 2u);
  ASSERT_TRUE(ring.points[0].stats.ring_shapes && ring.points[1].stats.ring_shapes);
  const RingShapesSummary& p0 = *ring.points[0].stats.ring_shapes;
  const RingShapesSummary& p1 = *ring.points[1].stats.ring_shapes;
  EXPECT_NEAR(p0.rings[0].h.mean, 1.95, 1e-12);
  EXPECT_NEAR(p0.rings[4].h.mean, 1.99, 1e-12);
  EXPECT_NEAR(p1.rings[0].h.mean, 1.6, 1e-12);
  EXPECT_EQ(p0.rings[2].h.n, 2);
  ASSERT_TRUE(ring.overall.ring_shapes);
  const RingShapesSummary& o = *ring.overall.ring_shapes;
  EXPECT_NEAR(o.h.min, 1.6, 1e-12);
  EXPECT_NEAR(o.h.max, 2.04, 1e-12);
  const auto& bins = o.delta_phi_by_u_over_v;
  ASSERT_EQ(bins.size(), 2u);
  EXPECT_NEAR(bins[0].u_over_v_from, 1.0, 1e-12);
  EXPECT_EQ(bins[0].n, 10);
  EXPECT_NEAR(bins[0].delta_phi_mean_deg, 2.5, 1e-12);
  EXPECT_NEAR(bins[1].u_over_v_from, 1.3, 1e-12);
  EXPECT_EQ(bins[1].n, 5);
  EXPECT_EQ(o.rule_n, 5);
  EXPECT_EQ(o.rule_delta_phi_below_3_deg, 3);
  // The report shows the table and flags the rule: 60 % is below the paper's claim.
  const std::string md = ReportMarkdown(s, ExperimentPaperTables(), {});
  EXPECT_NE(md.find("Ring shapes"), std::string::npos);
  EXPECT_NE(md.find("holds for 3 of 5 rings"), std::string::npos) << md;
  EXPECT_NE(md.find("disagrees with the paper's rule"), std::string::npos);
}

// paper_tables.yaml's content from text (JSON is YAML).
PaperTables PaperTablesFromText(const std::string& text) {
  return ParsePaperTables(ConfigNode::FromString(text, "paper_tables.yaml"));
}

// A summary whose detectors have the given mean translation errors (one point, yaw 0).
Summary SummaryWith(const std::map<std::string, double>& mean_mm) {
  Summary s;
  for (const auto& [family, mean] : mean_mm) {
    SummaryPoint point;
    point.values.yaw_deg = 0;
    point.stats.translation_mm.mean = mean;
    s.detectors[family] = {family, /*source=*/"", SummaryBucket(), {point}};
  }
  return s;
}

TEST(Table11, RatiosToTheRingAndPlainDisagreements) {
  const PaperTables paper = PaperTablesFromText(R"({"tables": [{"id": 11, "title": "t", "rows": [
      {"label": "cond A", "experiment": "exp_a", "metric": "translation_mean_mm", "select": {"yaw_deg": 0},
       "paper": {"ring": 1, "apriltag": 3.4, "aruco": 4.8, "checkerboard": 1.1}},
      {"label": "cond B", "experiment": "exp_missing", "metric": "translation_mean_mm",
       "paper": {"ring": 1, "apriltag": 2, "aruco": 2, "checkerboard": 2}}]}]})");
  std::map<std::string, Summary> summaries;
  summaries["exp_a"] = SummaryWith({{"ring", 0.5}, {"apriltag", 1.5}, {"aruco", 0.25}, {"checkerboard", 2.0}});
  const std::string md = Table11Markdown(summaries, paper);
  // ring 1, apriltag 3.0 (paper 3.4: agrees), aruco 0.5 (paper 4.8: other side of 1),
  // checkerboard 4.0 (paper 1.1: same side of 1 but a factor 3.6 apart).
  EXPECT_NE(md.find("| cond A | exp_a | translation_mean_mm | 1 | 1 | 3.4 | 3 | 4.8 | 0.5 | 1.1 | 4 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("cond A, ArUco: ringsim's ratio is 0.5, the paper's 4.8 (ringsim ranks it better"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("cond A, Checkerboard: ringsim's ratio is 4"), std::string::npos) << md;
  EXPECT_EQ(md.find("cond A, AprilTag"), std::string::npos) << md;
  EXPECT_NE(md.find("No summary was found for: exp_missing"), std::string::npos) << md;
}

// A ratio is computed from PaperMetric's numbers. Through the metrics'
// printed 3 digits (0.179 / 0.123 = 1.455) this ratio of 1.449 used to print as 1.5.
TEST(Table11, RatiosComeFromTheNumbersNotFromTheirPrintedDigits) {
  const PaperTables paper = PaperTablesFromText(R"({"tables": [{"id": 11, "title": "t", "rows": [
      {"label": "cond A", "experiment": "exp_a", "metric": "translation_mean_mm",
       "paper": {"ring": 1, "apriltag": 1.4}}]}]})");
  std::map<std::string, Summary> summaries;
  summaries["exp_a"] = SummaryWith({{"ring", 0.12349}, {"apriltag", 0.12349 * 1.449}});
  const std::string md = Table11Markdown(summaries, paper);
  EXPECT_NE(md.find("| cond A | exp_a | translation_mean_mm | 1 | 1 | 1.4 | 1.4 |"), std::string::npos) << md;
}

TEST(PaperMetric, NumbersAreFormattedInOnePlace) {
  DetectorSummary d;
  for (int i = 0; i < 3; ++i) {
    SummaryPoint& p = d.points.emplace_back();  // in place: GCC 12 warns on copying the optionals
    p.values.point = i;
    p.values.distance_m = 1.5 + i;
    p.values.exposure_us = 100.0 * (i + 1);
    p.stats.detection_rate = i < 2 ? 1.0 : 0.5;
    p.stats.translation_mm.mean = 0.123456 * (i + 1);
  }
  const PaperMetricValue mean = PaperMetric(d, "translation_mean_mm", {});
  ASSERT_TRUE(mean.IsNumber());
  EXPECT_DOUBLE_EQ(mean.value, 0.123456 * 2);  // the mean over the points, not its print
  EXPECT_EQ(FormatPaperMetric("translation_mean_mm", mean), "0.247");
  const PaperMetricValue range = PaperMetric(d, "detection_range_m", {});
  EXPECT_EQ(range.kind, PaperMetricValue::Kind::kRange);
  EXPECT_EQ(range.low, 1.5);
  EXPECT_EQ(range.high, 2.5);
  EXPECT_FALSE(range.IsNumber());
  EXPECT_EQ(FormatPaperMetric("detection_range_m", range), "1.5–2.5");
  EXPECT_EQ(PaperMetric(d, "exposure_high_us", {}).value, 200);
  EXPECT_EQ(FormatPaperMetric("exposure_high_us", {PaperMetricValue::Kind::kNumber, 1234.6, NAN, NAN}), "1235");
  EXPECT_EQ(FormatPaperMetric("x", PaperMetric(d, "no_such_metric", {})), "?");
  EXPECT_EQ(FormatPaperMetric("x", PaperMetric(d, "translation_mean_mm", {{"distance_m", 9}})), "-");
}

TEST(PaperMetric, PerAxisRelativeMaximaOverSelectedPoints) {
  DetectorSummary d;
  const double values[3][3] = {{0.1, 0.2, 0.3}, {0.4, 0.05, 0.6}, {9, 9, 9}};
  const double distances[3] = {2, 2, 4};
  for (int i = 0; i < 3; ++i) {
    SummaryPoint& p = d.points.emplace_back();  // in place: GCC 12 warns on copying the optionals
    p.values.point = i;
    p.values.distance_m = distances[i];
    p.stats.relative.translation_axes_mm.mean_abs = Eigen::Vector3d(values[i][0], values[i][1], values[i][2]);
    p.stats.relative.rotation_axes_deg.mean_abs = Eigen::Vector3d(values[i][2], values[i][1], values[i][0]);
  }
  const std::map<std::string, double> at2 = {{"distance_m", 2}};
  EXPECT_EQ(FormatPaperMetric("relative_tx_max_mm", PaperMetric(d, "relative_tx_max_mm", at2)), "0.4");
  EXPECT_EQ(FormatPaperMetric("relative_ty_max_mm", PaperMetric(d, "relative_ty_max_mm", at2)), "0.2");
  EXPECT_EQ(FormatPaperMetric("relative_rz_max_deg", PaperMetric(d, "relative_rz_max_deg", at2)), "0.4");
  EXPECT_EQ(FormatPaperMetric("relative_tz_max_mm", PaperMetric(d, "relative_tz_max_mm", {})), "9");
  EXPECT_EQ(FormatPaperMetric("relative_tx_max_mm", PaperMetric(d, "relative_tx_max_mm", {{"distance_m", 3}})), "-");
}

// A table shared by several experiments (Table 9) shows each experiment only its own rows.
TEST(Report, TableRowsOfAnotherExperimentAreLeftOut) {
  Summary summary;
  summary.experiment = "sec5_7_4_vertical";
  ExperimentPaperTables tables;
  tables.numbers = {9};
  tables.transcribed = PaperTablesFromText(R"({"tables": [{"id": 9, "title": "t", "rows": [
      {"label": "horizontal row", "metric": "translation_mean_mm", "experiment": "sec5_7_4_distances"},
      {"label": "vertical row", "metric": "translation_mean_mm", "experiment": "sec5_7_4_vertical"},
      {"label": "shared row", "metric": "translation_mean_mm"}]}]})");
  const std::string md = ReportMarkdown(summary, tables, {});
  EXPECT_EQ(md.find("horizontal row"), std::string::npos) << md;
  EXPECT_NE(md.find("vertical row"), std::string::npos) << md;
  EXPECT_NE(md.find("shared row"), std::string::npos) << md;
}

}  // namespace
}  // namespace ringsim
