// One writer per folder: while a sweep runs in a folder, `ringsim merge`, `validate`,
// `export` and `render` into it are refused with a message (rc 2), and the sweep's rows come
// out whole: every frame once, none lost. Also: a merge refuses a shard with a cut last line
// or rows of frames it does not own, and a resume drops such rows and redoes their frames.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <thread>

#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_util.h"
#include "validate/sweep_runner.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

constexpr int64_t kFrames = 120;

FrameProcessor SlowProcessor(int sleep_us) {
  return [sleep_us](int64_t frame) {
    if (sleep_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(sleep_us));
    FrameRow r;
    r.frame = frame;
    r.detector = "alpha";
    r.family = "ring";
    r.group = "g";
    r.seed = static_cast<uint64_t>(frame);
    return std::vector<FrameRow>{r};
  };
}

RunOptions Options(const std::string& dir, Shard shard = {}) {
  RunOptions o;
  o.out_dir = dir;
  o.shard = shard;
  o.threads = 1;
  o.progress = ProgressMode::kNone;
  o.fingerprint = {{"test", "folder_lock"}};
  return o;
}

// Every frame of [0, kFrames) exactly once.
void ExpectWholeSweep(const std::string& dir) {
  std::map<int64_t, int> count;
  for (const FrameRow& r : ReadFramesCsv(FramesCsvPath(dir))) ++count[r.frame];
  EXPECT_EQ(static_cast<int64_t>(count.size()), kFrames);
  for (const auto& [frame, n] : count) EXPECT_EQ(n, 1) << "frame " << frame;
}

TEST(FolderLock, WritersIntoAFolderWhereASweepRunsAreRefusedAndItsRowsStay) {
  const std::string dir = testing::MakeTempDir("lock");
  const std::string running = dir + "/running";
  const std::string shard = dir + "/shard";
  RunFrames(kFrames, [](int) { return SlowProcessor(0); }, Options(shard));
  auto r = testing::RunRingsim("render --scene " + testing::SourcePath("configs/scenes/four_markers.yaml") +
                               " --out " + dir + "/data --frames 1 --exr");
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // kFrames at 100 ms: 12 s, far longer than the commands below take.
    RunFrames(kFrames, [](int) { return SlowProcessor(100000); }, Options(running));
    _exit(0);
  }
  for (int i = 0; i < 2000 && !FileExists(FramesCsvPath(running)); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // a few rows in
  const std::string refused = "another ringsim process is writing to this folder";
  r = testing::RunRingsim("merge " + shard + " --out " + running);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(refused));
  r = testing::RunRingsim("validate --dataset " + dir + "/data --detector ring --out " + running);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(refused));
  r = testing::RunRingsim("render --scene " + testing::SourcePath("configs/scenes/four_markers.yaml") +
                          " --out " + running + " --frames 1");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(refused));
  r = testing::RunRingsim("export --format coco --dataset " + dir + "/data --out " + running);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the sweep did not finish";
  ExpectWholeSweep(running);
  EXPECT_FALSE(FileExists(running + "/summary.json"));  // no merge summary landed there
  // Once the sweep is done, a merge into a new folder works.
  r = testing::RunRingsim("merge " + shard + " --out " + dir + "/merged");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ExpectWholeSweep(dir + "/merged");
}

TEST(FolderLock, ExportsIntoOneFolderAtATimeAndATrailingSlashWorks) {
  const std::string dir = testing::MakeTempDir("export_lock");
  auto r = testing::RunRingsim("render --scene " + testing::SourcePath("configs/scenes/four_markers.yaml") +
                               " --out " + dir + "/data --frames 1 --exr");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    // As an export running into out/ holds it.
    EnsureWritableDirectory(dir + "/out.partial");
    const FolderLock held(dir + "/out.partial");
    r = testing::RunRingsim("export --format coco --dataset " + dir + "/data --out " + dir + "/out");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("another ringsim process is writing to this folder"));
  }
  r = testing::RunRingsim("export --format coco --dataset " + dir + "/data --out " + dir + "/out/");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(FileExists(dir + "/out/annotations.json"));
  EXPECT_FALSE(FileExists(dir + "/out.partial"));
  EXPECT_FALSE(FileExists(dir + "/out/.partial"));
}

TEST(FolderLock, MergeIntoAShardOrAnotherSweepIsRefusedAndWritesNothing) {
  const std::string dir = testing::MakeTempDir("merge_into");
  RunFrames(kFrames, [](int) { return SlowProcessor(0); }, Options(dir + "/a"));
  RunOptions other = Options(dir + "/b");
  other.fingerprint["test"] = "another";
  RunFrames(kFrames, [](int) { return SlowProcessor(0); }, other);
  const std::string before = ReadFileBytes(FramesCsvPath(dir + "/b"));
  EXPECT_THAT(testing::ErrorOf([&] { MergeShardFolders({dir + "/a"}, dir + "/b", nullptr, nullptr); }),
              HasSubstr("holds another sweep"));
  EXPECT_THAT(testing::ErrorOf([&] { MergeShardFolders({dir + "/a"}, dir + "/a", nullptr, nullptr); }),
              HasSubstr("is the shard folder"));
  EXPECT_EQ(ReadFileBytes(FramesCsvPath(dir + "/b")), before);
  // A merge replaces an earlier merge of the same sweep.
  MergeShardFolders({dir + "/a"}, dir + "/m", nullptr, nullptr);
  EXPECT_NO_THROW(MergeShardFolders({dir + "/a"}, dir + "/m", nullptr, nullptr));
}

TEST(FolderLock, ARefusedSweepRunsNoStartHookAndTheFinishHookRunsUnderTheLock) {
  const std::string dir = testing::MakeTempDir("hooks");
  bool started = false, finished = false;
  RunOptions o = Options(dir);
  o.on_start = [&] { started = true; };
  o.on_finish = [&] {
    // Still locked: a second writer is refused from here.
    EXPECT_THAT(testing::ErrorOf([&] { FolderLock again(dir); }), HasSubstr("another ringsim process"));
    finished = true;
  };
  RunFrames(10, [](int) { return SlowProcessor(0); }, o);
  EXPECT_TRUE(started);
  EXPECT_TRUE(finished);
  started = finished = false;
  o.fingerprint["test"] = "another";
  EXPECT_THAT(testing::ErrorOf([&] { RunFrames(10, [](int) { return SlowProcessor(0); }, o); }),
              HasSubstr("holds another sweep"));
  EXPECT_FALSE(started);  // the sweep's lab.json is written there: not for a refused sweep
  EXPECT_FALSE(finished);
}

void AppendLine(const std::string& path, const std::string& line) {
  std::ofstream(path, std::ios::app) << line;
}

TEST(FolderLock, RowsOfFramesAShardDoesNotOwnAreRefusedByMergeAndRedoneByResume) {
  const std::string dir = testing::MakeTempDir("foreign_rows");
  for (const int64_t frame : {int64_t{999}, int64_t{-7}, int64_t{1}}) {
    const std::string shard = dir + "/s" + std::to_string(frame + 10);
    RunFrames(kFrames, [](int) { return SlowProcessor(0); }, Options(shard, {0, 2}));
    std::vector<FrameRow> rows = ReadFramesCsv(FramesCsvPath(shard));
    FrameRow foreign = rows.front();
    foreign.frame = frame;  // 999: past the sweep; -7: before it; 1: shard 1's
    AppendLine(FramesCsvPath(shard), FormatRowLine(foreign));
    EXPECT_THAT(testing::ErrorOf([&] { MergeShardFolders({shard}, dir + "/m" + std::to_string(frame + 10), nullptr, nullptr); }),
                HasSubstr("is not a frame of shard 0/2"));
    const RunCounters s = RunFrames(kFrames, [](int) { return SlowProcessor(0); }, Options(shard, {0, 2}));
    EXPECT_EQ(s.dropped_rows, 1u);
    EXPECT_EQ(s.new_frames, 0);
    EXPECT_EQ(ReadFramesCsv(FramesCsvPath(shard)).size(), static_cast<size_t>(kFrames / 2));
  }
  // A cut last line: merge used to warn and lose the frame (rc 0).
  const std::string cut = dir + "/cut";
  RunFrames(kFrames, [](int) { return SlowProcessor(0); }, Options(cut));
  AppendLine(FramesCsvPath(cut), "3,alpha,0,ring");
  EXPECT_THAT(testing::ErrorOf([&] { MergeShardFolders({cut}, dir + "/mcut", nullptr, nullptr); }),
              HasSubstr("its last line is cut"));
  EXPECT_FALSE(FileExists(dir + "/mcut/frames.csv"));
}

}  // namespace
}  // namespace ringsim
