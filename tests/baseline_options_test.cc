// Detector options: bad values fail with an Error naming the file and key; good values reach
// the library (a changed option changes what the detector accepts).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <memory>
#include <random>
#include <utility>
#include <vector>
#include <filesystem>
#include <string>

#include "core/config.h"
#include "core/error.h"
#include "detector/apriltag_detector.h"
#include "detector/aruco_detector.h"
#include "detector/checkerboard_detector.h"
#include "detector/detector.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

// The Error message thrown by CreateDetector for `yaml` as `name`'s options ("" if none).
std::string ErrorFor(const std::string& name, const std::string& yaml) {
  DetectorRequest request;
  request.name = name;
  if (!yaml.empty()) request.options = ConfigNode::FromString(yaml, "opts.yaml");
  try {
    CreateDetector(request);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void ExpectError(const std::string& name, const std::string& yaml, const std::string& key) {
  const std::string message = ErrorFor(name, yaml);
  ASSERT_FALSE(message.empty()) << name << " accepted: " << yaml;
  EXPECT_NE(message.find("opts.yaml"), std::string::npos) << message;
  EXPECT_NE(message.find(key), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
}

// The ArUco ranges against OpenCV 4.6's aruco.cpp: each lower bound is one of its CV_Asserts
// (the value itself accepted, the next one below refused); the cell margin stops below 0.5,
// where OpenCV's cell of cellSize - 2 int(rate cellSize) px is empty (it asserts only <= 1).
TEST(DetectorOptions, ArucoRangesFollowOpenCvsAsserts) {
  const std::vector<std::pair<std::string, std::string>> accepted_refused = {
      {"adaptive_thresh_win_size_min: 3\n", "adaptive_thresh_win_size_min: 2\n"},
      {"adaptive_thresh_win_size_step: 1\n", "adaptive_thresh_win_size_step: 0\n"},
      {"min_marker_perimeter_rate: 0.001\n", "min_marker_perimeter_rate: 0\n"},
      {"polygonal_approx_accuracy_rate: 0.001\n", "polygonal_approx_accuracy_rate: 0\n"},
      {"min_corner_distance_rate: 0\n", "min_corner_distance_rate: -0.01\n"},
      {"min_distance_to_border: 0\n", "min_distance_to_border: -1\n"},
      {"min_marker_distance_rate: 0\n", "min_marker_distance_rate: -0.01\n"},
      {"marker_border_bits: 1\n", "marker_border_bits: 0\n"},
      {"perspective_remove_pixel_per_cell: 1\n", "perspective_remove_pixel_per_cell: 0\n"},
      {"min_otsu_std_dev: 0\n", "min_otsu_std_dev: -1\n"},
      {"corner_refinement_win_size: 1\n", "corner_refinement_win_size: 0\n"},
      {"corner_refinement_max_iterations: 1\n", "corner_refinement_max_iterations: 0\n"},
      {"corner_refinement_min_accuracy: 0.001\n", "corner_refinement_min_accuracy: 0\n"},
      {"perspective_remove_ignored_margin_per_cell: 0.49\n", "perspective_remove_ignored_margin_per_cell: 0.5\n"},
      {"april_tag_critical_rad: 1.57\n", "april_tag_critical_rad: 1.5707963267948966\n"},
  };
  for (const auto& [accepted, refused] : accepted_refused) {
    EXPECT_EQ(ErrorFor("aruco", accepted), "") << accepted;
    const std::string key = refused.substr(0, refused.find(':'));
    ExpectError("aruco", refused, key);
  }
}

TEST(DetectorOptions, BadOptionsNameFileAndKey) {
  ExpectError("aruco", "dictionary: DICT_9X9_50\n", "dictionary");
  ExpectError("aruco", "corner_refinement: BEST\n", "corner_refinement");
  ExpectError("aruco", "adaptive_thresh_win_size_min: 1\n", "adaptive_thresh_win_size_min");
  ExpectError("aruco", "adaptive_thresh_win_size_min: 9\nadaptive_thresh_win_size_max: 5\n",
              "adaptive_thresh_win_size_max");
  ExpectError("aruco", "min_marker_perimeter: 0.1\n", "min_marker_perimeter");  // misspelt
  ExpectError("apriltag", "quad_decimate: -2\n", "quad_decimate");
  ExpectError("apriltag", "tag_family: tag99h99\n", "tag_family");
  ExpectError("apriltag", "nthreads: 0\n", "nthreads");
  ExpectError("apriltag", "max_hamming: 4\n", "max_hamming");
  ExpectError("checkerboard", "inner_corners: [1, 1]\n", "inner_corners");
  ExpectError("checkerboard", "squares: [2, 2]\n", "squares");
  // OpenCV's own minimum is 3 x 3 inner corners, for both methods: an error here, not an
  // OpenCV exception at the first image.
  ExpectError("checkerboard", "squares: [3, 7]\n", "squares");
  ExpectError("checkerboard", "inner_corners: [2, 6]\nmethod: sb\n", "inner_corners");
  ExpectError("checkerboard", "squares: [7.5, 6]\n", "squares");
  ExpectError("checkerboard", "squares: [7, 6]\ninner_corners: [6, 5]\n", "inner_corners");
  ExpectError("checkerboard", "method: magic\n", "method");
  ExpectError("checkerboard", "square_mm: -3\n", "square_mm");
  ExpectError("checkerboard", "pose_method: dlt\n", "pose_method");
  ExpectError("checkerboard", "time_budget_ms: -1\n", "time_budget_ms");
  ExpectError("checkerboard", "search_max_side_px: 10\n", "search_max_side_px");
}

TEST(DetectorOptions, UnknownDetectorName) {
  DetectorRequest request;
  request.name = "qr";
  try {
    CreateDetector(request);
    FAIL() << "accepted an unknown detector";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("qr"), std::string::npos);
  }
}

// Every file shipped in configs/detectors/ names its detector and builds it (a new file is
// covered without editing this test).
TEST(DetectorOptions, ShippedConfigsLoad) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(testing::SourcePath("configs/detectors"))) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  }
  ASSERT_GE(files.size(), 5u);
  const auto names = DetectorNames();
  for (const std::string& file : files) {
    const DetectorConfigFile config = LoadDetectorConfigFile(file);
    // `ringsim bench` matches files by this key
    EXPECT_NE(std::find(names.begin(), names.end(), config.detector), names.end()) << file;
    DetectorRequest request;
    request.name = config.detector;
    request.options = config.options;
    EXPECT_NO_THROW(CreateDetector(request)) << file;
  }
}

TEST(DetectorOptions, ParsedValuesReachTheOptions) {
  const auto april = ParseAprilTagOptions(
      ConfigNode::FromString("tag_family: tag25h9\nquad_decimate: 1\nquad_sigma: 0.8\n"
                             "refine_edges: false\nnthreads: 2\ndecode_sharpening: 0.5\n",
                             "a.yaml"),
      {});
  EXPECT_EQ(april.tag_family, "tag25h9");
  EXPECT_EQ(april.quad_decimate, 1);
  EXPECT_DOUBLE_EQ(april.quad_sigma, 0.8);
  EXPECT_FALSE(april.refine_edges);
  EXPECT_EQ(april.nthreads, 2);
  EXPECT_DOUBLE_EQ(april.decode_sharpening, 0.5);

  const auto aruco = ParseArucoOptions(
      ConfigNode::FromString("dictionary: DICT_APRILTAG_36h11\ncorner_refinement: CONTOUR\n"
                             "min_otsu_std_dev: 3\nuse_aruco3_detection: true\n",
                             "b.yaml"),
      {});
  EXPECT_EQ(aruco.dictionary, "DICT_APRILTAG_36h11");
  EXPECT_EQ(aruco.corner_refinement, "CONTOUR");
  EXPECT_DOUBLE_EQ(aruco.min_otsu_std_dev, 3);
  EXPECT_TRUE(aruco.use_aruco3_detection);

  CheckerboardDetectorOptions board_defaults;
  board_defaults.layout.square_m = 0.09 / 7;
  const auto board = ParseCheckerboardOptions(
      ConfigNode::FromString("inner_corners: [9, 6]\nsquare_mm: 25\nmethod: sb\n", "c.yaml"),
      board_defaults);
  EXPECT_EQ(board.layout.squares_x, 10);
  EXPECT_EQ(board.layout.squares_y, 7);
  EXPECT_DOUBLE_EQ(board.layout.square_m, 0.025);
  EXPECT_EQ(board.method, "sb");
  // Without square_mm the board keeps its physical size rule (size = square x squares_x).
  const auto resized = ParseCheckerboardOptions(
      ConfigNode::FromString("squares: [9, 7]\n", "d.yaml"), board_defaults);
  EXPECT_NEAR(resized.layout.square_m * 9, 0.09, 1e-12);
}

TEST(DetectorOptions, EveryAprilTagFamilyAndArucoDictionaryOpens) {
  for (const auto& family : AprilTagFamilies()) {
    DetectorRequest request;
    request.name = "apriltag";
    // max_hamming 0: the big families (52h13: 48714 codes) would build huge decode tables.
    request.options = ConfigNode::FromString("tag_family: " + family + "\nmax_hamming: 0\n", "f.yaml");
    EXPECT_NO_THROW(CreateDetector(request)) << family;
  }
  for (const auto& dictionary : ArucoDictionaries()) {
    DetectorRequest request;
    request.name = "aruco";
    request.options = ConfigNode::FromString("dictionary: " + dictionary + "\n", "f.yaml");
    EXPECT_NO_THROW(CreateDetector(request)) << dictionary;
  }
}

// OpenCV's search ran over 300 s on a 20000^2 image. The wrapper refuses
// images above its stated limit (a key the config can raise) before searching.
TEST(BaselineOptions, CheckerboardRefusesImagesAboveItsPixelLimit) {
  DetectorRequest request;
  request.name = "checkerboard";
  request.options = ConfigNode::FromString("max_image_pixels: 400\n", "board.yaml");
  std::unique_ptr<Detector> detector = CreateDetector(request);
  CameraIntrinsics camera;
  camera.width = 21;
  camera.height = 20;
  camera.fx = camera.fy = 30;
  camera.cx = 10;
  camera.cy = 9.5;
  const std::string error = testing::ErrorOf([&] { detector->Detect(ImageU8(21, 20, 128), camera); });
  EXPECT_NE(error.find("checkerboard.max_image_pixels"), std::string::npos) << error;
  camera.width = 20;
  camera.cx = 9.5;
  EXPECT_TRUE(detector->Detect(ImageU8(20, 20, 128), camera).empty());
  // The default is 2^24 pixels.
  EXPECT_EQ(CheckerboardDetectorOptions().max_image_pixels, int64_t{1} << 24);
}

// Found by fuzz_detector_config: max_hamming 3 (or 2 with the big families) made libapriltag
// build a decode table of gigabytes. Its size is estimated from the family and refused
// above max_decode_table_mb; only CheckInto runs here, so no table is built.
TEST(BaselineOptions, AprilTagDecodeTablesAboveTheLimitAreRefused) {
  AprilTagDetectorOptions o;
  o.tag_family = "tagStandard52h13";  // 48714 codes of 52 bits: about 6 GB at max_hamming 2
  o.max_hamming = 2;
  EXPECT_NE(testing::ErrorOf([&] { ThrowIfInvalid(o, "t.yaml"); }).find("t.yaml:max_hamming: with tagStandard52h13"),
            std::string::npos);
  o.max_decode_table_mb = 8192;
  EXPECT_EQ(testing::ErrorOf([&] { ThrowIfInvalid(o, "t.yaml"); }), "<no error>");
  o.max_decode_table_mb = 1024;
  o.max_hamming = 1;
  EXPECT_EQ(testing::ErrorOf([&] { ThrowIfInvalid(o, "t.yaml"); }), "<no error>");
  o.tag_family = "tag36h11";  // the default family: 36 MB at 2, 1.2 GB at 3
  for (int h = 0; h <= 2; ++h) {
    o.max_hamming = h;
    EXPECT_EQ(testing::ErrorOf([&] { ThrowIfInvalid(o, "t.yaml"); }), "<no error>") << h;
  }
  o.max_hamming = 3;
  EXPECT_NE(testing::ErrorOf([&] { ThrowIfInvalid(o, "t.yaml"); }).find("max_decode_table_mb"), std::string::npos);
  o.max_decode_table_mb = 1300;
  EXPECT_EQ(testing::ErrorOf([&] { ThrowIfInvalid(o, "t.yaml"); }), "<no error>");
}

// Found by fuzz_detectors_image (a 100 s run, seed 7): the checkerboard detector on an 8 x 8
// image let OpenCV's adaptiveThreshold assertion (its block size rounds to 1) escape as a
// cv::Exception, which the command line reports as rc 3. Every detector on every small
// image, with flat, random and board-like pixels, either finds nothing or finds something:
// it never throws.
TEST(BaselineOptions, EveryDetectorTakesTinyImages) {
  // name, preset, options; AprilTag at each decimation path of libapriltag (none, 1.5, integer).
  const std::vector<std::array<std::string, 3>> detectors = {
      {"apriltag", "default", ""},
      {"apriltag", "default", "quad_decimate: 1\n"},
      {"apriltag", "default", "quad_decimate: 1.5\n"},
      {"apriltag", "default", "quad_decimate: 4\n"},
      {"apriltag", "default", "tag_family: tag16h5\n"},
      {"aruco", "default", ""},
      {"checkerboard", "default", ""},
      {"checkerboard", "default", "method: sb\n"},
      {"ring", "default", ""},
      {"ring", "paper", ""}};
  std::mt19937 rng(16);
  for (const auto& [name, preset, yaml] : detectors) {
    DetectorRequest request;
    request.name = name;
    request.preset = preset;
    if (!yaml.empty()) request.options = ConfigNode::FromString(yaml, "board.yaml");
    std::unique_ptr<Detector> detector = CreateDetector(request);
    for (int height = 1; height <= 40; height += (height < 20 ? 1 : 3)) {
      for (int width = 1; width <= 40; width += (width < 20 ? 1 : 3)) {
        CameraIntrinsics camera;
        camera.width = width;
        camera.height = height;
        camera.fx = camera.fy = 1.2 * width;
        camera.cx = (width - 1) / 2.0;
        camera.cy = (height - 1) / 2.0;
        for (int content = 0; content < 3; ++content) {
          ImageU8 image(width, height, 128);
          for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) {
              uint8_t& v = image.data()[y * width + x];
              if (content == 1) v = static_cast<uint8_t>(rng() & 255);
              if (content == 2) v = ((x / 3 + y / 3) % 2) ? 230 : 20;
            }
          }
          EXPECT_NO_THROW(detector->Detect(image, camera))
              << name << " " << preset << " " << yaml << " " << width << " x " << height << " content " << content;
        }
      }
    }
  }
}

// The classic search on a shrunk copy (search_max_side_px) must not hand OpenCV a copy
// below its smallest side either: a long thin image shrinks to a few rows.
TEST(BaselineOptions, CheckerboardShrunkSearchTakesThinImages) {
  DetectorRequest request;
  request.name = "checkerboard";
  request.options = ConfigNode::FromString("search_max_side_px: 64\n", "board.yaml");
  std::unique_ptr<Detector> detector = CreateDetector(request);
  for (const auto& [width, height] : {std::pair{1000, 40}, std::pair{40, 1000}, std::pair{300, 15}}) {
    CameraIntrinsics camera;
    camera.width = width;
    camera.height = height;
    camera.fx = camera.fy = 1.2 * width;
    camera.cx = (width - 1) / 2.0;
    camera.cy = (height - 1) / 2.0;
    ImageU8 image(width, height);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) image.data()[y * width + x] = ((x / 3 + y / 3) % 2) ? 230 : 20;
    }
    EXPECT_NO_THROW(detector->Detect(image, camera)) << width << " x " << height;
  }
}

}  // namespace
}  // namespace ringsim
