// Ring and checkerboard models, and the family dispatch (CreateMarkerModel).
#include "scene/marker_model.h"

#include <cmath>

#include "core/error.h"
#include "scene/module_grid.h"

namespace ringsim {
namespace {

// DESIGN §3: five black annuli r_i <= |p - centre| <= r_o on a white square of side S; the
// sheet is that square (no extra quiet zone: the rings sit S/3 - r_o = 7 S/30 inside it).
class RingMarker : public MarkerModel {
 public:
  RingMarker(int id, RingLayout layout) : id_(id), layout_(layout) {
    for (const Eigen::Vector3d& c : layout_.RingCentres()) centres_.push_back(c.head<2>());
  }

  std::string family() const override { return "ring"; }
  int id() const override { return id_; }
  double size_m() const override { return layout_.size_m; }
  Eigen::Vector2d HalfExtent_m() const override {
    return Eigen::Vector2d::Constant(0.5 * layout_.size_m);
  }

  bool IsInk(const Eigen::Vector2d& p) const override {
    const double ri2 = layout_.inner_radius_m * layout_.inner_radius_m;
    const double ro2 = layout_.outer_radius_m * layout_.outer_radius_m;
    for (const Eigen::Vector2d& c : centres_) {
      const double d2 = (p - c).squaredNorm();
      if (d2 >= ri2 && d2 <= ro2) return true;
    }
    return false;
  }

  std::vector<NamedPoint3d> Keypoints() const override { return layout_.Keypoints(); }

  // Each annulus is a circle of radius (r_i + r_o) / 2 stroked with width r_o - r_i.
  std::string SvgInk_mm() const override {
    const double half_mm = 0.5 * layout_.size_m * 1e3;
    const std::string r = SvgNumber(0.5 * (layout_.inner_radius_m + layout_.outer_radius_m) * 1e3);
    const std::string w = SvgNumber((layout_.outer_radius_m - layout_.inner_radius_m) * 1e3);
    std::string svg;
    for (const Eigen::Vector2d& c : centres_) {
      svg += "<circle cx=\"" + SvgNumber(half_mm + c.x() * 1e3) + "\" cy=\"" +
             SvgNumber(half_mm - c.y() * 1e3) + "\" r=\"" + r +
             "\" fill=\"none\" stroke=\"#000\" stroke-width=\"" + w + "\"/>\n";
    }
    return svg;
  }

 private:
  int id_;
  RingLayout layout_;
  std::vector<Eigen::Vector2d> centres_;
};

// Squares indexed (row, col), row 0 at the top (largest y), col 0 at the left; square
// (row, col) is black when row + col is even: the top-left square is black, the choice for
// which cv::findChessboardCorners returns corners in Keypoints() order (marker_model.h).
class CheckerboardMarker : public MarkerModel {
 public:
  explicit CheckerboardMarker(CheckerboardLayout layout) : layout_(layout) {}

  std::string family() const override { return "checkerboard"; }
  std::string variant() const override {
    return std::to_string(layout_.squares_x) + "x" + std::to_string(layout_.squares_y);
  }
  int id() const override { return 0; }
  double size_m() const override { return layout_.square_m * layout_.squares_x; }
  Eigen::Vector2d HalfExtent_m() const override {
    return {0.5 * (layout_.squares_x + 2) * layout_.square_m,
            0.5 * (layout_.squares_y + 2) * layout_.square_m};
  }

  bool IsInk(const Eigen::Vector2d& p) const override {
    const double col = std::floor(p.x() / layout_.square_m + 0.5 * layout_.squares_x);
    const double row = std::floor(0.5 * layout_.squares_y - p.y() / layout_.square_m);
    if (col < 0 || row < 0 || col >= layout_.squares_x || row >= layout_.squares_y) return false;
    return IsBlackSquare(static_cast<int>(row), static_cast<int>(col));
  }

  std::vector<NamedPoint3d> Keypoints() const override { return layout_.InnerCorners(); }

  std::string SvgInk_mm() const override {
    const double q_mm = layout_.square_m * 1e3;
    std::string d;
    for (int row = 0; row < layout_.squares_y; ++row) {
      for (int col = 0; col < layout_.squares_x; ++col) {
        if (!IsBlackSquare(row, col)) continue;
        const std::string x0 = SvgNumber((col + 1) * q_mm), x1 = SvgNumber((col + 2) * q_mm);
        const std::string y0 = SvgNumber((row + 1) * q_mm), y1 = SvgNumber((row + 2) * q_mm);
        d += "M" + x0 + " " + y0 + "H" + x1 + "V" + y1 + "H" + x0 + "Z";
      }
    }
    return "<path fill=\"#000\" d=\"" + d + "\"/>\n";
  }

  static bool IsBlackSquare(int row, int col) { return (row + col) % 2 == kBlackParity; }

 private:
  static constexpr int kBlackParity = 0;
  CheckerboardLayout layout_;
};

const std::vector<std::string> kFamilies = {"ring", "apriltag", "aruco", "checkerboard"};

void CheckFamily(const MarkerSpec& spec, const std::string& file, const std::string& prefix) {
  for (const auto& f : kFamilies) {
    if (spec.family == f) return;
  }
  throw Error(file, MarkerKeyName(prefix, "family"),
              "unknown marker family '" + spec.family +
                  "' (expected one of: ring, apriltag, aruco, checkerboard)");
}

}  // namespace

int MarkerIdCount(const MarkerSpec& spec, const std::string& file, const std::string& prefix) {
  CheckFamily(spec, file, prefix);
  if (spec.family == "ring") return static_cast<int>(RingCodeBookT().size());
  if (spec.family == "apriltag") return AprilTagCodeCount(spec.tag_family, file, prefix);
  if (spec.family == "aruco") return ArucoCodeCount(spec.dictionary, file, prefix);
  return 1;
}

std::shared_ptr<const MarkerModel> CreateMarkerModel(const MarkerSpec& spec,
                                                     const std::string& file,
                                                     const std::string& prefix) {
  CheckFamily(spec, file, prefix);
  if (!(spec.size_m > 0) || !std::isfinite(spec.size_m)) {
    throw Error(file, MarkerKeyName(prefix, "size_mm"),
                "must be > 0, got " + std::to_string(spec.size_m * 1e3));
  }
  if (spec.family == "ring") {
    const auto layout = MakeRingLayout(spec.id, spec.size_m);
    if (!layout) {
      throw Error(file, MarkerKeyName(prefix, "id"),
                  "id " + std::to_string(spec.id) + " is out of range for the ring code book (0.." +
                      std::to_string(RingCodeBookT().size() - 1) + ")");
    }
    return std::make_shared<RingMarker>(spec.id, *layout);
  }
  if (spec.family == "apriltag") {
    return MakeModuleGridMarker("apriltag", spec.tag_family, spec.id, spec.size_m,
                                MakeAprilTagGrid(spec.tag_family, spec.id, file, prefix));
  }
  if (spec.family == "aruco") {
    return MakeModuleGridMarker("aruco", spec.dictionary, spec.id, spec.size_m,
                                MakeArucoGrid(spec.dictionary, spec.id, file, prefix));
  }
  // checkerboard
  if (spec.id != 0) {
    throw Error(file, MarkerKeyName(prefix, "id"),
                "a checkerboard has only id 0, got " + std::to_string(spec.id));
  }
  if (spec.squares_x < 2 || spec.squares_y < 2 || spec.squares_x > 1000 || spec.squares_y > 1000) {
    throw Error(file, MarkerKeyName(prefix, "squares"),
                "expected [squares_x, squares_y], each in [2, 1000], got [" +
                    std::to_string(spec.squares_x) + ", " + std::to_string(spec.squares_y) + "]");
  }
  CheckerboardLayout layout;
  layout.squares_x = spec.squares_x;
  layout.squares_y = spec.squares_y;
  layout.square_m = spec.size_m / spec.squares_x;
  return std::make_shared<CheckerboardMarker>(layout);
}

std::shared_ptr<const MarkerModel> CreateMarkerModel(
    const ConfigNode& node, const std::vector<std::string>& allowed_extra_keys) {
  if (!node.IsMap()) throw node.MakeError("", "expected a map (a marker entry)");
  MarkerSpec spec;
  spec.family = node.String("family");
  std::vector<std::string> allowed = {"family", "id", "size_mm"};
  if (spec.family == "aruco") allowed.push_back("dictionary");
  if (spec.family == "apriltag") allowed.push_back("tag_family");
  if (spec.family == "checkerboard") allowed.push_back("squares");
  allowed.insert(allowed.end(), allowed_extra_keys.begin(), allowed_extra_keys.end());
  const std::string prefix = node.key_path().empty() ? "" : node.key_path() + ".";
  CheckFamily(spec, node.file(), prefix);
  node.CheckKeys(allowed);

  spec.id = node.Integer("id", 0, 0);
  spec.size_m = node.Number("size_mm", std::nullopt, 0, 1e6, /*min_exclusive=*/true) * 1e-3;
  spec.dictionary = node.String("dictionary", spec.dictionary);
  spec.tag_family = node.String("tag_family", spec.tag_family);
  if (node.Has("squares")) {
    const std::vector<double> squares = node.Numbers("squares", 2);
    for (double v : squares) {
      if (v != std::floor(v) || v < 0 || v > 1e6) {
        throw node.MakeError("squares", "expected two positive integers");
      }
    }
    spec.squares_x = static_cast<int>(squares[0]);
    spec.squares_y = static_cast<int>(squares[1]);
  }
  return CreateMarkerModel(spec, node.file(), prefix);
}

}  // namespace ringsim
