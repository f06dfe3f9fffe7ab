#include "scene/module_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace ringsim {
namespace {

class ModuleGridMarker : public MarkerModel {
 public:
  ModuleGridMarker(std::string family, std::string variant, int id, double size_m,
                   ModuleGrid grid)
      : family_(std::move(family)),
        variant_(std::move(variant)),
        id_(id),
        size_m_(size_m),
        grid_(std::move(grid)),
        module_m_(size_m / grid_.border_width) {
    RINGSIM_CHECK_GT(grid_.width, 0);
    RINGSIM_CHECK_EQ(grid_.ink.size(), static_cast<size_t>(grid_.width) * grid_.width);
    RINGSIM_CHECK_GT(grid_.border_width, 0);
    RINGSIM_CHECK_EQ((grid_.width - grid_.border_width) % 2, 0);
    RINGSIM_CHECK_GE(grid_.sheet_width, grid_.width);
    RINGSIM_CHECK_EQ((grid_.sheet_width - grid_.width) % 2, 0);
  }

  std::string family() const override { return family_; }
  std::string variant() const override { return variant_; }
  int id() const override { return id_; }
  double size_m() const override { return size_m_; }

  Eigen::Vector2d HalfExtent_m() const override {
    const double h = 0.5 * grid_.sheet_width * module_m_;
    return {h, h};
  }

  bool IsInk(const Eigen::Vector2d& p) const override {
    const double half = 0.5 * grid_.width;
    const double col = std::floor(p.x() / module_m_ + half);
    const double row = std::floor(half - p.y() / module_m_);
    if (col < 0 || row < 0 || col >= grid_.width || row >= grid_.width) return false;
    return grid_.InkAt(static_cast<int>(row), static_cast<int>(col));
  }

  std::vector<NamedPoint3d> Keypoints() const override { return SquareTagKeypoints(size_m_); }

  // One path of axis-aligned rectangles (one per horizontal run of ink modules), absolute
  // coordinates, so adjacent modules share exact edges and rasterise without seams.
  std::string SvgInk_mm() const override {
    const double m_mm = module_m_ * 1e3;
    const int margin = (grid_.sheet_width - grid_.width) / 2;
    std::string d;
    for (int row = 0; row < grid_.width; ++row) {
      int col = 0;
      while (col < grid_.width) {
        if (!grid_.InkAt(row, col)) {
          ++col;
          continue;
        }
        int end = col;
        while (end < grid_.width && grid_.InkAt(row, end)) ++end;
        const std::string x0 = SvgNumber((margin + col) * m_mm);
        const std::string x1 = SvgNumber((margin + end) * m_mm);
        const std::string y0 = SvgNumber((margin + row) * m_mm);
        const std::string y1 = SvgNumber((margin + row + 1) * m_mm);
        d += "M" + x0 + " " + y0 + "H" + x1 + "V" + y1 + "H" + x0 + "Z";
        col = end;
      }
    }
    return "<path fill=\"#000\" d=\"" + d + "\"/>\n";
  }

 private:
  std::string family_;
  std::string variant_;
  int id_;
  double size_m_;
  ModuleGrid grid_;
  double module_m_;
};

}  // namespace

void SetQuietZone(int min_white_modules, ModuleGrid* grid) {
  // Distance (in modules) from the grid edge to the nearest inked module.
  int white_inside = grid->width / 2;
  for (int row = 0; row < grid->width; ++row) {
    for (int col = 0; col < grid->width; ++col) {
      if (!grid->InkAt(row, col)) continue;
      const int to_edge = std::min({row, col, grid->width - 1 - row, grid->width - 1 - col});
      white_inside = std::min(white_inside, to_edge);
    }
  }
  grid->sheet_width = grid->width + 2 * std::max(0, min_white_modules - white_inside);
}

std::shared_ptr<const MarkerModel> MakeModuleGridMarker(std::string family, std::string variant,
                                                        int id, double size_m, ModuleGrid grid) {
  return std::make_shared<ModuleGridMarker>(std::move(family), std::move(variant), id, size_m,
                                            std::move(grid));
}

std::string MarkerKeyName(const std::string& prefix, const std::string& key) {
  std::string name = key;
  if (prefix == "--") std::replace(name.begin(), name.end(), '_', '-');
  return prefix + name;
}

std::string FormatSvgMm(double value_mm) { return SvgNumber(value_mm); }

std::string MarkerSvgDocument(const MarkerModel& model, const std::string& comment) {
  const Eigen::Vector2d size_mm = 2e3 * model.HalfExtent_m();
  const std::string w = SvgNumber(size_mm.x()), h = SvgNumber(size_mm.y());
  RINGSIM_CHECK(comment.find("--") == std::string::npos);
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
         w + "mm\" height=\"" + h + "mm\" viewBox=\"0 0 " + w + " " + h + "\">\n" +
         (comment.empty() ? std::string() : "<!-- " + comment + " -->\n") +
         "<rect x=\"0\" y=\"0\" width=\"" + w + "\" height=\"" + h + "\" fill=\"#fff\"/>\n" +
         model.SvgInk_mm() + "</svg>\n";
}

std::string SvgNumber(double value_mm) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", value_mm);
  std::string s = buffer;
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

}  // namespace ringsim
