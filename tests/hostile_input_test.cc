// Hostile inputs at the readers' edges: budgets of every YAML and JSON reader (depth, nodes,
// aliases counted expanded), detector options past their library's range, tampered
// sweep.json files, labels that name files outside their folder or hold values out of range,
// and experiment axes and lists of the wrong kind. Each answer is one `file:key: message`
// Error, never a crash, a hang or a library's exception.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "core/camera_io.h"
#include "core/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/input_budget.h"
#include "core/json_io.h"
#include "core/rng.h"
#include "detector/detector.h"
#include "render/frame_job.h"
#include "render/frame_truth.h"
#include "scene/scene.h"
#include "tests/test_util.h"
#include "validate/experiment.h"
#include "validate/image_read.h"
#include "validate/sweep_runner.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::ErrorOf;

double SecondsOf(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A "billion laughs": level k is a list of ten aliases of level k - 1, so the 900 bytes
// expand to 10^levels scalars.
std::string AliasBomb(int levels) {
  std::string yaml = "a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int k = 1; k <= levels; ++k) {
    const std::string p = "*a" + std::to_string(k - 1);
    yaml += "a" + std::to_string(k) + ": &a" + std::to_string(k) + " [" + p;
    for (int i = 1; i < 10; ++i) yaml += ", " + p;
    yaml += "]\n";
  }
  return yaml;
}

TEST(InputBudget, YamlAliasBombIsRefusedAtTheNodeBudget) {
  // Under the budget, aliases are fine and read as their anchors.
  const ConfigNode small = ConfigNode::FromString(AliasBomb(3), "small.yaml");
  EXPECT_EQ(small.Child("a3").Elements().size(), 10u);
  std::string error;
  // 10^9 expanded nodes: refused after the first kMaxInputNodes, in well under the 60 s the
  // done-when sets (about a second here).
  const double seconds = SecondsOf([&] { error = ErrorOf([] { ConfigNode::FromString(AliasBomb(9), "bomb.yaml"); }); });
  EXPECT_THAT(error, HasSubstr("bomb.yaml: more than " + std::to_string(kMaxInputNodes)));
  EXPECT_THAT(error, HasSubstr("aliases are expanded"));
  EXPECT_LT(seconds, /*max_s=*/20.0);
  // The same bomb as a camera file and as a detector config.
  const std::string dir = testing::MakeTempDir("alias_bomb");
  WriteFileAtomic(dir + "/camera.yaml", AliasBomb(9));
  EXPECT_THAT(ErrorOf([&] { LoadCameraFile(dir + "/camera.yaml"); }), HasSubstr("aliases are expanded"));
}

// Random JSON trees of every kind of value, strings full of brackets, quotes and escapes:
// the byte scan must accept every one within the depth budget and refuse the same tree
// wrapped past it.
nlohmann::json RandomJson(Rng& rng, int depth) {
  const double u = rng.Uniform();
  if (depth <= 0 || u < 0.3) {
    const int kind = static_cast<int>(rng.Uniform() * 5);
    if (kind == 0) return rng.Normal(0, 1e6);
    if (kind == 1) return rng.Uniform() < 0.5;
    if (kind == 2) return nullptr;
    std::string s;
    const std::string alphabet = "[]{}\",:\\ab\n\t";
    for (int i = 0, n = static_cast<int>(rng.Uniform() * 12); i < n; ++i) {
      s += alphabet[static_cast<size_t>(rng.Uniform() * alphabet.size()) % alphabet.size()];
    }
    return s;
  }
  const int n = static_cast<int>(rng.Uniform() * 4);
  if (u < 0.65) {
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < n; ++i) a.push_back(RandomJson(rng, depth - 1));
    return a;
  }
  nlohmann::json o = nlohmann::json::object();
  for (int i = 0; i < n; ++i) o["k{[\"" + std::to_string(i)] = RandomJson(rng, depth - 1);
  return o;
}

int DepthOf(const nlohmann::json& j) {
  int d = 0;
  if (j.is_structured()) {
    for (const auto& v : j) d = std::max(d, DepthOf(v));
    return d + 1;
  }
  return 0;
}

TEST(InputBudget, JsonScanAcceptsTreesWithinTheDepthAndRefusesDeeperOnes) {
  Rng rng(20261225);
  for (int trial = 0; trial < 300; ++trial) {
    nlohmann::json j = RandomJson(rng, 1 + trial % 12);
    const int depth = DepthOf(j);
    EXPECT_NO_THROW(CheckJsonBudget(j.dump(), "random.json")) << j.dump();
    EXPECT_NO_THROW(CheckJsonBudget(j.dump(2), "random.json"));
    // Wrapped so that it is one level past the budget.
    nlohmann::json deep = j;
    for (int k = depth; k <= kMaxInputDepth; ++k) deep = nlohmann::json::array({deep});
    EXPECT_THAT(ErrorOf([&] { CheckJsonBudget(deep.dump(), "deep.json"); }),
                HasSubstr("deep.json: nested deeper than " + std::to_string(kMaxInputDepth)));
  }
}

TEST(InputBudget, DeepAndHugeJsonFilesAreOneLineErrors) {
  const std::string dir = testing::MakeTempDir("deep_json");
  // 200,000 levels: nlohmann parses it without recursion, but nothing ringsim reads nests so.
  WriteFileAtomic(dir + "/000000.json", std::string(200000, '[') + std::string(200000, ']'));
  EXPECT_THAT(ErrorOf([&] { LoadFrameTruth(dir + "/000000.json"); }), HasSubstr("nested deeper than"));
  std::string many = "[0";
  for (int64_t i = 0; i < kMaxInputNodes; ++i) many += ",0";
  WriteFileAtomic(dir + "/many.json", many + "]");
  EXPECT_THAT(ErrorOf([&] { LoadJsonFile(dir + "/many.json"); }), HasSubstr("values"));
}

// ---- detector options past their library's range ------------------------------------------

std::string DetectorError(const std::string& name, const std::string& options_yaml) {
  return ErrorOf([&] {
    DetectorRequest request;
    request.name = name;
    request.options = ConfigNode::FromString(options_yaml, "det.yaml");
    CreateDetector(request);
  });
}

TEST(DetectorOptions, ValuesPastOpenCvsAndLibapriltagsRangesAreRefusedByKey) {
  // Each crashed (SIGSEGV), hung, or threw from OpenCV before.
  const std::vector<std::pair<std::string, std::string>> aruco = {
      {"marker_border_bits", "2147483647"},
      {"marker_border_bits", "100000"},
      {"corner_refinement_win_size", "1000"},
      {"perspective_remove_pixel_per_cell", "100000"},
      {"polygonal_approx_accuracy_rate", "1e300"},
      {"adaptive_thresh_win_size_max", "100000"},
      {"min_side_length_canonical_img", "1000000"},
      {"april_tag_quad_sigma", "1e300"},
      {"april_tag_max_nmaxima", "100000"},
      {"max_marker_perimeter_rate", "1e300"},
  };
  for (const auto& [key, value] : aruco) {
    EXPECT_THAT(DetectorError("aruco", key + ": " + value), HasSubstr("det.yaml:" + key + ": must be"))
        << key << " = " << value;
  }
  EXPECT_THAT(DetectorError("aruco", "adaptive_thresh_win_size_max: 1001\nadaptive_thresh_win_size_step: 1\n"),
              HasSubstr("adaptive_thresh_win_size_step"));
  EXPECT_THAT(DetectorError("apriltag", "max_nmaxima: 100000"), HasSubstr("det.yaml:max_nmaxima: must be in [1, 32]"));
  // The bounds themselves are accepted.
  EXPECT_EQ(DetectorError("aruco", "marker_border_bits: 8\nperspective_remove_pixel_per_cell: 64\n"
                                   "corner_refinement_win_size: 100\ncorner_refinement: SUBPIX\n"),
            "<no error>");
}

TEST(DetectorOptions, ArucoAtItsBoundsDetectsOnImagesOfEverySize) {
  // Options at their upper bounds on images from 1 x 1 to 320 x 240: no OpenCV exception
  // escapes (cornerSubPix's window is narrowed to the image), and no error either.
  DetectorRequest request;
  request.name = "aruco";
  request.options = ConfigNode::FromString(
      "marker_border_bits: 8\nperspective_remove_pixel_per_cell: 64\ncorner_refinement_win_size: 100\n"
      "corner_refinement: SUBPIX\nadaptive_thresh_win_size_max: 1001\nadaptive_thresh_win_size_step: 16\n",
      "det.yaml");
  const auto detector = CreateDetector(request);
  Rng rng(7);
  CameraIntrinsics camera;
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {6, 9}, {24, 24}, {205, 17}, {320, 240}}) {
    ImageU8 image(w, h, 0);
    for (size_t i = 0; i < image.size(); ++i) image.data()[i] = rng.Uniform() < 0.5 ? 0 : 255;
    camera.width = w;
    camera.height = h;
    camera.fx = camera.fy = 300;
    camera.cx = w / 2.0;
    camera.cy = h / 2.0;
    const double seconds = SecondsOf([&] { EXPECT_NO_THROW(detector->Detect(image, camera)) << w << "x" << h; });
    EXPECT_LT(seconds, /*max_s=*/30.0);
  }
}

// ---- sweep.json ------------------------------------------------------------------------

TEST(SweepManifest, TamperedFilesAreErrorsNamingTheKey) {
  const std::string dir = testing::MakeTempDir("manifest");
  const nlohmann::json good = {{"schema", "ringsim.sweep/1"},
                               {"fingerprint", {{"hash", "abc"}}},
                               {"shard", "0/1"},
                               {"planned_frames", 10}};
  WriteFileAtomic(dir + "/sweep.json", good.dump());
  EXPECT_EQ(ReadSweepManifest(dir + "/sweep.json").planned_frames, 10);
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> cases = {
      {[](nlohmann::json& j) { j.erase("fingerprint"); }, "fingerprint: missing"},
      {[](nlohmann::json& j) { j["schema"] = 5; }, "schema: expected"},
      {[](nlohmann::json& j) { j["planned_frames"] = "many"; }, "planned_frames: expected"},
      {[](nlohmann::json& j) { j["planned_frames"] = -3; }, "planned_frames: expected"},
      {[](nlohmann::json& j) { j["shard"] = 1; }, "shard: expected"},
      {[](nlohmann::json& j) { j["shard"] = "3/2"; }, "shard: expected"},
      {[](nlohmann::json& j) { j["fingerprint"]["overrides"] = 5; }, "fingerprint.overrides: expected"},
      {[](nlohmann::json& j) { j["fingerprint"]["overrides"] = {1, 2}; }, "fingerprint.overrides[0]: expected"},
      {[](nlohmann::json& j) { j = nlohmann::json::array({j}); }, " expected a JSON object"},
  };
  for (const auto& [tamper, message] : cases) {
    nlohmann::json j = good;
    tamper(j);
    WriteFileAtomic(dir + "/sweep.json", j.dump());
    EXPECT_THAT(ErrorOf([&] { ReadSweepManifest(dir + "/sweep.json"); }), HasSubstr("sweep.json:" + message))
        << j.dump();
  }
}

// ---- labels ----------------------------------------------------------------------------

nlohmann::json GoodLabel() {
  FrameTruth truth;
  truth.image = "000000.png";
  truth.camera.width = 640;
  truth.camera.height = 480;
  truth.camera.fx = truth.camera.fy = 800;
  truth.camera.cx = 319.5;
  truth.camera.cy = 239.5;
  TruthMarker m;
  m.family = "ring";
  m.size_m = 0.09;
  m.cam_from_marker.translation_m = Eigen::Vector3d(0, 0, 1);
  truth.markers.push_back(m);
  return FrameTruthToJson(truth);
}

TEST(FrameLabel, FilesOutsideTheFolderAndValuesOutOfRangeAreRefused) {
  EXPECT_NO_THROW(FrameTruthFromJson(GoodLabel(), "000000.json"));
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> cases = {
      {[](nlohmann::json& j) { j["image"] = "/etc/passwd"; }, "000000.json:image: must name a file inside"},
      {[](nlohmann::json& j) { j["image"] = "../other/000000.png"; }, "000000.json:image: must name a file inside"},
      {[](nlohmann::json& j) { j["image"] = "a/../../x.png"; }, "000000.json:image: must name a file inside"},
      {[](nlohmann::json& j) { j["markers"][0]["size_m"] = -3; }, "000000.json:markers[0].size_m: must be"},
      {[](nlohmann::json& j) { j["markers"][0]["visible_fraction"] = 7.5; },
       "000000.json:markers[0].visible_fraction: must be in [0, 1]"},
      // A reflection (det -1) used to pass as a rotation: the truth became the identity.
      {[](nlohmann::json& j) { j["markers"][0]["cam_from_marker"]["rotation"] = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}; },
       "000000.json:markers[0].cam_from_marker.rotation: a reflection"},
  };
  for (const auto& [tamper, message] : cases) {
    nlohmann::json j = GoodLabel();
    tamper(j);
    EXPECT_THAT(ErrorOf([&] { FrameTruthFromJson(j, "000000.json"); }), HasSubstr(message)) << j.dump();
  }
  // A pose that is not finite (motion values of 1e300) is refused when the label is written,
  // instead of becoming null that no reader accepts.
  FrameTruth truth = FrameTruthFromJson(GoodLabel(), "000000.json");
  truth.markers[0].cam_from_marker_open = truth.markers[0].cam_from_marker;
  truth.markers[0].cam_from_marker_open->translation_m.x() = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ErrorOf([&] { FrameTruthToJson(truth); }), HasSubstr("markers[0].cam_from_marker_open: the pose is not finite"));
  EXPECT_TRUE(IsPathInsideFolder("images/000000.png"));
  EXPECT_FALSE(IsPathInsideFolder(""));
}

// Motion values of 1e300 (each axis's speed, m/s or deg/s) move or turn the shutter poses
// by 1e297: the frame is refused naming the scene and the marker's key, before its PNG.
TEST(FrameLabel, ShutterPosesFarOutOfRangeAreRefusedBeforeAnyFileOfTheFrame) {
  const std::string dir = testing::MakeTempDir("motion_1e300");
  const std::string preset = testing::SourcePath("configs/cameras/jhsm130bs_640x480.yaml");
  for (const std::string motion : {"velocity_m_per_s: [1e300, 0, 0]", "angular_velocity_deg_per_s: [0, 1e300, 0]"}) {
    const std::string scene_path = dir + "/scene.yaml";
    WriteFileAtomic(scene_path, "camera: {preset: " + preset + "}\nrender: {samples_per_pixel: 1}\n"
                                "motion: {" + motion + ", time_samples: 1}\n"
                                "markers:\n  - {family: ring, id: 0, size_mm: 90,"
                                " cam_from_marker: {rvec_rad: [3.14159265, 0, 0], translation_m: [0, 0, 2]}}\n");
    const Scene scene = LoadSceneFile(scene_path, "");
    const std::string out = dir + (motion[0] == 'v' ? "/out_velocity" : "/out_angular");
    std::filesystem::create_directories(out);
    EXPECT_THAT(ErrorOf([&] { RenderFrameToFiles(scene, out, 0, 1, FrameJobOptions()); }),
                HasSubstr(scene_path + ":markers[0].cam_from_marker_open"))
        << motion;
    EXPECT_TRUE(std::filesystem::is_empty(out)) << motion;
  }
}

// ---- camera files ----------------------------------------------------------------------

// The fuzz corpus's camera files of the probe (selector byte first), each accepted before.
std::string CameraFileError(const std::string& seed, const std::string& name,
                            const std::vector<std::pair<std::string, std::string>>& edits = {}) {
  std::string text = ReadFileBytes(testing::SourcePath("tests/fuzz/camera_file/" + seed)).substr(1);
  for (const auto& [from, to] : edits) {
    const size_t at = text.find(from);
    if (at == std::string::npos) return "<test setup: '" + from + "' not in " + seed + ">";
    text.replace(at, from.size(), to);
  }
  const std::string path = testing::MakeTempDir("camera_file") + "/" + name;
  WriteFileAtomic(path, text);
  return ErrorOf([&] { LoadCameraFile(path); });
}

TEST(CameraFile, OpenCvAndRos1FilesAreHeldToTheRos2Rules) {
  EXPECT_EQ(CameraFileError("seed_opencv.yaml", "ok.yaml"), "<no error>");
  EXPECT_EQ(CameraFileError("seed_ros.yaml", "ok.yaml"), "<no error>");
  EXPECT_THAT(CameraFileError("crash_opencv_misspelt_distortion.yaml", "c.yaml"),
              HasSubstr("c.yaml:distortion_coeficients: unknown key"));
  EXPECT_THAT(CameraFileError("crash_opencv_skew.yaml", "c.yaml"), HasSubstr("c.yaml:camera_matrix: expected [fx, 0, cx"));
  EXPECT_THAT(CameraFileError("crash_opencv_skew.yaml", "c.yaml",
                              {{"250., 342.37, 0., 536.01, 235.53, 0., 0., 1.", "0., 342.37, 0., 536.01, 235.53, 3., 4., 0."}}),
              HasSubstr("c.yaml:camera_matrix: expected [fx, 0, cx"));
  EXPECT_THAT(CameraFileError("crash_opencv_rows_cols.yaml", "c.yaml"), HasSubstr("c.yaml:camera_matrix: rows x cols = 2 x 2"));
  EXPECT_THAT(CameraFileError("crash_ros1_short_matrices.yaml", "c.yaml"),
              HasSubstr("c.yaml:distortion_coefficients: plumb_bob has 5 coefficients"));
  const std::pair<std::string, std::string> five_d = {"cols: 4, data: [-0.27, 0.02, 0.0, 0.0]",
                                                       "cols: 5, data: [-0.27, 0.02, 0.0, 0.0, 0.0]"};
  const std::pair<std::string, std::string> nine_r = {"{rows: 1, cols: 3, data: [1, 0, 0]}",
                                                      "{rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}"};
  EXPECT_THAT(CameraFileError("crash_ros1_short_matrices.yaml", "c.yaml", {five_d}),
              HasSubstr("c.yaml:rectification_matrix.data: expected at least 9 numbers"));
  EXPECT_THAT(CameraFileError("crash_ros1_short_matrices.yaml", "c.yaml", {five_d, nine_r}),
              HasSubstr("c.yaml:projection_matrix.data: expected at least 12 numbers"));
  // A label's camera of another model is refused, not read as opencv.
  nlohmann::json label = GoodLabel();
  label["camera"]["model"] = "fisheye";
  EXPECT_THAT(ErrorOf([&] { FrameTruthFromJson(label, "000000.json"); }), HasSubstr("000000.json:camera.model: only \"opencv\""));
}

// ---- images ----------------------------------------------------------------------------

TEST(ImageBytes, DataTooSmallForItsSizeIsRefusedBeforeDecodingAndRealImagesStillDecode) {
  // Ground truth both ways: OpenCV's PNGs at every compression level, uniform (the most
  // compressible) and random, and its JPEGs, decode to the pixels they were made from...
  Rng rng(31);
  for (int trial = 0; trial < 24; ++trial) {
    const int w = 1 + static_cast<int>(rng.Uniform() * 700), h = 1 + static_cast<int>(rng.Uniform() * 500);
    cv::Mat grey(h, w, CV_8UC1, cv::Scalar(trial % 3 == 0 ? 0 : 200));
    if (trial % 2) cv::randu(grey, 0, 256);
    std::vector<uint8_t> png;
    cv::imencode(".png", grey, png, {cv::IMWRITE_PNG_COMPRESSION, trial % 10});
    const ImageU8 decoded = DecodeGreyImage(std::string(png.begin(), png.end()), "ok.png");
    ASSERT_EQ(decoded.width(), w);
    ASSERT_EQ(decoded.height(), h);
    EXPECT_EQ(std::memcmp(decoded.data(), grey.data, decoded.size()), 0);
    std::vector<uint8_t> jpg;
    cv::imencode(".jpg", grey, jpg, {cv::IMWRITE_JPEG_QUALITY, 50 + trial});
    EXPECT_EQ(DecodeGreyImage(std::string(jpg.begin(), jpg.end()), "ok.jpg").width(), w);
  }
  // ...and what the probe found is refused with one line: a 16384^2 RGBA16 PNG of 69 bytes,
  // a JPEG cut in half with its end marker appended, a 2 KB JPEG claiming 8192^2.
  const std::string dir = testing::SourcePath("tests/fuzz/image_decode");
  EXPECT_THAT(ErrorOf([&] { DecodeGreyImage(ReadFileBytes(dir + "/crash_png_16384_rgba16_tiny.png"), "t.png"); }),
              HasSubstr("t.png: image is 16384x16384 pixels, above the limit"));
  ImageLimits wide;
  wide.max_pixels = int64_t{1} << 28;
  EXPECT_THAT(ErrorOf([&] { DecodeGreyImage(ReadFileBytes(dir + "/crash_png_16384_rgba16_tiny.png"), "t.png", wide); }),
              HasSubstr("t.png: truncated PNG"));
  EXPECT_THAT(ErrorOf([&] { DecodeGreyImage(ReadFileBytes(dir + "/crash_jpeg_half_with_eoi.jpg"), "h.jpg"); }),
              HasSubstr("h.jpg: "));
  cv::Mat big(8192, 8192, CV_8UC1, cv::Scalar(0));
  cv::randu(big(cv::Rect(0, 0, 64, 64)), 0, 256);
  std::vector<uint8_t> jpg;
  cv::imencode(".jpg", big, jpg);
  std::string cut(jpg.begin(), jpg.begin() + 2048);
  cut += "\xff\xd9";
  EXPECT_THAT(ErrorOf([&] { DecodeGreyImage(cut, "c.jpg"); }), HasSubstr("c.jpg: truncated JPEG"));
  EXPECT_EQ(DecodeGreyImage(std::string(jpg.begin(), jpg.end()), "whole.jpg").width(), 8192);
}

// ---- experiments -----------------------------------------------------------------------

std::string ExperimentError(const std::string& replace, const std::string& with) {
  std::string text = ReadFileBytes(testing::SourcePath("configs/experiments/quickstart.yaml"));
  const size_t at = text.find(replace);
  if (at == std::string::npos) return "<test setup: '" + replace + "' not in quickstart.yaml>";
  text.replace(at, replace.size(), with);
  // In the layout of configs/ (links), so that its relative paths (scenes/, ../../cameras/)
  // resolve as they do beside the original.
  const std::string dir = testing::MakeTempDir("hostile_experiment");
  std::filesystem::create_directories(dir + "/experiments");
  std::error_code ec;
  std::filesystem::create_directory_symlink(testing::SourcePath("configs/experiments/scenes"),
                                            dir + "/experiments/scenes", ec);
  for (const char* sub : {"cameras", "scenes", "detectors"}) {
    std::filesystem::create_directory_symlink(testing::SourcePath(std::string("configs/") + sub), dir + "/" + sub, ec);
  }
  WriteFileAtomic(dir + "/experiments/experiment.yaml", text);
  return ErrorOf([&] { LoadExperiment(dir + "/experiments/experiment.yaml"); });
}

TEST(ExperimentFile, ListsOfTheWrongKindAndAxesOutOfRangeAreErrors) {
  EXPECT_EQ(ExperimentError("groups: point", "groups: point"), "<no error>");
  EXPECT_THAT(ExperimentError("groups: point", "groups: [{a: 1}]"), HasSubstr("groups[0]: expected an axis name"));
  EXPECT_THAT(ExperimentError("groups: point", "groups: [[distance_m]]"), HasSubstr("groups[0]: expected an axis name"));
  EXPECT_THAT(ExperimentError("  yaw_deg: [0, 30]", "  camera: [{a: 1}]"),
              HasSubstr("sweep.camera[0]: expected a camera preset name"));
  // 10^299 values used to wrap to a count of 0: "0 frames", rc 0.
  EXPECT_THAT(ExperimentError("  yaw_deg: [0, 30]", "  exposure_us: {from: 0, to: 1e300, step: 10}"),
              HasSubstr("sweep.exposure_us.step: gives more than 100000 values"));
  EXPECT_THAT(ExperimentError("distance_m: [1.0, 2.0, 3.0]", "distance_m: [1.0, 1e300]"),
              HasSubstr("sweep.distance_m[1]: value 1e+300 out of range"));
  EXPECT_THAT(ExperimentError("  yaw_deg: [0, 30]", "  size_mm: [1e300]"), HasSubstr("sweep.size_mm[0]: value"));
  EXPECT_THAT(ExperimentError("  yaw_deg: [0, 30]", "  offset_x_mm: [0, 1e300]"), HasSubstr("sweep.offset_x_mm[1]"));
  // Scenes refuse a marker at z <= 0; an experiment's offsets put one there as well.
  EXPECT_THAT(ExperimentError("{family: ring, id: 0, size_mm: 90}", "{family: ring, id: 0, size_mm: 90, offset_mm: [0, 0, 2500]}"),
              HasSubstr("sweep: marker 0 at sweep point 0 is at or behind the camera"));
  EXPECT_THAT(ExperimentError("groups: point", "groups: point\narm_repeatability: {translation_sigma_mm: 1e300}"),
              HasSubstr("arm_repeatability.translation_sigma_mm: must be <="));
}

}  // namespace
}  // namespace ringsim
