// `ringsim sweep --frames-per-point N --detectors LIST`: the overrides that
// run a cut-down experiment file at full size without a copy of it. They change what is run,
// they are recorded (fingerprint, sweep.json, summary.json, report), merge refuses shards
// whose overrides differ, and a bad value is one line naming the flag.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "tests/test_util.h"
#include "validate/experiment.h"
#include "validate/sweep_runner.h"

namespace ringsim {
namespace {

// Two markers at two distances on the 640 x 480 ideal camera: 2 points x 2 markers x 1 frame.
std::string WriteExperiment(const std::string& dir) {
  const std::string path = dir + "/exp.yaml";
  std::ofstream(path) << "name: t\nscene: " + testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml") +
                             "\nmarkers: [{family: ring, id: 0, size_mm: 90}, {family: aruco, id: 1, size_mm: 90}]\n"
                             "detectors: [ring, aruco]\nsweep: {distance_m: [1, 1.5]}\nframes_per_point: 1\n";
  return path;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(SweepOverrides, FramesPerPointChangesTheFrameCountAndTheFingerprint) {
  const std::string path = WriteExperiment(testing::MakeTempDir("ovr_fpp"));
  const Experiment file = LoadExperiment(path);
  ASSERT_EQ(file.frames_per_point, 1);
  ASSERT_EQ(file.NumFrames(), 2 * 2 * 1);
  EXPECT_TRUE(file.overrides.empty());
  for (int64_t n : {1, 3, 10}) {
    ExperimentOverrides o;
    o.frames_per_point = n;
    const Experiment e = LoadExperiment(path, "", o);
    EXPECT_EQ(e.frames_per_point, n);
    EXPECT_EQ(e.NumFrames(), 2 * 2 * n);
    ASSERT_EQ(e.overrides.size(), 1u);
    EXPECT_EQ(e.overrides[0], "--frames-per-point " + std::to_string(n));
    // Even an override equal to the file's value is recorded: the run was not the file alone.
    EXPECT_NE(e.fingerprint, file.fingerprint) << n;
  }
  // No overrides: the fingerprint is the one the file always had (old folders still resume).
  EXPECT_EQ(LoadExperiment(path, "", ExperimentOverrides()).fingerprint, file.fingerprint);
}

TEST(SweepOverrides, DetectorsReplaceTheFileListInEitherSpelling) {
  const std::string path = WriteExperiment(testing::MakeTempDir("ovr_det"));
  ExperimentOverrides comma;
  comma.detectors = "ring,aruco,checkerboard";
  const Experiment a = LoadExperiment(path, "", comma);
  ASSERT_EQ(a.detectors.size(), 3u);
  EXPECT_EQ(a.detectors[0].label, "ring");
  EXPECT_EQ(a.detectors[1].label, "aruco");
  EXPECT_EQ(a.detectors[2].label, "checkerboard");
  ExperimentOverrides yaml;
  yaml.detectors = "[ring, aruco, checkerboard]";
  const Experiment b = LoadExperiment(path, "", yaml);
  EXPECT_EQ(b.overrides, a.overrides);
  EXPECT_EQ(b.fingerprint, a.fingerprint);
  ExperimentOverrides options;
  options.detectors = "[ring, aruco, {name: checkerboard, options: {time_budget_ms: 2000, search_max_side_px: 1024}}]";
  const Experiment c = LoadExperiment(path, "", options);
  ASSERT_EQ(c.detectors.size(), 3u);
  ASSERT_TRUE(c.detectors[2].options.has_value());
  EXPECT_EQ(c.detectors[2].options->Number("time_budget_ms"), 2000);
  ASSERT_EQ(c.overrides.size(), 1u);
  EXPECT_NE(c.overrides[0].find("time_budget_ms"), std::string::npos) << c.overrides[0];
  EXPECT_NE(c.fingerprint, a.fingerprint);
  ExperimentOverrides both = options;
  both.frames_per_point = 4;
  const Experiment d = LoadExperiment(path, "", both);
  ASSERT_EQ(d.overrides.size(), 2u);
  EXPECT_EQ(d.overrides[0], "--frames-per-point 4");
  EXPECT_EQ(d.overrides[1], c.overrides[0]);
}

TEST(SweepOverrides, BadValuesThrowNamingTheFlag) {
  const std::string path = WriteExperiment(testing::MakeTempDir("ovr_bad"));
  const auto expect_error = [&](const ExperimentOverrides& o, const std::string& flag) {
    try {
      LoadExperiment(path, "", o);
      ADD_FAILURE() << "no error for " << flag;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(flag, 0), 0u) << e.what();
    }
  };
  for (int64_t n : {int64_t{0}, int64_t{-3}, int64_t{100001}}) {
    ExperimentOverrides o;
    o.frames_per_point = n;
    expect_error(o, "--frames-per-point: ");
  }
  // "ring,apriltag": the aruco marker's frames (layout separate) would have no detector.
  for (const char* list : {"nosuch", "ring,ring", "ring,apriltag", "[ring", "[]", "[{name: checkerboard, options: {time_budget_ms: -1}}]",
                           "[{name: aruco, options: {no_such_key: 1}}]", "[{config: /no/such/file.yaml}]"}) {
    ExperimentOverrides o;
    o.detectors = list;
    expect_error(o, "--detectors");
  }
}

TEST(SweepOverrides, CliRecordsTheOverridesInSummaryAndReport) {
  const std::string dir = testing::MakeTempDir("ovr_cli");
  const std::string path = WriteExperiment(dir);
  const auto r = testing::RunRingsim("sweep --config " + path + " --out " + dir + "/o --threads 1 --progress none" +
                                     " --frames-per-point 2 --detectors aruco,ring_paper");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = LoadJsonFile(SummaryPath(dir + "/o"));
  EXPECT_EQ(summary["frames"], 2 * 2 * 2);
  EXPECT_EQ(summary["planned_frames"], 2 * 2 * 2);
  ASSERT_TRUE(summary.contains("overrides"));
  EXPECT_EQ(summary["overrides"], nlohmann::json({"--frames-per-point 2", "--detectors [aruco, ring_paper]"}));
  EXPECT_TRUE(summary["detectors"].contains("ring_paper"));
  EXPECT_FALSE(summary["detectors"].contains("ring"));
  const std::string report = ReadText(dir + "/o/report.md");
  EXPECT_NE(report.find("Not the experiment file as written"), std::string::npos);
  EXPECT_NE(report.find("--frames-per-point 2"), std::string::npos);
  EXPECT_EQ(LoadJsonFile(ManifestPath(dir + "/o"))["fingerprint"]["overrides"], summary["overrides"]);
}

TEST(SweepOverrides, MergeRefusesShardsWhoseOverridesDiffer) {
  const std::string dir = testing::MakeTempDir("ovr_merge");
  const std::string path = WriteExperiment(dir);
  const std::string sweep = "sweep --config " + path + " --threads 1 --progress none";
  auto r = testing::RunRingsim(sweep + " --frames-per-point 2 --shard 0/2 --out " + dir + "/s0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = testing::RunRingsim(sweep + " --frames-per-point 2 --shard 1/2 --out " + dir + "/s1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = testing::RunRingsim(sweep + " --shard 1/2 --out " + dir + "/file1");  // the file as written
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = testing::RunRingsim(sweep + " --frames-per-point 3 --shard 1/2 --out " + dir + "/three1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* other : {"/file1", "/three1"}) {
    r = testing::RunRingsim("merge " + dir + "/s0 " + dir + other + " --out " + dir + "/bad");
    EXPECT_NE(r.exit_code, 0) << other;
    EXPECT_NE(r.err.find("overrides"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(FileExists(dir + "/bad/summary.json")) << other;
  }
  r = testing::RunRingsim("merge " + dir + "/s0 " + dir + "/s1 --out " + dir + "/merged");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json merged = LoadJsonFile(SummaryPath(dir + "/merged"));
  EXPECT_EQ(merged["frames"], 2 * 2 * 2);
  EXPECT_EQ(merged["overrides"], nlohmann::json({"--frames-per-point 2"}));
  EXPECT_NE(ReadText(dir + "/merged/report.md").find("--frames-per-point 2"), std::string::npos);
}

TEST(SweepOverrides, CliBadValuesAreOneLineNamingTheFlag) {
  const std::string dir = testing::MakeTempDir("ovr_cli_bad");
  const std::string path = WriteExperiment(dir);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--frames-per-point 0", "--frames-per-point"},     {"--frames-per-point abc", "--frames-per-point"},
      {"--frames-per-point 2x", "--frames-per-point"},    {"--frames-per-point 1e9", "--frames-per-point"},
      {"--frames-per-point 999999", "--frames-per-point"}, {"--detectors nosuch", "--detectors"},
      {"--detectors \"\"", "--detectors"},                {"--detectors '[ring'", "--detectors"},
      {"--detectors '[{name: checkerboard, options: {search_max_side_px: 10}}]'", "--detectors"}};
  for (const auto& [flags, flag] : cases) {
    const std::string out = dir + "/o";
    const auto r = testing::RunRingsim("sweep --config " + path + " --out " + out + " --threads 1 " + flags);
    EXPECT_NE(r.exit_code, 0) << flags;
    EXPECT_NE(r.err.find(flag), std::string::npos) << flags << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << flags << ": " << r.err;
    EXPECT_FALSE(FileExists(out)) << flags << ": output written for a bad override";
  }
}

}  // namespace
}  // namespace ringsim
