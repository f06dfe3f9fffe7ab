#include "calib/board_photo.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/image_header.h"
#include "render/image_codec.h"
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

BoardPhoto ReadBoardPhoto(const std::string& path, const CameraIntrinsics& camera,
                          const CheckerboardLayout& layout, Detector& detector,
                          const BoardViewOptions& options) {
  if (!FileExists(path)) throw Error(path, "", "image file not found");
  // No EXIF rotation: the calibration belongs to the sensor's own orientation. PNG or JPEG
  // (render/image_codec.h); a 16-bit PNG keeps its high bytes, as cv::imread did.
  const std::string bytes = ReadFileBytes(path);
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  BoardPhoto photo;
  photo.path = path;
  const ImageHeader header = ReadImageHeader(data, bytes.size(), path);
  CheckImageBytes(header, data, bytes.size(), ImageLimits(), path);  // one-line errors, not a decoder's
  photo.image = DecodeGreyPngOrJpeg(data, bytes.size(), header, path, /*keep_16bit=*/false).grey8;
  if (photo.image.width() != camera.width || photo.image.height() != camera.height) {
    throw Error(path, "", "image is " + std::to_string(photo.image.width()) + "x" +
                              std::to_string(photo.image.height()) + " but the camera is " +
                              std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  const auto board = FindBoard(photo.image, camera, layout, detector);
  if (!board) {
    throw Error(path, "", "no complete " + std::to_string(layout.squares_x - 1) + "x" +
                              std::to_string(layout.squares_y - 1) +
                              " board with a pose found (check --detector-config and --camera)");
  }
  photo.board = *board;
  photo.view.scene = BoardScene(camera, layout, *board->cam_from_marker, options);
  photo.jpeg = JpegQualityFromFile(path);
  return photo;
}

BoardPhoto LoadBoardPhoto(const std::string& path, const CameraIntrinsics& camera,
                          const CheckerboardLayout& layout, Detector& detector, uint64_t seed,
                          const BoardViewOptions& options) {
  BoardPhoto photo = ReadBoardPhoto(path, camera, layout, detector, options);
  photo.view = RenderBoardView(camera, layout, *photo.board.cam_from_marker, seed, options);
  return photo;
}

}  // namespace ringsim
