#include "calib/board_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "render/camera_response.h"

namespace ringsim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Sample = InteriorPixel;

// Board coordinates (a: columns, b: rows, in squares) of the pixel centres.
struct BoardCoordinates {
  ImageF a, b;
};

BoardCoordinates ToSquares(const BoardView& view, const CheckerboardLayout& layout) {
  const double s = layout.square_m;
  const double hx = 0.5 * layout.squares_x * s, hy = 0.5 * layout.squares_y * s;
  BoardCoordinates c{ImageF(view.u_m.width(), view.u_m.height()),
                     ImageF(view.u_m.width(), view.u_m.height())};
  for (size_t i = 0; i < view.u_m.size(); ++i) {
    c.a.data()[i] = static_cast<float>((view.u_m.data()[i] + hx) / s);
    c.b.data()[i] = static_cast<float>((hy - view.v_m.data()[i]) / s);  // row 0 at the top (+y)
  }
  return c;
}

// |grad f| at (x, y) by central differences (one-sided at a missing neighbour); NaN if none.
double GradientNorm(const ImageF& f, int x, int y) {
  auto at = [&](int xx, int yy) {
    return f.Contains(xx, yy) ? static_cast<double>(f(xx, yy)) : kNaN;
  };
  auto derivative = [&](double minus, double centre, double plus) {
    if (std::isfinite(minus) && std::isfinite(plus)) return 0.5 * (plus - minus);
    if (std::isfinite(plus)) return plus - centre;
    if (std::isfinite(minus)) return centre - minus;
    return kNaN;
  };
  const double c = at(x, y);
  const double gx = derivative(at(x - 1, y), c, at(x + 1, y));
  const double gy = derivative(at(x, y - 1), c, at(x, y + 1));
  return std::hypot(gx, gy);
}

// rms residual of the least-squares plane dn = p0 + p1 x + p2 y.
double PlaneResidualRms(const std::vector<Sample>& samples) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  const double x0 = samples[0].x, y0 = samples[0].y;
  for (const Sample& s : samples) {
    const Eigen::Vector3d row(1, s.x - x0, s.y - y0);
    ata += row * row.transpose();
    atb += row * s.dn;
  }
  const Eigen::Vector3d p = ata.ldlt().solve(atb);
  double ss = 0;
  for (const Sample& s : samples) {
    const double r = s.dn - (p[0] + p[1] * (s.x - x0) + p[2] * (s.y - y0));
    ss += r * r;
  }
  return std::sqrt(ss / static_cast<double>(samples.size() - 3));
}

}  // namespace

void BoardStatsOptions::CheckInto(OptionCheck* c) const {
  c->Above("edge_window_px", edge_window_px, 0.0);
  c->AtMost("edge_window_px", edge_window_px, 16.0);
  c->Within("edge_end_margin", edge_end_margin, 0.0, 0.45);
  c->Within("interior_margin", interior_margin, 0.0, 0.45);
  c->AtLeast("min_pixels", min_pixels, 4);
}

double MedianOf(std::vector<double> values) {
  if (values.empty()) return kNaN;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  if (values.size() % 2 == 1) return values[mid];
  const double upper = values[mid];
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + mid));
}

namespace {

// Edge key: (orientation 0 = between columns k-1 and k in row j, 1 = between rows), k, j.
using EdgeKey = std::tuple<int, int, int>;
struct EdgeSample {
  int x, y;
  double d_px;  // signed distance, + toward the edge's white square
  double dn;
};

// The pixels the measurement uses: each square's interior (row-major, squares_y x squares_x)
// and the band of every inner edge, within the edge's middle.
struct BoardSamples {
  std::vector<std::vector<Sample>> interiors;
  std::map<EdgeKey, std::vector<EdgeSample>> bands;
};

BoardSamples CollectSamples(const ImageU8& image, const BoardCoordinates& coords,
                            const CheckerboardLayout& layout, const BoardStatsOptions& options) {
  const int nx = layout.squares_x, ny = layout.squares_y;
  BoardSamples out;
  out.interiors.resize(static_cast<size_t>(nx) * ny);
  const double lo_int = options.interior_margin, hi_int = 1 - options.interior_margin;
  const double lo_end = options.edge_end_margin, hi_end = 1 - options.edge_end_margin;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const double a = coords.a(x, y), b = coords.b(x, y);
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      const int col = static_cast<int>(std::floor(a)), row = static_cast<int>(std::floor(b));
      if (col < 0 || row < 0 || col >= nx || row >= ny) continue;
      const double fa = a - col, fb = b - row;
      const double dn = image(x, y);
      if (fa >= lo_int && fa <= hi_int && fb >= lo_int && fb <= hi_int) {
        out.interiors[static_cast<size_t>(row) * nx + col].push_back({x, y, dn});
      }
      // Between columns k-1 and k (a vertical edge on the board), within the row's middle.
      const int ka = static_cast<int>(std::lround(a));
      if (ka >= 1 && ka <= nx - 1 && fb >= lo_end && fb <= hi_end) {
        const double d = (a - ka) / GradientNorm(coords.a, x, y);
        if (std::abs(d) <= options.edge_window_px) {
          const bool right_white = (row + ka) % 2 == 1;  // square (row, ka) is right of the edge
          out.bands[{0, ka, row}].push_back({x, y, right_white ? d : -d, dn});
        }
      }
      const int kb = static_cast<int>(std::lround(b));
      if (kb >= 1 && kb <= ny - 1 && fa >= lo_end && fa <= hi_end) {
        const double d = (b - kb) / GradientNorm(coords.b, x, y);
        if (std::abs(d) <= options.edge_window_px) {
          const bool below_white = (kb + col) % 2 == 1;  // square (kb, col) is below the edge
          out.bands[{1, kb, col}].push_back({x, y, below_white ? d : -d, dn});
        }
      }
    }
  }
  return out;
}

// Every square with enough interior pixels into stats->squares; returns each square's median
// (row-major, NaN for a square not measured).
std::vector<double> MeasureSquares(const ImageU8& image, const BoardSamples& samples, const CheckerboardLayout& layout,
                                   const CameraIntrinsics& camera, const BoardStatsOptions& options,
                                   BoardImageStats* stats) {
  const int nx = layout.squares_x, ny = layout.squares_y;
  std::vector<double> square_median(samples.interiors.size(), kNaN);
  for (int row = 0; row < ny; ++row) {
    for (int col = 0; col < nx; ++col) {
      const std::vector<Sample>& px = samples.interiors[static_cast<size_t>(row) * nx + col];
      if (static_cast<int>(px.size()) < options.min_pixels) continue;
      SquareStats sq;
      sq.row = row;
      sq.col = col;
      sq.black = (row + col) % 2 == 0;
      sq.pixels = static_cast<int>(px.size());
      std::vector<double> values;
      double sx = 0, sy = 0;
      for (const Sample& s : px) {
        values.push_back(s.dn);
        sx += s.x;
        sy += s.y;
      }
      sq.radius = CameraModelRadius(camera, sx / px.size(), sy / px.size());
      double sum = 0;
      for (double v : values) sum += v;
      sq.mean_dn = sum / values.size();
      sq.median_dn = MedianOf(values);
      sq.noise_dn = PlaneResidualRms(px);
      for (size_t b = 0; b < kNoiseBoxSizes.size(); ++b) {
        sq.band_dn[b] = BandResidualRms(image, px, kNoiseBoxSizes[b]);
      }
      square_median[static_cast<size_t>(row) * nx + col] = sq.median_dn;
      stats->squares.push_back(sq);
    }
  }
  return square_median;
}

// Every edge with enough pixels between two measured squares of enough contrast into
// stats->edges (its 10-90 width) and its samples into stats->profile.
void MeasureEdges(const BoardSamples& samples, const std::vector<double>& square_median,
                  const CheckerboardLayout& layout, const CameraIntrinsics& camera,
                  const BoardStatsOptions& options, BoardImageStats* stats) {
  const int nx = layout.squares_x;
  for (const auto& [key, band] : samples.bands) {
    if (static_cast<int>(band.size()) < options.min_pixels) continue;
    const auto [orientation, k, j] = key;
    // The two squares beside the edge, (row, col).
    const int r0 = orientation == 0 ? j : k - 1, c0 = orientation == 0 ? k - 1 : j;
    const int r1 = orientation == 0 ? j : k, c1 = orientation == 0 ? k : j;
    const double m0 = square_median[static_cast<size_t>(r0) * nx + c0];
    const double m1 = square_median[static_cast<size_t>(r1) * nx + c1];
    if (!std::isfinite(m0) || !std::isfinite(m1)) continue;
    const double white = (r0 + c0) % 2 == 1 ? m0 : m1, black = (r0 + c0) % 2 == 1 ? m1 : m0;
    if (!(white - black > 10)) continue;  // no contrast to measure a rise on
    int rising = 0;
    double sx = 0, sy = 0;
    std::vector<double> mid_d;
    for (const EdgeSample& s : band) {
      const double p = (s.dn - black) / (white - black);
      if (p > 0.1 && p < 0.9) ++rising;
      if (p > 0.25 && p < 0.75) mid_d.push_back(s.d_px);
      sx += s.x;
      sy += s.y;
    }
    EdgeStats edge;
    edge.pixels = static_cast<int>(band.size());
    edge.width_px = 2 * options.edge_window_px * rising / band.size();
    edge.radius = CameraModelRadius(camera, sx / band.size(), sy / band.size());
    stats->edges.push_back(edge);
    const double centre = mid_d.empty() ? 0.0 : MedianOf(mid_d);
    for (const EdgeSample& s : band) {
      stats->profile.emplace_back(s.d_px - centre, (s.dn - black) / (white - black));
    }
  }
}

}  // namespace

BoardImageStats MeasureBoardImage(const ImageU8& image, const BoardView& view,
                                  const CheckerboardLayout& layout,
                                  const BoardStatsOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  RINGSIM_CHECK_EQ(image.width(), view.u_m.width());
  RINGSIM_CHECK_EQ(image.height(), view.u_m.height());
  const CameraIntrinsics& camera = view.scene.camera;
  const BoardSamples samples = CollectSamples(image, ToSquares(view, layout), layout, options);
  BoardImageStats stats;
  const std::vector<double> square_median = MeasureSquares(image, samples, layout, camera, options, &stats);
  MeasureEdges(samples, square_median, layout, camera, options, &stats);
  FillLevelBins(stats.squares, &stats.noise);
  std::vector<double> paper, ink, noise_paper, noise_ink, widths;
  for (const SquareStats& sq : stats.squares) {
    (sq.black ? ink : paper).push_back(sq.median_dn);
    (sq.black ? noise_ink : noise_paper).push_back(sq.noise_dn);
  }
  for (const EdgeStats& edge : stats.edges) widths.push_back(edge.width_px);
  stats.paper_dn = MedianOf(paper);
  stats.ink_dn = MedianOf(ink);
  stats.noise_paper_dn = MedianOf(noise_paper);
  stats.noise_ink_dn = MedianOf(noise_ink);
  stats.edge_width_px = MedianOf(widths);
  return stats;
}

}  // namespace ringsim
