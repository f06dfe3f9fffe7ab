// The typed Summary (validate/summary.h) and its file edge: Summary -> JSON -> Summary is the
// identity, every published summary.json (docs/results) reads and re-serialises to its own
// bytes, and a malformed file is refused with its key named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_util.h"
#include "validate/summary.h"

namespace ringsim {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> PublishedSummaries() {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(testing::SourcePath("docs/results"))) {
    if (entry.path().filename() == "summary.json") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Summary, PublishedFilesReadAndWriteTheirOwnBytes) {
  const std::vector<std::string> files = PublishedSummaries();
  ASSERT_GE(files.size(), 10u);  // docs/results holds the paper's experiments
  bool saw_budget = false, saw_shapes = false, saw_relative = false;
  for (const std::string& file : files) {
    const std::string bytes = ReadFileBytes(file);
    const Summary s = SummaryFromJson(nlohmann::json::parse(bytes), file);
    EXPECT_EQ(SummaryJsonText(s), bytes) << file;
    // And the typed value survives its own JSON.
    EXPECT_TRUE(SummaryFromJson(SummaryToJson(s), file) == s) << file;
    saw_budget |= s.error_budget.has_value();
    for (const auto& [name, d] : s.detectors) {
      saw_shapes |= d.overall.ring_shapes.has_value();
      saw_relative |= d.overall.relative.n > 0;
    }
  }
  // The files cover every optional section.
  EXPECT_TRUE(saw_budget);
  EXPECT_TRUE(saw_shapes);
  EXPECT_TRUE(saw_relative);
}

// One row of a synthetic sweep: a ring at `distance_m` with a pose error of `err_mm` along z.
FrameRow Row(int64_t frame, const std::string& detector, int point, double distance_m, double err_mm) {
  FrameRow r;
  r.frame = frame;
  r.detector = detector;
  r.family = detector;
  r.marker = 0;
  r.id = 0;
  r.group = "g" + std::to_string(point);
  r.sweep.point = point;
  r.sweep.distance_m = distance_m;
  r.detected = r.has_pose = true;
  r.truth.translation = Eigen::Vector3d(0, 0, distance_m);
  r.estimate.translation = Eigen::Vector3d(0, 0, distance_m + err_mm * 1e-3);
  r.has_arm = true;
  r.arm = r.truth;
  r.error = ComputePoseError(r.estimate, r.truth);
  r.time_ms = 1.5 * (frame + 1);
  r.keypoint_error_px = 0.1 * (frame + 1);
  for (int k = 0; k < 5; ++k) {
    r.ring_h[k] = 1.9 + 0.01 * k;
    r.ring_delta_phi_deg[k] = 0.5 + k;
    r.ring_u_over_v[k] = 1.1 + 0.1 * k;
  }
  return r;
}

std::vector<FrameRow> SyntheticRows() {
  std::vector<FrameRow> rows;
  for (int64_t f = 0; f < 6; ++f) {
    const int point = static_cast<int>(f % 2);
    rows.push_back(Row(f, "ring", point, 1.0 + point, 0.2 * f));
    FrameRow miss = Row(f, "aruco", point, 1.0 + point, 0);
    miss.detected = miss.has_pose = false;
    miss.ring_h.fill(NAN);
    miss.ring_delta_phi_deg.fill(NAN);
    miss.ring_u_over_v.fill(NAN);
    rows.push_back(miss);
  }
  return rows;
}

TEST(Summary, TypedValueRoundTripsThroughJson) {
  const Summary s = ComputeSummary(SyntheticRows(), SummaryInfo{"synthetic", "x.yaml", 7, 6, {}});
  ASSERT_EQ(s.detectors.size(), 2u);
  ASSERT_TRUE(s.detectors.at("ring").overall.ring_shapes.has_value());
  EXPECT_GT(s.detectors.at("ring").overall.relative.n, 0);
  EXPECT_TRUE(std::isnan(s.detectors.at("aruco").overall.translation_mm.mean));  // NaN -> null -> NaN
  const nlohmann::json j = SummaryToJson(s);
  const Summary back = SummaryFromJson(j, "summary.json");
  EXPECT_TRUE(back == s);
  EXPECT_EQ(SummaryJsonText(back), SummaryJsonText(s));
  // The comparison sees a changed field (so the round trip above can fail).
  Summary changed = back;
  changed.detectors.at("ring").points[1].stats.arm.rotation_deg.p95 += 1e-9;
  EXPECT_FALSE(changed == s);
  changed = back;
  changed.detectors.at("ring").points[0].values.yaw_deg = 0;
  EXPECT_FALSE(changed == s);
  changed = back;
  changed.detectors.at("ring").overall.ring_shapes.reset();
  EXPECT_FALSE(changed == s);
}

TEST(Summary, MalformedFilesNameTheKey) {
  const Summary s = ComputeSummary(SyntheticRows(), SummaryInfo{"synthetic", "", 7, 6, {}});
  const nlohmann::json good = SummaryToJson(s);
  auto message = [](const nlohmann::json& j) {
    try {
      SummaryFromJson(j, "s.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  nlohmann::json j = good;
  j["detectors"]["ring"]["points"][1]["translation_mm"].erase("mean");
  EXPECT_NE(message(j).find("s.json"), std::string::npos) << message(j);
  EXPECT_NE(message(j).find("detectors.ring.points[1].translation_mm.mean"), std::string::npos) << message(j);
  j = good;
  j["detectors"]["aruco"]["overall"]["frames"] = "six";
  EXPECT_NE(message(j).find("detectors.aruco.overall.frames"), std::string::npos) << message(j);
  j = good;
  j["detectors"]["ring"]["points"][0]["values"]["speed"] = 1.0;
  EXPECT_NE(message(j).find("values.speed"), std::string::npos) << message(j);
  j = good;
  j["schema"] = "ringsim.summary/0";
  EXPECT_NE(message(j).find("schema"), std::string::npos) << message(j);
}

// Each struct's one field list drives ==, the writer and the reader: a change to a field of
// any kind (top level, a bucket's nested spread, a ring-shape bin, the budget's conditions,
// sources, intervals and totals) makes the summaries differ and survives its own JSON.
TEST(Summary, EveryKindOfFieldIsComparedWrittenAndRead) {
  const Summary s = LoadSummaryFile(testing::SourcePath("docs/results/error_budget/summary.json"));
  ASSERT_TRUE(s.error_budget.has_value());
  ASSERT_TRUE(s.detectors.at("ring").overall.ring_shapes.has_value());
  const std::vector<std::pair<std::string, std::function<void(Summary*)>>> changes = {
      {"seed", [](Summary* c) { c->seed += 1; }},
      {"overrides", [](Summary* c) { c->overrides.push_back("--frames-per-point 2"); }},
      {"source", [](Summary* c) { c->detectors.at("ring").source = "file: x.jsonl"; }},
      {"mean_abs", [](Summary* c) { c->detectors.at("ring").overall.translation_axes_mm.mean_abs.y() += 1; }},
      {"relative.n", [](Summary* c) { c->detectors.at("ring").points[0].stats.relative.n += 1; }},
      {"bin n", [](Summary* c) { c->detectors.at("ring").overall.ring_shapes->delta_phi_by_u_over_v[0].n += 1; }},
      {"rule", [](Summary* c) { c->detectors.at("ring").overall.ring_shapes->rule_fraction += 0.5; }},
      {"group", [](Summary* c) { c->detectors.at("ring").points[1].group += "x"; }},
      {"flips", [](Summary* c) { c->error_budget->detectors.at("ring").conditions.at("lab").flips += 1; }},
      {"alone_pairs", [](Summary* c) { c->error_budget->detectors.at("ring").sources[0].translation_mm.alone_pairs += 1; }},
      {"interaction", [](Summary* c) { c->error_budget->detectors.at("ring").total_rotation_deg.interaction += 1; }},
      {"reference", [](Summary* c) { c->error_budget->reference = "truth"; }},
  };
  for (const auto& [what, change] : changes) {
    Summary changed = s;
    change(&changed);
    EXPECT_FALSE(changed == s) << what;
    EXPECT_TRUE(SummaryFromJson(SummaryToJson(changed), "s.json") == changed) << what;
  }
}

}  // namespace
}  // namespace ringsim
