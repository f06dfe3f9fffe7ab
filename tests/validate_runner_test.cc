// Sharding, merging and resuming of sweeps (validate/sweep_runner.h) on a synthetic frame
// processor: no rendering, so the properties are checked on hundreds of frames in a second.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <thread>

#include "core/error.h"
#include "core/file_io.h"
#include "core/rng.h"
#include "tests/test_util.h"
#include "validate/summary.h"
#include "validate/sweep_runner.h"

namespace ringsim {
namespace {

constexpr int64_t kFrames = 240;
constexpr uint64_t kSeed = 42;

// Frame i: two detectors, one truth marker; errors drawn from DeriveSeed(kSeed, i) only, so a
// frame's rows do not depend on which shard or worker computes them. time_ms is real wall time.
FrameProcessor SyntheticProcessor(int sleep_us) {
  return [sleep_us](int64_t frame) {
    const auto t0 = std::chrono::steady_clock::now();
    if (sleep_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(sleep_us));
    Rng rng(DeriveSeed(kSeed, static_cast<uint64_t>(frame)));
    std::vector<FrameRow> rows;
    for (const char* detector : {"alpha", "beta"}) {
      FrameRow r;
      r.frame = frame;
      r.detector = detector;
      r.marker = 0;
      r.family = "ring";
      r.id = 0;
      r.sweep.point = static_cast<int>(frame / 8);
      r.sweep.distance_m = 1.0 + 0.25 * r.sweep.point;
      r.group = "p" + std::to_string(r.sweep.point);
      r.seed = DeriveSeed(kSeed, frame);
      r.truth = Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0, 0, r.sweep.distance_m));
      r.detected = rng.Uniform() < 0.9;
      r.false_positives = rng.Uniform() < 0.05 ? 1 : 0;
      if (r.detected) {
        r.has_pose = true;
        r.estimate = Rigid3d(r.truth.rotation, r.truth.translation + Eigen::Vector3d(rng.Normal(0, 1e-3),
                                                                                     rng.Normal(0, 1e-3),
                                                                                     rng.Normal(2e-3, 3e-3)));
        r.error = ComputePoseError(r.estimate, r.truth);
        r.keypoint_error_px = std::abs(rng.Normal(0, 0.2));
      }
      r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      rows.push_back(r);
    }
    return rows;
  };
}

RunOptions Options(const std::string& dir, Shard shard = {}) {
  RunOptions o;
  o.out_dir = dir;
  o.shard = shard;
  o.threads = 2;
  o.progress = ProgressMode::kNone;
  o.fingerprint = {{"test", "synthetic"}, {"seed", kSeed}};
  return o;
}

// Removes every "time_ms" key: the only figures allowed to differ between runs.
nlohmann::json WithoutTimings(nlohmann::json j) {
  if (j.is_object()) {
    j.erase("time_ms");
    for (auto& [k, v] : j.items()) v = WithoutTimings(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = WithoutTimings(v);
  }
  return j;
}

nlohmann::json SummaryOf(const std::string& dir) {
  return SummaryToJson(ComputeSummary(ReadFramesCsv(FramesCsvPath(dir)), SummaryInfo{"synthetic", "", kSeed, kFrames, {}}));
}

TEST(Runner, ShardsPartitionTheFrames) {
  std::set<int64_t> all;
  for (int k = 0; k < 3; ++k) {
    const std::string dir = testing::MakeTempDir("shard" + std::to_string(k));
    const RunCounters s = RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(dir, {k, 3}));
    EXPECT_EQ(s.new_frames, kFrames / 3);
    for (const auto& r : ReadFramesCsv(FramesCsvPath(dir))) {
      EXPECT_EQ(r.frame % 3, k);
      all.insert(r.frame);
    }
  }
  EXPECT_EQ(static_cast<int64_t>(all.size()), kFrames);
}

TEST(Runner, MergeOfShardsEqualsUnshardedSummary) {
  const std::string single = testing::MakeTempDir("single");
  RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(single));
  std::vector<std::string> shards;
  for (int k = 0; k < 4; ++k) {
    shards.push_back(testing::MakeTempDir("s" + std::to_string(k)));
    RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(shards.back(), {k, 4}));
  }
  const std::string merged = testing::MakeTempDir("merged");
  std::vector<std::string> warnings;
  MergeShardFolders(shards, merged, nullptr, &warnings);
  EXPECT_TRUE(warnings.empty());
  const nlohmann::json a = SummaryOf(single), b = SummaryOf(merged);
  EXPECT_EQ(a["rows"], 2 * kFrames);
  EXPECT_EQ(WithoutTimings(a).dump(), WithoutTimings(b).dump());
  // Timings are real measurements; they are in the summary but not compared.
  EXPECT_TRUE(a["detectors"]["alpha"]["overall"].contains("time_ms"));
}

TEST(Runner, MergeRefusesAnotherSweepAndMissingShardsWarn) {
  const std::string a = testing::MakeTempDir("ma"), b = testing::MakeTempDir("mb");
  RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(a, {0, 2}));
  RunOptions other = Options(b, {1, 2});
  other.fingerprint["seed"] = 43;
  RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, other);
  EXPECT_THROW(MergeShardFolders({a, b}, testing::MakeTempDir("mc"), nullptr, nullptr), Error);
  std::vector<std::string> warnings;
  MergeShardFolders({a}, testing::MakeTempDir("md"), nullptr, &warnings);
  EXPECT_EQ(warnings.size(), 1u);
}

TEST(Runner, RestartIntoAnotherSweepIsRefused) {
  const std::string dir = testing::MakeTempDir("refuse");
  RunFrames(10, [](int) { return SyntheticProcessor(0); }, Options(dir));
  RunOptions other = Options(dir);
  other.fingerprint["seed"] = 7;
  EXPECT_THROW(RunFrames(10, [](int) { return SyntheticProcessor(0); }, other), Error);
}

TEST(Runner, CutLastLineIsTruncatedOnRestart) {
  const std::string dir = testing::MakeTempDir("cut");
  RunOptions o = Options(dir);
  o.stop_after_frames = 30;
  RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, o);
  {
    std::ofstream out(FramesCsvPath(dir), std::ios::app);
    out << "999,alpha,0,ring,0,p1,12";  // a write cut short by a kill
  }
  const RunCounters s = RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(dir));
  EXPECT_GT(s.truncated_bytes, 0u);
  EXPECT_EQ(s.resumed_frames, 30);
  EXPECT_EQ(SummaryOf(dir)["rows"], 2 * kFrames);
}

TEST(Runner, ResumeAfterKillLosesNothingAndDuplicatesNothing) {
  const std::string dir = testing::MakeTempDir("kill");
  const std::string reference = testing::MakeTempDir("kill_ref");
  RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(reference));
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // 240 frames at 2 ms on two workers: ~0.25 s, killed long before the end.
    RunFrames(kFrames, [](int) { return SyntheticProcessor(2000); }, Options(dir));
    _exit(0);
  }
  // Wait for some frames, then kill -9 mid-way.
  int64_t lines = 0;
  for (int i = 0; i < 2000 && lines < 40; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::ifstream in(FramesCsvPath(dir));
    lines = 0;
    std::string l;
    while (std::getline(in, l)) ++lines;
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child sweep finished before it was killed";
  const RunCounters s = RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(dir));
  EXPECT_GT(s.resumed_frames, 0);
  EXPECT_LT(s.resumed_frames, kFrames);
  EXPECT_EQ(s.resumed_frames + s.new_frames, kFrames);
  std::map<std::tuple<int64_t, std::string, int>, int> count;
  for (const auto& r : ReadFramesCsv(FramesCsvPath(dir))) ++count[{r.frame, r.detector, r.marker}];
  EXPECT_EQ(static_cast<int64_t>(count.size()), 2 * kFrames);
  for (const auto& [key, n] : count) EXPECT_EQ(n, 1) << "frame " << std::get<0>(key) << " duplicated";
  EXPECT_EQ(WithoutTimings(SummaryOf(dir)).dump(), WithoutTimings(SummaryOf(reference)).dump());
}

// A record cut at a line boundary (here: its last row deleted, as a short
// write could leave it) used to count its frame as done, and the missing row was never
// written. The frame must be redone; a row deleted mid-file is caught the same way.
TEST(Runner, FrameRecordCutAtALineBoundaryIsRedone) {
  for (const bool middle : {false, true}) {
    const std::string dir = testing::MakeTempDir("cut_record");
    RunOptions o = Options(dir);
    o.stop_after_frames = 36;
    RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, o);
    std::vector<std::string> lines;
    {
      std::ifstream in(FramesCsvPath(dir));
      for (std::string l; std::getline(in, l);) lines.push_back(l);
    }
    ASSERT_EQ(lines.size(), 1u + 2 * 36);
    lines.erase(middle ? lines.begin() + 20 : lines.end() - 1);
    {
      std::ofstream out(FramesCsvPath(dir), std::ios::trunc);
      for (const auto& l : lines) out << l << "\n";
    }
    const RunCounters s = RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(dir));
    EXPECT_EQ(s.resumed_frames, 35) << middle;
    EXPECT_EQ(s.dropped_rows, 1u) << middle;
    std::map<std::tuple<int64_t, std::string, int>, int> count;
    for (const auto& r : ReadFramesCsv(FramesCsvPath(dir))) ++count[{r.frame, r.detector, r.marker}];
    EXPECT_EQ(static_cast<int64_t>(count.size()), 2 * kFrames) << middle;
    for (const auto& [key, n] : count) EXPECT_EQ(n, 1) << "frame " << std::get<0>(key);
  }
}

// A write cut short by the disk (here RLIMIT_FSIZE: EFBIG) leaves no part of
// the frame behind and the error names the real cause (it showed a stale errno).
TEST(Runner, ShortWriteLeavesNoPartialRecordAndNamesTheCause) {
  const std::string dir = testing::MakeTempDir("short_write");
  const std::string message_file = dir + "/../short_write_message.txt";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{20000, RLIM_INFINITY};
    setrlimit(RLIMIT_FSIZE, &limit);
    try {
      RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(dir));
    } catch (const Error& e) {
      std::ofstream(message_file) << e.what();
      _exit(2);
    }
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 2) << "the sweep did not fail on the file size limit";
  std::ifstream in(message_file);
  const std::string message((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(message.find("File too large"), std::string::npos) << message;
  size_t tail = 99;
  const auto rows = ReadFramesCsv(FramesCsvPath(dir), &tail);
  EXPECT_EQ(tail, 0u);
  EXPECT_GT(rows.size(), 0u);
  EXPECT_EQ(WholeFrames(rows).size() * 2, rows.size());  // every frame there is whole
  const RunCounters s = RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(dir));
  EXPECT_EQ(s.dropped_rows, 0u);
  EXPECT_EQ(s.resumed_frames + s.new_frames, kFrames);
  EXPECT_EQ(SummaryOf(dir)["rows"], 2 * kFrames);
}

// Two sweeps into one folder both ran and wrote every row twice.
TEST(Runner, SecondWriterOfAFolderIsRefused) {
  const std::string dir = testing::MakeTempDir("locked");
  {
    const FolderLock held(dir);  // as a running sweep holds it (flock: per open file)
    EXPECT_THAT(testing::ErrorOf([&] { RunFrames(10, [](int) { return SyntheticProcessor(0); }, Options(dir)); }),
                ::testing::HasSubstr("another ringsim process is writing to this folder"));
  }
  EXPECT_EQ(RunFrames(10, [](int) { return SyntheticProcessor(0); }, Options(dir)).new_frames, 10);
}

TEST(Runner, MergeRefusesAShardWithACutRecord) {
  const std::string a = testing::MakeTempDir("cut_a");
  RunFrames(kFrames, [](int) { return SyntheticProcessor(0); }, Options(a));
  std::vector<std::string> lines;
  {
    std::ifstream in(FramesCsvPath(a));
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  lines.pop_back();
  {
    std::ofstream out(FramesCsvPath(a), std::ios::trunc);
    for (const auto& l : lines) out << l << "\n";
  }
  EXPECT_THAT(testing::ErrorOf([&] { MergeShardFolders({a}, testing::MakeTempDir("cut_m"), nullptr, nullptr); }),
              ::testing::HasSubstr("its record is cut"));
}

TEST(Runner, ParseShard) {
  EXPECT_EQ(ParseShard("2/5").index, 2);
  EXPECT_EQ(ParseShard("2/5").count, 5);
  EXPECT_THROW(ParseShard("5/5"), Error);
  EXPECT_THROW(ParseShard("1"), Error);
  EXPECT_THROW(ParseShard("a/3"), Error);
  EXPECT_THROW(ParseShard("-1/3"), Error);
}

TEST(Runner, RowLineRoundTripIsExact) {
  for (const auto& row : SyntheticProcessor(0)(17)) {
    const FrameRow back = ParseRowLine(FormatRowLine(row), "x", 1);
    EXPECT_EQ(FormatRowLine(back), FormatRowLine(row));
  }
  EXPECT_THROW(ParseRowLine("1,2,3", "frames.csv", 4), Error);
}

}  // namespace
}  // namespace ringsim
