#include "detector/ring_decode.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/marker_geometry.h"

namespace ringsim {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double TriangleArea(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return 0.5 * std::abs(Cross(b - a, c - a));
}

}  // namespace

bool RingDecodeOptions::Check() const {
  return max_line_distance_px > 0 && max_line_distance_ratio >= 0 &&
         max_line_distance_ratio <= 0.1 && max_cross_ratio_error > 0 && max_t_error > 0 &&
         max_t_error < 0.5 && (max_ring_size_ratio == 0 || max_ring_size_ratio >= 1) &&
         min_diagonal_to_radius >= 0 && max_diagonal_to_radius >= 0 &&
         min_centre_distance_to_radius >= 0 && min_centre_distance_to_radius <= 2 && max_markers >= 1 &&
         max_ring_centres >= 5;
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

std::vector<DecodedMarker> DecodeRingMarkers(const std::vector<RingCentre>& centres,
                                             const std::vector<double>& code_book_t,
                                             const RingDecodeOptions& options,
                                             RingDecodeStats* stats) {
  RINGSIM_CHECK(options.Check());
  RINGSIM_CHECK(!code_book_t.empty());
  const auto start = std::chrono::steady_clock::now();
  std::vector<DecodedMarker> found;
  const int n = static_cast<int>(centres.size());
  if (n > options.max_ring_centres) {
    if (stats) ++stats->skipped_too_many;
    return {};
  }
  std::vector<double> code_book_r;
  for (double t : code_book_t) code_book_r.push_back(RingCrossRatioForT(t));

  for (int ie = 0; ie < n && n >= 5; ++ie) {
    const Eigen::Vector2d& e = centres[ie].centre_px;
    for (int i1 = 0; i1 < n; ++i1) {
      if (i1 == ie) continue;
      for (int i2 = i1 + 1; i2 < n; ++i2) {
        if (i2 == ie) continue;
        if (stats) ++stats->triples_tested;
        const Eigen::Vector2d& p1 = centres[i1].centre_px;
        const Eigen::Vector2d& p2 = centres[i2].centre_px;
        // Step 2: E strictly between the two and close to their line.
        if (!((p1 - e).dot(p2 - e) < 0)) continue;
        const double diag = (p2 - p1).norm();
        const double line_distance = std::abs(Cross(p2 - p1, e - p1)) / diag;
        const double line_tol =
            std::max(options.max_line_distance_px, options.max_line_distance_ratio * diag);
        if (line_distance >= line_tol) {
          if (stats) ++stats->rejected_line;
          continue;
        }
        for (int j1 = 0; j1 < n; ++j1) {
          if (j1 == ie || j1 == i1 || j1 == i2) continue;
          for (int j2 = j1 + 1; j2 < n; ++j2) {
            if (j2 == ie || j2 == i1 || j2 == i2) continue;
            const Eigen::Vector2d& q1 = centres[j1].centre_px;
            const Eigen::Vector2d& q2 = centres[j2].centre_px;
            // Step 3: F = AC x BD, strictly inside both segments (eq. 14).
            const Eigen::Vector2d r = p2 - p1, s = q2 - q1;
            const double denom = Cross(r, s);
            if (denom == 0) {
              if (stats) ++stats->rejected_intersection;
              continue;
            }
            const double alpha = Cross(q1 - p1, s) / denom;
            const double gamma = Cross(q1 - p1, r) / denom;
            const Eigen::Vector2d f = p1 + alpha * r;
            if (!((p1 - f).dot(p2 - f) < 0) || !((q1 - f).dot(q2 - f) < 0) || gamma <= 0 ||
                gamma >= 1) {
              if (stats) ++stats->rejected_intersection;
              continue;
            }
            // Step 4: A is on E's side of F (EF . EA < 0), C on the other (EF . EC > 0).
            int ia = i1, ic = i2;
            if (!((f - e).dot(centres[ia].centre_px - e) < 0)) std::swap(ia, ic);
            const Eigen::Vector2d& a = centres[ia].centre_px;
            const Eigen::Vector2d& c = centres[ic].centre_px;
            if (!((f - e).dot(a - e) < 0) || !((f - e).dot(c - e) > 0)) {
              if (stats) ++stats->rejected_intersection;
              continue;
            }
            // Step 1 (eq. 11, read as the sum over the hull's sides): E inside A q1 C q2.
            const double quad = TriangleArea(a, q1, c) + TriangleArea(a, c, q2);
            const double parts = TriangleArea(a, q1, e) + TriangleArea(q1, c, e) +
                                 TriangleArea(c, q2, e) + TriangleArea(q2, a, e);
            if (std::abs(parts - quad) > 1e-9 * quad) {
              if (stats) ++stats->rejected_geometry;
              continue;
            }
            // Default-preset sanity: ring sizes and spacing consistent with one marker.
            const int ids[5] = {ia, j1, ic, j2, ie};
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
              if (stats) ++stats->rejected_geometry;
              continue;
            }
            if (options.min_centre_distance_to_radius > 0) {
              const double min_distance = options.min_centre_distance_to_radius * u_sum / 5.0;
              bool squeezed = false;
              for (int x = 0; x < 5 && !squeezed; ++x) {
                for (int y = x + 1; y < 5 && !squeezed; ++y) {
                  squeezed = (centres[ids[x]].centre_px - centres[ids[y]].centre_px).norm() < min_distance;
                }
              }
              if (squeezed) {
                if (stats) ++stats->rejected_geometry;
                continue;
              }
            }
            // Step 5: cross ratio against the code book.
            const double cross_ratio = CrossRatioAEFC(a, e, f, c);
            const double t = RingTForCrossRatio(cross_ratio);
            int id = -1;
            double code_error = 0;
            for (size_t k = 0; k < code_book_t.size(); ++k) {
              const double err = options.use_t_tolerance
                                     ? std::abs(t - code_book_t[k]) / options.max_t_error
                                     : std::abs(cross_ratio - code_book_r[k]) /
                                           options.max_cross_ratio_error;
              if (id < 0 || err < code_error) {
                id = static_cast<int>(k);
                code_error = err;
              }
            }
            if (!(code_error <= 1.0)) {
              if (stats) ++stats->rejected_cross_ratio;
              continue;
            }
            // Step 6: beta order from A counter-clockwise must be A, B, C, D.
            auto beta = [&](const Eigen::Vector2d& p) {
              return PaperBeta(Eigen::Vector2d(p.x() - f.x(), -(p.y() - f.y())));
            };
            std::array<std::pair<double, int>, 4> by_beta = {
                {{beta(a), ia}, {beta(q1), j1}, {beta(c), ic}, {beta(q2), j2}}};
            std::sort(by_beta.begin(), by_beta.end());
            int pos_a = 0;
            while (by_beta[pos_a].second != ia) ++pos_a;
            const int after_a = by_beta[(pos_a + 1) % 4].second;
            const int opposite = by_beta[(pos_a + 2) % 4].second;
            if (opposite != ic) {
              if (stats) ++stats->rejected_order;
              continue;
            }
            const int ib = after_a, id_d = after_a == j1 ? j2 : j1;
            DecodedMarker marker;
            marker.id = id;
            marker.rings = {ia, ib, ic, id_d, ie};
            marker.f_px = f;
            marker.cross_ratio = cross_ratio;
            marker.t = t;
            marker.score = code_error + line_distance / diag;
            found.push_back(marker);
          }
        }
      }
    }
  }
  // Keep the best markers, each ring in one marker only.
  std::sort(found.begin(), found.end(),
            [](const DecodedMarker& x, const DecodedMarker& y) { return x.score < y.score; });
  std::vector<char> used(n, 0);
  std::vector<DecodedMarker> out;
  for (const DecodedMarker& m : found) {
    bool clash = false;
    for (int k : m.rings) clash = clash || used[k];
    if (clash || static_cast<int>(out.size()) >= options.max_markers) {
      if (stats) ++stats->rejected_duplicate;
      continue;
    }
    for (int k : m.rings) used[k] = 1;
    out.push_back(m);
  }
  if (stats) {
    stats->markers = static_cast<int>(out.size());
    stats->decode_ms = std::chrono::duration<double, std::milli>(
                           std::chrono::steady_clock::now() - start).count();
  }
  return out;
}

}  // namespace ringsim
