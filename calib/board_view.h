// A checkerboard seen by a camera: where the board is in a photograph (detector + pose), the
// ideal scene of that view (its digital twin before the camera model), and, per pixel, which
// point of the board the pixel centre sees.
//
// The board is the detector's CheckerboardLayout (detector/checkerboard_detector.h) printed
// as scene/marker_model.h draws it: squares_x by squares_y squares, the top-left one black,
// on a sheet with one white square of margin on every side. The twin has no room behind the
// sheet: the backdrop is uniform at `background_reflectance`.
#pragma once

#include <optional>
#include <string>

#include "core/camera.h"
#include "core/image.h"
#include "core/marker_geometry.h"
#include "core/option_check.h"
#include "core/rigid3d.h"
#include "detector/detection.h"
#include "detector/detector.h"
#include "scene/board_shape.h"
#include "scene/scene.h"

namespace ringsim {

struct BoardViewOptions {
  // Reflectance of what surrounds the sheet in the twin, [0, 1]. 0.2: a grey room; only pixels
  // on the board's squares are measured, so it matters within the blur radius of the sheet.
  double background_reflectance = 0.2;
  // Samples per pixel of the ideal render (perfect square, [1, 1024]) and of pixels an edge
  // runs through ([samples_per_pixel, 4096]). 64 rather than the renderer's 256: a board's
  // 120 edges make most of the render's cost, and 8 x 8 samples put an edge pixel's value
  // within 1/64 of its area (0.6 % of the contrast, below the photos' noise).
  int samples_per_pixel = 16;
  int edge_samples_per_pixel = 64;
  int threads = 0;  // render threads, >= 0; 0: all cores (the bytes do not depend on it)

  // A bug when violated (options come from code, not from users): RINGSIM_CHECK_OPTIONS.
  void CheckInto(OptionCheck* c) const;
};

// The board in an image: the one detection of `detector` (a checkerboard detector) with all
// inner corners and a pose; nullopt when there is none (its reprojection_error_px is the
// corner reprojection RMS at that pose).
std::optional<MarkerDetection> FindBoard(const ImageU8& image, const CameraIntrinsics& camera,
                                         const CheckerboardLayout& layout, Detector& detector);

// The ideal view of a board at a pose, rendered once; a camera model is applied to
// `reflectance` (render/camera_response.h) to make twins.
struct BoardView {
  Scene scene;           // the twin's scene: camera, the board, no physics
  ImageF reflectance;    // ideal render, linear (paper 0.9, ink 0.05)
  ImageF u_m, v_m;       // board-plane coordinates of each pixel centre, m; NaN off the sheet
};

// The twin's scene of `layout` at `cam_from_board`, printed with `shape` (scene/board_shape.h;
// the default: the nominal flat board).
Scene BoardScene(const CameraIntrinsics& camera, const CheckerboardLayout& layout,
                 const Rigid3d& cam_from_board, const BoardViewOptions& options,
                 const BoardShape& shape = {});
// Renders BoardScene (sample seed `seed`).
BoardView RenderBoardView(const CameraIntrinsics& camera, const CheckerboardLayout& layout,
                          const Rigid3d& cam_from_board, uint64_t seed,
                          const BoardViewOptions& options, const BoardShape& shape = {});

}  // namespace ringsim
