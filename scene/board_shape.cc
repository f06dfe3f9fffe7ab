#include "scene/board_shape.h"

#include <cmath>
#include <sstream>

#include "core/error.h"

namespace ringsim {
namespace {

constexpr int kMaxDegree = 6;
constexpr double kMaxCoefficientMm = 50;

std::string Str(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

std::string List(const std::vector<double>& values) {
  std::string out = "[";
  for (size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + Str(values[i]);
  return out + "]";
}

// MakeShapedMarker's model.
class ShapedMarker : public MarkerModel {
 public:
  ShapedMarker(std::shared_ptr<const MarkerModel> base, BoardShape shape, const Eigen::Vector3d& camera)
      : base_(std::move(base)), shape_(std::move(shape)), camera_(camera) {}

  std::string family() const override { return base_->family(); }
  int id() const override { return base_->id(); }
  double size_m() const override { return base_->size_m(); }
  std::string variant() const override { return base_->variant(); }
  Eigen::Vector2d HalfExtent_m() const override { return base_->HalfExtent_m(); }

  bool IsInk(const Eigen::Vector2d& p) const override {
    // X <- X + (target - P(X)_xy), target = p - h(X) / c_z (p - c): P moves X by under 1e-2
    // of a step's change per step for shapes of a few mm over a board of 0.1 m, so four
    // steps leave nanometres.
    Eigen::Vector2d x = p;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d q = BoardShapePoint(shape_, x);
      const Eigen::Vector2d target =
          camera_.z() > 0 ? Eigen::Vector2d(p - q.z() / camera_.z() * (p - camera_.head<2>())) : p;
      x += target - q.head<2>();
    }
    return base_->IsInk(x);
  }

  std::vector<NamedPoint3d> Keypoints() const override {
    std::vector<NamedPoint3d> points = base_->Keypoints();
    for (NamedPoint3d& point : points) {
      point.marker_m = BoardShapePoint(shape_, point.marker_m.head<2>()) +
                       Eigen::Vector3d(0, 0, point.marker_m.z());
    }
    return points;
  }

  std::string SvgInk_mm() const override { return base_->SvgInk_mm(); }

 private:
  std::shared_ptr<const MarkerModel> base_;
  BoardShape shape_;
  Eigen::Vector3d camera_;
};

}  // namespace

int BoardShapeHeightTerms(int degree) {
  int n = 0;
  for (int d = 2; d <= degree; ++d) n += d + 1;
  return n;
}

int BoardShapeInplaneTerms(int degree) {
  if (degree < 1) return 0;
  int n = 2;
  for (int d = 2; d <= degree; ++d) n += 2 * (d + 1);
  return n;
}

bool BoardShape::IsFlat() const {
  for (double c : height_mm) {
    if (c != 0) return false;
  }
  for (double c : inplane_mm) {
    if (c != 0) return false;
  }
  return true;
}

void BoardShape::Check(const std::string& file) const {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw Error(file, "board_shape." + key, what);
  };
  if (!(std::isfinite(half_extent_m) && half_extent_m > 0 && half_extent_m <= 100)) {
    fail("half_extent_m", "must be in (0, 100] m, got " + Str(half_extent_m));
  }
  if (height_degree < 0 || height_degree > kMaxDegree) {
    fail("height_degree", "must be in [0, 6], got " + std::to_string(height_degree));
  }
  if (inplane_degree < 0 || inplane_degree > kMaxDegree) {
    fail("inplane_degree", "must be in [0, 6], got " + std::to_string(inplane_degree));
  }
  auto check_list = [&](const std::vector<double>& values, int expected, const std::string& key,
                        const std::string& degree_key) {
    if (static_cast<int>(values.size()) != expected) {
      fail(key, "must have " + std::to_string(expected) + " entries for its " + degree_key + ", got " +
                    std::to_string(values.size()));
    }
    for (double c : values) {
      if (!(std::isfinite(c) && std::abs(c) <= kMaxCoefficientMm)) {
        fail(key, "entries must be within +-50 mm, got " + Str(c));
      }
    }
  };
  check_list(height_mm, BoardShapeHeightTerms(height_degree), "height_mm", "height_degree");
  check_list(inplane_mm, BoardShapeInplaneTerms(inplane_degree), "inplane_mm", "inplane_degree");
}

Eigen::Vector3d BoardShapePoint(const BoardShape& shape, const Eigen::Vector2d& printed_m) {
  Eigen::Vector3d p;
  BoardShapePointT(shape.half_extent_m, shape.height_degree, shape.inplane_degree,
                   shape.height_mm.data(), shape.inplane_mm.data(), printed_m, p.data());
  return p;
}

BoardShape ParseBoardShapeSection(const ConfigNode& node) {
  if (!node.IsMap()) throw node.MakeError("", "expected a map of board shape keys");
  node.CheckKeys({"half_extent_m", "height_degree", "inplane_degree", "height_mm", "inplane_mm"});
  BoardShape s;
  s.half_extent_m = node.Number("half_extent_m", s.half_extent_m);
  s.height_degree = node.Integer("height_degree", 0);
  s.inplane_degree = node.Integer("inplane_degree", 0);
  s.height_mm = node.Numbers("height_mm", -1, std::vector<double>{});
  s.inplane_mm = node.Numbers("inplane_mm", -1, std::vector<double>{});
  s.Check(node.file());
  return s;
}

BoardShape LoadBoardShapeFile(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  if (!root.IsMap()) throw Error(path, "", "expected a map");
  if (const auto node = root.FindChild("board_shape")) return ParseBoardShapeSection(*node);
  return {};
}

std::string BoardShapeToYaml(const BoardShape& s) {
  std::ostringstream out;
  out << "board_shape:\n"
      << "  half_extent_m: " << Str(s.half_extent_m) << "\n"
      << "  height_degree: " << s.height_degree << "\n"
      << "  inplane_degree: " << s.inplane_degree << "\n"
      << "  height_mm: " << List(s.height_mm) << "\n"
      << "  inplane_mm: " << List(s.inplane_mm) << "\n";
  return out.str();
}

std::shared_ptr<const MarkerModel> MakeShapedMarker(std::shared_ptr<const MarkerModel> base,
                                                    const BoardShape& shape,
                                                    const Eigen::Vector3d& camera_in_marker_m) {
  if (shape.IsFlat()) return base;
  return std::make_shared<ShapedMarker>(std::move(base), shape, camera_in_marker_m);
}

}  // namespace ringsim
