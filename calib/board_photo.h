// A photograph of a checkerboard, read and located: the input of the camera fit and the twin.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "calib/board_view.h"
#include "calib/jpeg_quality.h"

namespace ringsim {

// The checkerboard detector a --detector-config file describes, and its board.
struct BoardDetector {
  CheckerboardLayout layout;
  std::unique_ptr<Detector> detector;
};
// Throws Error(path, key, ...) when the file is bad or is not for the checkerboard detector.
BoardDetector LoadBoardDetector(const std::string& detector_config_path);

struct BoardPhoto {
  std::string path;
  ImageU8 image;
  MarkerDetection board;                    // FindBoard
  BoardView view;                           // RenderBoardView at board.cam_from_marker
  std::optional<JpegQualityEstimate> jpeg;  // nullopt: not a JPEG
};

// Reads an 8-bit grey (or colour, converted) photo, finds the board, renders its ideal view.
// Bad input throws Error(path, "", ...): unreadable, not 8-bit, not the camera's size, no
// complete board (a photo the user gave must hold one).
BoardPhoto LoadBoardPhoto(const std::string& path, const CameraIntrinsics& camera,
                          const CheckerboardLayout& layout, Detector& detector, uint64_t seed,
                          const BoardViewOptions& options = {});
// LoadBoardPhoto without the render: `view` holds only the flat board's scene (BoardScene at
// the detected pose), for a caller that renders its own view (the twin of a shaped board).
BoardPhoto ReadBoardPhoto(const std::string& path, const CameraIntrinsics& camera,
                          const CheckerboardLayout& layout, Detector& detector,
                          const BoardViewOptions& options = {});

}  // namespace ringsim
