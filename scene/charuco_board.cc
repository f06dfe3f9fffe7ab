// ChArUco board (family charuco): OpenCV 4.6's cv::aruco::CharucoBoard as
// CharucoBoard::draw draws it (scene/marker_model.h; tests/charuco_test.cc compares the two).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "scene/module_grid.h"

namespace ringsim {
namespace {

// Squares (row, col) as the checkerboard's: row 0 at the top, black when row + col is even.
// White square k in row-major order holds the dictionary's marker k.
class CharucoMarker : public MarkerModel {
 public:
  CharucoMarker(CheckerboardLayout layout, double marker_ratio, std::string dictionary,
                std::vector<ModuleGrid> markers)
      : layout_(layout),
        marker_m_(marker_ratio * layout.square_m),
        marker_ratio_(marker_ratio),
        dictionary_(std::move(dictionary)),
        markers_(std::move(markers)) {
    RINGSIM_CHECK_EQ(static_cast<int>(markers_.size()), WhiteSquares(layout_));
  }

  static int WhiteSquares(const CheckerboardLayout& layout) {
    return layout.squares_x * layout.squares_y / 2;
  }

  std::string family() const override { return "charuco"; }
  std::string variant() const override {
    char ratio[32];
    std::snprintf(ratio, sizeof(ratio), "%.9g", marker_ratio_);
    return std::to_string(layout_.squares_x) + "x" + std::to_string(layout_.squares_y) + "_" +
           dictionary_ + "_" + ratio;
  }
  int id() const override { return 0; }
  double size_m() const override { return layout_.square_m * layout_.squares_x; }
  Eigen::Vector2d HalfExtent_m() const override {
    return {0.5 * (layout_.squares_x + 2) * layout_.square_m,
            0.5 * (layout_.squares_y + 2) * layout_.square_m};
  }

  bool IsInk(const Eigen::Vector2d& p) const override {
    // Board coordinates in squares: x right from the left edge, y down from the top edge.
    const double bx = p.x() / layout_.square_m + 0.5 * layout_.squares_x;
    const double by = 0.5 * layout_.squares_y - p.y() / layout_.square_m;
    const double col = std::floor(bx), row = std::floor(by);
    if (col < 0 || row < 0 || col >= layout_.squares_x || row >= layout_.squares_y) return false;
    const int r = static_cast<int>(row), c = static_cast<int>(col);
    if ((r + c) % 2 == 0) return true;
    // Inside the white square: the marker, centred, side marker_ratio squares.
    const double margin = 0.5 * (1.0 - marker_ratio_);
    const double mx = (bx - col - margin) / marker_ratio_, my = (by - row - margin) / marker_ratio_;
    if (mx < 0 || my < 0 || mx >= 1 || my >= 1) return false;
    const ModuleGrid& grid = markers_[static_cast<size_t>(MarkerIndex(r, c))];
    const int mc = std::min(static_cast<int>(mx * grid.width), grid.width - 1);
    const int mr = std::min(static_cast<int>(my * grid.width), grid.width - 1);
    return grid.InkAt(mr, mc);
  }

  std::vector<NamedPoint3d> Keypoints() const override { return layout_.InnerCorners(); }

  std::string SvgInk_mm() const override {
    const double q_mm = layout_.square_m * 1e3;
    std::string d;
    auto rect = [&](double x0, double y0, double x1, double y1) {
      d += "M" + SvgNumber(x0) + " " + SvgNumber(y0) + "H" + SvgNumber(x1) + "V" + SvgNumber(y1) +
           "H" + SvgNumber(x0) + "Z";
    };
    for (int row = 0; row < layout_.squares_y; ++row) {
      for (int col = 0; col < layout_.squares_x; ++col) {
        const double sx = (col + 1) * q_mm, sy = (row + 1) * q_mm;
        if ((row + col) % 2 == 0) {
          rect(sx, sy, sx + q_mm, sy + q_mm);
          continue;
        }
        const ModuleGrid& grid = markers_[static_cast<size_t>(MarkerIndex(row, col))];
        const double module_mm = marker_m_ * 1e3 / grid.width;
        const double ox = sx + 0.5 * (q_mm - marker_m_ * 1e3), oy = sy + 0.5 * (q_mm - marker_m_ * 1e3);
        for (int r = 0; r < grid.width; ++r) {
          int c = 0;
          while (c < grid.width) {
            if (!grid.InkAt(r, c)) {
              ++c;
              continue;
            }
            int end = c;
            while (end < grid.width && grid.InkAt(r, end)) ++end;
            rect(ox + c * module_mm, oy + r * module_mm, ox + end * module_mm, oy + (r + 1) * module_mm);
            c = end;
          }
        }
      }
    }
    return "<path fill=\"#000\" d=\"" + d + "\"/>\n";
  }

 private:
  // Row-major index of white square (row, col) among the white squares.
  // Row r holds (squares_x + r % 2) / 2 white squares (odd columns on even rows, even
  // columns on odd rows), so column col is white square (col + r % 2) / 2 of its row.
  int MarkerIndex(int row, int col) const {
    int white = 0;
    for (int r = 0; r < row; ++r) white += (layout_.squares_x + r % 2) / 2;
    return white + (col + row % 2) / 2;
  }

  CheckerboardLayout layout_;
  double marker_m_;
  double marker_ratio_;
  std::string dictionary_;
  std::vector<ModuleGrid> markers_;
};

}  // namespace

std::shared_ptr<const MarkerModel> MakeCharucoMarker(const MarkerSpec& spec, const std::string& file,
                                                     const std::string& prefix) {
  if (spec.id != 0) {
    throw Error(file, MarkerKeyName(prefix, "id"),
                "a ChArUco board has only id 0, got " + std::to_string(spec.id));
  }
  if (spec.squares_x < 2 || spec.squares_y < 2 || spec.squares_x > 1000 || spec.squares_y > 1000) {
    throw Error(file, MarkerKeyName(prefix, "squares"),
                "expected [squares_x, squares_y], each in [2, 1000], got [" +
                    std::to_string(spec.squares_x) + ", " + std::to_string(spec.squares_y) + "]");
  }
  if (!(spec.marker_ratio > 0 && spec.marker_ratio < 1)) {
    throw Error(file, MarkerKeyName(prefix, "marker_mm"),
                "the marker must be smaller than the square (marker_mm / square_mm in (0, 1))");
  }
  CheckerboardLayout layout;
  layout.squares_x = spec.squares_x;
  layout.squares_y = spec.squares_y;
  layout.square_m = spec.size_m / spec.squares_x;
  const int count = CharucoMarker::WhiteSquares(layout);
  const int codes = ArucoCodeCount(spec.dictionary, file, prefix);
  if (count > codes) {
    throw Error(file, MarkerKeyName(prefix, "squares"),
                std::to_string(spec.squares_x) + " x " + std::to_string(spec.squares_y) +
                    " squares need " + std::to_string(count) + " markers; " + spec.dictionary +
                    " has " + std::to_string(codes));
  }
  std::vector<ModuleGrid> markers;
  for (int k = 0; k < count; ++k) markers.push_back(MakeArucoGrid(spec.dictionary, k, file, prefix));
  return std::make_shared<CharucoMarker>(layout, spec.marker_ratio, spec.dictionary,
                                         std::move(markers));
}

}  // namespace ringsim
