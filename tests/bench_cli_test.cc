// `ringsim bench` end to end on small frames: every detector through the registry finds its
// own marker on every frame, detector configs reach both the detector and what the frames
// show, the sensor noise is there and scales with the gain factor, and bad input fails with
// one error line before anything is printed. Speed itself is measured in bench/, not here.
// `--images` on small images the test makes: the counts, and that every summary figure
// (median, max, false markers per image, ratio to the ring) is computed from the per-image
// figures of the same run; never a timing value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "core/rng.h"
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
  const auto j = RunJson("--detector ring,apriltag,aruco,checkerboard --noise clean,sensor");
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
  const auto alone = RunJson("--detector ring,aruco,apriltag --frame-markers ring");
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
  const auto j = RunJson("--detector apriltag,aruco,checkerboard --detector-config " + april +
                         " --detector-config " + aruco + " --detector-config " + board);
  ASSERT_EQ(j["rows"].size(), 3u);
  for (const auto& row : j["rows"]) {
    EXPECT_EQ(row["found"], 2) << row["detector"];
    EXPECT_TRUE(row["ms_ratio_to_ring"].is_null());  // no ring row to compare with
  }
  EXPECT_EQ(j["detector_configs"]["apriltag"], april);
  EXPECT_EQ(j["detector_configs"]["checkerboard"], board);
}

// A bench row counts the frames on which the detector used up its own time budget
// (Detector::LastOverBudget): all of them with a budget of 1 us, none with the default.
TEST_F(BenchCliTest, RowsCountFramesOverTheDetectorsTimeBudget) {
  const std::string tiny = Write("tiny.yaml", "detector: checkerboard\ntime_budget_ms: 0.001\n");
  const auto spent = RunJson("--detector checkerboard --detector-config " + tiny);
  ASSERT_EQ(spent["rows"].size(), 1u);
  EXPECT_EQ(spent["rows"][0]["found"], 2);  // the search under way is finished, and finds the board
  EXPECT_EQ(spent["rows"][0]["over_budget"], spent["rows"][0]["frames"]);
  const auto within = RunJson("--detector checkerboard");
  ASSERT_EQ(within["rows"].size(), 1u);
  EXPECT_EQ(within["rows"][0]["over_budget"], 0);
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
  const auto r = RunRingsim("bench" + small_ + " --detector apriltag --noise clean,sensor,sensor:16"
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
  ExpectFailure("--detector ring,qr", {"--detector", "qr"});
  ExpectFailure("--detector ring,ring", {"--detector", "twice"});
  ExpectFailure("--noise clean,foggy", {"--noise", "foggy"});
  ExpectFailure("--noise sensor:0.5", {"--noise", "sensor:0.5"});
  ExpectFailure("--resolution 640x480,12x12", {"--resolution", "12x12"}, false);
  const std::string unnamed = Write("unnamed.yaml", "quad_decimate: 1\n");
  ExpectFailure("--detector apriltag --detector-config " + unnamed, {"unnamed.yaml", "detector"});
  const std::string a1 = Write("a1.yaml", "detector: apriltag\n");
  const std::string a2 = Write("a2.yaml", "detector: apriltag\nquad_decimate: 1\n");
  ExpectFailure("--detector apriltag --detector-config " + a1 + " --detector-config " + a2,
                {"a2.yaml", "second config"});
  ExpectFailure("--detector ring --detector-config " + a1, {"a1.yaml", "not in --detector"});
  const std::string threads = Write("threads.yaml", "detector: apriltag\nnthreads: 2\n");
  ExpectFailure("--detector apriltag --detector-config " + threads, {"threads.yaml", "nthreads"});
  const std::string bad = Write("bad.yaml", "detector: aruco\ndictionary: DICT_9X9_7\n");
  ExpectFailure("--detector aruco --detector-config " + bad, {"bad.yaml", "dictionary"});
  const std::string nosensor = Write("nosensor.yaml", "camera: {width: 640, height: 480, fx: 800, "
                                                      "fy: 800, cx: 319.5, cy: 239.5}\n");
  const auto r = RunRingsim("bench --resolution 480x480 --frames 1 --noise sensor --camera-preset " +
                            nosensor);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("sensor"), std::string::npos) << r.err;
}


// ---- ringsim bench --images ----

// Images for the --images tests, made here: an ArUco marker (DICT_4X4_50 id 3, the aruco
// detector's default dictionary) on white; a colour image of noise; a 16-bit gradient; and a
// folder holding two of them and a file that is no image.
class BenchImagesTest : public BenchCliTest {
 protected:
  void SetUp() override {
    BenchCliTest::SetUp();
    cv::Mat marker;
    cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50)->drawMarker(3, 180, marker, 1);
    cv::Mat page(300, 400, CV_8UC1, cv::Scalar(255));
    marker.copyTo(page(cv::Rect(110, 60, 180, 180)));
    aruco_ = dir_ + "/aruco.png";
    ASSERT_TRUE(cv::imwrite(aruco_, page));
    std::filesystem::create_directory(dir_ + "/folder");
    cv::Mat noise(240, 320, CV_8UC3);
    Rng rng(7);
    for (int y = 0; y < noise.rows; ++y) {
      for (int x = 0; x < noise.cols * 3; ++x) noise.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(rng.UniformInt(0, 255));
    }
    ASSERT_TRUE(cv::imwrite(dir_ + "/folder/b_noise.jpg", noise));
    cv::Mat gradient(200, 256, CV_16UC1);
    for (int y = 0; y < gradient.rows; ++y) {
      for (int x = 0; x < gradient.cols; ++x) gradient.at<uint16_t>(y, x) = static_cast<uint16_t>(x * 256 + y);
    }
    ASSERT_TRUE(cv::imwrite(dir_ + "/folder/a_gradient16.png", gradient));
    Write("folder/notes.txt", "not an image\n");
  }
  nlohmann::json RunImages(const std::string& args) {
    const auto r = RunRingsim("bench --json " + args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  }
  void ExpectImagesFailure(const std::string& args, const std::vector<std::string>& needles) {
    ExpectFailure(args, needles, /*small=*/false);
  }
  std::string aruco_;
};

double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Every summary figure follows from the per-image figures of the same document.
void ExpectSummariesFromImages(const nlohmann::json& j) {
  const nlohmann::json* ring = nullptr;
  for (const auto& row : j["rows"]) {
    if (row["detector"] == "ring") ring = &row;
  }
  for (const auto& row : j["rows"]) {
    const std::string label = row["detector"];
    std::vector<double> ms_per_mp, first_call_ms_per_mp;
    int judged = 0, false_markers = 0, with_false = 0;
    double max = 0, max_first_call = 0;
    std::string max_image;
    for (const auto& image : j["images"]) {
      const auto& r = image["results"][label];
      const double mp = image["width"].get<double>() * image["height"].get<double>() * 1e-6;
      EXPECT_DOUBLE_EQ(image["megapixels"].get<double>(), mp);
      EXPECT_NEAR(r["ms_per_mp"].get<double>(), r["cpu_ms"].get<double>() / mp, 1e-9);
      EXPECT_NEAR(r["first_call_ms_per_mp"].get<double>(), r["first_call_cpu_ms"].get<double>() / mp, 1e-9);
      EXPECT_EQ(r["detections"].get<size_t>(), r["families"].size());
      ms_per_mp.push_back(r["ms_per_mp"]);
      first_call_ms_per_mp.push_back(r["first_call_ms_per_mp"]);
      max_first_call = std::max(max_first_call, r["first_call_ms_per_mp"].get<double>());
      // Without a warm-up call the timed call is the first one.
      if (j["warmup_calls"] == 0) {
        EXPECT_EQ(r["cpu_ms"], r["first_call_cpu_ms"]);
      }
      if (r["ms_per_mp"].get<double>() >= max) {
        max = r["ms_per_mp"];
        max_image = image["path"];
      }
      if (!r["false_markers"].is_null()) {
        ++judged;
        false_markers += r["false_markers"].get<int>();
        with_false += r["false_markers"].get<int>() > 0;
      }
    }
    EXPECT_EQ(row["images"], j["images"].size()) << label;
    EXPECT_DOUBLE_EQ(row["median_ms_per_mp"].get<double>(), MedianOf(ms_per_mp)) << label;
    EXPECT_DOUBLE_EQ(row["max_ms_per_mp"].get<double>(), max) << label;
    EXPECT_DOUBLE_EQ(row["median_first_call_ms_per_mp"].get<double>(), MedianOf(first_call_ms_per_mp)) << label;
    EXPECT_DOUBLE_EQ(row["max_first_call_ms_per_mp"].get<double>(), max_first_call) << label;
    EXPECT_EQ(row["max_image"], max_image) << label;
    EXPECT_EQ(row["judged_images"], judged) << label;
    EXPECT_EQ(row["false_markers"], false_markers) << label;
    EXPECT_EQ(row["images_with_false_markers"], with_false) << label;
    if (judged > 0) {
      EXPECT_DOUBLE_EQ(row["false_markers_per_image"].get<double>(),
                       static_cast<double>(false_markers) / judged) << label;
    } else {
      EXPECT_TRUE(row["false_markers_per_image"].is_null()) << label;
    }
    if (ring) {
      EXPECT_DOUBLE_EQ(row["ms_per_mp_ratio_to_ring"].get<double>(),
                       row["median_ms_per_mp"].get<double>() / (*ring)["median_ms_per_mp"].get<double>())
          << label;
    } else {
      EXPECT_TRUE(row["ms_per_mp_ratio_to_ring"].is_null()) << label;
    }
  }
}

TEST_F(BenchImagesTest, FoldersFilesCountsAndRatiosFromOneRun) {
  const auto j = RunImages("--images " + dir_ + "/folder " + aruco_ +
                           " --detector ring,aruco,apriltag --no-markers");
  ASSERT_EQ(j["mode"], "images");
  ASSERT_EQ(j["rows"].size(), 3u);
  ASSERT_EQ(j["images"].size(), 3u);  // the folder's two images, sorted, then the file
  EXPECT_EQ(j["images"][0]["path"], dir_ + "/folder/a_gradient16.png");
  EXPECT_EQ(j["images"][1]["path"], dir_ + "/folder/b_noise.jpg");
  EXPECT_EQ(j["images"][2]["path"], aruco_);
  EXPECT_EQ(j["images"][0]["width"], 256);
  EXPECT_EQ(j["images"][1]["height"], 240);
  EXPECT_NE(j["camera"].get<std::string>().find("f = image width"), std::string::npos);
  for (const auto& image : j["images"]) {
    EXPECT_EQ(image["shows"], nlohmann::json::array());  // --no-markers
    for (const char* label : {"ring", "aruco", "apriltag"}) {
      const auto& r = image["results"][label];
      EXPECT_EQ(r["failure"], "") << label;
      EXPECT_FALSE(r["timed_out"].get<bool>());
      // Nothing is shown: every detection is false.
      EXPECT_EQ(r["false_markers"], r["detections"]) << label << " " << image["path"];
    }
  }
  // The marker is there and ArUco finds it: with --no-markers, that one is false.
  EXPECT_EQ(j["images"][2]["results"]["aruco"]["families"], nlohmann::json({"aruco"}));
  EXPECT_EQ(j["rows"][0]["detector"], "ring");
  EXPECT_DOUBLE_EQ(j["rows"][0]["ms_per_mp_ratio_to_ring"].get<double>(), 1.0);
  EXPECT_TRUE(j["rows"][0].contains("median_step_ms"));  // Detector::LastStepMs from the child
  ExpectSummariesFromImages(j);
}

TEST_F(BenchImagesTest, ManifestSaysWhatEachImageShows) {
  // The manifest lists the folder (nothing shown) and labels the marker image as showing an
  // ArUco marker; an entry that is not installed is reported and skipped.
  const std::string manifest = Write("manifest.yaml",
                                     "images:\n"
                                     "  - path: folder\n    shows: []\n"
                                     "  - path: aruco.png\n    package: test\n    shows: [aruco]\n"
                                     "  - path: /nonexistent/x.png\n    package: nopkg\n    shows: []\n");
  const auto r = RunRingsim("bench --json --manifest " + manifest + " --detector aruco,apriltag");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/x.png not installed (Debian package nopkg)"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["images"].size(), 3u);
  ASSERT_EQ(j["missing"].size(), 1u);
  EXPECT_EQ(j["missing"][0]["package"], "nopkg");
  const auto& marker = j["images"][2];
  EXPECT_EQ(marker["shows"], nlohmann::json({"aruco"}));
  EXPECT_EQ(marker["package"], "test");
  EXPECT_EQ(marker["results"]["aruco"]["detections"], 1);
  EXPECT_EQ(marker["results"]["aruco"]["false_markers"], 0);  // it shows an ArUco marker
  EXPECT_EQ(marker["results"]["apriltag"]["false_markers"], marker["results"]["apriltag"]["detections"]);
  ExpectSummariesFromImages(j);

  // Without a manifest or --no-markers nothing is judged; ratios are null without a ring row.
  const auto unjudged = RunImages("--images " + aruco_ + " --detector aruco");
  ASSERT_EQ(unjudged["rows"].size(), 1u);
  EXPECT_EQ(unjudged["rows"][0]["judged_images"], 0);
  EXPECT_TRUE(unjudged["images"][0]["results"]["aruco"]["false_markers"].is_null());
  ExpectSummariesFromImages(unjudged);

  // --warmup 0 times the first call; the default warms up once and says so.
  const auto cold = RunImages("--images " + aruco_ + " --detector aruco --warmup 0");
  EXPECT_EQ(cold["warmup_calls"], 0);
  EXPECT_EQ(cold["images"][0]["results"]["aruco"]["detections"], 1);
  ExpectSummariesFromImages(cold);
  EXPECT_EQ(unjudged["warmup_calls"], 1);
  EXPECT_NE(unjudged["time"].get<std::string>().find("after 1 untimed call"), std::string::npos);
}

TEST_F(BenchImagesTest, EveryDetectorByDefaultAndATableWithOneRowEach) {
  const auto r = RunRingsim("bench --images " + dir_ + "/folder --no-markers");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // A progress line per image and detector, naming the image.
  EXPECT_NE(r.err.find("[2/2] " + dir_ + "/folder/b_noise.jpg 320x240 checkerboard ..."),
            std::string::npos) << r.err;
  for (const char* label : {"ring", "ring_paper", "apriltag", "aruco", "checkerboard"}) {
    int rows = 0;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      rows += line.rfind(std::string(label) + " ", 0) == 0;
    }
    EXPECT_EQ(rows, 1) << label << " in\n" << r.out;
  }
  EXPECT_NE(r.out.find("median_ms/MP"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("f = image width"), std::string::npos) << r.out;
}

TEST_F(BenchImagesTest, ATimeoutStopsTheCallAndIsReported) {
  // 1 ms of wall clock: no detector reads 1 MP of noise in that (the ring takes tens of ms).
  cv::Mat noise(1000, 1000, CV_8UC1);
  Rng rng(3);
  for (int y = 0; y < noise.rows; ++y) {
    for (int x = 0; x < noise.cols; ++x) noise.at<uint8_t>(y, x) = static_cast<uint8_t>(rng.UniformInt(0, 255));
  }
  ASSERT_TRUE(cv::imwrite(dir_ + "/noise.png", noise));
  const auto j = RunImages("--images " + dir_ + "/noise.png --detector ring --timeout-s 0.001");
  ASSERT_EQ(j["images"].size(), 1u);
  const auto& r = j["images"][0]["results"]["ring"];
  EXPECT_TRUE(r["timed_out"].get<bool>());
  EXPECT_NE(r["failure"].get<std::string>().find("timed out"), std::string::npos);
  EXPECT_EQ(j["rows"][0]["timed_out"], 1);
  EXPECT_EQ(j["rows"][0]["failed"], 0);
}

TEST_F(BenchImagesTest, BadInputFailsBeforeOutput) {
  ExpectImagesFailure("--images " + dir_ + "/missing.png", {"missing.png", "not found"});
  std::filesystem::create_directory(dir_ + "/empty");
  ExpectImagesFailure("--images " + dir_ + "/empty", {"empty", "no PNG or JPEG"});
  ExpectImagesFailure("--images " + aruco_ + " --resolution 640x480", {"--resolution", "--images"});
  ExpectImagesFailure("--images " + aruco_ + " --timeout-s -1", {"--timeout-s"});
  ExpectImagesFailure("--images " + aruco_ + " --budget-ms-per-mp 0", {"--budget-ms-per-mp"});
  ExpectImagesFailure("--images " + aruco_ + " --warmup -1", {"--warmup", "0-100"});
  ExpectImagesFailure("--resolution 640x480 --warmup 2", {"--warmup", "--images"});
  ExpectImagesFailure("--images " + aruco_ + " --detector ring,qr", {"--detector", "qr"});
  ExpectImagesFailure("--no-markers", {"--no-markers", "--images"});
  const std::string camera = Write("camera.yaml", "camera: {width: 640, height: 480, fx: 800, "
                                                  "fy: 800, cx: 319.5, cy: 239.5}\n");
  ExpectImagesFailure("--images " + aruco_ + " --camera " + camera, {"aruco.png", "400x300", "640x480"});
  const std::string family = Write("family.yaml", "images:\n  - path: aruco.png\n    shows: [qr]\n");
  ExpectImagesFailure("--manifest " + family, {"family.yaml", "shows", "qr"});
  const std::string key = Write("key.yaml", "images:\n  - path: aruco.png\n    show: []\n");
  ExpectImagesFailure("--manifest " + key, {"key.yaml", "show"});
  // A camera of the images' size is taken.
  const std::string fits = Write("fits.yaml", "camera: {width: 400, height: 300, fx: 500, "
                                              "fy: 500, cx: 199.5, cy: 149.5}\n");
  const auto j = RunImages("--images " + aruco_ + " --detector aruco --camera " + fits);
  EXPECT_EQ(j["camera"], fits);
  EXPECT_EQ(j["images"][0]["results"]["aruco"]["detections"], 1);
}

// `--detector` is bench's list too, spelt as the other commands spell detectors;
// the old `--detectors`, `ring-paper` and `--preset paper` still work, each with one warning
// line, and give the same rows.
TEST_F(BenchImagesTest, OldSpellingsOfTheDetectorListWarnAndGiveTheSameRows) {
  auto rows = [](const nlohmann::json& j) {
    std::vector<std::string> out;
    for (const auto& row : j["rows"]) out.push_back(row["detector"]);
    return out;
  };
  const auto now = RunRingsim("bench --json --images " + aruco_ + " --detector ring_paper,aruco");
  ASSERT_EQ(now.exit_code, 0) << now.err;
  EXPECT_EQ(now.err.find("warning"), std::string::npos) << now.err;
  const std::vector<std::string> expected = {"ring_paper", "aruco"};
  EXPECT_EQ(rows(nlohmann::json::parse(now.out)), expected);
  const std::vector<std::pair<std::string, size_t>> old = {
      {"--detectors ring_paper,aruco", 1}, {"--detectors ring-paper,aruco", 2},
      {"--detector ring,aruco --preset paper", 1}, {"--detector ring:paper,aruco", 1}};
  for (const auto& [args, warnings] : old) {
    const auto r = RunRingsim("bench --json --images " + aruco_ + " " + args);
    ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    size_t n = 0;
    for (size_t at = r.err.find("ringsim bench: warning: "); at != std::string::npos;
         at = r.err.find("ringsim bench: warning: ", at + 1)) {
      ++n;
    }
    EXPECT_EQ(n, warnings) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("old spelling of"), std::string::npos) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(rows(j), expected) << args;
    EXPECT_EQ(j["images"][0]["results"]["aruco"]["detections"], 1) << args;
  }
  ExpectImagesFailure("--images " + aruco_ + " --detector aruco --detectors ring", {"--detectors", "--detector only"});
}

// --camera-preset takes a preset's name (configs/cameras/NAME.yaml under the
// working folder) as well as its path.
TEST_F(BenchCliTest, CameraPresetByName) {
  ExpectFailure("--resolution 480x480 --frames 1 --camera-preset no_such_camera",
                {"configs/cameras/no_such_camera.yaml", "camera preset not found"}, false);
}

}  // namespace
}  // namespace ringsim
