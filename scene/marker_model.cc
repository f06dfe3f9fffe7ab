// Ring and checkerboard models, and the family dispatch (CreateMarkerModel).
#include "scene/marker_model.h"

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "core/file_io.h"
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

const std::vector<std::string> kFamilies = {"ring",         "apriltag", "aruco",
                                            "checkerboard", "charuco",  "image"};

void CheckFamily(const MarkerSpec& spec, const std::string& file, const std::string& prefix) {
  std::string list;
  for (const auto& f : kFamilies) {
    if (spec.family == f) return;
    list += (list.empty() ? "" : ", ") + f;
  }
  throw Error(file, MarkerKeyName(prefix, "family"),
              "unknown marker family '" + spec.family + "' (expected one of: " + list + ")");
}

// True when `path` (symbolic links resolved) lies inside `folder`.
bool InsideFolder(const std::string& folder, const std::string& path) {
  std::error_code ec;
  const std::string root = std::filesystem::weakly_canonical(folder.empty() ? "." : folder, ec).string();
  if (ec) return false;
  const std::string p = std::filesystem::weakly_canonical(path, ec).string();
  if (ec) return false;
  return p.size() > root.size() && p.compare(0, root.size(), root) == 0 &&
         (root.back() == '/' || p[root.size()] == '/');
}

}  // namespace

int MarkerIdCount(const MarkerSpec& spec, const std::string& file, const std::string& prefix) {
  CheckFamily(spec, file, prefix);
  if (spec.family == "ring") return static_cast<int>(RingCodeBookT().size());
  if (spec.family == "apriltag") return AprilTagCodeCount(spec.tag_family, file, prefix);
  if (spec.family == "aruco") return ArucoCodeCount(spec.dictionary, file, prefix);
  return 1;  // checkerboard, charuco, image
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
  if (spec.family == "charuco") return MakeCharucoMarker(spec, file, prefix);
  if (spec.family == "image") return MakeImageMarker(spec, file, prefix);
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

MarkerSpec ParseMarkerSpec(const ConfigNode& node,
                           const std::vector<std::string>& allowed_extra_keys) {
  if (!node.IsMap()) throw node.MakeError("", "expected a map (a marker entry)");
  MarkerSpec spec;
  spec.family = node.String("family");
  std::vector<std::string> allowed = {"family", "id"};
  if (spec.family != "charuco") allowed.push_back("size_mm");
  if (spec.family == "aruco") allowed.push_back("dictionary");
  if (spec.family == "apriltag") allowed.push_back("tag_family");
  if (spec.family == "checkerboard") allowed.push_back("squares");
  if (spec.family == "charuco") {
    allowed.insert(allowed.end(), {"squares", "square_mm", "marker_mm", "dictionary"});
  }
  if (spec.family == "image") allowed.insert(allowed.end(), {"image", "keypoints", "allow_outside_folder"});
  allowed.insert(allowed.end(), allowed_extra_keys.begin(), allowed_extra_keys.end());
  const std::string prefix = node.key_path().empty() ? "" : node.key_path() + ".";
  CheckFamily(spec, node.file(), prefix);
  node.CheckKeys(allowed);

  spec.id = node.Integer("id", 0, 0);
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
  if (spec.family == "charuco") {
    const double square_mm = node.Number("square_mm", std::nullopt, 0, 1e5, /*min_exclusive=*/true);
    const double marker_mm = node.Number("marker_mm", std::nullopt, 0, 1e5, /*min_exclusive=*/true);
    if (!(marker_mm < square_mm)) {
      throw node.MakeError("marker_mm", "must be below square_mm (" + SvgNumber(square_mm) + ")");
    }
    spec.size_m = square_mm * spec.squares_x * 1e-3;
    spec.marker_ratio = marker_mm / square_mm;
  } else {
    spec.size_m = node.Number("size_mm", std::nullopt, 0, 1e6, /*min_exclusive=*/true) * 1e-3;
  }
  if (spec.family == "image") {
    const std::string given = node.String("image");
    const std::string folder = std::filesystem::path(node.file()).parent_path().string();
    spec.image_path = ResolvePath(node.file(), given);
    if (!node.Boolean("allow_outside_folder", false) && !InsideFolder(folder, spec.image_path)) {
      throw node.MakeError("image", "'" + given + "' resolves outside the folder of " + node.file() +
                                        " (set allow_outside_folder: true to allow it)");
    }
    spec.image = std::make_shared<const ImageTexture>(
        ReadGreyPngTexture(spec.image_path, node.file(), node.KeyPath("image")));
    if (node.Has("keypoints")) {
      const ConfigNode list = node.Child("keypoints");
      if (!list.IsSequence()) throw node.MakeError("keypoints", "expected a list of {name, image_px: [x, y]}");
      for (const ConfigNode& k : list.Elements()) {
        if (!k.IsMap()) throw k.MakeError("", "expected {name, image_px: [x, y]}");
        k.CheckKeys({"name", "image_px"});
        ImageKeypoint point;
        point.name = k.String("name");
        const std::vector<double> px = k.Numbers("image_px", 2);
        point.image_px = Eigen::Vector2d(px[0], px[1]);
        spec.image_keypoints.push_back(point);
      }
    }
  }
  CreateMarkerModel(spec, node.file(), prefix);  // the model's own checks, file:key
  return spec;
}

std::shared_ptr<const MarkerModel> CreateMarkerModel(
    const ConfigNode& node, const std::vector<std::string>& allowed_extra_keys) {
  const MarkerSpec spec = ParseMarkerSpec(node, allowed_extra_keys);
  const std::string prefix = node.key_path().empty() ? "" : node.key_path() + ".";
  return CreateMarkerModel(spec, node.file(), prefix);
}

}  // namespace ringsim
