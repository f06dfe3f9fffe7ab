// `ringsim detect` end to end: JSON lines on stdout for good input, one error line naming
// file and key with a non-zero exit for bad input, and nothing on stdout then.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/test_util.h"

namespace ringsim {
namespace {

using testing::RunRingsim;

const std::string kSample = "/usr/share/doc/opencv-doc/examples/data/left01.jpg";

class DetectCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("detect_cli");
    camera_ = dir_ + "/camera.yaml";
    std::ofstream(camera_) << "camera: {width: 640, height: 480, fx: 536, fy: 536, cx: 342, "
                              "cy: 235, distortion: [-0.27, 0.02, 0, 0, 0]}\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ + "/" + name) << text;
  }
  // Runs and expects failure with one stderr line containing every string in `needles`.
  void ExpectFailure(const std::string& args, const std::vector<std::string>& needles) {
    const auto r = RunRingsim("detect " + args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_TRUE(r.out.empty()) << "partial output for " << args << ": " << r.out;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    for (const auto& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << n << " in " << r.err;
  }

  std::string dir_, camera_;
};

TEST_F(DetectCliTest, CheckerboardOnSamplePhotoPrintsJsonLines) {
  if (!std::filesystem::exists(kSample)) GTEST_SKIP() << kSample << " missing (opencv-doc)";
  const auto r = RunRingsim("detect --detector checkerboard --camera " + camera_ +
                            " --detector-config " +
                            testing::SourcePath("configs/detectors/checkerboard_9x6.yaml") + " " +
                            kSample + " " + kSample);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j.at("image"), kSample);
    ASSERT_EQ(j.at("detections").size(), 1u);
    const auto& d = j.at("detections")[0];
    EXPECT_EQ(d.at("family"), "checkerboard");
    EXPECT_EQ(d.at("id"), 0);
    EXPECT_EQ(d.at("keypoints").size(), 54u);
    EXPECT_EQ(d.at("keypoints")[0].at("name"), "corner_0_0");
    ASSERT_TRUE(d.at("cam_from_marker").is_object());
    const double z = d.at("cam_from_marker").at("translation_m")[2];
    EXPECT_GT(z, 0.1);  // a 25 mm board photographed from some decimetres
    EXPECT_LT(z, 2.0);
    EXPECT_TRUE(d.contains("time_ms"));
    ++n;
  }
  EXPECT_EQ(n, 2);
}

TEST_F(DetectCliTest, ConfigFileNamesTheDetector) {
  if (!std::filesystem::exists(kSample)) GTEST_SKIP() << kSample << " missing (opencv-doc)";
  // No --detector: configs/detectors/checkerboard_9x6.yaml says `detector: checkerboard`.
  const auto r = RunRingsim("detect --camera " + camera_ + " --detector-config " +
                            testing::SourcePath("configs/detectors/checkerboard_9x6.yaml") + " " +
                            kSample);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("detector"), "checkerboard");
  ASSERT_EQ(j.at("detections").size(), 1u);
  EXPECT_EQ(j.at("detections")[0].at("keypoints").size(), 54u);
}

TEST_F(DetectCliTest, BadInputNamesFileAndKey) {
  const std::string board = " --detector-config " +
                            testing::SourcePath("configs/detectors/checkerboard_9x6.yaml");
  ExpectFailure("--detector checkerboard --camera " + camera_ + " " + dir_ + "/missing.png",
                {"missing.png", "not found"});
  Write("junk.png", "this is not a png");
  ExpectFailure("--detector checkerboard --camera " + camera_ + " " + dir_ + "/junk.png",
                {"junk.png"});
  ExpectFailure("--detector qr --camera " + camera_ + " " + kSample, {"--detector", "qr"});
  Write("bad_camera.yaml", "camera: {width: 640, height: 480, fx: -5, fy: 536, cx: 1, cy: 1}\n");
  ExpectFailure("--detector checkerboard --camera " + dir_ + "/bad_camera.yaml " + kSample,
                {"bad_camera.yaml", "fx"});
  ExpectFailure("--detector checkerboard --camera " + dir_ + "/nope.yaml " + kSample,
                {"nope.yaml"});
  Write("dict.yaml", "dictionary: DICT_9X9_7\n");
  ExpectFailure("--detector aruco --detector-config " + dir_ + "/dict.yaml --camera " + camera_ +
                    " " + kSample,
                {"dict.yaml", "dictionary"});
  Write("pattern.yaml", "inner_corners: [1, 1]\n");
  ExpectFailure("--detector checkerboard --detector-config " + dir_ + "/pattern.yaml --camera " +
                    camera_ + " " + kSample,
                {"pattern.yaml", "inner_corners"});
  Write("decimate.yaml", "quad_decimate: -1\n");
  ExpectFailure("--detector apriltag --detector-config " + dir_ + "/decimate.yaml --camera " +
                    camera_ + " " + kSample,
                {"decimate.yaml", "quad_decimate"});
  Write("unknown.yaml", "quad_decimat: 2\n");
  ExpectFailure("--detector apriltag --detector-config " + dir_ + "/unknown.yaml --camera " +
                    camera_ + " " + kSample,
                {"unknown.yaml", "quad_decimat"});
  ExpectFailure("--detector aruco --size-mm=-4 --camera " + camera_ + " " + kSample,
                {"--size-mm"});
  // A config naming another detector than --detector, and no detector at all.
  ExpectFailure("--detector aruco" + board + " --camera " + camera_ + " " + kSample,
                {"checkerboard_9x6.yaml", "detector", "checkerboard", "aruco"});
  Write("nameless.yaml", "quad_decimate: 1\n");
  ExpectFailure("--detector-config " + dir_ + "/nameless.yaml --camera " + camera_ + " " + kSample,
                {"--detector", "required"});
  Write("misnamed.yaml", "detector: qr\n");
  ExpectFailure("--detector-config " + dir_ + "/misnamed.yaml --camera " + camera_ + " " + kSample,
                {"misnamed.yaml", "detector", "qr"});
  if (std::filesystem::exists(kSample)) {
    Write("small.yaml", "camera: {width: 320, height: 240, fx: 300, fy: 300, cx: 160, cy: 120}\n");
    ExpectFailure("--detector aruco --camera " + dir_ + "/small.yaml " + kSample,
                  {"left01.jpg", "640x480"});
  }
}

}  // namespace
}  // namespace ringsim
