// `ringsim detect` end to end: JSON lines on stdout for good input, one error line naming
// file and key with a non-zero exit for bad input, and nothing on stdout then.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "core/rng.h"
#include "tests/ring_synth.h"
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

// A detector that finds nothing because of its configuration says which option to look at:
// OpenCV's sample photo shows a board of 9 x 6 inner corners (the default is 7 x 6 squares),
// and a rendered marker of a 6 x 6 dictionary is not found with the default 4 x 4 one. With
// the right configuration there is no hint.
TEST_F(DetectCliTest, ConfigurationThatFindsNothingNamesTheOption) {
  auto hint_of = [](const testing::CommandResult& r) {
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
    return std::make_pair(j.value("hint", std::string()), j.at("detections").size());
  };
  if (std::filesystem::exists(kSample)) {
    const auto [hint, found] = hint_of(RunRingsim("detect --detector checkerboard --camera " + camera_ + " " + kSample));
    EXPECT_EQ(found, 0u);
    EXPECT_NE(hint.find("inner_corners: [9, 6]"), std::string::npos) << hint;
    const auto right = hint_of(RunRingsim("detect --detector checkerboard --camera " + camera_ + " --detector-config " +
                                          testing::SourcePath("configs/detectors/checkerboard_9x6.yaml") + " " + kSample));
    EXPECT_EQ(right.second, 1u);
    EXPECT_EQ(right.first, "");
  }
  Write("aruco6.yaml", "camera: {width: 320, height: 240, fx: 400, fy: 400, cx: 159.5, cy: 119.5}\n"
                       "render: {samples_per_pixel: 4}\n"
                       "markers: [{family: aruco, id: 3, dictionary: DICT_6X6_250, size_mm: 90,\n"
                       "           cam_from_marker: {rvec_deg: [185, 5, 0], translation_m: [0, 0, 0.5]}}]\n"
                       "background: {reflectance: 0.5}\n");
  ASSERT_EQ(RunRingsim("render --scene " + dir_ + "/aruco6.yaml --out " + dir_ + "/a6").exit_code, 0);
  const std::string label = dir_ + "/a6/000000.json", image = dir_ + "/a6/000000.png";
  const auto [hint, found] = hint_of(RunRingsim("detect --detector aruco --camera " + label + " " + image));
  EXPECT_EQ(found, 0u);
  EXPECT_NE(hint.find("DICT_6X6_"), std::string::npos) << hint;
  Write("dict6.yaml", "dictionary: DICT_6X6_250\n");
  const auto right = hint_of(RunRingsim("detect --detector aruco --detector-config " + dir_ + "/dict6.yaml --camera " +
                                        label + " " + image));
  EXPECT_EQ(right.second, 1u);
  EXPECT_EQ(right.first, "");
}

// A hint is advice to change a setting, so texture that a 1000-id dictionary's error
// correction reads as the odd marker must not give one: OpenCV's checkerboard photos show no
// ArUco marker (with error correction, DICT_5X5_1000 "found" one on left02.jpg).
TEST_F(DetectCliTest, PhotosWithoutMarkersGiveNoDictionaryHint) {
  const std::string dir = "/usr/share/doc/opencv-doc/examples/data/";
  int photos = 0;
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "left%02d.jpg", i);
    if (!std::filesystem::exists(dir + name)) continue;
    const auto r = RunRingsim("detect --detector aruco --camera " + camera_ + " " + dir + name);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
    EXPECT_FALSE(j.contains("hint")) << name << ": " << j.value("hint", std::string());
    ++photos;
  }
  if (photos == 0) GTEST_SKIP() << dir << " missing (opencv-doc)";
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

// A 16-bit PNG whose values round to an 8-bit frame's (v16 = 257 v8 + d, |d| <= 128) gives
// exactly the 8-bit frame's detections: the 16-to-8 conversion is Grey16To8's rounding, as in
// the sweep and the validator, not OpenCV's shift (v16 >> 8 is v8 + 1 for many of these pixels).
TEST_F(DetectCliTest, SixteenBitPngReadLikeTheValidator) {
  const CameraIntrinsics camera = testing::PaperCameraCrop(1024 - 200, 1024 - 150, 400, 300);
  const ImageU8 v8 = testing::RenderSheets(
      camera, {testing::RingMarkerSheet(0, 0.09, testing::FacingPose(2.5, 0.4, 0.3, 0.5))}, {});
  cv::Mat m8(v8.height(), v8.width(), CV_8UC1), m16(v8.height(), v8.width(), CV_16UC1);
  Rng rng(16);
  int shift_differs = 0;
  for (int y = 0; y < v8.height(); ++y) {
    for (int x = 0; x < v8.width(); ++x) {
      const int d = rng.UniformInt(-128, 128);
      const int v16 = std::clamp(257 * v8(x, y) + d, 0, 65535);
      ASSERT_EQ((v16 + 128) / 257, v8(x, y));
      m8.at<uint8_t>(y, x) = v8(x, y);
      m16.at<uint16_t>(y, x) = static_cast<uint16_t>(v16);
      shift_differs += (v16 >> 8) != v8(x, y);
    }
  }
  EXPECT_GT(shift_differs, v8.width() * v8.height() / 20);  // the test can tell the two apart
  ASSERT_TRUE(cv::imwrite(dir_ + "/a8.png", m8));
  ASSERT_TRUE(cv::imwrite(dir_ + "/a16.png", m16));
  std::ofstream(dir_ + "/paper.yaml") << "camera: {width: 400, height: 300, fx: " << camera.fx
                                      << ", fy: " << camera.fy << ", cx: " << camera.cx
                                      << ", cy: " << camera.cy << "}\n";
  const auto r = RunRingsim("detect --detector ring --camera " + dir_ + "/paper.yaml --size-mm 90 " + dir_ + "/a8.png " +
                            dir_ + "/a16.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line8, line16;
  ASSERT_TRUE(std::getline(lines, line8));
  ASSERT_TRUE(std::getline(lines, line16));
  const auto j8 = nlohmann::json::parse(line8), j16 = nlohmann::json::parse(line16);
  ASSERT_EQ(j8.at("detections").size(), 1u);
  EXPECT_EQ(j8.at("detections")[0].at("keypoints"), j16.at("detections")[0].at("keypoints"));
  EXPECT_EQ(j8.at("detections")[0].at("cam_from_marker"), j16.at("detections")[0].at("cam_from_marker"));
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

// A truncated JPEG was scored "no marker" with rc 0; a PNG header
// claiming 100000^2 pixels hit OpenCV's assertion (rc 3); a cut PNG printed libpng's line
// before ours; the first image's line was printed before the second failed; --size-mm inf
// gave `cam_from_marker: null`. Each is now one line, rc 2, and nothing on stdout.
TEST_F(DetectCliTest, BadImagesFailBeforeAnyOutput) {
  if (!std::filesystem::exists(kSample)) GTEST_SKIP() << kSample << " missing (opencv-doc)";
  const std::string jpeg = [] {
    std::ifstream in(kSample, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  Write("cut.jpg", jpeg.substr(0, jpeg.size() * 2 / 3));
  const std::string detect = "--detector aruco --camera " + camera_ + " ";
  ExpectFailure(detect + kSample + " " + dir_ + "/cut.jpg", {"cut.jpg", "truncated JPEG"});
  std::vector<uint8_t> png;
  cv::imencode(".png", cv::imread(kSample, cv::IMREAD_GRAYSCALE), png);
  std::string png_bytes(png.begin(), png.end());
  Write("cut.png", png_bytes.substr(0, png_bytes.size() / 2));
  ExpectFailure(detect + kSample + " " + dir_ + "/cut.png", {"cut.png", "truncated PNG"});
  for (int offset : {16, 20}) {  // IHDR: 100000 x 100000
    png_bytes[offset] = 0;
    png_bytes[offset + 1] = 0x01;
    png_bytes[offset + 2] = static_cast<char>(0x86);
    png_bytes[offset + 3] = static_cast<char>(0xA0);
  }
  Write("huge.png", png_bytes);
  ExpectFailure(detect + dir_ + "/huge.png", {"huge.png", "100000x100000", "above the limit"});
  for (const std::string size : {"inf", "nan", "1e300"}) {
    ExpectFailure("--detector aruco --size-mm " + size + " --camera " + camera_ + " " + kSample, {"--size-mm"});
  }
  // The refused value is printed as the user wrote it, not as its 301 digits.
  const auto big = RunRingsim("detect --detector aruco --size-mm 1e300 --camera " + camera_ + " " + kSample);
  EXPECT_NE(big.err.find("got 1e+300"), std::string::npos) << big.err;
  EXPECT_LT(big.err.size(), 200u) << big.err;
  const auto r = RunRingsim("detect " + detect + kSample + " " + dir_ + "/cut.jpg");
  EXPECT_EQ(r.exit_code, 2);
}

// Frame 000000 of a scene: a 480 x 360 camera (f = 1000 px) and ring markers facing it at
// 1 m, `markers` the scene's marker entries. Returns the label's path (the PNG is beside it).
std::string RenderRings(const std::string& dir, const std::string& name, const std::string& markers) {
  const std::string scene = dir + "/" + name + ".yaml";
  std::ofstream(scene) << "camera: {width: 480, height: 360, fx: 1000, fy: 1000, cx: 239.5, cy: 179.5}\n"
                          "render: {samples_per_pixel: 4}\nmarkers:\n"
                       << markers;
  const auto r = RunRingsim("render --scene " + scene + " --out " + dir + "/" + name);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir + "/" + name + "/000000.json";
}

std::string Ring(int id, double size_mm, double x_m) {
  return "  - {family: ring, id: " + std::to_string(id) + ", size_mm: " + std::to_string(size_mm) +
         ", cam_from_marker: {rvec_rad: [3.14159265, 0, 0], translation_m: [" + std::to_string(x_m) +
         ", 0, 1.0]}}\n";
}

std::vector<nlohmann::json> Lines(const std::string& out) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

size_t CountOf(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

double DistanceM(const nlohmann::json& line) {
  EXPECT_EQ(line.at("detections").size(), 1u) << line.dump();
  if (line.at("detections").empty()) return 0;
  return line.at("detections")[0].at("cam_from_marker").at("translation_m")[2].get<double>();
}

// A frame label given as --camera also gives the marker size (its markers' size_m),
// so the pose comes out at the right distance without --size-mm; a --size-mm that disagrees
// is used, with a warning naming the label's key; a label with two sizes of the family needs
// --size-mm. The 120 mm marker at 1 m would read 0.75 m with the 90 mm default.
TEST_F(DetectCliTest, LabelAsCameraGivesTheMarkerSize) {
  const std::string label = RenderRings(dir_, "one", Ring(0, 120, 0));
  const std::string image = dir_ + "/one/000000.png";
  constexpr double kDistanceTolM = 0.01;  // 1 % at 1 m: the pose of a clean 120 px marker
  auto r = RunRingsim("detect --detector ring --camera " + label + " " + image);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NEAR(DistanceM(Lines(r.out).at(0)), 1.0, kDistanceTolM);
  r = RunRingsim("detect --detector ring --size-mm 120 --camera " + label + " " + image);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  r = RunRingsim("detect --detector ring --size-mm 90 --camera " + label + " " + image);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(CountOf(r.err, "\n"), 1u) << r.err;
  EXPECT_NE(r.err.find("ringsim detect: warning: " + label + ":markers[0].size_m: the label's ring marker is 120 mm "
                       "but --size-mm is 90 mm; using --size-mm"), std::string::npos) << r.err;
  EXPECT_NEAR(DistanceM(Lines(r.out).at(0)), 0.75, 0.75 * kDistanceTolM);

  const std::string two = RenderRings(dir_, "two", Ring(0, 120, -0.1) + Ring(1, 90, 0.11));
  ExpectFailure("--detector ring --camera " + two + " " + dir_ + "/two/000000.png",
                {two + ":markers[1].size_m:", "120 and 90 mm", "give --size-mm"});
  r = RunRingsim("detect --detector ring --size-mm 90 --camera " + two + " " + dir_ + "/two/000000.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // 90 mm is one of the label's sizes
  // No marker of the family in the label: --size-mm or 90, silently.
  r = RunRingsim("detect --detector aruco --camera " + two + " " + dir_ + "/two/000000.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

// The same camera as a ROS 2 camera_info message gives the same detections as the
// label's camera block.
TEST_F(DetectCliTest, Ros2CameraInfoIsACameraFile) {
  const std::string label = RenderRings(dir_, "one", Ring(0, 120, 0));
  const std::string image = dir_ + "/one/000000.png";
  Write("info.yaml", "header:\n  frame_id: cam\nheight: 360\nwidth: 480\ndistortion_model: plumb_bob\n"
                     "d: [0.0, 0.0, 0.0, 0.0, 0.0]\nk: [1000.0, 0.0, 239.5, 0.0, 1000.0, 179.5, 0.0, 0.0, 1.0]\n"
                     "r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]\n"
                     "p: [1000.0, 0.0, 239.5, 0.0, 0.0, 1000.0, 179.5, 0.0, 0.0, 0.0, 1.0, 0.0]\n"
                     "binning_x: 0\nbinning_y: 0\n");
  const auto a = RunRingsim("detect --detector ring --size-mm 120 --camera " + label + " " + image);
  const auto b = RunRingsim("detect --detector ring --size-mm 120 --camera " + dir_ + "/info.yaml " + image);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto ja = Lines(a.out).at(0), jb = Lines(b.out).at(0);
  ASSERT_EQ(ja.at("detections").size(), 1u);
  EXPECT_EQ(ja.at("detections")[0].at("keypoints"), jb.at("detections")[0].at("keypoints"));
  EXPECT_EQ(ja.at("detections")[0].at("cam_from_marker"), jb.at("detections")[0].at("cam_from_marker"));
  Write("bad_info.yaml", "height: 360\nwidth: 480\ndistortion_model: fisheye\nd: [0.1, 0, 0, 0]\n"
                         "k: [1000.0, 0.0, 239.5, 0.0, 1000.0, 179.5, 0.0, 0.0, 1.0]\n");
  ExpectFailure("--detector ring --camera " + dir_ + "/bad_info.yaml " + image,
                {"bad_info.yaml:distortion_model:", "fisheye"});
}

// --detector takes a comma list (one line per image and detector, in the order
// given), spelt as frames.csv labels; the old spellings of the paper preset still work, each
// with one warning line naming the new spelling, and give the same detections.
TEST_F(DetectCliTest, DetectorListAndOldSpellingsOfThePaperPreset) {
  const std::string label = RenderRings(dir_, "one", Ring(0, 120, 0));
  const std::string image = dir_ + "/one/000000.png";
  const std::string camera = " --camera " + label + " ";
  auto r = RunRingsim("detect --detector ring,ring_paper,aruco" + camera + image + " " + image);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const auto lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 6u);
  const std::vector<std::string> order = {"ring", "ring_paper", "aruco"};
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i].at("detector"), order[i % 3]) << i;
    EXPECT_EQ(lines[i].at("image"), image);
    EXPECT_EQ(lines[i].at("detections").size(), order[i % 3] == "aruco" ? 0u : 1u) << lines[i].dump();
  }
  // The paper preset is another detector than the default one (EPnP against IPPE), so the
  // comparisons below can tell which one ran.
  EXPECT_NE(lines[0].at("detections")[0].at("cam_from_marker"), lines[1].at("detections")[0].at("cam_from_marker"));
  for (const std::string old : {"--detector ring --preset paper", "--detector ring:paper",
                                "--detector ring-paper"}) {
    r = RunRingsim("detect " + old + camera + image);
    ASSERT_EQ(r.exit_code, 0) << old << ": " << r.err;
    EXPECT_EQ(CountOf(r.err, "\n"), 1u) << old << ": " << r.err;
    EXPECT_NE(r.err.find("ringsim detect: warning: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("old spelling of"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("ring_paper"), std::string::npos) << r.err;
    const auto j = Lines(r.out).at(0);
    EXPECT_EQ(j.at("detector"), "ring_paper") << old;
    ASSERT_EQ(j.at("detections").size(), 1u) << old;
    EXPECT_EQ(j.at("detections")[0].at("keypoints"), lines[1].at("detections")[0].at("keypoints")) << old;
    EXPECT_EQ(j.at("detections")[0].at("cam_from_marker"), lines[1].at("detections")[0].at("cam_from_marker")) << old;
  }
  ExpectFailure("--detector ring,,aruco" + camera + image, {"--detector", "empty entry"});
  ExpectFailure("--detector ring,ring_paper,ring:paper" + camera + image, {"--detector", "'ring_paper' given twice"});
  ExpectFailure("--detector ring_papr" + camera + image, {"--detector", "ring_papr", "ring_paper"});
  ExpectFailure("--detector ring --preset papr" + camera + image, {"--preset", "papr"});
  Write("nameless.yaml", "quad_decimate: 1\n");
  ExpectFailure("--detector ring,apriltag --detector-config " + dir_ + "/nameless.yaml" + camera + image,
                {"nameless.yaml:detector: missing"});
}

}  // namespace
}  // namespace ringsim
