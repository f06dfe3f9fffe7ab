// A detector that used up its time budget says so in frames.csv (the over_budget
// column), in the summary (frames over budget per detector) and in the report. A real sweep:
// the checkerboard with a budget of 1 us, which its first OpenCV search always exceeds, beside
// the same detector with no budget.
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_util.h"
#include "validate/experiment.h"
#include "validate/frame_rows.h"
#include "validate/pipeline.h"
#include "validate/summary.h"
#include "validate/sweep_runner.h"

namespace ringsim {
namespace {

TEST(OverBudget, SweepRowsSummaryAndReportShowIt) {
  const std::string dir = testing::MakeTempDir("over_budget");
  const std::string config = dir + "/over_budget.yaml";
  WriteFileAtomic(config, "name: over_budget\n"
                          "scene: " + testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml") + "\n"
                          "markers:\n"
                          "  - {family: checkerboard, size_mm: 90}\n"
                          "detectors:\n"
                          "  - {name: checkerboard, label: cb_tiny, options: {time_budget_ms: 0.001}}\n"
                          "  - {name: checkerboard, label: cb_free, options: {time_budget_ms: 0}}\n"
                          "sweep:\n"
                          "  distance_m: [1.0, 1.5]\n"
                          "frames_per_point: 1\n"
                          "seed: 3\n");
  PipelineOptions options;
  options.threads = 1;
  options.progress = ProgressMode::kNone;
  RunExperiment(LoadExperiment(config), dir + "/run", options);

  // frames.csv: the column is the last one, and it is set on the tiny budget's rows only.
  const std::string csv = ReadFileBytes(FramesCsvPath(dir + "/run"));
  const std::string header = csv.substr(0, csv.find('\n'));
  const std::string last = ",over_budget";
  ASSERT_GT(header.size(), last.size());
  EXPECT_EQ(header.substr(header.size() - last.size()), last);
  int tiny = 0, free = 0;
  for (const FrameRow& r : ReadFramesCsv(FramesCsvPath(dir + "/run"))) {
    if (r.detector == "cb_tiny") {
      ++tiny;
      EXPECT_TRUE(r.over_budget) << "frame " << r.frame;
      // The budget stops further searches, not the one under way: the board is still found.
      EXPECT_TRUE(r.detected) << "frame " << r.frame;
    } else {
      ++free;
      EXPECT_FALSE(r.over_budget) << "frame " << r.frame;
    }
  }
  EXPECT_EQ(tiny, 2);
  EXPECT_EQ(free, 2);

  // The summary counts frames over budget, overall and per point, and reads back the same.
  const Summary s = LoadSummaryFile(SummaryPath(dir + "/run"));
  EXPECT_EQ(s.detectors.at("cb_tiny").overall.over_budget, 2);
  EXPECT_EQ(s.detectors.at("cb_free").overall.over_budget, 0);
  for (const SummaryPoint& p : s.detectors.at("cb_tiny").points) EXPECT_EQ(p.stats.over_budget, 1);

  const std::string report = ReadFileBytes(dir + "/run/report.md");
  EXPECT_NE(report.find("Over its time budget"), std::string::npos);
  EXPECT_NE(report.find("cb_tiny on 2 of 2 frames"), std::string::npos) << report;
  EXPECT_EQ(report.find("cb_free on"), std::string::npos);
}

// A folder written before the column existed cannot be resumed or merged into (two row formats
// would mix): reading its frames.csv names the file, the line and what to do.
TEST(OverBudget, FramesCsvOfAnEarlierVersionIsRefusedWithAHint) {
  const std::string header = FramesCsvHeader();
  const std::string suffix = ",over_budget\n";
  ASSERT_EQ(header.substr(header.size() - suffix.size()), suffix);
  const std::string dir = testing::MakeTempDir("over_budget_old");
  const std::string path = dir + "/frames.csv";
  WriteFileAtomic(path, header.substr(0, header.size() - suffix.size()) + "\n");
  try {
    ReadFramesCsv(path);
    FAIL() << "an earlier version's frames.csv was read";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("line 1"), std::string::npos) << what;
    EXPECT_NE(what.find("write to a new folder"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace ringsim
