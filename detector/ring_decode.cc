#include "detector/ring_decode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <tuple>

#include "core/error.h"
#include "core/marker_geometry.h"
#include "core/option_check.h"
#include "core/timing.h"

namespace ringsim {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double TriangleArea(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return 0.5 * std::abs(Cross(b - a, c - a));
}

// A uniform grid over the centres for disc queries: O(n) to build, a query costs the cells it
// touches plus the points in them. Chosen over a k-d tree: every query is a disc a few ring
// sizes across, and a grid needs no balancing. The cell count is at most ~4 per centre, so
// memory stays O(n) whatever cell size is asked for.
class CentreGrid {
 public:
  CentreGrid(const std::vector<RingCentre>& centres, double cell_px) : centres_(centres) {
    if (centres.empty()) return;
    Eigen::Vector2d lo = centres[0].centre_px, hi = lo;
    for (const RingCentre& c : centres) {
      lo = lo.cwiseMin(c.centre_px);
      hi = hi.cwiseMax(c.centre_px);
    }
    origin_ = lo;
    const double area = (hi.x() - lo.x() + 1) * (hi.y() - lo.y() + 1);
    cell_ = std::max({cell_px, std::sqrt(area / (4.0 * static_cast<double>(centres.size()))), 1.0});
    nx_ = static_cast<int>((hi.x() - lo.x()) / cell_) + 1;
    ny_ = static_cast<int>((hi.y() - lo.y()) / cell_) + 1;
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    for (const RingCentre& c : centres) ++start_[CellOf(c.centre_px) + 1];
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    items_.resize(centres.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < centres.size(); ++i) items_[fill[CellOf(centres[i].centre_px)]++] = static_cast<int>(i);
  }

  // The indices within `radius` of p, into `out` (cleared first).
  void Near(const Eigen::Vector2d& p, double radius, std::vector<int>* out) const {
    out->clear();
    if (centres_.empty() || !(radius >= 0)) return;
    const double fx0 = std::floor((p.x() - radius - origin_.x()) / cell_);
    const double fx1 = std::floor((p.x() + radius - origin_.x()) / cell_);
    const double fy0 = std::floor((p.y() - radius - origin_.y()) / cell_);
    const double fy1 = std::floor((p.y() + radius - origin_.y()) / cell_);
    if (fx1 < 0 || fy1 < 0 || fx0 >= nx_ || fy0 >= ny_) return;
    const int x0 = static_cast<int>(std::max(fx0, 0.0)), x1 = static_cast<int>(std::min<double>(fx1, nx_ - 1));
    const int y0 = static_cast<int>(std::max(fy0, 0.0)), y1 = static_cast<int>(std::min<double>(fy1, ny_ - 1));
    const double r2 = radius * radius;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const size_t cell = static_cast<size_t>(y) * nx_ + x;
        for (int k = start_[cell]; k < start_[cell + 1]; ++k) {
          if ((centres_[items_[k]].centre_px - p).squaredNorm() <= r2) out->push_back(items_[k]);
        }
      }
    }
  }

 private:
  size_t CellOf(const Eigen::Vector2d& p) const {
    const int x = std::min(nx_ - 1, static_cast<int>((p.x() - origin_.x()) / cell_));
    const int y = std::min(ny_ - 1, static_cast<int>((p.y() - origin_.y()) / cell_));
    return static_cast<size_t>(y) * nx_ + x;
  }
  const std::vector<RingCentre>& centres_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double cell_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_, items_;
};

// The code book's acceptance as an interval of cross ratios R > 1 (step 6.5): the hull over the
// code words of |R - R_id| <= max_cross_ratio_error (paper) or |t - t_id| <= max_t_error.
std::pair<double, double> AcceptedCrossRatios(const std::vector<double>& code_book_t,
                                              const RingDecodeOptions& options) {
  double lo = HUGE_VAL, hi = 1;
  for (double t : code_book_t) {
    double r_lo, r_hi;
    if (options.use_t_tolerance) {
      const double tol = std::max(options.max_t_error, options.candidate_t_error);
      r_lo = RingCrossRatioForT(std::max(0.0, t - tol));
      r_hi = t + tol < 1 ? RingCrossRatioForT(t + tol) : HUGE_VAL;
    } else {
      const double r = RingCrossRatioForT(t);
      r_lo = r - options.max_cross_ratio_error;
      r_hi = r + options.max_cross_ratio_error;
    }
    lo = std::min(lo, r_lo);
    hi = std::max(hi, r_hi);
  }
  return {std::max(lo, 1.0), hi};
}

// Where F = AC x BD may lie on line AC for a cross ratio R(A, E, F, C) = R: with A at 0, E at
// s_e and C at s_c along the line, R = f (s_c - s_e) / ((f - s_e) s_c), so
// f = R s_e s_c / (R s_c - s_c + s_e), decreasing from s_c (R = 1) towards s_e (R -> inf).
double FForCrossRatio(double r, double s_e, double s_c) {
  if (!std::isfinite(r)) return s_e;
  return r * s_e * s_c / (r * s_c - s_c + s_e);
}

}  // namespace

void RingDecodeOptions::CheckInto(OptionCheck* c) const {
  c->Above("max_line_distance_px", max_line_distance_px, 0.0);
  c->Within("max_line_distance_ratio", max_line_distance_ratio, 0.0, 0.1);
  c->Above("max_cross_ratio_error", max_cross_ratio_error, 0.0);
  c->Above("max_t_error", max_t_error, 0.0);
  c->Below("max_t_error", max_t_error, 0.5);
  c->Within("code_book_size", code_book_size, 1, static_cast<int>(RingCodeBookT().size()));
  c->AtLeast("candidate_t_error", candidate_t_error, 0.0);
  c->Below("candidate_t_error", candidate_t_error, 0.5);
  if (c->ok()) {
    // Never rounded: the tolerance below half the spacing of the ids decoded.
    const auto& book = RingCodeBookT();
    if (use_t_tolerance) {
      c->Below("max_t_error", max_t_error, 0.5 * RingCodeBookSpacing(code_book_size));
    } else {
      std::vector<double> r;
      for (int k = 0; k < code_book_size; ++k) r.push_back(RingCrossRatioForT(book[k]));
      std::sort(r.begin(), r.end());
      double spacing = HUGE_VAL;
      for (size_t k = 1; k < r.size(); ++k) spacing = std::min(spacing, r[k] - r[k - 1]);
      c->Below("max_cross_ratio_error", max_cross_ratio_error, 0.5 * spacing);
    }
  }
  if (max_ring_size_ratio != 0) c->AtLeast("max_ring_size_ratio", max_ring_size_ratio, 1.0);
  c->AtLeast("min_diagonal_to_radius", min_diagonal_to_radius, 0.0);
  c->AtLeast("max_diagonal_to_radius", max_diagonal_to_radius, 0.0);
  c->Within("min_centre_distance_to_radius", min_centre_distance_to_radius, 0.0, 2.0);
  c->AtLeast("max_partner_distance_to_radius", max_partner_distance_to_radius, 0.0);
  if (max_diagonal_split_ratio != 0) c->AtLeast("max_diagonal_split_ratio", max_diagonal_split_ratio, 1.0);
  if (max_diagonal_ratio != 0) c->AtLeast("max_diagonal_ratio", max_diagonal_ratio, 1.0);
  c->AtLeast("max_markers", max_markers, 1);
  c->AtLeast("max_ring_centres", max_ring_centres, 5);
  c->AtLeast("max_group_tests", max_group_tests, 1L);
}

double PaperBeta(const Eigen::Vector2d& p) {
  // Eq. 16. Points on an axis (P_x or P_y exactly zero) are given to the quadrant that keeps
  // beta increasing: they sit on the boundary between two branches.
  // The ratios are clamped below 2^16: unclamped, a point within 1e-3 deg of an axis would
  // overtake the next quadrant's offset and break the ordering.
  const double px = p.x(), py = p.y();
  static constexpr double k16 = 65536.0, k17 = 131072.0, kMaxRatio = 65535.0;
  auto r = [](double v) { return std::min(v, kMaxRatio); };
  if (py > 0 && px < 0) return k17 + r(-px / py);
  if (py > 0 && px > 0) return k16 + r(py / px);
  if (py < 0 && px < 0) return -k16 + r(py / px);
  if (py < 0 && px > 0) return r(-px / py);
  if (py == 0 && px > 0) return k16;
  if (px == 0 && py > 0) return k17;
  if (py == 0 && px < 0) return -k16;
  return 0;  // px == 0, py < 0 (or the origin)
}

double CrossRatioAEFC(const Eigen::Vector2d& a, const Eigen::Vector2d& e,
                      const Eigen::Vector2d& f, const Eigen::Vector2d& c) {
  return (a - f).norm() * (e - c).norm() / ((e - f).norm() * (a - c).norm());
}

namespace {

// Steps 6.3-6.4 on one group: F = AC x BD strictly inside both segments (eq. 14), A on E's side of
// F (EF . EA < 0) and C on the other (EF . EC > 0); nullopt, counted, otherwise.
std::optional<Eigen::Vector2d> DiagonalsCrossing(const Eigen::Vector2d& a, const Eigen::Vector2d& c,
                                                 const Eigen::Vector2d& q1, const Eigen::Vector2d& q2,
                                                 const Eigen::Vector2d& e, RingDecodeCounters& st) {
  const Eigen::Vector2d r = c - a, s = q2 - q1;
  const double denom = Cross(r, s);
  if (denom == 0) {
    ++st.rejected_intersection;
    return std::nullopt;
  }
  const double alpha = Cross(q1 - a, s) / denom;
  const double gamma = Cross(q1 - a, r) / denom;
  const Eigen::Vector2d f = a + alpha * r;
  if (!((a - f).dot(c - f) < 0) || !((q1 - f).dot(q2 - f) < 0) || gamma <= 0 || gamma >= 1) {
    ++st.rejected_intersection;
    return std::nullopt;
  }
  if (!((f - e).dot(a - e) < 0) || !((f - e).dot(c - e) > 0)) {
    ++st.rejected_intersection;
    return std::nullopt;
  }
  return f;
}

// Step 6.1 (eq. 11, read as the sum over the hull's sides: E inside A q1 C q2) and the default
// preset's sanity rules (ring sizes and spacing consistent with one marker) on the group
// `ids` = A, q1, C, q2, E; false, counted, when one fails.
bool GroupGeometryHolds(const std::vector<RingCentre>& centres, const int (&ids)[5], double diag,
                        const RingDecodeOptions& options, RingDecodeCounters& st) {
  const Eigen::Vector2d& a = centres[ids[0]].centre_px;
  const Eigen::Vector2d& q1 = centres[ids[1]].centre_px;
  const Eigen::Vector2d& c = centres[ids[2]].centre_px;
  const Eigen::Vector2d& q2 = centres[ids[3]].centre_px;
  const Eigen::Vector2d& e = centres[ids[4]].centre_px;
  const double quad = TriangleArea(a, q1, c) + TriangleArea(a, c, q2);
  const double parts = TriangleArea(a, q1, e) + TriangleArea(q1, c, e) + TriangleArea(c, q2, e) +
                       TriangleArea(q2, a, e);
  if (std::abs(parts - quad) > 1e-9 * quad) {
    ++st.rejected_geometry;
    return false;
  }
  double u_min = centres[ids[0]].outer_u_px, u_max = u_min, u_sum = 0;
  for (int k : ids) {
    u_min = std::min(u_min, centres[k].outer_u_px);
    u_max = std::max(u_max, centres[k].outer_u_px);
    u_sum += centres[k].outer_u_px;
  }
  const double diag_ratio = diag / (u_sum / 5.0);
  if ((options.max_ring_size_ratio > 0 && u_max > options.max_ring_size_ratio * u_min) ||
      (options.min_diagonal_to_radius > 0 && diag_ratio < options.min_diagonal_to_radius) ||
      (options.max_diagonal_to_radius > 0 && diag_ratio > options.max_diagonal_to_radius)) {
    ++st.rejected_geometry;
    return false;
  }
  if (options.min_centre_distance_to_radius > 0) {
    const double min_distance = options.min_centre_distance_to_radius * u_sum / 5.0;
    for (int x = 0; x < 5; ++x) {
      for (int y = x + 1; y < 5; ++y) {
        if ((centres[ids[x]].centre_px - centres[ids[y]].centre_px).norm() < min_distance) {
          ++st.rejected_geometry;
          return false;
        }
      }
    }
  }
  return true;
}

// Step 6.5: the code word nearest the cross ratio (or its t) as (id, error / tolerance); the
// caller rejects an error above 1.
std::pair<int, double> NearestCodeWord(double cross_ratio, double t, const std::vector<double>& code_book_t,
                                       const std::vector<double>& code_book_r, const RingDecodeOptions& options) {
  int id = -1;
  double code_error = 0;
  const double t_tolerance = std::max(options.max_t_error, options.candidate_t_error);
  for (size_t k = 0; k < code_book_t.size(); ++k) {
    const double err = options.use_t_tolerance
                           ? std::abs(t - code_book_t[k]) / t_tolerance
                           : std::abs(cross_ratio - code_book_r[k]) / options.max_cross_ratio_error;
    if (id < 0 || err < code_error) {
      id = static_cast<int>(k);
      code_error = err;
    }
  }
  return {id, code_error};
}

// Step 6.6: the beta order from A counter-clockwise about F must be A, B, C, D; B (the centre
// after A) or nullopt when C is not opposite A.
std::optional<int> RingAfterA(const std::vector<RingCentre>& centres, const Eigen::Vector2d& f, int ia, int j1,
                              int ic, int j2) {
  auto beta = [&](int k) {
    const Eigen::Vector2d& p = centres[k].centre_px;
    return PaperBeta(Eigen::Vector2d(p.x() - f.x(), -(p.y() - f.y())));
  };
  std::array<std::pair<double, int>, 4> by_beta = {{{beta(ia), ia}, {beta(j1), j1}, {beta(ic), ic}, {beta(j2), j2}}};
  std::sort(by_beta.begin(), by_beta.end());
  int pos_a = 0;
  while (by_beta[pos_a].second != ia) ++pos_a;
  if (by_beta[(pos_a + 2) % 4].second != ic) return std::nullopt;
  return by_beta[(pos_a + 1) % 4].second;
}

// Steps 6.3-6.6 (and the default preset's size and spacing rules) on one group: A = ia, C = ic,
// E = ie from steps 6.1-6.2 and the candidates q1, q2 for B and D. nullopt, with the reason
// counted, when a rule fails.
std::optional<DecodedMarker> TestGroup(const std::vector<RingCentre>& centres, int ie, int ia, int ic,
                                       int j1, int j2, double line_distance,
                                       const std::vector<double>& code_book_t,
                                       const std::vector<double>& code_book_r,
                                       const RingDecodeOptions& options, RingDecodeCounters& st) {
  const Eigen::Vector2d& e = centres[ie].centre_px;
  const Eigen::Vector2d& a = centres[ia].centre_px;
  const Eigen::Vector2d& c = centres[ic].centre_px;
  const double diag = (c - a).norm();
  const auto f = DiagonalsCrossing(a, c, centres[j1].centre_px, centres[j2].centre_px, e, st);
  if (!f) return std::nullopt;
  const int ids[5] = {ia, j1, ic, j2, ie};
  if (!GroupGeometryHolds(centres, ids, diag, options, st)) return std::nullopt;
  const double cross_ratio = CrossRatioAEFC(a, e, *f, c);
  const double t = RingTForCrossRatio(cross_ratio);
  const auto [id, code_error] = NearestCodeWord(cross_ratio, t, code_book_t, code_book_r, options);
  if (!(code_error <= 1.0)) {
    ++st.rejected_cross_ratio;
    return std::nullopt;
  }
  const auto after_a = RingAfterA(centres, *f, ia, j1, ic, j2);
  if (!after_a) {
    ++st.rejected_order;
    return std::nullopt;
  }
  DecodedMarker marker;
  marker.id = id;
  marker.rings = {ia, *after_a, ic, *after_a == j1 ? j2 : j1, ie};
  marker.f_px = *f;
  marker.cross_ratio = cross_ratio;
  marker.t = t;
  marker.score = code_error + line_distance / diag;
  return marker;
}

// reject_interior_centres: another centre strictly inside the convex quadrilateral ABCD and
// farther than `clearance_px` from each of the five.
bool HasInteriorCentre(const std::vector<RingCentre>& centres, const CentreGrid& grid,
                       const DecodedMarker& m, double clearance_px, std::vector<int>* scratch) {
  const Eigen::Vector2d& f = m.f_px;
  double reach = 0;
  for (int k = 0; k < 4; ++k) reach = std::max(reach, (centres[m.rings[k]].centre_px - f).norm());
  grid.Near(f, reach, scratch);
  for (int q : *scratch) {
    if (std::find(m.rings.begin(), m.rings.end(), q) != m.rings.end()) continue;
    const Eigen::Vector2d& p = centres[q].centre_px;
    bool clear = true;
    for (int k : m.rings) clear = clear && (centres[k].centre_px - p).norm() > clearance_px;
    if (!clear) continue;
    int positive = 0, negative = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d& u = centres[m.rings[k]].centre_px;
      const Eigen::Vector2d& v = centres[m.rings[(k + 1) % 4]].centre_px;
      const double side = Cross(v - u, p - u);
      positive += side > 0;
      negative += side < 0;
    }
    if (positive == 4 || negative == 4) return true;
  }
  return false;
}

// The candidates to decode, best quality first (the order E is tried in); over the cap the
// worst are dropped and counted. Non-finite centres cannot be part of any marker. Returns the
// input index of each candidate.
std::vector<int> CandidateOrder(const std::vector<RingCentre>& input, const RingDecodeOptions& options,
                                RingDecodeCounters& st) {
  std::vector<int> order;
  for (size_t i = 0; i < input.size(); ++i) {
    if (input[i].centre_px.allFinite() && std::isfinite(input[i].outer_u_px)) order.push_back(static_cast<int>(i));
  }
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return input[x].quality < input[y].quality; });
  if (static_cast<int>(order.size()) > options.max_ring_centres) {
    st.centres_dropped += static_cast<int>(order.size()) - options.max_ring_centres;
    order.resize(options.max_ring_centres);
  }
  return order;
}

// The median outer u of the centres, at least 1 px (1 when there are none).
double MedianRadius(const std::vector<RingCentre>& centres) {
  std::vector<double> sizes;
  for (const RingCentre& c : centres) sizes.push_back(c.outer_u_px);
  if (sizes.empty()) return 1;
  std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
  return std::max(1.0, sizes[sizes.size() / 2]);
}

// Steps 6.1-6.6 over every E: the groups tested, within the budget of max_group_tests. The
// vectors are members so that their storage is reused from one group to the next.
class MarkerSearch {
 public:
  MarkerSearch(const std::vector<RingCentre>& centres, const CentreGrid& grid, const std::vector<double>& code_book_t,
               const RingDecodeOptions& options, RingDecodeCounters& st)
      : centres_(centres), grid_(grid), code_book_t_(code_book_t), options_(options), st_(st),
        size_ratio_(options.max_ring_size_ratio), split_(options.max_diagonal_split_ratio) {
    for (double t : code_book_t) code_book_r_.push_back(RingCrossRatioForT(t));
    std::tie(r_min_, r_max_) = AcceptedCrossRatios(code_book_t, options);
    all_.resize(centres.size());
    std::iota(all_.begin(), all_.end(), 0);
  }

  // Every group's marker, unsorted; exhausted() tells whether the budget ran out.
  std::vector<DecodedMarker> Run() {
    const int n = static_cast<int>(centres_.size());
    for (int ie = 0; ie < n && n >= 5 && !exhausted_; ++ie) FromE(ie);
    return std::move(found_);
  }
  bool exhausted() const { return exhausted_; }

 private:
  bool Spend() {
    if (++st_.group_tests > options_.max_group_tests) exhausted_ = true;
    return !exhausted_;
  }

  // Steps 6.1-6.2 start from E: A and C are other centres E lies between (near E, of a size E's
  // ring allows, under the default preset's rules).
  void FromE(int ie) {
    const Eigen::Vector2d& e = centres_[ie].centre_px;
    const double u_e = centres_[ie].outer_u_px;
    if (options_.max_partner_distance_to_radius > 0) {
      grid_.Near(e, options_.max_partner_distance_to_radius * u_e, &partners_);
    } else {
      partners_ = all_;
    }
    partners_.erase(std::remove_if(partners_.begin(), partners_.end(),
                                   [&](int k) {
                                     return k == ie ||
                                            (size_ratio_ > 0 && (centres_[k].outer_u_px > size_ratio_ * u_e ||
                                                                 u_e > size_ratio_ * centres_[k].outer_u_px));
                                   }),
                    partners_.end());
    for (size_t x = 0; x < partners_.size() && !exhausted_; ++x) {
      for (size_t y = x + 1; y < partners_.size() && !exhausted_; ++y) {
        if (!Spend()) break;
        ++st_.triples_tested;
        FromTriple(ie, partners_[x], partners_[y]);
      }
    }
  }

  // Step 6.2 on E and the pair (i1, i2): E strictly between the two and close to their line;
  // then each way round as A and C.
  void FromTriple(int ie, int i1, int i2) {
    const Eigen::Vector2d& e = centres_[ie].centre_px;
    const Eigen::Vector2d& p1 = centres_[i1].centre_px;
    const Eigen::Vector2d& p2 = centres_[i2].centre_px;
    if (!((p1 - e).dot(p2 - e) < 0)) return;
    const double diag = (p2 - p1).norm();
    const double line_distance = std::abs(Cross(p2 - p1, e - p1)) / diag;
    const double line_tol = std::max(options_.max_line_distance_px, options_.max_line_distance_ratio * diag);
    if (line_distance >= line_tol) {
      ++st_.rejected_line;
      return;
    }
    if (options_.reject_interior_centres && DiagonalCrowded(ie, i1, i2, diag)) {
      ++st_.rejected_interior;
      return;
    }
    // Each way round: A at the origin of the line, C at distance diag, F between E and C.
    FromDiagonal(ie, i1, i2, diag, line_distance);
    FromDiagonal(ie, i2, i1, diag, line_distance);
  }

  // The diagonal AC holds only A, E and C (the interior rule, early): a foreign centre near
  // the segment rejects every group on it. On a lattice of blobs this leaves only triples of
  // consecutive lattice points.
  bool DiagonalCrowded(int ie, int i1, int i2, double diag) const {
    const Eigen::Vector2d& e = centres_[ie].centre_px;
    const Eigen::Vector2d& p1 = centres_[i1].centre_px;
    const double clearance = std::max(options_.min_centre_distance_to_radius, 0.5) *
                             (centres_[ie].outer_u_px + centres_[i1].outer_u_px + centres_[i2].outer_u_px) / 3;
    const Eigen::Vector2d axis = (centres_[i2].centre_px - p1) / diag;
    for (int q : partners_) {
      if (q == i1 || q == i2) continue;
      const Eigen::Vector2d d = centres_[q].centre_px - p1;
      const double s = d.dot(axis);
      if (s <= clearance || s >= diag - clearance || std::abs(Cross(axis, d)) >= clearance) continue;
      if ((centres_[q].centre_px - e).norm() <= clearance) continue;
      return true;
    }
    return false;
  }

  // Step 6.5 as a position: the accepted cross ratios put F within [f_lo, f_hi] along AC; the
  // padding covers E off the line (the exact rules are applied to every group in TestGroup).
  // false when the stretch is empty.
  bool FStretch(double s_e, double diag, double* f_lo, double* f_hi) const {
    const double pad = 1.0 + 0.02 * diag;
    *f_lo = std::max(s_e, FForCrossRatio(r_max_, s_e, diag)) - pad;
    *f_hi = std::min(diag, FForCrossRatio(r_min_, s_e, diag)) + pad;
    if (split_ > 0) {  // |AF| / |FC| within [1 / split, split]
      *f_lo = std::max(*f_lo, diag / (1 + split_) - pad);
      *f_hi = std::min(*f_hi, diag * split_ / (1 + split_) + pad);
    }
    return *f_lo < *f_hi;
  }

  // B and D candidates: on either side of AC (plus_, minus_); with the size rules, within the
  // largest diagonal the five rings' sizes allow of F's stretch around f_mid.
  void SideCandidates(int ie, int ia, int ic, const Eigen::Vector2d& axis, double diag, const Eigen::Vector2d& f_mid,
                      double f_half) {
    if (options_.max_diagonal_to_radius > 0 && size_ratio_ > 0) {
      const double u_e = centres_[ie].outer_u_px;
      const double u_min3 = std::min({u_e, centres_[ia].outer_u_px, centres_[ic].outer_u_px});
      const double u_sum3 = u_e + centres_[ia].outer_u_px + centres_[ic].outer_u_px;
      const double mean5_max = (u_sum3 + 2 * size_ratio_ * u_min3) / 5;
      double reach = options_.max_diagonal_to_radius * mean5_max;
      if (options_.max_diagonal_ratio > 0) {  // |FB| <= split / (1 + split) |BD|
        const double share = split_ > 0 ? split_ / (1 + split_) : 1.0;
        reach = std::min(reach, share * options_.max_diagonal_ratio * diag);
      }
      grid_.Near(f_mid, reach + f_half, &quad_candidates_);
    } else {
      quad_candidates_ = all_;
    }
    plus_.clear();
    minus_.clear();
    const Eigen::Vector2d& a = centres_[ia].centre_px;
    for (int q : quad_candidates_) {
      if (q == ie || q == ia || q == ic) continue;
      const double side = Cross(axis, centres_[q].centre_px - a);
      if (side > 0) plus_.push_back(q);
      if (side < 0) minus_.push_back(q);
    }
  }

  // With the split rule, D lies on the ray from B = j1 through F, |FD| within |FB| [1 / split,
  // split]: the D candidates in a disc around that stretch (d_candidates_).
  const std::vector<int>* PredictedD(int ie, int ia, int ic, int j1, const Eigen::Vector2d& axis,
                                     const Eigen::Vector2d& f_mid, double f_half) {
    const Eigen::Vector2d& a = centres_[ia].centre_px;
    const Eigen::Vector2d towards_f = f_mid - centres_[j1].centre_px;
    const double b_dist = towards_f.norm();
    const Eigen::Vector2d dir = towards_f / std::max(b_dist, 1e-12);
    const Eigen::Vector2d centre = f_mid + dir * (0.5 * b_dist * (split_ + 1 / split_));
    // F anywhere in its stretch moves that segment by at most f_half (1 + 3 split).
    const double radius = 0.5 * b_dist * (split_ - 1 / split_) + f_half * (1 + 3 * split_) + 1;
    grid_.Near(centre, radius, &d_candidates_);
    d_candidates_.erase(std::remove_if(d_candidates_.begin(), d_candidates_.end(),
                                       [&](int q) {
                                         return q == ie || q == ia || q == ic ||
                                                !(Cross(axis, centres_[q].centre_px - a) < 0);
                                       }),
                        d_candidates_.end());
    return &d_candidates_;
  }

  // Steps 6.3-6.6 on E = ie, A = ia, C = ic and every (B, D) pair the stretch of F allows.
  void FromDiagonal(int ie, int ia, int ic, double diag, double line_distance) {
    const Eigen::Vector2d& a = centres_[ia].centre_px;
    const Eigen::Vector2d axis = (centres_[ic].centre_px - a) / diag;
    const double s_e = (centres_[ie].centre_px - a).dot(axis);
    double f_lo, f_hi;
    if (!FStretch(s_e, diag, &f_lo, &f_hi)) return;
    const Eigen::Vector2d f_mid = a + axis * (0.5 * (f_lo + f_hi));
    const double f_half = 0.5 * (f_hi - f_lo);
    SideCandidates(ie, ia, ic, axis, diag, f_mid, f_half);
    const bool predict_d = split_ > 0 && options_.max_diagonal_to_radius > 0 && size_ratio_ > 0;
    for (int j1 : plus_) {
      const std::vector<int>* d_list = predict_d ? PredictedD(ie, ia, ic, j1, axis, f_mid, f_half) : &minus_;
      for (int j2 : *d_list) {
        if (!Spend()) break;
        if (!PairFitsStretch(ia, j1, j2, axis, diag, f_lo, f_hi)) continue;
        auto m = TestGroup(centres_, ie, ia, ic, std::min(j1, j2), std::max(j1, j2), line_distance, code_book_t_,
                           code_book_r_, options_, st_);
        if (m) found_.push_back(*m);
      }
      if (exhausted_) break;
    }
  }

  // B = j1 and D = j2 cross AC within F's stretch, and their diagonal's length and split obey
  // the default preset's rules; false, counted, otherwise.
  bool PairFitsStretch(int ia, int j1, int j2, const Eigen::Vector2d& axis, double diag, double f_lo,
                       double f_hi) {
    const Eigen::Vector2d& a = centres_[ia].centre_px;
    const Eigen::Vector2d d1 = centres_[j1].centre_px - a;
    const double s1 = d1.dot(axis), y1 = Cross(axis, d1);
    const Eigen::Vector2d d2 = centres_[j2].centre_px - a;
    const double s2 = d2.dot(axis), y2 = -Cross(axis, d2);
    const double f_s = (s1 * y2 + s2 * y1) / (y1 + y2);  // where q1 q2 crosses AC
    if (f_s < f_lo || f_s > f_hi) {
      ++st_.rejected_intersection;
      return false;
    }
    if (options_.max_diagonal_ratio > 0) {
      const double bd = (centres_[j1].centre_px - centres_[j2].centre_px).norm();
      if (bd > options_.max_diagonal_ratio * diag || diag > options_.max_diagonal_ratio * bd) {
        ++st_.rejected_geometry;
        return false;
      }
    }
    if (split_ > 0) {  // |BF| / |FD| within [1 / split, split]
      const double b = std::hypot(s1 - f_s, y1), d = std::hypot(s2 - f_s, y2);
      if (b > split_ * d || d > split_ * b) {
        ++st_.rejected_geometry;
        return false;
      }
    }
    return true;
  }

  const std::vector<RingCentre>& centres_;
  const CentreGrid& grid_;
  const std::vector<double>& code_book_t_;
  std::vector<double> code_book_r_;
  const RingDecodeOptions& options_;
  RingDecodeCounters& st_;
  const double size_ratio_, split_;
  double r_min_ = 1, r_max_ = 1;
  bool exhausted_ = false;
  std::vector<DecodedMarker> found_;
  std::vector<int> partners_, quad_candidates_, plus_, minus_, d_candidates_, all_;
};

// reject_interior_centres after the search: markers with another centre inside ABCD go,
// counted.
std::vector<DecodedMarker> WithoutInteriorCentres(std::vector<DecodedMarker> found,
                                                  const std::vector<RingCentre>& centres, const CentreGrid& grid,
                                                  const RingDecodeOptions& options, RingDecodeCounters& st) {
  std::vector<DecodedMarker> clear;
  std::vector<int> scratch;
  for (const DecodedMarker& m : found) {
    double u_sum = 0;
    for (int k : m.rings) u_sum += centres[k].outer_u_px;
    const double clearance = std::max(options.min_centre_distance_to_radius, 0.5) * u_sum / 5;
    if (HasInteriorCentre(centres, grid, m, clearance, &scratch)) {
      ++st.rejected_interior;
    } else {
      clear.push_back(m);
    }
  }
  return clear;
}

// The best markers, each ring in one marker only (ties: the lower indices), at most
// max_markers, with their rings mapped back to the caller's indices through `order`.
std::vector<DecodedMarker> BestDisjointMarkers(std::vector<DecodedMarker> found, const std::vector<int>& order,
                                               const RingDecodeOptions& options, RingDecodeCounters& st) {
  std::sort(found.begin(), found.end(), [](const DecodedMarker& x, const DecodedMarker& y) {
    return x.score != y.score ? x.score < y.score : x.rings < y.rings;
  });
  std::vector<char> used(order.size(), 0);
  std::vector<DecodedMarker> out;
  for (DecodedMarker m : found) {
    bool clash = false;
    for (int k : m.rings) clash = clash || used[k];
    if (clash || static_cast<int>(out.size()) >= options.max_markers) {
      ++st.rejected_duplicate;
      continue;
    }
    for (int k : m.rings) used[k] = 1;
    for (int& k : m.rings) k = order[k];  // back to the caller's indices
    out.push_back(m);
  }
  return out;
}

}  // namespace

std::vector<DecodedMarker> DecodeRingMarkers(const std::vector<RingCentre>& input,
                                             const std::vector<double>& code_book_t,
                                             const RingDecodeOptions& options,
                                             RingDecodeCounters* stats) {
  RINGSIM_CHECK_OPTIONS(options);  // user values are checked by the factory (CheckInto)
  RINGSIM_CHECK(!code_book_t.empty());
  const auto start = std::chrono::steady_clock::now();
  RingDecodeCounters local;
  RingDecodeCounters& st = stats ? *stats : local;
  const std::vector<int> order = CandidateOrder(input, options, st);
  std::vector<RingCentre> centres;
  centres.reserve(order.size());
  for (int i : order) centres.push_back(input[i]);
  // The grid's cells are sized for the default preset's queries (a few ring radii).
  const CentreGrid grid(centres, 4 * MedianRadius(centres));
  MarkerSearch search(centres, grid, code_book_t, options, st);
  std::vector<DecodedMarker> found = search.Run();
  st.budget_exhausted = search.exhausted() ? 1 : 0;
  if (options.reject_interior_centres) found = WithoutInteriorCentres(std::move(found), centres, grid, options, st);
  std::vector<DecodedMarker> out = BestDisjointMarkers(std::move(found), order, options, st);
  st.markers = static_cast<int>(out.size());
  st.decode_ms = MsSince(start);
  return out;
}

}  // namespace ringsim
