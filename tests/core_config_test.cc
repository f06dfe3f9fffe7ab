// Config reading: typed values, and `file:key: message` errors for every kind of bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <tuple>
#include <opencv2/core.hpp>

#include "core/camera_io.h"
#include "core/config.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

TEST(ConfigNode, ReadsTypedValuesWithDefaults) {
  const ConfigNode root = ConfigNode::FromString("a: 1.5\nb: 3\nc: hello\nd: [1, 2, 3]\n", "x.yaml");
  EXPECT_DOUBLE_EQ(root.Number("a"), 1.5);
  EXPECT_EQ(root.Integer("b"), 3);
  EXPECT_EQ(root.String("c"), "hello");
  EXPECT_EQ(root.Numbers("d", 3), (std::vector<double>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(root.Number("missing", 7.0), 7.0);
}

TEST(ConfigNode, ErrorsNameFileAndKey) {
  const ConfigNode root =
      ConfigNode::FromString("camera: {fx: -3, name: cam}\nlist: [1, x]\nn: abc\n", "s.yaml");
  const ConfigNode camera = root.Child("camera");
  EXPECT_THAT(ErrorOf([&] { camera.Number("fx", std::nullopt, 0, 1e9, true); }),
              HasSubstr("s.yaml:camera.fx: must be > 0"));
  EXPECT_THAT(ErrorOf([&] { camera.CheckKeys({"fx"}); }),
              HasSubstr("s.yaml:camera.name: unknown key"));
  EXPECT_THAT(ErrorOf([&] { camera.Number("fy"); }),
              HasSubstr("s.yaml:camera.fy: missing required key"));
  EXPECT_THAT(ErrorOf([&] { root.Numbers("list"); }), HasSubstr("s.yaml:list[1]: expected a number"));
  EXPECT_THAT(ErrorOf([&] { root.Number("n"); }), HasSubstr("s.yaml:n: expected a number"));
  EXPECT_THAT(ErrorOf([&] { root.Choice("n", {"a", "b"}); }), HasSubstr("s.yaml:n: unknown value"));
}

// Integer and Integer64 read one way: the same scalars are integers, both check [min, max]
// and quote the bad value, and Integer refuses what does not fit an int by its range.
TEST(ConfigNode, IntegerAndInteger64AreOneReader) {
  std::mt19937_64 rng(26);
  for (int trial = 0; trial < 200; ++trial) {
    const int shift = static_cast<int>(rng() % 63);
    const int64_t value = static_cast<int64_t>(rng() >> shift) * (rng() % 2 ? 1 : -1);
    const ConfigNode root = ConfigNode::FromString("n: " + std::to_string(value) + "\n", "i.yaml");
    EXPECT_EQ(root.Integer64("n"), value);
    const bool fits_int = value >= std::numeric_limits<int>::min() && value <= std::numeric_limits<int>::max();
    if (fits_int) {
      EXPECT_EQ(root.Integer("n"), static_cast<int>(value));
    } else {
      EXPECT_THAT(ErrorOf([&] { root.Integer("n"); }),
                  HasSubstr("i.yaml:n: must be " + std::string(value < 0 ? ">= " : "<= ")));
    }
    // The bounds hold for both, with the value in the message.
    if (value < INT64_MAX) {
      EXPECT_EQ(ErrorOf([&] { root.Integer64("n", std::nullopt, value + 1); }),
                "i.yaml:n: must be >= " + std::to_string(value + 1) + ", got " + std::to_string(value));
    }
    if (value > INT64_MIN) {
      EXPECT_EQ(ErrorOf([&] { root.Integer64("n", std::nullopt, INT64_MIN, value - 1); }),
                "i.yaml:n: must be <= " + std::to_string(value - 1) + ", got " + std::to_string(value));
    }
  }
  const ConfigNode bad = ConfigNode::FromString("a: 1.5\nb: [1]\nc: x7\n", "b.yaml");
  for (const char* key : {"a", "c"}) {
    const std::string quoted = std::string(", got '") + (key[0] == 'a' ? "1.5" : "x7") + "'";
    EXPECT_EQ(ErrorOf([&] { bad.Integer(key); }), std::string("b.yaml:") + key + ": expected an integer" + quoted);
    EXPECT_EQ(ErrorOf([&] { bad.Integer64(key); }), std::string("b.yaml:") + key + ": expected an integer" + quoted);
  }
  EXPECT_EQ(ErrorOf([&] { bad.Integer64("b"); }), "b.yaml:b: expected an integer");
  EXPECT_EQ(ErrorOf([&] { bad.Integer("b"); }), "b.yaml:b: expected an integer");
}

TEST(ConfigNode, MalformedAndMissingFiles) {
  EXPECT_THAT(ErrorOf([] { ConfigNode::FromString("a: [1, 2\n", "bad.yaml"); }),
              HasSubstr("bad.yaml: malformed YAML at line"));
  EXPECT_THAT(ErrorOf([] { ConfigNode::LoadFile("/nonexistent/x.yaml"); }),
              HasSubstr("/nonexistent/x.yaml: cannot open file"));
}

// Found by the fuzzers in CI: a folder where a file is expected (its read() fails, and
// libstdc++ throws through the iterator), and a JSON number beyond double. Both are one-line
// Errors naming the file.
TEST(ConfigNode, FoldersAndOutOfRangeJsonNumbersAreErrors) {
  const std::string dir = testing::MakeTempDir("folder_as_file");
  EXPECT_THAT(ErrorOf([&] { ReadFileBytes(dir); }), HasSubstr(dir + ": is a folder, not a file"));
  EXPECT_THAT(ErrorOf([&] { ConfigNode::LoadFile(dir); }), HasSubstr(dir));
  const std::string json = dir + "/big.json";
  std::ofstream(json) << "{\"fx\": -1.2246467994215e373}";
  EXPECT_THAT(ErrorOf([&] { LoadJsonFile(json); }), HasSubstr(json + ": malformed JSON"));
}

TEST(CameraIo, ReadsTheYamlThatOpenCvWrites) {
  const std::string dir = testing::MakeTempDir("camio");
  const std::string path = dir + "/calib.yaml";
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_width" << 1280 << "image_height" << 1024;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 2001.5, 0, 640.25, 0, 1999.5, 511.75, 0, 0, 1);
    fs << "distortion_coefficients" << (cv::Mat_<double>(1, 5) << -0.1, 0.02, 0.001, -0.002, 0.003);
  }
  const CameraIntrinsics c = LoadCameraFile(path);
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 1024);
  EXPECT_DOUBLE_EQ(c.fx, 2001.5);
  EXPECT_DOUBLE_EQ(c.fy, 1999.5);
  EXPECT_DOUBLE_EQ(c.cx, 640.25);
  EXPECT_DOUBLE_EQ(c.cy, 511.75);
  EXPECT_DOUBLE_EQ(c.distortion[0], -0.1);
  EXPECT_DOUBLE_EQ(c.distortion[4], 0.003);
}

TEST(CameraIo, ReadsRosCameraInfoYaml) {
  const std::string dir = testing::MakeTempDir("camio");
  const std::string path = dir + "/ros.yaml";
  std::ofstream(path) << "image_width: 640\nimage_height: 480\ncamera_name: narrow\n"
                         "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [500, 0, 319.5, 0, 501, 239.5, 0, 0, 1]\n"
                         "distortion_model: plumb_bob\n"
                         "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0.1, -0.2, 0, 0, 0]\n";
  const CameraIntrinsics c = LoadCameraFile(path);
  EXPECT_EQ(c.width, 640);
  EXPECT_DOUBLE_EQ(c.fy, 501);
  EXPECT_DOUBLE_EQ(c.cy, 239.5);
  EXPECT_DOUBLE_EQ(c.distortion[1], -0.2);
}

// A sensor_msgs/msg/CameraInfo as `ros2 topic echo --once /camera_info` prints it (block
// sequences, a header, roi, and the document end marker), read as the same camera as the
// OpenCV file of the same numbers.
const char* const kRos2CameraInfo =
    "header:\n  stamp:\n    sec: 1700000000\n    nanosec: 5\n  frame_id: camera_optical\n"
    "height: 480\nwidth: 640\ndistortion_model: plumb_bob\n"
    "d:\n- 0.1\n- -0.2\n- 0.001\n- -0.002\n- 0.003\n"
    "k:\n- 500.0\n- 0.0\n- 319.25\n- 0.0\n- 501.0\n- 239.75\n- 0.0\n- 0.0\n- 1.0\n"
    "r:\n- 1.0\n- 0.0\n- 0.0\n- 0.0\n- 1.0\n- 0.0\n- 0.0\n- 0.0\n- 1.0\n"
    "p:\n- 490.0\n- 0.0\n- 318.0\n- 0.0\n- 0.0\n- 491.0\n- 238.0\n- 0.0\n- 0.0\n- 0.0\n- 1.0\n- 0.0\n"
    "binning_x: 0\nbinning_y: 0\n"
    "roi:\n  x_offset: 0\n  y_offset: 0\n  height: 0\n  width: 0\n  do_rectify: false\n---\n";

TEST(CameraIo, ReadsRos2CameraInfoMessage) {
  const std::string dir = testing::MakeTempDir("camio");
  const std::string path = dir + "/ros2.yaml";
  std::ofstream(path) << kRos2CameraInfo;
  const CameraIntrinsics c = LoadCameraFile(path);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_DOUBLE_EQ(c.fx, 500);   // k, not p: the detectors see the raw image
  EXPECT_DOUBLE_EQ(c.fy, 501);
  EXPECT_DOUBLE_EQ(c.cx, 319.25);
  EXPECT_DOUBLE_EQ(c.cy, 239.75);
  const std::array<double, 5> d = {0.1, -0.2, 0.001, -0.002, 0.003};
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(c.distortion[i], d[i]) << i;
  {
    const std::string opencv = dir + "/opencv.yaml";
    cv::FileStorage fs(opencv, cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 500, 0, 319.25, 0, 501, 239.75, 0, 0, 1);
    fs << "distortion_coefficients" << (cv::Mat_<double>(1, 5) << 0.1, -0.2, 0.001, -0.002, 0.003);
    fs.release();
    const CameraIntrinsics o = LoadCameraFile(opencv);
    EXPECT_EQ(CameraToJson(o), CameraToJson(c));
  }
  // ROS 1's `rostopic echo` spells the fields K, D, R, P; rational_polynomial with k4..k6 = 0
  // is the 5-term model.
  std::ofstream(dir + "/ros1_msg.yaml")
      << "height: 480\nwidth: 640\ndistortion_model: rational_polynomial\n"
         "D: [0.1, -0.2, 0.001, -0.002, 0.003, 0, 0, 0]\n"
         "K: [500, 0, 319.25, 0, 501, 239.75, 0, 0, 1]\n";
  EXPECT_EQ(CameraToJson(LoadCameraFile(dir + "/ros1_msg.yaml")), CameraToJson(c));
  // No distortion at all: an empty d and no model.
  std::ofstream(dir + "/plain.yaml") << "height: 480\nwidth: 640\nd: []\nk: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n";
  EXPECT_EQ(LoadCameraFile(dir + "/plain.yaml").distortion, (std::array<double, 5>{0, 0, 0, 0, 0}));

  // Bad input names the file and the key, one line.
  auto edited = [&](const std::string& from, const std::string& to) {
    std::string text = kRos2CameraInfo;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    const std::string bad = dir + "/bad.yaml";
    std::ofstream(bad) << text;
    const std::string what = ErrorOf([&] { LoadCameraFile(bad); });
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  };
  EXPECT_THAT(edited("- 1.0\nr:", "r:"), HasSubstr("bad.yaml:k: expected 9 numbers"));
  EXPECT_THAT(edited("k:\n- 500.0\n- 0.0", "k:\n- 500.0\n- 0.5"), HasSubstr("bad.yaml:k: expected [fx, 0, cx"));
  EXPECT_THAT(edited("plumb_bob", "equidistant"), HasSubstr("bad.yaml:distortion_model: unsupported 'equidistant'"));
  EXPECT_THAT(edited("d:\n- 0.1\n", "d:\n"), HasSubstr("bad.yaml:d: plumb_bob has 5 coefficients"));
  EXPECT_THAT(edited("binning_x: 0", "binning_x: 2"), HasSubstr("bad.yaml:binning_x: 2: binned"));
  EXPECT_THAT(edited("x_offset: 0", "x_offset: 8"), HasSubstr("bad.yaml:roi: a region of interest"));
  EXPECT_THAT(edited("width: 640", "width: 0"), HasSubstr("bad.yaml:width:"));
  EXPECT_THAT(edited("binning_y: 0\n", "binning_y: 0\nbinnig_z: 0\n"), HasSubstr("bad.yaml:binnig_z"));
  std::ofstream(dir + "/zero.yaml") << "height: 480\nwidth: 640\nd: []\nk: [0, 0, 0, 0, 0, 0, 0, 0, 0]\n";
  EXPECT_THAT(ErrorOf([&] { LoadCameraFile(dir + "/zero.yaml"); }),
              HasSubstr("zero.yaml:k: all zero: the camera is not calibrated"));
}

TEST(CameraIo, LabelRoundTripAndBadCameraFiles) {
  const std::string dir = testing::MakeTempDir("camio");
  CameraIntrinsics c;
  c.width = 100;
  c.height = 80;
  c.fx = c.fy = 120;
  c.cx = 49.5;
  c.cy = 39.5;
  c.distortion = {0.01, 0, 0, 0, 0};
  WriteFileAtomic(dir + "/000000.json", nlohmann::json{{"camera", CameraToJson(c)}}.dump());
  const CameraIntrinsics back = LoadCameraFile(dir + "/000000.json");
  EXPECT_EQ(back.width, c.width);
  EXPECT_DOUBLE_EQ(back.cx, c.cx);
  EXPECT_DOUBLE_EQ(back.distortion[0], 0.01);

  std::ofstream(dir + "/neg.yaml") << "camera: {width: 10, height: 10, fx: -1, fy: 1}\n";
  EXPECT_THAT(ErrorOf([&] { LoadCameraFile(dir + "/neg.yaml"); }),
              HasSubstr("neg.yaml:camera.fx: must be > 0"));
  std::ofstream(dir + "/other.yaml") << "foo: 1\n";
  EXPECT_THAT(ErrorOf([&] { LoadCameraFile(dir + "/other.yaml"); }),
              HasSubstr("other.yaml:camera_matrix: missing"));
  std::ofstream(dir + "/broken.json") << "{\"camera\": ";
  EXPECT_THAT(ErrorOf([&] { LoadCameraFile(dir + "/broken.json"); }),
              HasSubstr("broken.json: malformed JSON"));
}

TEST(FileIo, AtomicWriteLeavesNothingOnFailure) {
  const std::string dir = testing::MakeTempDir("fileio");
  std::ofstream(dir + "/plain") << "x";
  // A folder below a regular file cannot exist, even for root.
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomic(dir + "/plain/out.json", "{}"); }),
              HasSubstr("plain/out.json: cannot write"));
  EXPECT_THAT(ErrorOf([&] { EnsureWritableDirectory(dir + "/plain/sub"); }),
              HasSubstr("cannot create output folder"));
  WriteFileAtomic(dir + "/ok.json", "{}");
  EXPECT_EQ(testing::CountFiles(dir), 2);  // plain and ok.json, no temporaries
}

// Duplicate keys were accepted (the first won); deep nesting gave
// yaml-cpp's "bad file".
TEST(ConfigNode, DuplicateKeysAndDeepNestingAreRefusedWithTheirKey) {
  EXPECT_THAT(ErrorOf([] { ConfigNode::FromString("fx: 900\nfy: 900\nfx: 1200\n", "cam.yaml"); }),
              HasSubstr("cam.yaml:fx: duplicate key (line 3)"));
  EXPECT_THAT(ErrorOf([] { ConfigNode::FromString("a:\n  - {b: 1, b: 2}\n", "x.yaml"); }),
              HasSubstr("x.yaml:a[0].b: duplicate key"));
  // Nested 100 deep: our limit; 5000 deep: yaml-cpp's guard. Both one clear line.
  for (int depth : {100, 5000}) {
    const std::string yaml = std::string(depth, '[') + std::string(depth, ']');
    const std::string error = ErrorOf([&] { ConfigNode::FromString(yaml, "deep.yaml"); });
    EXPECT_THAT(error, HasSubstr("deep.yaml"));
    EXPECT_THAT(error, HasSubstr("nested deeper than"));
    EXPECT_EQ(error.find('\n'), std::string::npos);
  }
  EXPECT_EQ(ConfigNode::FromString("a: {b: {c: 1}}\nd: [1, 2]\n", "ok.yaml").Keys().size(), 2u);
}

// A label's camera width 1280.9 was truncated, 1e12 gave "got
// -2147483648", a string inside distortion was an internal error (rc 3), and cx 1e308 or a
// distortion of 1e308 rendered no rays with rc 0.
TEST(CameraIo, LabelCameraValuesOutOfRangeAreRefused) {
  const std::string dir = testing::MakeTempDir("camio");
  const nlohmann::json good = {{"width", 1280}, {"height", 1024}, {"fx", 1000}, {"fy", 1000},
                               {"cx", 639.5}, {"cy", 511.5}, {"distortion", {0, 0, 0, 0, 0}}};
  EXPECT_EQ(CameraFromJson(good, "l.json").width, 1280);
  const std::vector<std::tuple<std::string, nlohmann::json, std::string>> cases = {
      {"width", 1280.9, "camera.width: must be a whole number"},
      {"width", 1e12, "camera.width: must be a whole number of pixels in 1..65536, got 1e+12"},
      {"height", -3, "camera.height: must be a whole number"},
      {"distortion", {0, "x", 0, 0, 0}, "camera.distortion[1]: expected a number"},
      {"cx", 1e308, "camera.cx: must be within"},
      {"cy", -1e9, "camera.cy: must be within"},
      {"distortion", {1e308, 0, 0, 0, 0}, "camera.distortion: coefficients must be finite"},
      {"fx", 1e300, "camera.fx: focal length must be in"},
  };
  for (const auto& [key, value, message] : cases) {
    nlohmann::json camera = good;
    camera[key] = value;
    WriteFileAtomic(dir + "/000000.json", nlohmann::json{{"camera", camera}}.dump());
    EXPECT_THAT(ErrorOf([&] { LoadCameraFile(dir + "/000000.json"); }), HasSubstr("000000.json:" + message))
        << key;
  }
  // The YAML side goes through the same Check().
  std::ofstream(dir + "/far.yaml") << "camera: {width: 10, height: 10, fx: 10, fy: 10, cx: 1e308}\n";
  EXPECT_THAT(ErrorOf([&] { LoadCameraFile(dir + "/far.yaml"); }), HasSubstr("far.yaml:camera.cx: must be within"));
}

TEST(FileIo, ReadRecorderSeesEveryFileReadAndFolderLockIsExclusive) {
  const std::string dir = testing::MakeTempDir("fileio");
  WriteFileAtomic(dir + "/a.yaml", "x: 1\n");
  WriteFileAtomic(dir + "/b.json", "{}");
  {
    const FileReadRecorder recorder;
    ConfigNode::LoadFile(dir + "/a.yaml");
    LoadJsonFile(dir + "/b.json");
    EXPECT_EQ(recorder.paths(), (std::set<std::string>{dir + "/a.yaml", dir + "/b.json"}));
  }
  const FolderLock lock(dir);
  // flock locks belong to the open file: a second open in this process conflicts as another
  // process's would.
  EXPECT_THAT(ErrorOf([&] { FolderLock again(dir); }), HasSubstr("another ringsim process is writing to this folder"));
}

}  // namespace
}  // namespace ringsim
