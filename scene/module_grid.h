// A square tag as a grid of modules (AprilTag, ArUco): the shared marker model behind both
// families. The library-specific code (libapriltag, OpenCV) only fills a ModuleGrid.
//
// Grid frame: row 0 is the top row as printed (largest marker y), column 0 the left
// (smallest marker x), exactly as the library draws the tag into an image (row = image y).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "scene/marker_model.h"

namespace ringsim {

struct ModuleGrid {
  int width = 0;             // modules per side of the drawn pattern
  std::vector<uint8_t> ink;  // width * width, row-major, 1 = black ink
  // Modules spanned by the detection square (the black border's outer edge for classic
  // tags); centred in the grid, (width - border_width) even. size_m = border_width modules.
  int border_width = 0;
  // Modules per side of the printed sheet (grid + white quiet zone), centred,
  // (sheet_width - width) even and >= 0.
  int sheet_width = 0;

  bool InkAt(int row, int col) const { return ink[static_cast<size_t>(row) * width + col] != 0; }
};

// Sets sheet_width so that at least `min_white_modules` white modules surround the
// outermost inked module (counting white modules already inside the grid).
void SetQuietZone(int min_white_modules, ModuleGrid* grid);

// `family`/`variant`/`id` are reported by the model; keypoints are SquareTagKeypoints(size_m).
std::shared_ptr<const MarkerModel> MakeModuleGridMarker(std::string family, std::string variant,
                                                        int id, double size_m, ModuleGrid grid);

// Library adapters (one .cc each, the only files that include the library).
// Throw Error(file, key_prefix + "tag_family" / "dictionary" / "id", ...) on bad input.
ModuleGrid MakeAprilTagGrid(const std::string& tag_family, int id, const std::string& file,
                            const std::string& key_prefix);
int AprilTagCodeCount(const std::string& tag_family, const std::string& file,
                      const std::string& key_prefix);
ModuleGrid MakeArucoGrid(const std::string& dictionary, int id, const std::string& file,
                         const std::string& key_prefix);
int ArucoCodeCount(const std::string& dictionary, const std::string& file,
                   const std::string& key_prefix);

// The ChArUco board and the image marker (scene/charuco_board.cc, scene/image_marker.cc),
// after CreateMarkerModel's common checks; they throw Error(file, prefix + key, ...).
std::shared_ptr<const MarkerModel> MakeCharucoMarker(const MarkerSpec& spec, const std::string& file,
                                                     const std::string& prefix);
std::shared_ptr<const MarkerModel> MakeImageMarker(const MarkerSpec& spec, const std::string& file,
                                                   const std::string& prefix);

// `prefix + key`; with the command line's prefix "--", underscores become dashes so the
// error names the flag ("--tag-family", "--size-mm").
std::string MarkerKeyName(const std::string& prefix, const std::string& key);

// Formats a length in mm for SVG: fixed, 6 decimals (1 nm), trailing zeros removed.
std::string SvgNumber(double value_mm);

}  // namespace ringsim
