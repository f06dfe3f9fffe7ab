// `ringsim bench` end to end on small frames: every detector through the registry finds its
// own marker on every frame, detector configs reach both the detector and what the frames
// show, the sensor noise is there and scales with the gain factor, and bad input fails with
// one error line before anything is printed. Speed itself is measured in bench/, not here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "tests/test_util.h"

namespace ringsim {
namespace {

using testing::RunRingsim;

// Small frames: 480 x 480 of the 2048-pixel camera's field of view, markers at 1.3-1.5 m
// so each family's marker is some 60-70 px wide (the default 2-4 m would leave ~30 px).
const std::string kSmall = " --resolution 480x480 --frames 2 --distance-min-m 1.3 "
                           "--distance-max-m 1.5 --camera-preset ";

class BenchCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("bench_cli");
    small_ = kSmall + testing::SourcePath("configs/cameras/ts4mcl_180m_25mm.yaml");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ + "/" + name) << text;
    return dir_ + "/" + name;
  }
  nlohmann::json RunJson(const std::string& args) {
    const auto r = RunRingsim("bench --json" + small_ + " " + args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  }
  void ExpectFailure(const std::string& args, const std::vector<std::string>& needles,
                     bool small = true) {
    const auto r = RunRingsim("bench" + (small ? small_ : std::string()) + " " + args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_TRUE(r.out.empty()) << "partial output for " << args << ": " << r.out;
    for (const auto& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << n << " in " << r.err;
  }
  std::string dir_, small_;
};

TEST_F(BenchCliTest, EveryDetectorFindsItsMarkerOnCleanAndSensorFrames) {
  const auto j = RunJson("--detectors ring,apriltag,aruco,checkerboard --noise clean,sensor");
  ASSERT_TRUE(j.contains("rows"));
  ASSERT_EQ(j["rows"].size(), 8u);  // 1 resolution x 2 noise x 4 detectors
  for (const auto& row : j["rows"]) {
    const std::string what = row["detector"].get<std::string>() + " " + row["noise"].get<std::string>();
    EXPECT_EQ(row["resolution"], "480x480");
    EXPECT_EQ(row["frames"], 2);
    EXPECT_EQ(row["found"], 2) << what;
    // Nothing but its own marker, once (a second copy of the ring's marker, with an unset
    // centre, was seen here on 15 Dec 2026 while detector/ring_* was mid-edit).
    EXPECT_EQ(row["other_detections"], 0) << what;
    EXPECT_GT(row["median_ms"].get<double>(), 0) << what;
    EXPECT_LE(row["min_ms"].get<double>(), row["median_ms"].get<double>()) << what;
    EXPECT_GE(row["max_ms"].get<double>(), row["median_ms"].get<double>()) << what;
    EXPECT_DOUBLE_EQ(row["found_ratio_to_ring"].get<double>(), 1.0) << what;
    if (row["detector"] == "ring") {
      EXPECT_DOUBLE_EQ(row["ms_ratio_to_ring"].get<double>(), 1.0);
      EXPECT_TRUE(row.contains("median_step_ms"));  // Detector::LastStepMs through the registry
    }
  }
}

// --frame-markers ring: frames of the ring marker alone (the "frames of one marker"):
// the ring is found on every frame, the other detectors find nothing.
TEST_F(BenchCliTest, FrameMarkersChooseWhatTheFramesShow) {
  const auto alone = RunJson("--detectors ring,aruco,apriltag --frame-markers ring");
  ASSERT_EQ(alone["rows"].size(), 3u);
  EXPECT_EQ(alone["frame_markers"], nlohmann::json({"ring"}));
  for (const auto& row : alone["rows"]) {
    EXPECT_EQ(row["found"], row["detector"] == "ring" ? 2 : 0) << row["detector"];
    EXPECT_EQ(row["other_detections"], 0) << row["detector"];
  }
  ExpectFailure("--frame-markers ring,qr", {"--frame-markers", "qr"});
  ExpectFailure("--frame-markers ring,ring", {"--frame-markers", "twice"});
}

TEST_F(BenchCliTest, ConfigsChooseTheDetectorsOptionsAndTheMarkersShown) {
  // Other code books than the defaults: found on every frame only if the frames show them
  // too (a tag36h11 detector never reads a tag25h9 tag, nor DICT_4X4 a DICT_6X6 marker).
  const std::string april = Write("april.yaml", "detector: apriltag\ntag_family: tag25h9\n");
  const std::string aruco = Write("aruco.yaml", "detector: aruco\ndictionary: DICT_6X6_250\n"
                                                "corner_refinement: CONTOUR\n");
  const std::string board = Write("board.yaml", "detector: checkerboard\ninner_corners: [5, 4]\n"
                                                "square_mm: 16\nmethod: sb\n");
  const auto j = RunJson("--detectors apriltag,aruco,checkerboard --detector-config " + april +
                         " --detector-config " + aruco + " --detector-config " + board);
  ASSERT_EQ(j["rows"].size(), 3u);
  for (const auto& row : j["rows"]) {
    EXPECT_EQ(row["found"], 2) << row["detector"];
    EXPECT_TRUE(row["ms_ratio_to_ring"].is_null());  // no ring row to compare with
  }
  EXPECT_EQ(j["detector_configs"]["apriltag"], april);
  EXPECT_EQ(j["detector_configs"]["checkerboard"], board);
}

// Standard deviation of horizontal neighbour differences / sqrt(2) over the top-left
// 64 x 64 pixels, which see only the uniform background: the temporal + fixed-pattern noise.
double BackgroundNoise(const std::string& png) {
  const cv::Mat image = cv::imread(png, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(image.empty()) << png;
  if (image.empty()) return -1;
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x + 1 < 64; ++x) {
      const double d = image.at<uint8_t>(y, x + 1) - image.at<uint8_t>(y, x);
      sum += d;
      sum2 += d * d;
      ++n;
    }
  }
  return std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)) / 2);
}

TEST_F(BenchCliTest, SensorNoiseIsThereAndGrowsWithTheGainFactor) {
  const auto r = RunRingsim("bench" + small_ + " --detectors apriltag --noise clean,sensor,sensor:16"
                            " --save-frames " + dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double clean = BackgroundNoise(dir_ + "/bench_480x480_clean.png");
  const double sensor = BackgroundNoise(dir_ + "/bench_480x480_sensor.png");
  const double sensor16 = BackgroundNoise(dir_ + "/bench_480x480_sensor:16.png");
  std::printf("background noise, grey levels: clean %.3f, sensor %.3f, sensor:16 %.3f\n", clean,
              sensor, sensor16);
  EXPECT_LT(clean, 0.05);  // the ideal renderer on a uniform plane
  EXPECT_GT(sensor, 0.3);
  // 16 times fewer electrons at the same brightness: shot noise x4, read noise x16 in DN.
  EXPECT_GT(sensor16, 3.0 * sensor);
  EXPECT_LT(sensor16, 16.0 * sensor);
}

TEST_F(BenchCliTest, BadInputFailsBeforeOutput) {
  ExpectFailure("--detectors ring,qr", {"--detectors", "qr"});
  ExpectFailure("--detectors ring,ring", {"--detectors", "twice"});
  ExpectFailure("--noise clean,foggy", {"--noise", "foggy"});
  ExpectFailure("--noise sensor:0.5", {"--noise", "sensor:0.5"});
  ExpectFailure("--resolution 640x480,12x12", {"--resolution", "12x12"}, false);
  const std::string unnamed = Write("unnamed.yaml", "quad_decimate: 1\n");
  ExpectFailure("--detectors apriltag --detector-config " + unnamed, {"unnamed.yaml", "detector"});
  const std::string a1 = Write("a1.yaml", "detector: apriltag\n");
  const std::string a2 = Write("a2.yaml", "detector: apriltag\nquad_decimate: 1\n");
  ExpectFailure("--detectors apriltag --detector-config " + a1 + " --detector-config " + a2,
                {"a2.yaml", "second config"});
  ExpectFailure("--detectors ring --detector-config " + a1, {"a1.yaml", "not in --detectors"});
  const std::string threads = Write("threads.yaml", "detector: apriltag\nnthreads: 2\n");
  ExpectFailure("--detectors apriltag --detector-config " + threads, {"threads.yaml", "nthreads"});
  const std::string bad = Write("bad.yaml", "detector: aruco\ndictionary: DICT_9X9_7\n");
  ExpectFailure("--detectors aruco --detector-config " + bad, {"bad.yaml", "dictionary"});
  const std::string nosensor = Write("nosensor.yaml", "camera: {width: 640, height: 480, fx: 800, "
                                                      "fy: 800, cx: 319.5, cy: 239.5}\n");
  const auto r = RunRingsim("bench --resolution 480x480 --frames 1 --noise sensor --camera-preset " +
                            nosensor);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("sensor"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace ringsim
