// `ringsim validate` and `ringsim merge` end to end on a small rendered dataset: the merge of
// two validate shards gives the summary of one unsharded run (all but timings).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "core/file_io.h"
#include "core/json_io.h"
#include "tests/test_util.h"
#include "validate/sweep_runner.h"

namespace ringsim {
namespace {

nlohmann::json WithoutTimings(nlohmann::json j) {
  if (j.is_object()) {
    j.erase("time_ms");
    for (auto& [k, v] : j.items()) v = WithoutTimings(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = WithoutTimings(v);
  }
  return j;
}

TEST(ValidateCli, ShardedValidateMergesToUnshardedSummary) {
  const std::string dir = testing::MakeTempDir("vcli");
  const std::string data = dir + "/data";
  auto r = testing::RunRingsim("render --scene " + testing::SourcePath("configs/scenes/four_markers.yaml") +
                               " --out " + data + " --frames 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string detectors = " --detector ring,apriltag,aruco,checkerboard --threads 1";
  r = testing::RunRingsim("validate --dataset " + data + detectors + " --out " + dir + "/all");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int k = 0; k < 2; ++k) {
    r = testing::RunRingsim("validate --dataset " + data + detectors + " --shard " + std::to_string(k) +
                            "/2 --out " + dir + "/s" + std::to_string(k));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  r = testing::RunRingsim("merge " + dir + "/s0 " + dir + "/s1 --out " + dir + "/merged");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json all = LoadJsonFile(SummaryPath(dir + "/all"));
  const nlohmann::json merged = LoadJsonFile(SummaryPath(dir + "/merged"));
  EXPECT_EQ(all["frames"], 3);
  EXPECT_EQ(all["detectors"].size(), 4u);
  // Every marker of the dataset is found in these clean renders (four families, 2 m).
  for (const auto& [name, d] : all["detectors"].items()) {
    EXPECT_EQ(d["overall"]["detection_rate"], 1.0) << name;
  }
  EXPECT_EQ(WithoutTimings(all["detectors"]).dump(), WithoutTimings(merged["detectors"]).dump());
  EXPECT_TRUE(FileExists(dir + "/all/report.md"));
  EXPECT_TRUE(FileExists(dir + "/all/report.html"));
}

TEST(ValidateCli, BadArgumentsFailWithOneLine) {
  const std::string dir = testing::MakeTempDir("vcli_bad");
  auto r = testing::RunRingsim("validate --dataset " + dir + "/none --detector ring --out " + dir + "/o");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(dir + "/none"), std::string::npos) << r.err;
  r = testing::RunRingsim("sweep --config " + testing::SourcePath("configs/experiments/quickstart.yaml") +
                          " --out " + dir + "/o --shard 3/3");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--shard"), std::string::npos) << r.err;
  r = testing::RunRingsim("merge " + dir + "/missing --out " + dir + "/m");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("sweep.json"), std::string::npos) << r.err;
}

// A bad label mid-dataset failed after frames.csv and sweep.json were
// written. Every label and image is checked first; the folder stays empty.
TEST(ValidateCli, BadLabelLeavesNoOutput) {
  const std::string dir = testing::MakeTempDir("vcli_label");
  const std::string data = dir + "/data";
  auto r = testing::RunRingsim("render --scene " + testing::SourcePath("configs/scenes/default.yaml") +
                               " --out " + data + " --frames 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json label = LoadJsonFile(data + "/000001.json");
  label["camera"]["distortion"] = {0, "x", 0, 0, 0};
  std::ofstream(data + "/000001.json") << label.dump();
  r = testing::RunRingsim("validate --dataset " + data + " --detector ring --threads 1 --out " + dir + "/o");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("000001.json:camera.distortion[1]"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(FileExists(dir + "/o/frames.csv"));
  EXPECT_FALSE(FileExists(dir + "/o/sweep.json"));
}

}  // namespace
}  // namespace ringsim
