#include "core/marker_geometry.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace ringsim {

std::vector<Eigen::Vector3d> RingLayout::RingCentres() const {
  const double s = half_spacing_m();
  const Eigen::Vector3d a(-s, -s, 0), b(s, -s, 0), c(s, s, 0), d(-s, s, 0), f(0, 0, 0);
  const Eigen::Vector3d e = a + t * (f - a);
  return {a, b, c, d, e};
}

std::vector<NamedPoint3d> RingLayout::Keypoints() const {
  const auto centres = RingCentres();
  return {{"A", centres[0]}, {"B", centres[1]}, {"C", centres[2]},
          {"D", centres[3]}, {"E", centres[4]}, {"F", Eigen::Vector3d::Zero()}};
}

double RingCrossRatioForT(double t) {
  RINGSIM_CHECK_LT(t, 1.0);
  return (2.0 - t) / (2.0 * (1.0 - t));
}

double RingTForCrossRatio(double r) {
  // R = (2 - t) / (2 (1 - t))  =>  t = (2 R - 2) / (2 R - 1).
  return (2.0 * r - 2.0) / (2.0 * r - 1.0);
}

const std::vector<double>& RingCodeBookT() {
  // Id 0 is the paper's t = 0.5; ids 0-4 are the first code book, 0.08 apart in t, and keep
  // their t. Why t: the detector recovers t from the cross ratio of perspective-correct
  // centres, and its error is set by the centre noise over |AF|, roughly constant in t (the
  // cross ratio R itself stretches as 1 / (2 (1 - t)^2), so equal steps in R would crowd the
  // upper ids). The book is nested: ids 5-16 halve the spacing twice (0.02 apart
  // with ids 0-4), ids 17-32 halve it once more (0.01), so ids 0..N-1 for N = 5, 17, 33 are
  // each equally spaced (RingCodeBookSpacing). How many of them the detector decodes is
  // RingDecodeOptions::code_book_size; the spacing the measured decode noise allows is the
  // study configs/experiments/ring_code_book.yaml (docs/results/ring_code_book/).
  // Range: t >= 0.5 keeps a gap of at least 0.5 * |AF| - 2 r_o = 3.2 mm (S = 90 mm) between
  // the rings of A and E; t <= 0.82 keeps E's ring 7.6 mm from F so that |EF| (in the cross
  // ratio's denominator) stays several pixels at 6 m.
  static const std::vector<double> kCodeBook = [] {
    std::vector<double> book = {0.5, 0.58, 0.66, 0.74, 0.82};
    // Hundredths, so that every t is the double nearest to k / 100 (0.58 stays 0.58).
    for (int k = 52; k <= 80; k += 2) {
      if ((k - 50) % 8 != 0) book.push_back(k / 100.0);
    }
    for (int k = 51; k <= 81; k += 2) book.push_back(k / 100.0);
    return book;
  }();
  return kCodeBook;
}

double RingCodeBookSpacing(int code_book_size) {
  const auto& book = RingCodeBookT();
  RINGSIM_CHECK_GE(code_book_size, 1);
  RINGSIM_CHECK_LE(code_book_size, static_cast<int>(book.size()));
  std::vector<double> t(book.begin(), book.begin() + code_book_size);
  std::sort(t.begin(), t.end());
  double spacing = HUGE_VAL;
  for (size_t k = 1; k < t.size(); ++k) spacing = std::min(spacing, t[k] - t[k - 1]);
  return spacing;
}

std::optional<RingLayout> MakeRingLayout(int id, double size_m) {
  const auto& book = RingCodeBookT();
  if (id < 0 || id >= static_cast<int>(book.size())) return std::nullopt;
  RingLayout layout;
  layout.size_m = size_m;
  layout.outer_radius_m = size_m / 10.0;
  layout.inner_radius_m = layout.outer_radius_m / 2.0;
  layout.t = book[id];
  return layout;
}

std::vector<NamedPoint3d> SquareTagKeypoints(double size_m) {
  const double h = size_m / 2.0;
  return {{"top_left", {-h, h, 0}},
          {"top_right", {h, h, 0}},
          {"bottom_right", {h, -h, 0}},
          {"bottom_left", {-h, -h, 0}},
          {"center", {0, 0, 0}}};
}

std::vector<NamedPoint3d> CheckerboardLayout::InnerCorners() const {
  std::vector<NamedPoint3d> corners;
  const double x0 = -0.5 * squares_x * square_m;
  const double y0 = 0.5 * squares_y * square_m;
  for (int row = 0; row + 1 < squares_y; ++row) {
    for (int col = 0; col + 1 < squares_x; ++col) {
      corners.push_back({"corner_" + std::to_string(row) + "_" + std::to_string(col),
                         {x0 + (col + 1) * square_m, y0 - (row + 1) * square_m, 0}});
    }
  }
  return corners;
}

}  // namespace ringsim
