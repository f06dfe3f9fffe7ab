// Hostile inputs at the writers: each command refuses bad input with one `file:key: message`
// line and exit code 2 before it writes its first byte, so no output folder is left behind
// half written, and a frame's image never lands without its label.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "render/frame_job.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::RunRingsim;

// quickstart.yaml cut to one ring at one point and one frame, with `detectors` replaced, in
// a copy of configs/'s layout (links) so that its relative paths resolve.
std::string SmallExperiment(const std::string& dir, const std::string& detectors) {
  std::string text = ReadFileBytes(testing::SourcePath("configs/experiments/quickstart.yaml"));
  const auto replace = [&text](const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    if (at != std::string::npos) text.replace(at, from.size(), to);
  };
  replace("detectors: [ring, apriltag, aruco, checkerboard]", "detectors: " + detectors);
  replace("  - {family: apriltag, id: 0, size_mm: 90}\n", "");
  replace("  - {family: aruco, id: 1, size_mm: 90}\n", "");
  replace("  - {family: checkerboard, size_mm: 90}\n", "");
  replace("distance_m: [1.0, 2.0, 3.0]", "distance_m: [2.0]");
  replace("yaw_deg: [0, 30]", "yaw_deg: [0]");
  replace("frames_per_point: 2", "frames_per_point: 1");
  fs::create_directories(dir + "/experiments");
  std::error_code ec;
  fs::create_directory_symlink(testing::SourcePath("configs/experiments/scenes"), dir + "/experiments/scenes", ec);
  for (const char* sub : {"cameras", "scenes", "detectors"}) {
    fs::create_directory_symlink(testing::SourcePath(std::string("configs/") + sub), dir + "/" + sub, ec);
  }
  const std::string path = dir + "/experiments/small.yaml";
  WriteFileAtomic(path, text);
  return path;
}

// One rendered frame (ring, 640 x 480, 1 sample per pixel) in `dir`/ds: its label path.
std::string RenderOneFrame(const std::string& dir) {
  const std::string scene = dir + "/scene.yaml";
  WriteFileAtomic(scene, "camera: {preset: " + testing::SourcePath("configs/cameras/jhsm130bs_640x480.yaml") +
                             "}\nrender: {samples_per_pixel: 1}\nmarkers:\n  - {family: ring, id: 0, size_mm: 90,"
                             " cam_from_marker: {rvec_rad: [3.14159265, 0, 0], translation_m: [0, 0, 2]}}\n");
  const auto r = RunRingsim("render --scene " + scene + " --out " + dir + "/ds --frames 1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir + "/ds/000000.json";
}

void ExpectRefusedWithoutOutput(const testing::CommandResult& r, const std::string& message, const std::string& out) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(message));
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_FALSE(fs::exists(out)) << out;
}

// marker_border_bits 2147483647 crashed the sweep (SIGSEGV in OpenCV) after frames.csv and
// sweep.json were written.
TEST(HostileOutput, SweepWithDetectorOptionsPastTheirRangeWritesNothing) {
  const std::string dir = testing::MakeTempDir("hostile_sweep");
  const std::string config = SmallExperiment(dir, "[ring, {name: aruco, options: {marker_border_bits: 2147483647}}]");
  ExpectRefusedWithoutOutput(RunRingsim("sweep --progress none --config " + config + " --out " + dir + "/out"),
                             "marker_border_bits: must be in [1, 8]", dir + "/out");
}

// A label with size_m -3: validate printed no file name and left frames.csv and sweep.json.
TEST(HostileOutput, ValidateOfABadLabelNamesItAndWritesNothing) {
  const std::string dir = testing::MakeTempDir("hostile_validate");
  const std::string label = RenderOneFrame(dir);
  nlohmann::json j = LoadJsonFile(label);
  j["markers"][0]["size_m"] = -3;
  WriteFileAtomic(label, j.dump());
  const auto r = RunRingsim("validate --detector ring --dataset " + dir + "/ds --out " + dir + "/out");
  ExpectRefusedWithoutOutput(r, label + ":markers[0].size_m: must be", dir + "/out");
}

// A label named 99999999999999999999.json: export exited with rc 3 from std::stoi.
TEST(HostileOutput, ExportOfALabelNumberPastItsRangeIsOneLineAndWritesNothing) {
  const std::string dir = testing::MakeTempDir("hostile_export");
  const std::string label = RenderOneFrame(dir);
  fs::rename(label, dir + "/ds/99999999999999999999.json");
  for (const char* format : {"coco", "bop"}) {
    const std::string out = dir + "/out_" + format;
    ExpectRefusedWithoutOutput(RunRingsim(std::string("export --format ") + format + " --dataset " + dir +
                                          "/ds --out " + out),
                               "99999999999999999999.json: frame number above", out);
  }
}

// A merge whose first shard's summary.json is bad left the merged folder's files behind.
TEST(HostileOutput, MergeWithABadShardSummaryWritesNothing) {
  const std::string dir = testing::MakeTempDir("hostile_merge");
  const std::string config = SmallExperiment(dir, "[ring]");
  const auto sweep = RunRingsim("sweep --progress none --config " + config + " --out " + dir + "/shard");
  ASSERT_EQ(sweep.exit_code, 0) << sweep.err;
  WriteFileAtomic(dir + "/shard/summary.json", "{\"detectors\": 5}");
  ExpectRefusedWithoutOutput(RunRingsim("merge " + dir + "/shard --out " + dir + "/merged"),
                             dir + "/shard/summary.json:", dir + "/merged");
}

// A bench manifest whose `shows:` lists a map: rc 3 from yaml-cpp's bad conversion.
TEST(HostileOutput, BenchManifestWithAMapForAFamilyIsOneLine) {
  const std::string dir = testing::MakeTempDir("hostile_manifest");
  RenderOneFrame(dir);
  WriteFileAtomic(dir + "/manifest.yaml", "images:\n  - path: " + dir + "/ds/000000.png\n    shows: [{a: 1}]\n");
  const auto r = RunRingsim("bench --json --detector aruco --manifest " + dir + "/manifest.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(dir + "/manifest.yaml:images[0].shows[0]: expected a marker family name"));
  EXPECT_EQ(r.out, "");
}

// The label is the frame's last file: when it cannot be written (a full disk; here a folder
// of its name), the frame's PNG is removed too, so no image is left without its label.
TEST(HostileOutput, AFrameWhoseLabelCannotBeWrittenLeavesNoImage) {
  const std::string dir = testing::MakeTempDir("hostile_label_write");
  const std::string scene_path = dir + "/scene.yaml";
  WriteFileAtomic(scene_path, "camera: {preset: " + testing::SourcePath("configs/cameras/jhsm130bs_640x480.yaml") +
                                  "}\nrender: {samples_per_pixel: 1}\nmarkers:\n  - {family: ring, id: 0, size_mm: 90,"
                                  " cam_from_marker: {rvec_rad: [3.14159265, 0, 0], translation_m: [0, 0, 2]}}\n");
  const Scene scene = LoadSceneFile(scene_path, "");
  const std::string out = dir + "/out";
  fs::create_directories(out + "/000000.json/in_the_way");
  const FrameInMemory frame = RenderFrameToMemory(scene, 0, 1, FrameJobOptions());
  EXPECT_THAT(testing::ErrorOf([&] { WriteFrameFiles(frame, out, FrameJobOptions()); }), StartsWith(out + "/000000.json"));
  EXPECT_FALSE(fs::exists(out + "/000000.png"));
  // The same frame into a writable folder: both files (the test's own control).
  fs::create_directories(dir + "/ok");
  const FrameJobResult written = WriteFrameFiles(frame, dir + "/ok", FrameJobOptions());
  EXPECT_TRUE(fs::exists(written.image_path));
  EXPECT_TRUE(fs::exists(written.label_path));
}

}  // namespace
}  // namespace ringsim
