#include "calib/board_photo.h"

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "detector/checkerboard_detector.h"

namespace ringsim {

BoardDetector LoadBoardDetector(const std::string& detector_config_path) {
  const DetectorConfigFile file = LoadDetectorConfigFile(detector_config_path);
  if (!file.detector.empty() && file.detector != "checkerboard") {
    throw Error(detector_config_path, "detector",
                "must be checkerboard (the camera is fitted on a board), got '" + file.detector + "'");
  }
  if (!file.options) {
    throw Error(detector_config_path, "", "give the board: inner_corners (or squares) and square_mm");
  }
  DetectorRequest request;
  request.name = "checkerboard";
  request.options = file.options;
  BoardDetector out;
  out.layout = ParseCheckerboardOptions(*file.options, CheckerboardDetectorOptions()).layout;
  out.detector = CreateDetector(request);
  return out;
}

BoardPhoto LoadBoardPhoto(const std::string& path, const CameraIntrinsics& camera,
                          const CheckerboardLayout& layout, Detector& detector, uint64_t seed,
                          const BoardViewOptions& options) {
  if (!FileExists(path)) throw Error(path, "", "image file not found");
  // No EXIF rotation: the calibration belongs to the sensor's own orientation.
  const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE | cv::IMREAD_IGNORE_ORIENTATION);
  if (grey.empty() || grey.type() != CV_8UC1) {
    throw Error(path, "", "cannot read an 8-bit image (the camera model is fitted in 8-bit DN)");
  }
  if (grey.cols != camera.width || grey.rows != camera.height) {
    throw Error(path, "", "image is " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                              " but the camera is " + std::to_string(camera.width) + "x" +
                              std::to_string(camera.height));
  }
  BoardPhoto photo;
  photo.path = path;
  photo.image = ImageU8(grey.cols, grey.rows);
  for (int y = 0; y < grey.rows; ++y) {
    std::copy(grey.ptr<uint8_t>(y), grey.ptr<uint8_t>(y) + grey.cols, photo.image.row(y));
  }
  const auto board = FindBoard(photo.image, camera, layout, detector);
  if (!board) {
    throw Error(path, "", "no complete " + std::to_string(layout.squares_x - 1) + "x" +
                              std::to_string(layout.squares_y - 1) +
                              " board with a pose found (check --detector-config and --camera)");
  }
  photo.board = *board;
  photo.view = RenderBoardView(camera, layout, *board->cam_from_marker, seed, options);
  photo.jpeg = JpegQualityFromFile(path);
  return photo;
}

}  // namespace ringsim
