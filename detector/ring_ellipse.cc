#include "detector/ring_ellipse.h"

#include "core/option_check.h"
#include "core/timing.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Dense>

namespace ringsim {
namespace {

// Hartley normalisation: mean to the origin, mean distance sqrt(2). Returns N with
// x_normalised = N x_pixel (homogeneous).
Eigen::Matrix3d NormalisingTransform(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double spread = 0;
  for (const auto& p : points) spread += (p - mean).norm();
  spread /= static_cast<double>(points.size());
  const double s = spread > 0 ? std::sqrt(2.0) / spread : 1.0;
  Eigen::Matrix3d n;
  n << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
  return n;
}

Eigen::Matrix3d ConicMatrix(double a, double b, double c, double d, double e, double f) {
  Eigen::Matrix3d m;
  m << a, b / 2, d / 2, b / 2, c, e / 2, d / 2, e / 2, f;
  return m;
}

}  // namespace

std::optional<Eigen::Matrix3d> FitConicPaper(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 5) return std::nullopt;
  const Eigen::Matrix3d n = NormalisingTransform(points);
  const double s = n(0, 0);
  Eigen::MatrixXd a(points.size(), 5);
  Eigen::VectorXd b(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const double x = s * points[i].x() + n(0, 2), y = s * points[i].y() + n(1, 2);
    a.row(i) << x * y, y * y, x, y, 1.0;
    b(i) = -x * x;
  }
  // Normal equations in 5x5 are well conditioned after the normalisation and much faster
  // than a QR of the tall matrix.
  const Eigen::Matrix<double, 5, 5> ata = a.transpose() * a;
  const Eigen::Matrix<double, 5, 1> atb = a.transpose() * b;
  Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, 5, 1> l = ldlt.solve(atb);
  if (!l.allFinite()) return std::nullopt;
  if (l(0) * l(0) - 4.0 * l(1) >= 0) return std::nullopt;  // eq. 6 inequality
  const Eigen::Matrix3d cn = ConicMatrix(1.0, l(0), l(1), l(2), l(3), l(4));
  return Eigen::Matrix3d(n.transpose() * cn * n);
}

std::optional<Eigen::Matrix3d> FitConicDirect(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 5) return std::nullopt;
  const Eigen::Matrix3d n = NormalisingTransform(points);
  Eigen::Matrix3d s1 = Eigen::Matrix3d::Zero(), s2 = Eigen::Matrix3d::Zero(),
                  s3 = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const double x = n(0, 0) * p.x() + n(0, 2), y = n(1, 1) * p.y() + n(1, 2);
    const Eigen::Vector3d d1(x * x, x * y, y * y), d2(x, y, 1.0);
    s1 += d1 * d1.transpose();
    s2 += d1 * d2.transpose();
    s3 += d2 * d2.transpose();
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(s3);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Matrix3d t = -lu.solve(s2.transpose());
  const Eigen::Matrix3d m = s1 + s2 * t;
  Eigen::Matrix3d reduced;  // C1^-1 M with C1 the ellipse constraint 4ac - b^2 = 1
  reduced.row(0) = m.row(2) / 2.0;
  reduced.row(1) = -m.row(1);
  reduced.row(2) = m.row(0) / 2.0;
  Eigen::EigenSolver<Eigen::Matrix3d> eig(reduced);
  if (eig.info() != Eigen::Success) return std::nullopt;
  int best = -1;
  double best_cond = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d v = eig.eigenvectors().col(k).real();
    const double cond = 4.0 * v(0) * v(2) - v(1) * v(1);
    if (cond > 0 && (best < 0 || cond > best_cond)) {
      best = k;
      best_cond = cond;
    }
  }
  if (best < 0) return std::nullopt;
  const Eigen::Vector3d a1 = eig.eigenvectors().col(best).real();
  const Eigen::Vector3d a2 = t * a1;
  const Eigen::Matrix3d cn = ConicMatrix(a1(0), a1(1), a1(2), a2(0), a2(1), a2(2));
  Eigen::Matrix3d c = n.transpose() * cn * n;
  c /= c.norm();
  if (!c.allFinite()) return std::nullopt;
  return c;
}

std::optional<Ellipse> EllipseFromConic(const Eigen::Matrix3d& c) {
  const Eigen::Matrix2d q = c.topLeftCorner<2, 2>();
  const Eigen::Vector2d l = c.topRightCorner<2, 1>();
  const double det = q.determinant();
  if (!(det > 0)) return std::nullopt;
  const Eigen::Vector2d centre = -q.inverse() * l;
  const double f_centre = c(2, 2) + l.dot(centre);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(q);
  const Eigen::Vector2d lambda = eig.eigenvalues();  // ascending
  // Both eigenvalues share a sign (det > 0); the ellipse is real when -f / lambda > 0.
  const double a0 = -f_centre / lambda(0), a1 = -f_centre / lambda(1);
  if (!(a0 > 0 && a1 > 0)) return std::nullopt;
  Ellipse e;
  e.centre_px = centre;
  // The major axis belongs to the eigenvalue of smaller magnitude.
  const int major = std::abs(lambda(0)) < std::abs(lambda(1)) ? 0 : 1;
  e.u_px = std::sqrt(major == 0 ? a0 : a1);
  e.v_px = std::sqrt(major == 0 ? a1 : a0);
  const Eigen::Vector2d axis = eig.eigenvectors().col(major);
  double phi = std::atan2(axis.y(), axis.x());
  if (phi < 0) phi += M_PI;
  if (phi >= M_PI) phi -= M_PI;
  e.phi_rad = phi;
  return e;
}

Eigen::Matrix3d ConicFromEllipse(const Ellipse& e) {
  const double c = std::cos(e.phi_rad), s = std::sin(e.phi_rad);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  const Eigen::Matrix2d q =
      r * Eigen::Vector2d(1.0 / (e.u_px * e.u_px), 1.0 / (e.v_px * e.v_px)).asDiagonal() *
      r.transpose();
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m.topLeftCorner<2, 2>() = q;
  m.topRightCorner<2, 1>() = -q * e.centre_px;
  m.bottomLeftCorner<1, 2>() = (-q * e.centre_px).transpose();
  m(2, 2) = e.centre_px.dot(q * e.centre_px) - 1.0;
  return m;
}

double ConicRmsDistancePx(const Eigen::Matrix3d& conic, const std::vector<Eigen::Vector2d>& points_px) {
  if (points_px.empty()) return HUGE_VAL;
  double sum = 0;
  for (const Eigen::Vector2d& p : points_px) {
    const Eigen::Vector3d x(p.x(), p.y(), 1);
    const Eigen::Vector3d g = conic * x;
    const double d = x.dot(g) / (2 * std::max(g.head<2>().norm(), 1e-300));
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(points_px.size()));
}

std::vector<Eigen::Vector2d> SampleEllipse(const Ellipse& e, int count) {
  std::vector<Eigen::Vector2d> out;
  const double c = std::cos(e.phi_rad), s = std::sin(e.phi_rad);
  for (int k = 0; k < count; ++k) {
    const double a = 2 * M_PI * k / count;
    const double x = e.u_px * std::cos(a), y = e.v_px * std::sin(a);
    out.emplace_back(e.centre_px.x() + c * x - s * y, e.centre_px.y() + s * x + c * y);
  }
  return out;
}

void EllipseScreenOptions::CheckInto(OptionCheck* c) const {
  c->Above("max_axis_image_ratio", max_axis_image_ratio, 0.0);
  c->AtMost("max_axis_image_ratio", max_axis_image_ratio, 1.0);
  c->AtLeast("min_semi_axis_px", min_semi_axis_px, 0.0);
  c->AtLeast("min_area_px2", min_area_px2, 0.0);
}

std::vector<FittedEdge> FitAndScreenEllipses(const std::vector<EdgeSegment>& segments,
                                             int image_width, int image_height,
                                             const EllipseScreenOptions& options,
                                             EllipseFitCounters* stats) {
  RINGSIM_CHECK_OPTIONS(options);
  const auto start = std::chrono::steady_clock::now();
  std::vector<FittedEdge> out;
  std::vector<Eigen::Vector2d> points;
  const double max_major = options.max_axis_image_ratio * std::min(image_width, image_height);
  for (size_t i = 0; i < segments.size(); ++i) {
    points.clear();
    for (const auto& p : segments[i].doubled_points) points.emplace_back(0.5 * p.x(), 0.5 * p.y());
    const auto conic = FitConicPaper(points);
    const auto ellipse = conic ? EllipseFromConic(*conic) : std::nullopt;
    if (!ellipse) {
      if (stats) ++stats->fit_failed;
      continue;
    }
    const Ellipse& e = *ellipse;
    // Rule (1), read as "the major axis is at most 1/3 of the image's width and height".
    if (2.0 * e.u_px > max_major) {
      if (stats) ++stats->rejected_too_large;
      continue;
    }
    // Rule (2): (x0 - u, y0 - u) and (x0 + u, y0 + u) inside the image.
    if (e.centre_px.x() - e.u_px < -0.5 || e.centre_px.y() - e.u_px < -0.5 ||
        e.centre_px.x() + e.u_px > image_width - 0.5 ||
        e.centre_px.y() + e.u_px > image_height - 0.5) {
      if (stats) ++stats->rejected_outside;
      continue;
    }
    // Rule (3).
    if (e.u_px < options.min_semi_axis_px || e.v_px < options.min_semi_axis_px ||
        M_PI * e.u_px * e.v_px <= options.min_area_px2) {
      if (stats) ++stats->rejected_too_small;
      continue;
    }
    out.push_back({static_cast<int>(i), *conic, e, segments[i].g});
  }
  if (stats) {
    stats->accepted = static_cast<int>(out.size());
    stats->fit_ms = MsSince(start);
  }
  return out;
}

void RingPairOptions::CheckInto(OptionCheck* c) const {
  c->Above("h_min", h_min, 1.0);
  c->AtLeast("h_max", h_max, h_min);
  c->Above("k", k, 0.0);
  c->Below("k", k, 1.0);
  c->AtLeast("uv_ratio_for_phi", uv_ratio_for_phi, 1.0);
  c->Above("max_delta_phi_deg", max_delta_phi_deg, 0.0);
  c->AtMost("max_delta_phi_deg", max_delta_phi_deg, 90.0);
  c->AtLeast("delta_phi_allowance_px", delta_phi_allowance_px, 0.0);
}

namespace {

// A pair of fitted edges that passes the pairing rules, and its score: the centre distance
// relative to the outer u (smaller is better).
struct EdgePair {
  int outer, inner;
  double score;
};

// Rules (7), (4), (5)-(6) and the section 5.1 delta-phi rule on an outer / inner pair, in that
// order; the first that fails is counted.
bool PassesPairRules(const FittedEdge& o, const FittedEdge& i, const RingPairOptions& options,
                     RingPairCounters* stats) {
  const double max_axis = o.ellipse.u_px;
  const Eigen::Vector2d d = o.ellipse.centre_px - i.ellipse.centre_px;
  if (std::abs(d.x()) >= options.k * max_axis || std::abs(d.y()) >= options.k * max_axis) {
    if (stats) ++stats->rejected_centre;
    return false;
  }
  const double h = o.ellipse.u_px / i.ellipse.u_px;
  if (h < options.h_min || h > options.h_max) {
    if (stats) ++stats->rejected_ratio;
    return false;
  }
  // Rules (5), (6): opposite signs, and the larger ellipse has the larger G.
  if (!(o.g * i.g < 0) || !((o.ellipse.u_px - i.ellipse.u_px) * (o.g - i.g) > 0) ||
      !((o.ellipse.v_px - i.ellipse.v_px) * (o.g - i.g) > 0)) {
    if (stats) ++stats->rejected_polarity;
    return false;
  }
  if (o.ellipse.u_px / o.ellipse.v_px > options.uv_ratio_for_phi) {
    double dphi = std::abs(o.ellipse.phi_rad - i.ellipse.phi_rad);
    dphi = std::min(dphi, M_PI - dphi);
    const double allowance_rad =
        options.delta_phi_allowance_px > 0
            ? std::atan(options.delta_phi_allowance_px / std::max(i.ellipse.u_px - i.ellipse.v_px, 1e-9))
            : 0.0;
    if (dphi >= options.max_delta_phi_deg * M_PI / 180.0 + allowance_rad) {
      if (stats) ++stats->rejected_phi;
      return false;
    }
  }
  return true;
}

// Every pair that passes the rules, from a sweep over the edges sorted by centre x: rule (7)
// bounds |x_m - x_n|.
std::vector<EdgePair> CandidatePairs(const std::vector<FittedEdge>& edges, const RingPairOptions& options,
                                     RingPairCounters* stats) {
  std::vector<int> order(edges.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return edges[a].ellipse.centre_px.x() < edges[b].ellipse.centre_px.x();
  });
  double max_u = 0;
  for (const auto& e : edges) max_u = std::max(max_u, e.ellipse.u_px);
  std::vector<EdgePair> pairs;
  for (size_t a = 0; a < order.size(); ++a) {
    const FittedEdge& m = edges[order[a]];
    for (size_t b = a + 1; b < order.size(); ++b) {
      const FittedEdge& n = edges[order[b]];
      // Any pair that passes rules (4) and (7) has |dx| < k u_outer <= k h_max u_inner <=
      // k h_max u_m: the sweep stops there (one large ellipse no longer widens every sweep).
      if (n.ellipse.centre_px.x() - m.ellipse.centre_px.x() >= options.k * std::min(max_u, options.h_max * m.ellipse.u_px)) break;
      if (stats) ++stats->pairs_tested;
      // Name the pair so that `outer` has the larger semi-major axis.
      const bool m_outer = m.ellipse.u_px >= n.ellipse.u_px;
      const FittedEdge& o = m_outer ? m : n;
      const FittedEdge& i = m_outer ? n : m;
      if (!PassesPairRules(o, i, options, stats)) continue;
      const Eigen::Vector2d d = o.ellipse.centre_px - i.ellipse.centre_px;
      pairs.push_back({m_outer ? order[a] : order[b], m_outer ? order[b] : order[a], d.norm() / o.ellipse.u_px});
    }
  }
  return pairs;
}

// The rings of the pairs, best score first, each fitted edge in one ring at most.
std::vector<RingCandidate> MatchPairs(const std::vector<FittedEdge>& edges, std::vector<EdgePair> pairs) {
  std::sort(pairs.begin(), pairs.end(),
            [](const EdgePair& a, const EdgePair& b) { return a.score < b.score; });
  std::vector<char> used(edges.size(), 0);
  std::vector<RingCandidate> rings;
  for (const EdgePair& p : pairs) {
    if (used[p.outer] || used[p.inner]) continue;
    used[p.outer] = used[p.inner] = 1;
    RingCandidate ring;
    ring.outer = p.outer;
    ring.inner = p.inner;
    ring.centre_px = 0.5 * (edges[p.outer].ellipse.centre_px + edges[p.inner].ellipse.centre_px);
    rings.push_back(ring);
  }
  return rings;
}

}  // namespace

std::vector<RingCandidate> PairRings(const std::vector<FittedEdge>& edges,
                                     const RingPairOptions& options, RingPairCounters* stats) {
  RINGSIM_CHECK_OPTIONS(options);
  const auto start = std::chrono::steady_clock::now();
  std::vector<RingCandidate> rings = MatchPairs(edges, CandidatePairs(edges, options, stats));
  if (stats) {
    stats->rings = static_cast<int>(rings.size());
    stats->pair_ms = MsSince(start);
  }
  return rings;
}

void SubpixelEdgeOptions::CheckInto(OptionCheck* c) const {
  c->Above("max_shift_px", max_shift_px, 0.0);
  c->AtMost("max_shift_px", max_shift_px, 1.0);
  c->AtLeast("min_gradient", min_gradient, 0.0);
  c->Within("centroid_passes", centroid_passes, 0, 5);
  c->Above("centroid_half_width_px", centroid_half_width_px, 0.0);
  c->AtMost("centroid_half_width_px", centroid_half_width_px, 4.0);
  c->Within("image_fit_iterations", image_fit_iterations, 1, 20);
}

namespace {

// Central-difference gradient at integer pixel (x, y), clamped at the border.
inline Eigen::Vector2d PixelGradient(const ImageU8& img, int x, int y) {
  const int xl = std::max(x - 1, 0), xr = std::min(x + 1, img.width() - 1);
  const int yu = std::max(y - 1, 0), yd = std::min(y + 1, img.height() - 1);
  return Eigen::Vector2d(0.5 * (static_cast<double>(img(xr, y)) - img(xl, y)),
                         0.5 * (static_cast<double>(img(x, yd)) - img(x, yu)));
}

// Bilinear interpolation of the pixel gradients at a real position.
Eigen::Vector2d GradientAt(const ImageU8& img, const Eigen::Vector2d& p) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y());
  const int x0 = std::clamp(static_cast<int>(fx), 0, img.width() - 2);
  const int y0 = std::clamp(static_cast<int>(fy), 0, img.height() - 2);
  const double ax = std::clamp(p.x() - x0, 0.0, 1.0), ay = std::clamp(p.y() - y0, 0.0, 1.0);
  if (x0 >= 1 && y0 >= 1 && x0 + 2 < img.width() && y0 + 2 < img.height()) {
    // Interior: the same central differences from the 4 x 4 block, without clamping
    // (the hot loop of the sub-pixel refinement).
    const uint8_t* rm = img.row(y0 - 1) + x0;
    const uint8_t* r0 = img.row(y0) + x0;
    const uint8_t* r1 = img.row(y0 + 1) + x0;
    const uint8_t* r2 = img.row(y0 + 2) + x0;
    const double gx00 = 0.5 * (r0[1] - r0[-1]), gx10 = 0.5 * (r0[2] - r0[0]);
    const double gx01 = 0.5 * (r1[1] - r1[-1]), gx11 = 0.5 * (r1[2] - r1[0]);
    const double gy00 = 0.5 * (r1[0] - rm[0]), gy10 = 0.5 * (r1[1] - rm[1]);
    const double gy01 = 0.5 * (r2[0] - r0[0]), gy11 = 0.5 * (r2[1] - r0[1]);
    const double w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
    return Eigen::Vector2d(w00 * gx00 + w10 * gx10 + w01 * gx01 + w11 * gx11,
                           w00 * gy00 + w10 * gy10 + w01 * gy01 + w11 * gy11);
  }
  return (1 - ax) * (1 - ay) * PixelGradient(img, x0, y0) +
         ax * (1 - ay) * PixelGradient(img, x0 + 1, y0) +
         (1 - ax) * ay * PixelGradient(img, x0, y0 + 1) +
         ax * ay * PixelGradient(img, x0 + 1, y0 + 1);
}

}  // namespace

std::vector<Eigen::Vector2d> RefineEdgePixels(const ImageU8& image,
                                              const std::vector<Eigen::Vector2i>& edge_pixels,
                                              const SubpixelEdgeOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  std::vector<Eigen::Vector2i> pixels = edge_pixels;
  std::sort(pixels.begin(), pixels.end(), [](const Eigen::Vector2i& a, const Eigen::Vector2i& b) {
    return a.y() < b.y() || (a.y() == b.y() && a.x() < b.x());
  });
  pixels.erase(std::unique(pixels.begin(), pixels.end()), pixels.end());
  std::vector<Eigen::Vector2d> out;
  out.reserve(pixels.size());
  if (image.width() < 3 || image.height() < 3) return out;
  for (const auto& q : pixels) {
    const Eigen::Vector2d g = PixelGradient(image, q.x(), q.y());
    const double m0 = g.norm();
    if (m0 < options.min_gradient || m0 == 0) continue;
    const Eigen::Vector2d n = g / m0;
    const Eigen::Vector2d pq = q.cast<double>();
    const double mm = GradientAt(image, pq - n).norm();
    const double mp = GradientAt(image, pq + n).norm();
    const double curvature = mm - 2.0 * m0 + mp;
    if (!(curvature < 0)) continue;  // not a maximum along the normal
    const double shift = 0.5 * (mm - mp) / curvature;
    if (std::abs(shift) > options.max_shift_px) continue;
    double s_hat = shift;
    bool ok = true;
    for (int pass = 0; pass < options.centroid_passes && ok; ++pass) {
      double sw = 0, sws = 0;
      for (double s = -options.centroid_half_width_px; s <= options.centroid_half_width_px + 1e-9;
           s += 0.25) {
        const double w = std::max(0.0, GradientAt(image, pq + (s_hat + s) * n).dot(n));
        sw += w;
        sws += w * s;
      }
      if (!(sw > 0)) ok = false; else s_hat += sws / sw;
      if (std::abs(s_hat) > options.max_shift_px) ok = false;
    }
    if (!ok) continue;
    out.push_back(pq + s_hat * n);
  }
  return out;
}

namespace {

// S with S^2 the shape matrix of `e` ((x - c)^T S^2 (x - c) = 1 on the ellipse), symmetric
// positive definite.
Eigen::Matrix2d EllipseRoot(const Ellipse& e) {
  const double c = std::cos(e.phi_rad), s = std::sin(e.phi_rad);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r * Eigen::Vector2d(1.0 / e.u_px, 1.0 / e.v_px).asDiagonal() * r.transpose();
}

// First-order signed distance (positive outside) of y = x - centre from the ellipse |S y| = 1.
inline double RootDistance(const Eigen::Matrix2d& s, const Eigen::Vector2d& y) {
  const Eigen::Vector2d u = s * y;
  const double rho = u.norm();
  const double h = (s * u).norm();
  if (!(h > 0)) return -1e9;
  return (rho - 1.0) * rho / h;
}

// x-range [lo, hi] of row y inside the ellipse conic c; false when the row misses it.
bool RowSpan(const Eigen::Matrix3d& c, double y, double* lo, double* hi) {
  const double a = c(0, 0), b = 2 * (c(0, 1) * y + c(0, 2)),
               cc = c(1, 1) * y * y + 2 * c(1, 2) * y + c(2, 2);
  const double disc = b * b - 4 * a * cc;
  if (!(disc > 0) || !(a > 0)) return false;
  const double r = std::sqrt(disc);
  *lo = (-b - r) / (2 * a);
  *hi = (-b + r) / (2 * a);
  return true;
}

}  // namespace

void CollectRingSamples(const ImageU8& image, const Eigen::Vector2i& origin, const Ellipse& outer,
                        const Ellipse& inner, double band_px, std::vector<EdgeSample>* outer_samples,
                        std::vector<EdgeSample>* inner_samples) {
  outer_samples->clear();
  inner_samples->clear();
  if (image.width() < 1 || image.height() < 1) return;
  const double pad = band_px + 0.75;
  Ellipse grown = outer;
  grown.u_px += pad;
  grown.v_px += pad;
  Ellipse shrunk = inner;
  shrunk.u_px -= pad;
  shrunk.v_px -= pad;
  const bool hole = shrunk.v_px > 0.5;
  const Eigen::Matrix2d so = EllipseRoot(outer), si = EllipseRoot(inner);
  const Eigen::Matrix3d grown_conic = ConicFromEllipse(grown);
  const Eigen::Matrix3d shrunk_conic = hole ? ConicFromEllipse(shrunk) : Eigen::Matrix3d::Zero();
  const int y0 = std::max(origin.y(), static_cast<int>(std::floor(grown.centre_px.y() - grown.u_px)));
  const int y1 = std::min(origin.y() + image.height() - 1,
                          static_cast<int>(std::ceil(grown.centre_px.y() + grown.u_px)));
  for (int y = y0; y <= y1; ++y) {
    double lo, hi;
    if (!RowSpan(grown_conic, y, &lo, &hi)) continue;
    double hole_lo = 1, hole_hi = 0;
    if (hole && !RowSpan(shrunk_conic, y, &hole_lo, &hole_hi)) hole_lo = 1, hole_hi = 0;
    const int x0 = std::max(origin.x(), static_cast<int>(std::ceil(lo)));
    const int x1 = std::min(origin.x() + image.width() - 1, static_cast<int>(std::floor(hi)));
    const uint8_t* row = image.row(y - origin.y()) - origin.x();
    for (int x = x0; x <= x1; ++x) {
      if (x > hole_lo && x < hole_hi) {
        x = static_cast<int>(std::ceil(hole_hi)) - 1;
        continue;
      }
      const Eigen::Vector2d p(x, y);
      const double d_o = std::abs(RootDistance(so, p - outer.centre_px));
      const double d_i = std::abs(RootDistance(si, p - inner.centre_px));
      if (std::min(d_o, d_i) > band_px) continue;
      (d_o <= d_i ? outer_samples : inner_samples)->push_back({p, static_cast<float>(row[x])});
    }
  }
}

namespace {

// The edge profile of a box pixel against a straight step, blurred by a Gaussian of sigma w:
// the fraction F(d) of a pixel on the outside of the step, its centre at signed distance d
// side. The unit box projects onto the normal (nx, ny) as the sum of two uniforms of widths
// a = max(|nx|, |ny|), b = min(...) (a trapezoid), so F = E[Phi((d - t) / w)] over that
// trapezoid, in closed form from the second antiderivative of Phi:
//   W(x) = w^2 G2(x / w), G2(z) = ((z^2 + 1) Phi(z) + z phi(z)) / 2, G1 = G2' = z Phi + phi,
//   F(d) = [W(d + al) - W(d + be) - W(d - be) + W(d - al)] / (a b), al = (a + b)/2, be = (a - b)/2,
// with dF/dd the same second difference of w G1 and dF/dw that of w Phi.
struct Profile {
  double f, df_dd, df_dw;
};

// Phi(z) and phi(z) (the standard normal CDF and density) with one exp: Abramowitz & Stegun
// 7.1.26 for erf, |error| < 1.5e-7.
inline void NormalCdfPdf(double z, double* cdf, double* pdf) {
  const double x = std::abs(z) * M_SQRT1_2;
  const double e = std::exp(-x * x);
  const double t = 1.0 / (1.0 + 0.3275911 * x);
  const double tail =
      0.5 * t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429)))) * e;
  *cdf = z >= 0 ? 1.0 - tail : tail;
  *pdf = 0.3989422804014327 * e;
}

inline Profile BoxGaussProfile(double d, double a, double b, double w) {
  b = std::max(b, 1e-4);
  const double al = 0.5 * (a + b), be = 0.5 * (a - b);

  const double xs[4] = {d + al, d + be, d - be, d - al};
  const double sg[4] = {1, -1, -1, 1};
  const double inv_w = 1.0 / w;
  double f = 0, g = 0, h = 0;
  for (int k = 0; k < 4; ++k) {
    const double z = xs[k] * inv_w;
    double big_phi = 0, small_phi = 0;
    if (z > 6) {
      big_phi = 1;  // Phi(6) = 1 - 1e-9, phi(6) = 6e-9
    } else if (z >= -6) {
      NormalCdfPdf(z, &big_phi, &small_phi);
    }
    const double g1 = z * big_phi + small_phi;
    const double g2 = 0.5 * ((z * z + 1) * big_phi + z * small_phi);
    f += sg[k] * g2;
    g += sg[k] * g1;
    h += sg[k] * big_phi;
  }
  const double inv_ab = 1.0 / (a * b);
  return {w * w * f * inv_ab, w * g * inv_ab, w * h * inv_ab};
}

constexpr int kFitParams = 8;  // cx, cy, s11, s12, s22, m, delta, log width
using FitVec = Eigen::Matrix<double, kFitParams, 1>;
using FitMat = Eigen::Matrix<double, kFitParams, kFitParams>;

// The model of FitEllipseToImage: the samples, the start's centre c0 (the parameters' centre
// is relative to it) and the frame's normal map.
struct ImageFitModel {
  const std::vector<EdgeSample>& samples;
  Eigen::Vector2d c0;
  // A line n.x = c of the fit's frame is (J^-T n).x' = c in pixels x' = J x: distances scale
  // by 1 / |J^-T n| and the normal turns to J^-T n.
  Eigen::Matrix2d normal_to_pixel;
  bool identity;  // pixel_from_fit is the identity
};

// The start: the initial ellipse's geometry, a profile width of 0.3 px and the levels for it
// by linear least squares of the values on the profile; nullopt when those are degenerate.
std::optional<FitVec> InitialParameters(const std::vector<EdgeSample>& samples, const Ellipse& initial) {
  const Eigen::Vector2d c0 = initial.centre_px;
  const Eigen::Matrix2d s0 = EllipseRoot(initial);
  FitVec x;
  x << 0, 0, s0(0, 0), s0(0, 1), s0(1, 1), 0, 0, std::log(0.3);
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  for (const auto& smp : samples) {
    const double e = std::clamp(0.5 + RootDistance(s0, smp.p - c0), 0.0, 1.0) - 0.5;
    ata += Eigen::Vector2d(1, e) * Eigen::RowVector2d(1, e);
    atb += Eigen::Vector2d(1, e) * smp.value;
  }
  if (!(std::abs(ata.determinant()) > 1e-9)) return std::nullopt;
  const Eigen::Vector2d l = ata.inverse() * atb;
  x(5) = l(0);
  x(6) = l(1);
  return x;
}

// One sample's distance from the ellipse |S y| = 1 (y = p - c0 - c) and what its derivatives
// need: u = S y, rho = |u|, v = S u, h = |v|; d and the normal (nx, ny) in image pixels, and
// dd_scale = d(pixel distance) / d(fit-frame distance).
struct SampleGeometry {
  Eigen::Vector2d y, u, v;
  double rho, h, d, nx, ny, dd_scale;
};

bool GeometryOf(const ImageFitModel& model, const EdgeSample& smp, const Eigen::Matrix2d& s,
                const Eigen::Vector2d& c, SampleGeometry* g) {
  g->y = smp.p - model.c0 - c;
  g->u = s * g->y;
  g->rho = g->u.norm();
  g->v = s * g->u;
  g->h = g->v.norm();
  if (!(g->rho > 0) || !(g->h > 0)) return false;
  g->d = (g->rho - 1.0) * g->rho / g->h;
  g->nx = std::abs(g->v.x()) / g->h;
  g->ny = std::abs(g->v.y()) / g->h;
  g->dd_scale = 1;
  if (!model.identity) {
    const Eigen::Vector2d np = model.normal_to_pixel * g->v;
    const double len = np.norm();
    g->dd_scale = g->h / len;
    g->d *= g->dd_scale;
    g->nx = std::abs(np.x()) / len;
    g->ny = std::abs(np.y()) / len;
  }
  return true;
}

// The residual's Jacobian row of a sample on the profile's slope: d(d) / d(parameter) from
// d(rho) and d(h), times the profile's derivatives.
FitVec ProfileJacobian(const SampleGeometry& g, const Eigen::Matrix2d& s, double delta, double w,
                       const Profile& pr) {
  static const Eigen::Matrix2d kE1 = (Eigen::Matrix2d() << 1, 0, 0, 0).finished();
  static const Eigen::Matrix2d kE2 = (Eigen::Matrix2d() << 0, 1, 1, 0).finished();
  static const Eigen::Matrix2d kE3 = (Eigen::Matrix2d() << 0, 0, 0, 1).finished();
  const Eigen::Matrix2d* es[3] = {&kE1, &kE2, &kE3};
  const double a = (2.0 * g.rho - 1.0) / g.h, b = -(g.rho - 1.0) * g.rho / (g.h * g.h);
  FitVec j;
  const Eigen::Vector2d drho_dc = -g.v / g.rho, dh_dc = -(s * g.v) / g.h;
  const Eigen::Vector2d dd_dc = a * drho_dc + b * dh_dc;
  const double dval_dd = delta * pr.df_dd * g.dd_scale;
  j(0) = dval_dd * dd_dc.x();
  j(1) = dval_dd * dd_dc.y();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d du = *es[k] * g.y;
    const double drho = g.u.dot(du) / g.rho;
    const double dh = g.v.dot(*es[k] * g.u + s * du) / g.h;
    j(2 + k) = dval_dd * (a * drho + b * dh);
  }
  j(5) = 1.0;
  j(6) = pr.f - 0.5;
  j(7) = delta * pr.df_dw * w;  // parameter log w
  return j;
}

// The cost (sum of squared residuals) at parameters x, the upper triangle of J^T J into jtj
// and J^T r into jtr. Samples on the flat part of the profile (beyond 6 w of the trapezoid's
// support it is flat to 1e-9; most of the band for sharp edges) depend on the levels only,
// and are summed in closed form.
double AccumulateNormalEquations(const ImageFitModel& model, const FitVec& x, FitMat* jtj, FitVec* jtr) {
  Eigen::Matrix2d s;
  s << x(2), x(3), x(3), x(4);
  const Eigen::Vector2d c(x(0), x(1));
  const double m = x(5), delta = x(6), w = std::exp(x(7));
  double cost = 0, flat_n = 0, flat_half = 0, flat_r = 0, flat_half_r = 0;
  jtj->setZero();
  jtr->setZero();
  SampleGeometry g;
  for (const auto& smp : model.samples) {
    if (!GeometryOf(model, smp, s, c, &g)) continue;
    if (std::abs(g.d) > 0.5 * (g.nx + g.ny) + 6 * w) {
      const double half = g.d > 0 ? 0.5 : -0.5;
      const double r = smp.value - (m + delta * half);
      cost += r * r;
      flat_n += 1;
      flat_half += half;
      flat_r += r;
      flat_half_r += half * r;
      continue;
    }
    const Profile pr = BoxGaussProfile(g.d, std::max(g.nx, g.ny), std::min(g.nx, g.ny), w);
    const double r = smp.value - (m + delta * (pr.f - 0.5));
    cost += r * r;
    const FitVec j = ProfileJacobian(g, s, delta, w, pr);
    jtj->selfadjointView<Eigen::Upper>().rankUpdate(j);
    *jtr += j * r;
  }
  (*jtj)(5, 5) += flat_n;
  (*jtj)(5, 6) += flat_half;
  (*jtj)(6, 6) += 0.25 * flat_n;
  (*jtr)(5) += flat_r;
  (*jtr)(6) += flat_half_r;
  return cost;
}

// Levenberg-Marquardt from x: at most `iterations` accepted steps, each with up to six tries
// of the damping lambda (diagonal scaled by 1 + lambda; x10 on a rejected or non-elliptic
// trial, x0.1 on an accepted one), stopping early when the centre moves < 1e-4 px and the log
// width < 0.01. On return x, cost and jtj (upper) are those of the last accepted parameters.
// False when a step is not finite.
bool LevenbergMarquardt(const ImageFitModel& model, int iterations, FitVec& x, double& cost, FitMat& jtj) {
  FitMat trial_jtj;
  FitVec jtr, trial_jtr;
  cost = AccumulateNormalEquations(model, x, &jtj, &jtr);
  double lambda = 1e-4;
  bool converged = false;
  for (int it = 0; it < iterations && !converged; ++it) {
    const FitMat full = jtj.selfadjointView<Eigen::Upper>();
    bool improved = false;
    for (int attempt = 0; attempt < 6 && !improved; ++attempt) {
      FitMat a = full;
      for (int k = 0; k < kFitParams; ++k) a(k, k) *= 1.0 + lambda;
      const FitVec step = a.ldlt().solve(jtr);
      if (!step.allFinite()) return false;
      FitVec trial = x + step;
      trial(7) = std::clamp(trial(7), std::log(0.02), std::log(10.0));
      if (!(trial(2) > 0 && trial(2) * trial(4) - trial(3) * trial(3) > 0)) {
        lambda *= 10;
        continue;
      }
      const double trial_cost = AccumulateNormalEquations(model, trial, &trial_jtj, &trial_jtr);
      if (trial_cost <= cost) {
        converged = step.head<2>().norm() < 1e-4 && std::abs(trial(7) - x(7)) < 0.01;
        x = trial;
        cost = trial_cost;
        jtj = trial_jtj;
        jtr = trial_jtr;
        lambda = std::max(1e-7, lambda * 0.1);
        improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return true;
}

// The fit of parameters x (cost and jtj at x): nullopt when they are no ellipse or left the
// start by more than 1 px in centre or u (a diverged fit leaves the band).
std::optional<ImageEllipseFit> FitOfParameters(const FitVec& x, double cost, const FitMat& jtj,
                                               size_t sample_count, const Ellipse& initial) {
  Eigen::Matrix2d s;
  s << x(2), x(3), x(3), x(4);
  const Eigen::Vector2d centre = initial.centre_px + Eigen::Vector2d(x(0), x(1));
  const Eigen::Matrix2d q = s * s;
  Eigen::Matrix3d conic;
  conic.topLeftCorner<2, 2>() = q;
  conic.topRightCorner<2, 1>() = -q * centre;
  conic.bottomLeftCorner<1, 2>() = (-q * centre).transpose();
  conic(2, 2) = centre.dot(q * centre) - 1.0;
  const auto ellipse = EllipseFromConic(conic);
  if (!ellipse || !conic.allFinite()) return std::nullopt;
  if ((ellipse->centre_px - initial.centre_px).norm() > 1.0 || std::abs(ellipse->u_px - initial.u_px) > 1.0) {
    return std::nullopt;
  }
  ImageEllipseFit fit;
  fit.ellipse = *ellipse;
  fit.conic = conic / conic.norm();
  const FitMat full = jtj.selfadjointView<Eigen::Upper>();
  const FitMat cov = full.ldlt().solve(FitMat::Identity());
  const double dof = std::max<double>(1, static_cast<double>(sample_count) - kFitParams);
  fit.centre_covariance = (cost / dof) * cov.topLeftCorner<2, 2>();
  fit.width_px = std::exp(x(7));
  fit.inside_level = x(5) - 0.5 * x(6);
  fit.outside_level = x(5) + 0.5 * x(6);
  fit.rms_residual = std::sqrt(cost / static_cast<double>(sample_count));
  return fit;
}

}  // namespace

std::optional<ImageEllipseFit> FitEllipseToImage(const std::vector<EdgeSample>& samples,
                                                 const Ellipse& initial, int iterations,
                                                 const Eigen::Matrix2d& pixel_from_fit) {
  const ImageFitModel model{samples, initial.centre_px, pixel_from_fit.inverse().transpose(),
                            pixel_from_fit.isIdentity(0)};
  if (samples.size() < 3 * kFitParams) return std::nullopt;
  std::optional<FitVec> x = InitialParameters(samples, initial);
  if (!x) return std::nullopt;
  double cost = 0;
  FitMat jtj;
  if (!LevenbergMarquardt(model, iterations, *x, cost, jtj)) return std::nullopt;
  return FitOfParameters(*x, cost, jtj, samples.size(), initial);
}

}  // namespace ringsim
