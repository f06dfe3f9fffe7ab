// The checkerboard detector on real photographs: OpenCV's own calibration sample set
// (left01..14.jpg, 9 x 6 inner corners, Debian package opencv-doc). Every image must give
// the full pattern, and a calibration from our corners (cv::calibrateCamera, an independent
// consumer) must fit them to a small RMS: corners that are inaccurate, or ordered
// inconsistently between views (a flipped board), cannot be fitted by one camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "core/config.h"
#include "detector/checkerboard_detector.h"
#include "detector/detector.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

constexpr const char* kSampleDir = "/usr/share/doc/opencv-doc/examples/data";

std::vector<std::string> SampleImages() {
  std::vector<std::string> paths;
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/left%02d.jpg", i);
    const std::string path = kSampleDir + std::string(name);
    if (std::filesystem::exists(path)) paths.push_back(path);
  }
  return paths;
}

ImageU8 ReadGrey(const std::string& path) {
  const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ImageU8 image(grey.cols, grey.rows);
  for (int y = 0; y < grey.rows; ++y) {
    std::copy(grey.ptr<uint8_t>(y), grey.ptr<uint8_t>(y) + grey.cols, image.row(y));
  }
  return image;
}

class CheckerboardPhotoTest : public ::testing::TestWithParam<std::string> {};

TEST_P(CheckerboardPhotoTest, FullPatternOnOpenCvSamples) {
  const auto paths = SampleImages();
  if (paths.empty()) {
    GTEST_SKIP() << "OpenCV sample images not found in " << kSampleDir
                 << " (install Debian's opencv-doc: apt-get install opencv-doc)";
  }
  DetectorRequest request;
  request.name = "checkerboard";
  request.options =
      LoadDetectorConfigFile(testing::SourcePath("configs/detectors/checkerboard_9x6.yaml")).options;
  if (GetParam() == "sb") {
    request.options = ConfigNode::FromString(
        "inner_corners: [9, 6]\nsquare_mm: 25\nmethod: sb\n", "sb.yaml");
  }
  const auto detector = CreateDetector(request);
  CameraIntrinsics no_camera;  // poses need intrinsics; here we only want corners

  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<cv::Point3f> board;
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 9; ++col) board.emplace_back(col * 0.025f, -row * 0.025f, 0.f);
  }
  // findChessboardCornersSB is slow on these photos (~2 s each on a loaded 2-core machine):
  // the sb case checks the first four views only.
  const size_t num_views = GetParam() == "sb" ? std::min<size_t>(4, paths.size()) : paths.size();
  cv::Size size;
  for (size_t view = 0; view < num_views; ++view) {
    const std::string& path = paths[view];
    const ImageU8 image = ReadGrey(path);
    size = cv::Size(image.width(), image.height());
    const auto detections = detector->Detect(image, no_camera);
    ASSERT_EQ(detections.size(), 1u) << path;
    ASSERT_EQ(detections[0].keypoints.size(), 54u) << path;
    std::vector<cv::Point2f> points;
    for (int i = 0; i < 54; ++i) {
      const auto& k = detections[0].keypoints[i];
      EXPECT_EQ(k.name, "corner_" + std::to_string(i / 9) + "_" + std::to_string(i % 9));
      points.emplace_back(static_cast<float>(k.image_px.x()), static_cast<float>(k.image_px.y()));
    }
    image_points.push_back(points);
    object_points.push_back(board);
  }
  if (GetParam() == "classic") {
    EXPECT_GE(paths.size(), 13u) << "the sample set has 13 images (no left10)";
  }
  cv::Mat k, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms = cv::calibrateCamera(object_points, image_points, size, k, dist, rvecs, tvecs);
  std::printf("%s: calibration RMS %.4f px over %zu views, fx %.1f\n", GetParam().c_str(), rms,
              num_views, k.at<double>(0, 0));
  // OpenCV's sample calibration of these images reports ~0.2-0.4 px; a flipped board in one
  // view gives several px.
  EXPECT_LT(rms, /*calibration_rms_px=*/0.5);
}

INSTANTIATE_TEST_SUITE_P(Methods, CheckerboardPhotoTest, ::testing::Values("classic", "sb"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace ringsim
