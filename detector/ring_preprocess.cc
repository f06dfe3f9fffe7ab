#include "detector/ring_preprocess.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/option_check.h"
#include "detector/canny.h"
#include "detector/row_bits.h"

namespace ringsim {
namespace {

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

constexpr uint8_t kEdge = 255;
constexpr uint8_t kFlooded = 127;

}  // namespace

void RingPreprocessOptions::CheckInto(OptionCheck* c) const {
  c->Within("blur_kernel_px", blur_kernel_px, 1, 31);
  if (blur_kernel_px % 2 != 1) c->Fail("blur_kernel_px", "must be odd, got " + std::to_string(blur_kernel_px));
  c->Above("blur_sigma_px", blur_sigma_px, 0.0);
  c->AtMost("blur_sigma_px", blur_sigma_px, 10.0);
  c->Above("canny_low", canny_low, 0.0);
  c->AtMost("canny_low", canny_low, 1000.0);
  c->AtLeast("canny_high", canny_high, canny_low);
  c->AtMost("canny_high", canny_high, 1000.0);
  c->Within("flat_tile_px", flat_tile_px, 4, 256);
  c->Above("max_tile_edge_density", max_tile_edge_density, 0.0);
  c->AtMost("max_tile_edge_density", max_tile_edge_density, 1.0);
  c->Within("texture_tile_px", texture_tile_px, 8, 256);
}

bool RingPreprocessOptions::Check() const {
  OptionCheck check;
  CheckInto(&check);
  return check.ok();
}

namespace {

// The 8-neighbourhood in cyclic order.
constexpr int kRing[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
// A gap is bridged towards an edge pixel within acos(this) of the end's away direction.
constexpr double kMinGapCos = 0.4;

}  // namespace

int CloseCurveGaps(ImageU8& edges, bool to_sides, CurveGapScratch* scratch) {
  const int w = edges.width(), h = edges.height();
  if (w < 5 || h < 5) return 0;
  CurveGapScratch local;
  CurveGapScratch& arrays = scratch ? *scratch : local;
  // Curve ends: edge pixels (2 px from the border) with 1-3 edge neighbours forming one cyclic
  // group; `away` is the direction from the end's neighbours to the end.
  using End = CurveGapScratch::End;
  // Whether a pixel with a given 8-neighbourhood (bit k: kRing[k] is an edge pixel) is an end,
  // and its away direction, once for all 256 neighbourhoods: photographs have 8-25 % edge
  // pixels, and the per-pixel loop's branches were most of this function's time.
  struct EndShape {
    bool end = false;
    double ax = 0, ay = 0;
  };
  static const std::array<EndShape, 256> kShapes = [] {
    std::array<EndShape, 256> shapes;
    for (int mask = 0; mask < 256; ++mask) {
      int count = 0, rises = 0;
      double sx = 0, sy = 0;
      bool prev = (mask >> 7) & 1;
      for (int k = 0; k < 8; ++k) {
        const bool on = (mask >> k) & 1;
        if (on) {
          ++count;
          sx += kRing[k][0];
          sy += kRing[k][1];
          if (!prev) ++rises;
        }
        prev = on;
      }
      if (count >= 1 && count <= 3 && rises == 1) shapes[mask] = {true, -sx / count, -sy / count};
    }
    return shapes;
  }();
  std::vector<End>& ends = arrays.ends;
  ends.clear();
  // Ends as a mask too, with the ends in the rows and words before each word: an end's index
  // in `ends` (raster order) is then a prefix count and a popcount. The partner test asks for
  // up to 16 pixels around every end; a binary search over the ends' keys was a third of this
  // function's time on photographs.
  const int words = MaskWords(w);
  std::vector<uint64_t>& edge_mask = arrays.edge_mask;
  std::vector<uint64_t>& end_mask = arrays.end_mask;
  std::vector<int>& ends_before = arrays.ends_before;
  edge_mask.resize(static_cast<size_t>(words));
  end_mask.assign(static_cast<size_t>(words) * h, 0);
  ends_before.assign(static_cast<size_t>(words) * h, 0);
  for (int y = 2; y < h - 2; ++y) {
    const uint8_t* above = edges.row(y - 1);
    const uint8_t* row = edges.row(y);
    const uint8_t* below = edges.row(y + 1);
    RowMask(row, w, kEdge, edge_mask.data());
    edge_mask[0] &= ~LowBits(2);  // ends are 2 px from the border
    for (int k = 0; k < words; ++k) {
      ends_before[static_cast<size_t>(y) * words + k] = static_cast<int>(ends.size());
      for (uint64_t m = edge_mask[k]; m != 0; m &= m - 1) {
        const int x = 64 * k + LowestBit(m);
        if (x >= w - 2) break;
        // Bits in kRing order: (1,0) (1,1) (0,1) (-1,1) (-1,0) (-1,-1) (0,-1) (1,-1).
        auto on = [](uint8_t v) { return v == kEdge ? 1 : 0; };
        const int mask = on(row[x + 1]) | on(below[x + 1]) << 1 | on(below[x]) << 2 |
                         on(below[x - 1]) << 3 | on(row[x - 1]) << 4 | on(above[x - 1]) << 5 |
                         on(above[x]) << 6 | on(above[x + 1]) << 7;
        const EndShape& shape = kShapes[mask];
        if (!shape.end) continue;
        ends.push_back({x, y, shape.ax, shape.ay});
        end_mask[static_cast<size_t>(y) * words + k] |= uint64_t{1} << (x % 64);
      }
    }
  }
  // The end at (x, y), or null.
  auto find_end = [&](int x, int y) -> const End* {
    const size_t i = static_cast<size_t>(y) * words + x / 64;
    const uint64_t bit = uint64_t{1} << (x % 64);
    if (!(end_mask[i] & bit)) return nullptr;
    return &ends[static_cast<size_t>(ends_before[i] + PopCount(end_mask[i] & (bit - 1)))];
  };
  std::vector<Eigen::Vector2i>& fill = arrays.fill;
  fill.clear();
  for (const End& e : ends) {
    // The edge pixel 2 px away (Chebyshev) most nearly ahead of the end, within ~66 deg of
    // its away direction: another end or the side of a curve.
    const double norm = std::hypot(e.ax, e.ay);
    if (!(norm > 0)) continue;
    double best = kMinGapCos;
    int best_dx = 0, best_dy = 0;
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        if (std::max(std::abs(dx), std::abs(dy)) != 2) continue;
        if (edges(e.x + dx, e.y + dy) != kEdge) continue;
        if (!to_sides) {
          // Another end, facing back.
          const End* f = find_end(e.x + dx, e.y + dy);
          if (!f || !(f->ax * -dx + f->ay * -dy > 0)) continue;
        }
        const double c = (e.ax * dx + e.ay * dy) / (norm * std::hypot(dx, dy));
        if (c > best) {
          best = c;
          best_dx = dx;
          best_dy = dy;
        }
      }
    }
    if (best_dx == 0 && best_dy == 0) continue;
    const int px = e.x + (std::abs(best_dx) == 2 ? best_dx / 2 : 0);
    const int py = e.y + (std::abs(best_dy) == 2 ? best_dy / 2 : 0);
    if (edges(px, py) != kEdge) fill.emplace_back(px, py);
  }
  int closed = 0;
  for (const auto& p : fill) {
    if (edges(p.x(), p.y()) != kEdge) {
      edges(p.x(), p.y()) = kEdge;
      ++closed;
    }
  }
  return closed;
}

namespace {

// Margin of PreprocessForRings' gradient window around the last candidate pixel, px: Canny
// never marks the window's outer pixel row (no neighbour outside for the non-maximum test),
// CloseCurveGaps looks 2 px around curve ends, and the sub-pixel refinement samples the
// blurred image up to ~3 px from an edge pixel.
constexpr int kGradientBoxMarginPx = 4;

// A cv::Mat header over `buffer` made width x height (its storage reused when large enough), so
// that OpenCV writes into it instead of allocating.
template <typename T>
cv::Mat MatOver(Image<T>& buffer, int width, int height, int type) {
  buffer.Reshape(width, height);
  return cv::Mat(height, width, type, buffer.data());
}

// Gaussian blur of `input` into `blurred` (same size) with the preprocessing options.
void BlurForCanny(const cv::Mat& input, cv::Mat& blurred, const RingPreprocessOptions& options) {
  if (options.blur_kernel_px > 1) {
    cv::GaussianBlur(input, blurred, cv::Size(options.blur_kernel_px, options.blur_kernel_px),
                     options.blur_sigma_px, options.blur_sigma_px, cv::BORDER_REPLICATE);
  } else {
    input.copyTo(blurred);
  }
}

// Bounding box of the pixels whose Canny magnitude |dx| + |dy| (3x3 Sobel of the blurred
// image, replicated border: what cv::Canny computes) exceeds `low` (only those can be edge
// pixels: Canny's candidate test is m > low), grown by `margin_px` and clipped to the image;
// empty when there is none. Computed in bands of rows with band-sized buffers: a whole-frame
// blurred image and two 16-bit derivative images are 20 MB of fresh pages per 2048 x 2048
// frame, and page faults cost more than the arithmetic on these machines.
cv::Rect EdgeCandidateBox(const cv::Mat& input, const RingPreprocessOptions& options, int margin_px,
                          RingScratch& scratch) {
  constexpr int kBandRows = 64;
  const int w = input.cols, h = input.rows;
  const int r = options.blur_kernel_px / 2;
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  // 16-bit lanes (|dx| + |dy| <= 2 * 1020 fits): twice the SIMD width of int arithmetic.
  std::vector<int16_t> magnitude(w);
  const int16_t low = static_cast<int16_t>(std::min(32767.0, std::floor(options.canny_low)));
  for (int ya = 0; ya < h; ya += kBandRows) {
    const int yb = std::min(h, ya + kBandRows);
    // Rows [ya - 1, yb + 1) of the blurred image (their Sobel needs one row more each side),
    // blurred from rows [ya - 1 - r, yb + 1 + r) of the input: a band's first and last r + 1
    // rows see its replicated border instead of the image and are not used, except at the
    // image's own top and bottom, where the whole-image blur replicates too.
    const int ba = std::max(0, ya - 1 - r), bb = std::min(h, yb + 1 + r);
    cv::Mat band_in = MatOver(scratch.band_in, w, bb - ba, CV_8UC1);
    cv::Mat blurred = MatOver(scratch.band_blurred, w, bb - ba, CV_8UC1);
    cv::Mat dx = MatOver(scratch.band_dx, w, bb - ba, CV_16SC1);
    cv::Mat dy = MatOver(scratch.band_dy, w, bb - ba, CV_16SC1);
    input.rowRange(ba, bb).copyTo(band_in);
    BlurForCanny(band_in, blurred, options);
    cv::spatialGradient(blurred, dx, dy, 3, cv::BORDER_REPLICATE);
    for (int y = ya; y < yb; ++y) {
      const int16_t* gx = dx.ptr<int16_t>(y - ba);
      const int16_t* gy = dy.ptr<int16_t>(y - ba);
      // The whole row first (vectorises), then the first and last candidate only in rows that
      // hold one: most rows of a noisy background hold none.
      // m > canny_low for an integer m is m > floor(canny_low).
      int16_t row_max = 0;
      for (int x = 0; x < w; ++x) {
        const int16_t ax = gx[x] < 0 ? static_cast<int16_t>(-gx[x]) : gx[x];
        const int16_t ay = gy[x] < 0 ? static_cast<int16_t>(-gy[x]) : gy[x];
        magnitude[x] = static_cast<int16_t>(ax + ay);
        row_max = std::max(row_max, magnitude[x]);
      }
      if (!(row_max > low)) continue;
      int first = 0, last = w - 1;
      while (!(magnitude[first] > low)) ++first;
      while (!(magnitude[last] > low)) --last;
      x0 = std::min(x0, first);
      x1 = std::max(x1, last);
      y0 = std::min(y0, y);
      y1 = y;
    }
    if (x0 <= margin_px && x1 >= w - 1 - margin_px) {
      // The grown box spans the full width already (photographs: texture everywhere): the rest
      // of the test could only trim bottom rows, and it costs a blur and a Sobel of the image
      // that the caller then computes again (photo set median: blur 9.7 ms per image of
      // 12 ms of Canny before this shortcut). Compared after the margin: on photographs the
      // first and last columns themselves are seldom candidates, and a test on them ran the
      // bands to the bottom on 0.31 MP photographs more often than not.
      y1 = h - 1;
      break;
    }
  }
  if (x1 < 0) return cv::Rect();
  x0 = std::max(0, x0 - margin_px);
  y0 = std::max(0, y0 - margin_px);
  x1 = std::min(w - 1, x1 + margin_px);
  y1 = std::min(h - 1, y1 + margin_px);
  return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

}  // namespace

int ClearTexturedTiles(ImageU8& edges, int tile_px, double max_density, int* cleared_pixels) {
  if (cleared_pixels) *cleared_pixels = 0;
  if (max_density >= 1.0 || edges.empty()) return 0;
  const int w = edges.width(), h = edges.height();
  const int tiles_x = (w + tile_px - 1) / tile_px;
  std::vector<int> count(tiles_x);
  int tiles = 0;
  for (int ty = 0; ty * tile_px < h; ++ty) {
    const int ya = ty * tile_px, yb = std::min(h, ya + tile_px);
    std::fill(count.begin(), count.end(), 0);
    for (int y = ya; y < yb; ++y) {
      const uint8_t* row = edges.row(y);
      // Edge pixels are 255, the rest 0: the sum / 255 is the count (vectorises).
      for (int tx = 0; tx < tiles_x; ++tx) {
        const int xa = tx * tile_px, xb = std::min(w, xa + tile_px);
        int sum = 0;
        for (int x = xa; x < xb; ++x) sum += row[x];
        count[tx] += sum / kEdge;
      }
    }
    for (int tx = 0; tx < tiles_x; ++tx) {
      const int xa = tx * tile_px, xb = std::min(w, xa + tile_px);
      if (count[tx] <= max_density * (xb - xa) * (yb - ya)) continue;
      ++tiles;
      if (cleared_pixels) *cleared_pixels += count[tx];
      for (int y = ya; y < yb; ++y) std::memset(edges.row(y) + xa, 0, static_cast<size_t>(xb - xa));
    }
  }
  return tiles;
}

RingPreprocessResult PreprocessForRings(const ImageU8& image, const RingPreprocessOptions& options,
                                        RingPreprocessStats* stats) {
  RingPreprocessResult result;
  PreprocessForRingsInto(image, options, result, stats, nullptr);
  return result;
}

namespace {

// The empty result (nothing to process), keeping the images' storage for the next call.
void ClearKeepingStorage(RingPreprocessResult& result) {
  result.origin = Eigen::Vector2i::Zero();
  result.blurred.Reshape(0, 0);
  result.floodfill.Reshape(0, 0);
  result.has_enclosed_runs = false;
}

}  // namespace

void PreprocessForRingsInto(const ImageU8& image, const RingPreprocessOptions& options,
                            RingPreprocessResult& result, RingPreprocessStats* stats, RingScratch* scratch) {
  RINGSIM_CHECK(options.Check());
  RINGSIM_CHECK(!image.empty());
  RingScratch local;
  RingScratch& buffers = scratch ? *scratch : local;
  result.origin = Eigen::Vector2i::Zero();
  result.has_enclosed_runs = false;
  int w = image.width(), h = image.height();
  // cv::Mat headers over our buffers: no copies.
  cv::Mat input(h, w, CV_8UC1, const_cast<uint8_t*>(image.data()));
  if (options.skip_flat_regions && !options.flood_from_origin_only) {
    const auto start_tiles = std::chrono::steady_clock::now();
    const int t = options.flat_tile_px;
    const int grow = options.blur_kernel_px / 2 + 1;
    const int tiles_x = (w + t - 1) / t, tiles_y = (h + t - 1) / t;
    // Per tile row band: column-wise min / max over the band's rows, then per tile.
    int x0 = w, y0 = h, x1 = -1, y1 = -1;
    std::vector<uint8_t> col_min(w), col_max(w);
    for (int ty = 0; ty < tiles_y; ++ty) {
      const int ya = std::max(0, ty * t - grow), yb = std::min(h, (ty + 1) * t + grow);
      std::fill(col_min.begin(), col_min.end(), 255);
      std::fill(col_max.begin(), col_max.end(), 0);
      for (int y = ya; y < yb; ++y) {
        const uint8_t* row = image.row(y);
        for (int x = 0; x < w; ++x) {
          col_min[x] = std::min(col_min[x], row[x]);
          col_max[x] = std::max(col_max[x], row[x]);
        }
      }
      for (int tx = 0; tx < tiles_x; ++tx) {
        const int xa = std::max(0, tx * t - grow), xb = std::min(w, (tx + 1) * t + grow);
        int lo = 255, hi = 0;
        for (int x = xa; x < xb; ++x) {
          lo = std::min<int>(lo, col_min[x]);
          hi = std::max<int>(hi, col_max[x]);
        }
        if (8.0 * (hi - lo) < options.canny_low) continue;
        x0 = std::min(x0, tx * t);
        y0 = std::min(y0, ty * t);
        x1 = std::max(x1, std::min(w, (tx + 1) * t));
        y1 = std::max(y1, std::min(h, (ty + 1) * t));
      }
      if (options.skip_flat_gradient && x0 == 0 && y0 == 0 && x1 == w) {
        // The box already spans the top band's full width (sensor noise does that): the range
        // test could only trim bottom rows now, which the gradient test does anyway.
        y1 = h;
        break;
      }
    }
    if (stats) stats->blur_ms += MsSince(start_tiles);
    if (x1 < 0) {  // all flat: no edge anywhere
      ClearKeepingStorage(result);
      return;
    }
    // Margin of flat pixels around the active tiles, so the window's border sees no edge.
    const int margin = grow + 2;
    x0 = std::max(0, x0 - margin);
    y0 = std::max(0, y0 - margin);
    x1 = std::min(w, x1 + margin);
    y1 = std::min(h, y1 + margin);
    result.origin = Eigen::Vector2i(x0, y0);
    // A contiguous copy: cv::GaussianBlur on a submatrix reads the parent's pixels beyond it
    // but then differs from the whole-image blur by 1 DN at ~0.3 % of interior pixels
    // (OpenCV 4.6); on a copy the interior matches exactly (tests/ring_preprocess_test.cc).
    if (x1 - x0 < w || y1 - y0 < h) {
      cv::Mat window_copy = MatOver(buffers.window_copy, x1 - x0, y1 - y0, CV_8UC1);
      input(cv::Rect(x0, y0, x1 - x0, y1 - y0)).copyTo(window_copy);
      input = window_copy;
    }
    w = x1 - x0;
    h = y1 - y0;
  }

  auto start = std::chrono::steady_clock::now();
  // The gradient test costs a blur and a Sobel of the window: worth it only where the range
  // test left much of the image (sensor noise); clean frames' windows are tight already.
  constexpr double kGradientTestMinFraction = 0.5;
  if (options.skip_flat_regions && options.skip_flat_gradient && !options.flood_from_origin_only &&
      static_cast<double>(w) * h > kGradientTestMinFraction * image.width() * image.height()) {
    const cv::Rect box = EdgeCandidateBox(input, options, kGradientBoxMarginPx, buffers);
    if (stats) stats->blur_ms += MsSince(start);
    if (box.empty()) {  // no pixel can be an edge
      ClearKeepingStorage(result);
      return;
    }
    // Blur and derivatives of the box grown by the blur radius + 1, from a contiguous copy
    // (exact inside, see the window copy above); Canny on the box from those derivatives.
    start = std::chrono::steady_clock::now();
    const int g = options.blur_kernel_px / 2 + 1;
    const cv::Rect grown = cv::Rect(box.x - g, box.y - g, box.width + 2 * g, box.height + 2 * g) &
                           cv::Rect(0, 0, w, h);
    const cv::Rect inner(box.x - grown.x, box.y - grown.y, box.width, box.height);
    cv::Mat grown_in;
    result.origin += Eigen::Vector2i(box.x, box.y);
    w = box.width;
    h = box.height;
    cv::Mat grown_blurred = MatOver(buffers.grown_blurred, grown.width, grown.height, CV_8UC1);
    if (grown == cv::Rect(0, 0, input.cols, input.rows)) {
      // The box is (nearly) the whole window, as on photographs: no copy of the input.
      BlurForCanny(input, grown_blurred, options);
    } else {
      input(grown).copyTo(grown_in);
      BlurForCanny(grown_in, grown_blurred, options);
    }
    grown_blurred(inner).copyTo(MatOver(result.blurred, w, h, CV_8UC1));
    if (stats) stats->blur_ms += MsSince(start);
    start = std::chrono::steady_clock::now();
    cv::Mat dx = MatOver(buffers.dx, grown.width, grown.height, CV_16SC1);
    cv::Mat dy = MatOver(buffers.dy, grown.width, grown.height, CV_16SC1);
    cv::spatialGradient(grown_blurred, dx, dy, 3, cv::BORDER_REPLICATE);
    // cv::Canny's edges from the derivatives of the box (detector/canny.h: the same edges
    // without a fresh state map per call).
    const cv::Mat box_dx = dx(inner), box_dy = dy(inner);
    CannyFromSobel(box_dx.ptr<int16_t>(), box_dx.step1(), box_dy.ptr<int16_t>(), box_dy.step1(), w, h,
                   options.canny_low, options.canny_high, result.floodfill, &buffers.canny);
  } else {
    cv::Mat blurred = MatOver(result.blurred, w, h, CV_8UC1);
    BlurForCanny(input, blurred, options);
    if (stats) stats->blur_ms += MsSince(start);
    start = std::chrono::steady_clock::now();
    if (options.skip_flat_regions) {
      // The same edges as cv::Canny (detector/canny.h) without its fresh state map and its
      // thread pool per call: windows of the retries and the small-marker pass come here.
      cv::Mat dx = MatOver(buffers.dx, w, h, CV_16SC1);
      cv::Mat dy = MatOver(buffers.dy, w, h, CV_16SC1);
      cv::spatialGradient(blurred, dx, dy, 3, cv::BORDER_REPLICATE);
      CannyFromSobel(dx.ptr<int16_t>(), dx.step1(), dy.ptr<int16_t>(), dy.step1(), w, h, options.canny_low,
                     options.canny_high, result.floodfill, &buffers.canny);
    } else {  // the paper preset: OpenCV's Canny, as the paper's pipeline is written
      cv::Mat edges = MatOver(result.floodfill, w, h, CV_8UC1);
      cv::Canny(blurred, edges, options.canny_low, options.canny_high, 3, /*L2gradient=*/false);
    }
  }
  cv::Mat edges(h, w, CV_8UC1, result.floodfill.data());
  {
    int cleared = 0;
    const int tiles = ClearTexturedTiles(result.floodfill, options.texture_tile_px,
                                         options.max_tile_edge_density, &cleared);
    if (stats) {
      stats->textured_tiles = tiles;
      stats->textured_edge_pixels = cleared;
    }
  }
  if (stats) {
    stats->canny_ms = MsSince(start);
    stats->edge_pixels = cv::countNonZero(edges);
  }

  if (options.close_gaps) {
    const int closed = CloseCurveGaps(result.floodfill, options.close_gaps_to_sides, &buffers.gaps);
    if (stats) stats->gaps_closed = closed;
  }

  // Flood fill (4-connected, exact value) with 127 from (0, 0): the background region.
  start = std::chrono::steady_clock::now();
  auto fill_from = [&](int x, int y) {
    if (result.floodfill(x, y) != 0) return;
    cv::floodFill(edges, cv::Point(x, y), cv::Scalar(kFlooded), nullptr, cv::Scalar(0), cv::Scalar(0), 4);
  };
  if (options.flood_from_origin_only) {
    // Paper: seed (0, 0). If (0, 0) is itself an edge pixel the paper's fill would remove
    // that edge curve instead; we take the nearest non-edge pixel of row 0 (documented choice).
    int x0 = 0;
    while (x0 < w && result.floodfill(x0, 0) == kEdge) ++x0;
    if (x0 < w) fill_from(x0, 0);
  } else {
    // What cv::floodFill from every border pixel gives (tests/ring_preprocess_test.cc), over
    // row runs: its pixel-by-pixel fill was 10 % of the detector's time on photographs.
    FloodFromBorder(result.floodfill, &result.enclosed_runs);
  }
  result.has_enclosed_runs = !options.flood_from_origin_only;
  if (stats) stats->flood_ms = MsSince(start);
}

}  // namespace ringsim
