// Marker models: geometry, size rules, quiet zones, conventions, and SVG == IsInk.
#include "scene/marker_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <random>
#include <regex>

#include "core/error.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

std::shared_ptr<const MarkerModel> Make(const std::string& family, int id, double size_m,
                                        const std::string& variant = "") {
  MarkerSpec spec;
  spec.family = family;
  spec.id = id;
  spec.size_m = size_m;
  if (family == "apriltag" && !variant.empty()) spec.tag_family = variant;
  if (family == "aruco" && !variant.empty()) spec.dictionary = variant;
  return CreateMarkerModel(spec, "test.yaml");
}

Eigen::Vector3d Keypoint(const MarkerModel& m, const std::string& name) {
  for (const auto& k : m.Keypoints()) {
    if (k.name == name) return k.marker_m;
  }
  ADD_FAILURE() << "no keypoint " << name;
  return Eigen::Vector3d::Zero();
}

// ---------------------------------------------------------------------------------------
// Ring (DESIGN §3).
TEST(RingMarker, KeypointsFollowTheDesignTable) {
  for (double size_m : {0.0675, 0.09, 0.126}) {
    const auto m = Make("ring", 0, size_m);
    const double s = size_m / 3;
    EXPECT_EQ(m->family(), "ring");
    EXPECT_DOUBLE_EQ(m->size_m(), size_m);
    EXPECT_TRUE(Keypoint(*m, "A").isApprox(Eigen::Vector3d(-s, -s, 0)));
    EXPECT_TRUE(Keypoint(*m, "B").isApprox(Eigen::Vector3d(s, -s, 0)));
    EXPECT_TRUE(Keypoint(*m, "C").isApprox(Eigen::Vector3d(s, s, 0)));
    EXPECT_TRUE(Keypoint(*m, "D").isApprox(Eigen::Vector3d(-s, s, 0)));
    EXPECT_TRUE(Keypoint(*m, "F").isZero());
    // Id 0: E halfway from A to F.
    EXPECT_TRUE(Keypoint(*m, "E").isApprox(Eigen::Vector3d(-s / 2, -s / 2, 0)));
    // A, B, C, D counter-clockwise seen from the front (+z, x right, y up).
    const Eigen::Vector3d a = Keypoint(*m, "A"), b = Keypoint(*m, "B"), c = Keypoint(*m, "C"),
                          d = Keypoint(*m, "D");
    auto cross_z = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                      const Eigen::Vector3d& r) { return ((q - p).cross(r - q)).z(); };
    EXPECT_GT(cross_z(a, b, c), 0);
    EXPECT_GT(cross_z(b, c, d), 0);
    EXPECT_GT(cross_z(c, d, a), 0);
    EXPECT_GT(cross_z(d, a, b), 0);
    EXPECT_DOUBLE_EQ(m->HalfExtent_m().x(), size_m / 2);
    EXPECT_DOUBLE_EQ(m->HalfExtent_m().y(), size_m / 2);
  }
}

TEST(RingMarker, CrossRatioOfAEFCMatchesTheCodeBook) {
  const auto& book = RingCodeBookT();
  ASSERT_FALSE(book.empty());
  EXPECT_DOUBLE_EQ(book[0], 0.5);
  EXPECT_DOUBLE_EQ(RingCrossRatioForT(0.5), 1.5);
  for (int id = 0; id < static_cast<int>(book.size()); ++id) {
    const auto m = Make("ring", id, 0.09);
    const Eigen::Vector3d a = Keypoint(*m, "A"), e = Keypoint(*m, "E"), f = Keypoint(*m, "F"),
                          c = Keypoint(*m, "C");
    // Collinear on AC, in the order A, E, F, C.
    EXPECT_NEAR((e - a).cross(c - a).norm(), 0, 1e-15);
    EXPECT_LT((e - a).norm(), (f - a).norm());
    const double r = (f - a).norm() * (c - e).norm() / ((f - e).norm() * (c - a).norm());
    const double t = book[id];
    EXPECT_NEAR(r, (2 - t) / (2 * (1 - t)), 1e-12) << "id " << id;
    EXPECT_NEAR(RingTForCrossRatio(r), t, 1e-12);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> t_dist(0.05, 0.95);
  for (int trial = 0; trial < 1000; ++trial) {
    const double t = t_dist(rng);
    EXPECT_NEAR(RingTForCrossRatio(RingCrossRatioForT(t)), t, 1e-12);
  }
}

TEST(RingMarker, InkIsFiveAnnuliWithRatioOneToTwo) {
  const double size_m = 0.09;
  const auto m = Make("ring", 0, size_m);
  const double ro = size_m / 10, ri = ro / 2;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI);
  for (const char* name : {"A", "B", "C", "D", "E"}) {
    const Eigen::Vector2d c = Keypoint(*m, name).head<2>();
    EXPECT_FALSE(m->IsInk(c)) << name << ": white centre";
    for (int i = 0; i < 100; ++i) {
      const double th = angle(rng);
      const Eigen::Vector2d u(std::cos(th), std::sin(th));
      EXPECT_TRUE(m->IsInk(c + 0.5 * (ri + ro) * u)) << name;
      EXPECT_TRUE(m->IsInk(c + (ri * 1.001) * u)) << name;
      EXPECT_TRUE(m->IsInk(c + (ro * 0.999) * u)) << name;
      EXPECT_FALSE(m->IsInk(c + (ri * 0.999) * u)) << name;
      EXPECT_FALSE(m->IsInk(c + (ro * 1.001) * u)) << name;
    }
  }
  EXPECT_FALSE(m->IsInk(Eigen::Vector2d::Zero())) << "no ring at F";
}

// ---------------------------------------------------------------------------------------
// Square tags.
struct TagCase {
  std::string family, variant;
};
std::vector<TagCase> AllTagCases() {
  std::vector<TagCase> cases;
  for (const auto& f : AprilTagFamilyNames()) cases.push_back({"apriltag", f});
  for (const auto& d : ArucoDictionaryNames()) cases.push_back({"aruco", d});
  return cases;
}

// Modules across the detection square, from the model alone: count ink/white changes is
// fragile, so read the quiet-zone and border properties at known module positions instead.
TEST(SquareTags, SizeIsTheDetectionSquareAndQuietZoneIsTwoModules) {
  const double size_m = 0.08;
  for (const TagCase& tc : AllTagCases()) {
    SCOPED_TRACE(tc.variant);
    MarkerSpec spec;
    spec.family = tc.family;
    spec.tag_family = tc.family == "apriltag" ? tc.variant : spec.tag_family;
    spec.dictionary = tc.family == "aruco" ? tc.variant : spec.dictionary;
    spec.size_m = size_m;
    const int count = MarkerIdCount(spec, "test.yaml");
    ASSERT_GT(count, 0);
    for (int id : {0, count - 1}) {
      const auto m = Make(tc.family, id, size_m, tc.variant);
      EXPECT_EQ(m->id(), id);
      EXPECT_DOUBLE_EQ(m->size_m(), size_m);
      const double h = size_m / 2;
      EXPECT_TRUE(Keypoint(*m, "top_left").isApprox(Eigen::Vector3d(-h, h, 0)));
      EXPECT_TRUE(Keypoint(*m, "top_right").isApprox(Eigen::Vector3d(h, h, 0)));
      EXPECT_TRUE(Keypoint(*m, "bottom_right").isApprox(Eigen::Vector3d(h, -h, 0)));
      EXPECT_TRUE(Keypoint(*m, "bottom_left").isApprox(Eigen::Vector3d(-h, -h, 0)));
      EXPECT_TRUE(Keypoint(*m, "center").isZero());

      // Find the module size from the detection-square edge: walking inward from the
      // sheet edge along the centre row, classic tags turn black exactly at x = -h.
      const Eigen::Vector2d half = m->HalfExtent_m();
      EXPECT_DOUBLE_EQ(half.x(), half.y());
      // Quiet zone: nothing printed within two modules of the sheet edge. The module is
      // at most size/4 (16h5/4X4 have the fewest: 6 modules) so test the widest margin
      // the family promises: 2 modules of size_m / border_modules.
      int border_modules = 0;
      if (tc.family == "aruco") {
        // markerSize + 2, markerSize from the name (DICT_5X5_..) or the AprilTag dictionaries.
        std::smatch match;
        if (std::regex_search(tc.variant, match, std::regex("DICT_(\\d)X"))) {
          border_modules = std::stoi(match[1]) + 2;
        } else if (tc.variant == "DICT_ARUCO_ORIGINAL") {
          border_modules = 7;
        } else {
          const std::map<std::string, int> april = {{"DICT_APRILTAG_16h5", 6},
                                                    {"DICT_APRILTAG_25h9", 7},
                                                    {"DICT_APRILTAG_36h10", 8},
                                                    {"DICT_APRILTAG_36h11", 8}};
          border_modules = april.at(tc.variant);
        }
      } else {
        const std::map<std::string, int> at_border = {
            {"tag36h11", 8},      {"tag16h5", 6},          {"tag25h9", 7},
            {"tag36h10", 8},      {"tagStandard41h12", 5}, {"tagStandard52h13", 6},
            {"tagCircle21h7", 5}, {"tagCircle49h12", 5},   {"tagCustom48h12", 6}};
        border_modules = at_border.at(tc.variant);
      }
      const double module_m = size_m / border_modules;
      std::mt19937 rng(id + 3);
      std::uniform_real_distribution<double> along(-half.x(), half.x());
      std::uniform_real_distribution<double> into(0, 2 * module_m * 0.999);
      for (int i = 0; i < 400; ++i) {
        const double a = along(rng), d = into(rng);
        EXPECT_FALSE(m->IsInk({a, half.y() - d}));
        EXPECT_FALSE(m->IsInk({a, -half.y() + d}));
        EXPECT_FALSE(m->IsInk({half.x() - d, a}));
        EXPECT_FALSE(m->IsInk({-half.x() + d, a}));
      }
      // The detection square's edge: black inside / white outside for classic tags, white
      // inside / black outside for reversed-border AprilTag families (tagStandard*,
      // tagCircle*, tagCustom*), sampled at every module along all four edges.
      const bool reversed = tc.variant.rfind("tagStandard", 0) == 0 ||
                            tc.variant.rfind("tagCircle", 0) == 0 ||
                            tc.variant.rfind("tagCustom", 0) == 0;
      const double eps = 0.25 * module_m;
      for (int k = 0; k < border_modules; ++k) {
        const double a = -h + (k + 0.5) * module_m;
        for (const auto& [inside, outside] :
             std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>{
                 {{a, h - eps}, {a, h + eps}},
                 {{a, -h + eps}, {a, -h - eps}},
                 {{h - eps, a}, {h + eps, a}},
                 {{-h + eps, a}, {-h - eps, a}}}) {
          EXPECT_EQ(m->IsInk(inside), !reversed) << inside.transpose();
          EXPECT_EQ(m->IsInk(outside), reversed) << outside.transpose();
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// Checkerboard.
TEST(Checkerboard, ConventionTopLeftSquareBlackAndOneSquareQuietZone) {
  for (const auto& [sx, sy] : std::vector<std::pair<int, int>>{{7, 6}, {9, 6}, {4, 3}}) {
    MarkerSpec spec;
    spec.family = "checkerboard";
    spec.squares_x = sx;
    spec.squares_y = sy;
    spec.size_m = 0.014 * sx;
    const auto m = CreateMarkerModel(spec, "test.yaml");
    const double q = 0.014;
    EXPECT_DOUBLE_EQ(m->size_m(), q * sx);
    EXPECT_NEAR(m->HalfExtent_m().x(), 0.5 * (sx + 2) * q, 1e-15);
    EXPECT_NEAR(m->HalfExtent_m().y(), 0.5 * (sy + 2) * q, 1e-15);
    for (int row = 0; row < sy; ++row) {
      for (int col = 0; col < sx; ++col) {
        const Eigen::Vector2d centre(-0.5 * sx * q + (col + 0.5) * q,
                                     0.5 * sy * q - (row + 0.5) * q);
        EXPECT_EQ(m->IsInk(centre), (row + col) % 2 == 0) << row << "," << col;
      }
    }
    // Quiet zone: the ring of one square around the board is white.
    for (int k = 0; k < 200; ++k) {
      const double t = -1 + 2 * k / 199.0;
      const Eigen::Vector2d half = m->HalfExtent_m();
      EXPECT_FALSE(m->IsInk({t * half.x(), half.y() - 0.999 * q}));
      EXPECT_FALSE(m->IsInk({t * half.x(), -half.y() + 0.999 * q}));
      EXPECT_FALSE(m->IsInk({half.x() - 0.999 * q, t * half.y()}));
      EXPECT_FALSE(m->IsInk({-half.x() + 0.999 * q, t * half.y()}));
    }
    // Inner corners: row-major from the top-left, each with diagonal squares of one colour.
    const auto corners = m->Keypoints();
    ASSERT_EQ(static_cast<int>(corners.size()), (sx - 1) * (sy - 1));
    EXPECT_EQ(corners.front().name, "corner_0_0");
    EXPECT_TRUE(
        corners.front().marker_m.isApprox(Eigen::Vector3d(-0.5 * sx * q + q, 0.5 * sy * q - q, 0)));
    for (size_t i = 0; i < corners.size(); ++i) {
      const Eigen::Vector2d p = corners[i].marker_m.head<2>();
      const double e = 0.3 * q;
      EXPECT_EQ(m->IsInk(p + Eigen::Vector2d(-e, e)), m->IsInk(p + Eigen::Vector2d(e, -e)));
      EXPECT_NE(m->IsInk(p + Eigen::Vector2d(-e, e)), m->IsInk(p + Eigen::Vector2d(e, e)));
      if (i + 1 < corners.size() && (i + 1) % (sx - 1) != 0) {
        EXPECT_NEAR(corners[i + 1].marker_m.x() - corners[i].marker_m.x(), q,
                    1e-15);  // along a row: +x
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// Bad specs name the key (the file/key format itself is tested through the scene loader).
TEST(MarkerSpecErrors, NameTheKey) {
  auto expect = [](MarkerSpec spec, const std::string& key, const std::string& what) {
    try {
      CreateMarkerModel(spec, "f.yaml", "markers[2].");
      ADD_FAILURE() << key;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("f.yaml:markers[2]." + key + ": ")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
    }
  };
  MarkerSpec s;
  s.family = "hexagon";
  expect(s, "family", "unknown marker family");
  s = MarkerSpec();
  s.size_m = 0;
  expect(s, "size_mm", "> 0");
  s.size_m = -1;
  expect(s, "size_mm", "> 0");
  s = MarkerSpec();
  s.id = static_cast<int>(RingCodeBookT().size());
  expect(s, "id", "out of range");
  s = MarkerSpec();
  s.family = "apriltag";
  s.id = 587;  // tag36h11 has 587 codes
  expect(s, "id", "out of range for tag36h11 (0..586)");
  s.id = -1;
  expect(s, "id", "out of range");
  s.id = 0;
  s.tag_family = "tag36h12";
  expect(s, "tag_family", "unknown AprilTag family");
  s = MarkerSpec();
  s.family = "aruco";
  s.dictionary = "DICT_7X7_1000";
  s.id = 1000;
  expect(s, "id", "out of range for DICT_7X7_1000 (0..999)");
  s.dictionary = "DICT_ARUCO_MIP_36h12";  // OpenCV 4.7+, not in 4.6
  s.id = 0;
  expect(s, "dictionary", "unknown ArUco dictionary");
  s = MarkerSpec();
  s.family = "checkerboard";
  s.squares_x = 1;
  expect(s, "squares", "[2, 1000]");
  s.squares_x = 7;
  s.id = 2;
  expect(s, "id", "only id 0");
}

// ---------------------------------------------------------------------------------------
// SVG parity: the SVG elements and IsInk describe the same ink. The SVG is parsed here
// (paths of absolute M/H/V/Z rectangles, stroked circles) and evaluated at random points.
struct SvgInk {
  struct Rect {
    double x0, y0, x1, y1;
  };
  struct Annulus {
    double cx, cy, r, w;
  };
  std::vector<Rect> rects;
  std::vector<Annulus> annuli;

  bool Contains(double x, double y) const {
    for (const Rect& r : rects) {
      if (x >= std::min(r.x0, r.x1) && x <= std::max(r.x0, r.x1) && y >= std::min(r.y0, r.y1) &&
          y <= std::max(r.y0, r.y1)) {
        return true;
      }
    }
    for (const Annulus& a : annuli) {
      if (std::abs(std::hypot(x - a.cx, y - a.cy) - a.r) <= a.w / 2) return true;
    }
    return false;
  }
};

SvgInk ParseSvg(const std::string& svg) {
  SvgInk ink;
  const std::regex path_re("<path fill=\"#000\" d=\"([^\"]*)\"/>");
  const std::regex rect_re("M([-0-9.]+) ([-0-9.]+)H([-0-9.]+)V([-0-9.]+)H([-0-9.]+)Z");
  const std::regex circle_re(
      "<circle cx=\"([-0-9.]+)\" cy=\"([-0-9.]+)\" r=\"([-0-9.]+)\" fill=\"none\" stroke=\"#000\" "
      "stroke-width=\"([-0-9.]+)\"/>");
  size_t elements = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), path_re);
       it != std::sregex_iterator(); ++it) {
    ++elements;
    const std::string d = (*it)[1];
    size_t matched = 0;
    for (auto r = std::sregex_iterator(d.begin(), d.end(), rect_re); r != std::sregex_iterator();
         ++r) {
      EXPECT_EQ((*r)[1], (*r)[5]) << "a closed rectangle";
      ink.rects.push_back(
          {std::stod((*r)[1]), std::stod((*r)[2]), std::stod((*r)[3]), std::stod((*r)[4])});
      matched += r->length();
    }
    EXPECT_EQ(matched, d.size()) << "every path command understood";
  }
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), circle_re);
       it != std::sregex_iterator(); ++it) {
    ++elements;
    ink.annuli.push_back(
        {std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]), std::stod((*it)[4])});
  }
  EXPECT_EQ(elements, static_cast<size_t>(std::count(svg.begin(), svg.end(), '<')))
      << "no other elements";
  return ink;
}

TEST(MarkerSvg, AgreesWithIsInkEverywhere) {
  std::vector<std::shared_ptr<const MarkerModel>> models = {Make("ring", 0, 0.09)};
  for (const TagCase& tc : AllTagCases()) models.push_back(Make(tc.family, 1, 0.07, tc.variant));
  MarkerSpec board;
  board.family = "checkerboard";
  board.size_m = 0.09;
  models.push_back(CreateMarkerModel(board, "test"));
  board.squares_x = 4;
  board.squares_y = 5;
  models.push_back(CreateMarkerModel(board, "test"));
  std::mt19937 rng(5);
  for (const auto& m : models) {
    SCOPED_TRACE(m->family() + " " + std::to_string(m->id()));
    const SvgInk svg = ParseSvg(m->SvgInk_mm());
    const Eigen::Vector2d half = m->HalfExtent_m();
    std::uniform_real_distribution<double> ux(-half.x(), half.x()), uy(-half.y(), half.y());
    int ink = 0, mismatches = 0;
    const int kSamples = 20000;
    for (int i = 0; i < kSamples; ++i) {
      const Eigen::Vector2d p(ux(rng), uy(rng));
      const bool model_ink = m->IsInk(p);
      // SVG frame: mm, origin at the sheet's top-left, y down.
      const bool svg_ink = svg.Contains((p.x() + half.x()) * 1e3, (half.y() - p.y()) * 1e3);
      ink += model_ink;
      mismatches += model_ink != svg_ink;
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(ink, kSamples / 50) << "the test must see ink";
    EXPECT_LT(ink, kSamples * 0.8);
  }
}

}  // namespace
}  // namespace ringsim
