// The typed data between render/ and validate/ (FrameTruth, PaperMetricValue,
// the frame plan's camera index) changed no byte a sweep writes. Two small sweeps run here in
// process and their labels, frames.csv, summary.json, report.md and report.html are compared
// with the files main's binary wrote before the change (tests/golden/typed_io/README.md says
// how they were made). Detector times are the one thing that differs between runs: both sides
// set frames.csv's time_ms to 0 and rebuild the summary and report from those rows, as
// `ringsim merge` does.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "tests/test_util.h"
#include "validate/experiment.h"
#include "validate/pipeline.h"
#include "validate/sweep_runner.h"

namespace ringsim {
namespace {

namespace fs = std::filesystem;

// Paths are absolute in the files (the experiment, scene and arm files); the golden files
// hold "@SRC@" for the source folder.
std::string Normalised(std::string text) {
  const std::string source = testing::SourcePath("");
  const std::string root = source.back() == '/' ? source.substr(0, source.size() - 1) : source;
  for (size_t at = text.find(root); at != std::string::npos; at = text.find(root, at)) {
    text.replace(at, root.size(), "@SRC@");
    at += 5;
  }
  return text;
}

// EXPECTs the two texts equal, naming the first line that differs.
void ExpectSameText(const std::string& expected, const std::string& actual, const std::string& what) {
  if (expected == actual) return;
  size_t line = 1, i = 0;
  while (i < expected.size() && i < actual.size() && expected[i] == actual[i]) line += expected[i++] == '\n';
  auto line_at = [](const std::string& s, size_t pos) {
    const size_t begin = s.rfind('\n', pos == 0 ? 0 : pos - 1);
    const size_t start = begin == std::string::npos ? 0 : begin + 1;
    return s.substr(start, s.find('\n', start) - start);
  };
  ADD_FAILURE() << what << " differs from main's at line " << line << ":\n  main: "
                << line_at(expected, i) << "\n  now:  " << line_at(actual, i);
}

void ExpectSweepMatchesGolden(const std::string& name) {
  const std::string golden = testing::SourcePath("tests/golden/typed_io/expected/" + name);
  const Experiment e = LoadExperiment(testing::SourcePath("tests/golden/typed_io/" + name + ".yaml"));
  const std::string dir = testing::MakeTempDir("typed_io_" + name);
  PipelineOptions options;
  options.threads = 2;
  options.progress = ProgressMode::kNone;
  RunExperiment(e, dir + "/run", options);

  // Step 1. The labels, byte for byte.
  int labels = 0;
  for (const auto& entry : fs::directory_iterator(golden + "/labels")) {
    const std::string file = entry.path().filename().string();
    ExpectSameText(ReadFileBytes(entry.path().string()),
                   Normalised(ReadFileBytes(dir + "/run/images/" + file)), "label " + file);
    ++labels;
  }
  EXPECT_EQ(labels, e.NumFrames());

  // Step 2. Rows without their times, then the summary and report of those rows, as the
  // golden files were made (`ringsim merge` of the zeroed folder).
  const std::string zeroed = dir + "/zeroed";
  fs::create_directories(zeroed);
  std::string csv = FramesCsvHeader();
  for (FrameRow row : ReadFramesCsv(FramesCsvPath(dir + "/run"))) {
    if (!std::isnan(row.time_ms)) row.time_ms = 0;
    csv += FormatRowLine(row);
  }
  WriteFileAtomic(FramesCsvPath(zeroed), csv);
  fs::copy_file(ManifestPath(dir + "/run"), ManifestPath(zeroed));
  const std::string merged = dir + "/merged";
  MergeShardFolders({zeroed}, merged, nullptr, nullptr);
  if (FileExists(dir + "/run/lab.json")) fs::copy_file(dir + "/run/lab.json", merged + "/lab.json");
  const SummaryInfo info{e.name, e.file, e.seed, e.NumFrames(), e.overrides};
  FinishOutput(merged, info, /*write_report=*/true, e.file);
  for (const char* file : {"frames.csv", "summary.json", "report.md", "report.html"}) {
    ExpectSameText(ReadFileBytes(golden + "/" + file), Normalised(ReadFileBytes(merged + "/" + file)), file);
  }
}

// A physical camera (optics, sensor), the arm, two markers on one board, a lab source and
// an error budget: camera_physics, arm, lab and open/close poses in the labels; relative,
// arm and error-budget sections in the summary.
TEST(TypedIoGolden, PhysicalArmSweepWritesWhatMainWrote) { ExpectSweepMatchesGolden("physical_arm"); }

// The ideal camera, a camera axis of two presets and all four families.
TEST(TypedIoGolden, IdealCameraAxisSweepWritesWhatMainWrote) { ExpectSweepMatchesGolden("ideal_cameras"); }

}  // namespace
}  // namespace ringsim
