// `ringsim render` end to end: files and labels for good input; for bad input a non-zero
// exit, one line on stderr naming the file, and nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/rng.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using testing::CountFiles;
using testing::MakeTempDir;
using testing::RunRingsim;

int CountLines(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines + (!text.empty() && text.back() != '\n');
}

std::string WriteSmallScene(const std::string& dir) {
  const std::string path = dir + "/small.yaml";
  std::ofstream(path) << "camera: {width: 160, height: 120, fx: 200, fy: 200, cx: 79.5, cy: 59.5,\n"
                         "         distortion: [-0.1, 0.01, 0, 0, 0]}\n"
                         "render: {samples_per_pixel: 4}\n"
                         "markers:\n"
                         "  - family: ring\n"
                         "    id: 0\n"
                         "    size_mm: 90\n"
                         "    cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 0.5]}\n"
                         "background: {reflectance: 0.5, distance_m: 0.8}\n"
                         "seed: 11\n";
  return path;
}

TEST(RenderCli, WritesImagesLabelsAndExr) {
  const std::string dir = MakeTempDir("cli_ok");
  const std::string scene = WriteSmallScene(dir);
  const std::string out = dir + "/out";
  const auto result = RunRingsim("render --scene " + scene + " --out " + out + " --frames 2 --seed 5 --exr --threads 2");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find(out), std::string::npos) << "must say where the files went: " << result.out;
  EXPECT_EQ(CountLines(result.err), 2) << "one progress line per frame: " << result.err;
  // The progress line counts the pixels each refinement re-rendered (a pinhole: no defocus).
  EXPECT_NE(result.err.find(" edge pixels, 0 defocus pixels)"), std::string::npos) << result.err;
  EXPECT_EQ(CountFiles(out), 6);
  for (const char* name : {"000000.png", "000000.json", "000000.exr", "000001.png", "000001.json", "000001.exr"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + name)) << name;
  }
  std::ifstream in(out + "/000001.json");
  std::stringstream text;
  text << in.rdbuf();
  const auto label = nlohmann::json::parse(text.str());
  EXPECT_EQ(label["schema"], "ringsim.frame/1");
  EXPECT_EQ(label["image"], "000001.png");
  EXPECT_EQ(label["seed"].get<uint64_t>(), DeriveSeed(5, 1));  // frame i: DeriveSeed(seed, i)
  EXPECT_EQ(label["markers"][0]["family"], "ring");
  std::filesystem::remove_all(dir);
}

TEST(RenderCli, MissingSceneFileFailsWithOneLineAndNoOutput) {
  const std::string dir = MakeTempDir("cli_missing");
  const std::string out = dir + "/out";
  const std::string scene = dir + "/no_such_scene.yaml";
  const auto result = RunRingsim("render --scene " + scene + " --out " + out);
  EXPECT_NE(result.exit_code, 0);
  EXPECT_EQ(CountLines(result.err), 1) << result.err;
  EXPECT_NE(result.err.find(scene), std::string::npos) << result.err;
  EXPECT_FALSE(std::filesystem::exists(out)) << "no output folder for a failed run";
  std::filesystem::remove_all(dir);
}

TEST(RenderCli, UnwritableOutputFolderFailsWithOneLineAndNoOutput) {
  // Root can write anywhere, so make the folder impossible: a path under a regular file.
  const std::string dir = MakeTempDir("cli_unwritable");
  const std::string scene = WriteSmallScene(dir);
  const std::string blocker = dir + "/plain_file";
  std::ofstream(blocker) << "not a folder\n";
  const std::string out = blocker + "/out";
  const auto result = RunRingsim("render --scene " + scene + " --out " + out);
  EXPECT_NE(result.exit_code, 0);
  EXPECT_EQ(CountLines(result.err), 1) << result.err;
  EXPECT_NE(result.err.find(out), std::string::npos) << result.err;
  EXPECT_EQ(CountFiles(dir), 2) << "only the scene and the blocker";
  std::filesystem::remove_all(dir);
}

TEST(RenderCli, OutDashIsRefusedAndWritesNothing) {
  const std::string dir = MakeTempDir("cli_dash");
  const std::string scene = WriteSmallScene(dir);
  const auto result = RunRingsim("render --scene " + scene + " --out -");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(CountLines(result.err), 1) << result.err;
  EXPECT_NE(result.err.find("--out"), std::string::npos) << result.err;
  EXPECT_TRUE(result.out.empty()) << result.out;
  EXPECT_FALSE(std::filesystem::exists("-")) << "no folder named '-' in the working directory";
  std::filesystem::remove_all(dir);
}

TEST(RenderCli, MalformedSceneNamesFileAndKey) {
  const std::string dir = MakeTempDir("cli_bad_key");
  const std::string scene = dir + "/bad.yaml";
  std::ofstream(scene) << "camera: {width: 160, height: 120, fx: -5, fy: 200}\nmarkers: []\n";
  const auto result = RunRingsim("render --scene " + scene + " --out " + dir + "/out");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_EQ(CountLines(result.err), 1) << result.err;
  EXPECT_NE(result.err.find(scene), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("fx"), std::string::npos) << result.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ringsim
