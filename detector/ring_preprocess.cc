#include "detector/ring_preprocess.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/option_check.h"
#include "core/timing.h"
#include "detector/canny.h"
#include "detector/row_bits.h"

namespace ringsim {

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

namespace {

// The 8-neighbourhood in cyclic order.
constexpr int kRing[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
// A gap is bridged towards an edge pixel within acos(this) of the end's away direction.
constexpr double kMinGapCos = 0.4;

using CurveEnd = CurveGapScratch::End;

// Whether an edge pixel with a given 8-neighbourhood (bit k: kRing[k] is an edge pixel) is a
// curve end (1-3 edge neighbours forming one cyclic group), and its away direction (from the
// neighbours to the pixel).
struct EndShape {
  bool end = false;
  double ax = 0, ay = 0;
};

// EndShape of each of the 256 neighbourhoods, computed once: photographs have many edge
// pixels, and a per-pixel test's branches cost more than the table lookup.
const std::array<EndShape, 256>& EndShapes() {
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
  return kShapes;
}

// The curve ends of `edges` (edge pixels 2 px from the border or more) into arrays.ends, in
// raster order, and as a mask (arrays.end_mask) with the ends in the rows and words before
// each word (arrays.ends_before): an end's index in `ends` is then a prefix count and a
// popcount, which the partner test asks for up to 16 times around every end.
void FindCurveEnds(const ImageU8& edges, CurveGapScratch& arrays) {
  const int w = edges.width(), h = edges.height();
  const std::array<EndShape, 256>& shapes = EndShapes();
  const int words = MaskWords(w);
  arrays.ends.clear();
  arrays.edge_mask.resize(static_cast<size_t>(words));
  arrays.end_mask.assign(static_cast<size_t>(words) * h, 0);
  arrays.ends_before.assign(static_cast<size_t>(words) * h, 0);
  for (int y = 2; y < h - 2; ++y) {
    const uint8_t* above = edges.row(y - 1);
    const uint8_t* row = edges.row(y);
    const uint8_t* below = edges.row(y + 1);
    RowMask(row, w, kEdge, arrays.edge_mask.data());
    arrays.edge_mask[0] &= ~LowBits(2);  // ends are 2 px from the border
    for (int k = 0; k < words; ++k) {
      arrays.ends_before[static_cast<size_t>(y) * words + k] = static_cast<int>(arrays.ends.size());
      for (uint64_t m = arrays.edge_mask[k]; m != 0; m &= m - 1) {
        const int x = 64 * k + LowestBit(m);
        if (x >= w - 2) break;
        // Bits in kRing order: (1,0) (1,1) (0,1) (-1,1) (-1,0) (-1,-1) (0,-1) (1,-1).
        auto on = [](uint8_t v) { return v == kEdge ? 1 : 0; };
        const int mask = on(row[x + 1]) | on(below[x + 1]) << 1 | on(below[x]) << 2 |
                         on(below[x - 1]) << 3 | on(row[x - 1]) << 4 | on(above[x - 1]) << 5 |
                         on(above[x]) << 6 | on(above[x + 1]) << 7;
        const EndShape& shape = shapes[mask];
        if (!shape.end) continue;
        arrays.ends.push_back({x, y, shape.ax, shape.ay});
        arrays.end_mask[static_cast<size_t>(y) * words + k] |= uint64_t{1} << (x % 64);
      }
    }
  }
}

// The curve end at (x, y) of an image `width` wide, or null.
const CurveEnd* EndAt(const CurveGapScratch& arrays, int width, int x, int y) {
  const size_t i = static_cast<size_t>(y) * MaskWords(width) + x / 64;
  const uint64_t bit = uint64_t{1} << (x % 64);
  if (!(arrays.end_mask[i] & bit)) return nullptr;
  return &arrays.ends[static_cast<size_t>(arrays.ends_before[i] + PopCount(arrays.end_mask[i] & (bit - 1)))];
}

// The pixel that bridges the gap ahead of end `e`: between it and the edge pixel 2 px away
// (Chebyshev) most nearly ahead of it, within acos(kMinGapCos) of its away direction: another
// end facing back, or (to_sides) any edge pixel. False when there is none.
bool GapPixelAhead(const ImageU8& edges, const CurveEnd& e, bool to_sides, const CurveGapScratch& arrays,
                   Eigen::Vector2i* pixel) {
  const double norm = std::hypot(e.ax, e.ay);
  if (!(norm > 0)) return false;
  double best = kMinGapCos;
  int best_dx = 0, best_dy = 0;
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      if (std::max(std::abs(dx), std::abs(dy)) != 2) continue;
      if (edges(e.x + dx, e.y + dy) != kEdge) continue;
      if (!to_sides) {
        const CurveEnd* f = EndAt(arrays, edges.width(), e.x + dx, e.y + dy);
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
  if (best_dx == 0 && best_dy == 0) return false;
  *pixel = Eigen::Vector2i(e.x + (std::abs(best_dx) == 2 ? best_dx / 2 : 0),
                           e.y + (std::abs(best_dy) == 2 ? best_dy / 2 : 0));
  return true;
}

}  // namespace

int CloseCurveGaps(ImageU8& edges, bool to_sides, CurveGapScratch* scratch) {
  if (edges.width() < 5 || edges.height() < 5) return 0;
  CurveGapScratch local;
  CurveGapScratch& arrays = scratch ? *scratch : local;
  FindCurveEnds(edges, arrays);
  // Every end's gap pixel first, then all of them set: a pixel set early must not make a
  // later end's test see a curve that was not in the Canny image.
  std::vector<Eigen::Vector2i>& fill = arrays.fill;
  fill.clear();
  for (const CurveEnd& e : arrays.ends) {
    Eigen::Vector2i p;
    if (GapPixelAhead(edges, e, to_sides, arrays, &p) && edges(p.x(), p.y()) != kEdge) fill.push_back(p);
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

// The 3x3 Sobel derivatives of rows [ya - 1, yb + 1) of the blurred image (their Sobel needs
// one row more each side), blurred from rows [ba, bb) = [ya - 1 - r, yb + 1 + r) of the input,
// clipped to the image, into the scratch's band buffers. A band's first and last r + 1 rows
// see its replicated border instead of the image and are not used, except at the image's own
// top and bottom, where the whole-image blur replicates too.
void SobelOfBand(const cv::Mat& input, int ba, int bb, const RingPreprocessOptions& options,
                 RingScratch& scratch, cv::Mat* dx, cv::Mat* dy) {
  const int w = input.cols;
  cv::Mat band_in = MatOver(scratch.band_in, w, bb - ba, CV_8UC1);
  cv::Mat blurred = MatOver(scratch.band_blurred, w, bb - ba, CV_8UC1);
  *dx = MatOver(scratch.band_dx, w, bb - ba, CV_16SC1);
  *dy = MatOver(scratch.band_dy, w, bb - ba, CV_16SC1);
  input.rowRange(ba, bb).copyTo(band_in);
  BlurForCanny(band_in, blurred, options);
  cv::spatialGradient(blurred, *dx, *dy, 3, cv::BORDER_REPLICATE);
}

// The first and last column of a row (derivatives gx, gy, w wide) whose Canny magnitude
// |gx| + |gy| exceeds `low`; false when none does. The whole row's magnitudes first (in 16-bit
// lanes, |dx| + |dy| <= 2 * 1020 fits: twice the SIMD width of int arithmetic), then the ends
// only in rows that hold a candidate: most rows of a noisy background hold none.
bool RowCandidateSpan(const int16_t* gx, const int16_t* gy, int w, int16_t low, int16_t* magnitude,
                      int* first, int* last) {
  int16_t row_max = 0;
  for (int x = 0; x < w; ++x) {
    const int16_t ax = gx[x] < 0 ? static_cast<int16_t>(-gx[x]) : gx[x];
    const int16_t ay = gy[x] < 0 ? static_cast<int16_t>(-gy[x]) : gy[x];
    magnitude[x] = static_cast<int16_t>(ax + ay);
    row_max = std::max(row_max, magnitude[x]);
  }
  if (!(row_max > low)) return false;
  *first = 0;
  *last = w - 1;
  while (!(magnitude[*first] > low)) ++*first;
  while (!(magnitude[*last] > low)) --*last;
  return true;
}

// Bounding box of the pixels whose Canny magnitude |dx| + |dy| (3x3 Sobel of the blurred
// image, replicated border: what cv::Canny computes) exceeds `low` (only those can be edge
// pixels: Canny's candidate test is m > low), grown by `margin_px` and clipped to the image;
// empty when there is none. Computed in bands of rows with band-sized buffers: whole-frame
// blurred and derivative images would be fresh pages on every call, and page faults cost
// more than the arithmetic.
cv::Rect EdgeCandidateBox(const cv::Mat& input, const RingPreprocessOptions& options, int margin_px,
                          RingScratch& scratch) {
  constexpr int kBandRows = 64;
  const int w = input.cols, h = input.rows;
  const int r = options.blur_kernel_px / 2;
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  std::vector<int16_t> magnitude(w);
  // m > canny_low for an integer m is m > floor(canny_low).
  const int16_t low = static_cast<int16_t>(std::min(32767.0, std::floor(options.canny_low)));
  for (int ya = 0; ya < h; ya += kBandRows) {
    const int yb = std::min(h, ya + kBandRows);
    const int ba = std::max(0, ya - 1 - r), bb = std::min(h, yb + 1 + r);
    cv::Mat dx, dy;
    SobelOfBand(input, ba, bb, options, scratch, &dx, &dy);
    for (int y = ya; y < yb; ++y) {
      int first, last;
      if (!RowCandidateSpan(dx.ptr<int16_t>(y - ba), dy.ptr<int16_t>(y - ba), w, low, magnitude.data(),
                            &first, &last)) {
        continue;
      }
      x0 = std::min(x0, first);
      x1 = std::max(x1, last);
      y0 = std::min(y0, y);
      y1 = y;
    }
    if (x0 <= margin_px && x1 >= w - 1 - margin_px) {
      // The grown box spans the full width already (photographs: texture everywhere): the rest
      // of the test could only trim bottom rows, and it costs a blur and a Sobel of the image
      // that the caller then computes again. Compared after the margin: the first and last
      // columns themselves are seldom candidates, and a test on them would run the bands to
      // the bottom of most photographs.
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
                                        RingPreprocessCounters* stats) {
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

// Step 1a, the range test of skip_flat_regions: the box of the flat_tile_px tiles whose raw
// grey range over the tile grown by the blur radius + 1 can hold a Canny edge, in image
// pixels; empty when every tile is flat.
cv::Rect NonFlatTileBox(const ImageU8& image, const RingPreprocessOptions& options) {
  const int w = image.width(), h = image.height();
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
  if (x1 < 0) return cv::Rect();
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

// The window of `tiles` grown by a margin of flat pixels (so that its border sees no edge) and
// clipped to the input; `origin` gets its top-left pixel. A contiguous copy in
// scratch.window_copy unless it is the whole input: cv::GaussianBlur on a submatrix reads the
// parent's pixels beyond it but then differs from the whole-image blur by 1 DN at a few
// interior pixels (OpenCV 4.6); on a copy the interior matches exactly
// (tests/ring_preprocess_test.cc).
cv::Mat NonFlatWindow(const cv::Mat& input, const cv::Rect& tiles, const RingPreprocessOptions& options,
                      RingScratch& scratch, Eigen::Vector2i* origin) {
  const int w = input.cols, h = input.rows;
  const int margin = options.blur_kernel_px / 2 + 1 + 2;
  const int x0 = std::max(0, tiles.x - margin), y0 = std::max(0, tiles.y - margin);
  const int x1 = std::min(w, tiles.x + tiles.width + margin), y1 = std::min(h, tiles.y + tiles.height + margin);
  *origin = Eigen::Vector2i(x0, y0);
  if (x1 - x0 == w && y1 - y0 == h) return input;
  cv::Mat window_copy = MatOver(scratch.window_copy, x1 - x0, y1 - y0, CV_8UC1);
  input(cv::Rect(x0, y0, x1 - x0, y1 - y0)).copyTo(window_copy);
  return window_copy;
}

// Steps 1b-1c with the gradient test (skip_flat_gradient): blur and Canny on the box of
// EdgeCandidateBox only, into result.blurred and result.floodfill (whose origin moves to the
// box). The blur and derivatives are those of the box grown by the blur radius + 1, from a
// contiguous copy (exact inside, see NonFlatWindow); Canny runs on the box from those
// derivatives. False when no pixel can be an edge. *canny_ms gets the Sobel and Canny time.
bool BlurAndCannyOnCandidateBox(const cv::Mat& input, const RingPreprocessOptions& options, RingScratch& scratch,
                                RingPreprocessResult& result, RingPreprocessCounters* stats, double* canny_ms) {
  auto start = std::chrono::steady_clock::now();
  const cv::Rect box = EdgeCandidateBox(input, options, kGradientBoxMarginPx, scratch);
  if (stats) stats->blur_ms += MsSince(start);
  if (box.empty()) return false;
  start = std::chrono::steady_clock::now();
  const int g = options.blur_kernel_px / 2 + 1;
  const cv::Rect grown = cv::Rect(box.x - g, box.y - g, box.width + 2 * g, box.height + 2 * g) &
                         cv::Rect(0, 0, input.cols, input.rows);
  const cv::Rect inner(box.x - grown.x, box.y - grown.y, box.width, box.height);
  result.origin += Eigen::Vector2i(box.x, box.y);
  cv::Mat grown_blurred = MatOver(scratch.grown_blurred, grown.width, grown.height, CV_8UC1);
  if (grown == cv::Rect(0, 0, input.cols, input.rows)) {
    // The box is (nearly) the whole window, as on photographs: no copy of the input.
    BlurForCanny(input, grown_blurred, options);
  } else {
    cv::Mat grown_in;
    input(grown).copyTo(grown_in);
    BlurForCanny(grown_in, grown_blurred, options);
  }
  grown_blurred(inner).copyTo(MatOver(result.blurred, box.width, box.height, CV_8UC1));
  if (stats) stats->blur_ms += MsSince(start);
  start = std::chrono::steady_clock::now();
  cv::Mat dx = MatOver(scratch.dx, grown.width, grown.height, CV_16SC1);
  cv::Mat dy = MatOver(scratch.dy, grown.width, grown.height, CV_16SC1);
  cv::spatialGradient(grown_blurred, dx, dy, 3, cv::BORDER_REPLICATE);
  const cv::Mat box_dx = dx(inner), box_dy = dy(inner);
  CannyFromSobel(box_dx.ptr<int16_t>(), box_dx.step1(), box_dy.ptr<int16_t>(), box_dy.step1(), box.width,
                 box.height, options.canny_low, options.canny_high, result.floodfill, &scratch.canny);
  *canny_ms = MsSince(start);
  return true;
}

// Steps 1b-1c on the whole window: blur into result.blurred, Canny into result.floodfill.
// CannyFromSobel (the same edges as cv::Canny without its fresh state map and thread pool per
// call) unless the preset is the paper's, which runs OpenCV's Canny as the paper's pipeline
// is written. *canny_ms gets the Sobel and Canny time.
void BlurAndCannyOnWindow(const cv::Mat& input, const RingPreprocessOptions& options, RingScratch& scratch,
                          RingPreprocessResult& result, RingPreprocessCounters* stats, double* canny_ms) {
  const int w = input.cols, h = input.rows;
  auto start = std::chrono::steady_clock::now();
  cv::Mat blurred = MatOver(result.blurred, w, h, CV_8UC1);
  BlurForCanny(input, blurred, options);
  if (stats) stats->blur_ms += MsSince(start);
  start = std::chrono::steady_clock::now();
  if (options.skip_flat_regions) {
    cv::Mat dx = MatOver(scratch.dx, w, h, CV_16SC1);
    cv::Mat dy = MatOver(scratch.dy, w, h, CV_16SC1);
    cv::spatialGradient(blurred, dx, dy, 3, cv::BORDER_REPLICATE);
    CannyFromSobel(dx.ptr<int16_t>(), dx.step1(), dy.ptr<int16_t>(), dy.step1(), w, h, options.canny_low,
                   options.canny_high, result.floodfill, &scratch.canny);
  } else {
    cv::Mat edges = MatOver(result.floodfill, w, h, CV_8UC1);
    cv::Canny(blurred, edges, options.canny_low, options.canny_high, 3, /*L2gradient=*/false);
  }
  *canny_ms = MsSince(start);
}

// Step 1f: the flood fill (4-connected, exact value) with 127 of the background region.
void FloodBackground(const RingPreprocessOptions& options, RingPreprocessResult& result) {
  ImageU8& f = result.floodfill;
  if (options.flood_from_origin_only) {
    // The paper seeds (0, 0). If (0, 0) is itself an edge pixel the paper's fill would remove
    // that edge curve instead; the seed is the first non-edge pixel of row 0 then.
    int x0 = 0;
    while (x0 < f.width() && f(x0, 0) == kEdge) ++x0;
    if (x0 < f.width() && f(x0, 0) == 0) {
      cv::Mat edges(f.height(), f.width(), CV_8UC1, f.data());
      cv::floodFill(edges, cv::Point(x0, 0), cv::Scalar(kFlooded), nullptr, cv::Scalar(0), cv::Scalar(0), 4);
    }
  } else {
    // What cv::floodFill from every border pixel gives (tests/ring_preprocess_test.cc), over
    // row runs: the pixel-by-pixel fill costs much more on photographs.
    FloodFromBorder(f, &result.enclosed_runs);
  }
  result.has_enclosed_runs = !options.flood_from_origin_only;
}

}  // namespace

void PreprocessForRingsInto(const ImageU8& image, const RingPreprocessOptions& options,
                            RingPreprocessResult& result, RingPreprocessCounters* stats, RingScratch* scratch) {
  RINGSIM_CHECK_OPTIONS(options);
  RINGSIM_CHECK(!image.empty());
  RingScratch local;
  RingScratch& buffers = scratch ? *scratch : local;
  result.origin = Eigen::Vector2i::Zero();
  result.has_enclosed_runs = false;
  // A cv::Mat header over the input: no copy.
  cv::Mat input(image.height(), image.width(), CV_8UC1, const_cast<uint8_t*>(image.data()));
  if (options.skip_flat_regions && !options.flood_from_origin_only) {
    const auto start_tiles = std::chrono::steady_clock::now();
    const cv::Rect tiles = NonFlatTileBox(image, options);
    if (stats) stats->blur_ms += MsSince(start_tiles);
    if (tiles.empty()) {  // all flat: no edge anywhere
      ClearKeepingStorage(result);
      return;
    }
    input = NonFlatWindow(input, tiles, options, buffers, &result.origin);
  }
  // The gradient test costs a blur and a Sobel of the window: worth it only where the range
  // test left much of the image (sensor noise); clean frames' windows are tight already.
  constexpr double kGradientTestMinFraction = 0.5;
  double canny_ms = 0;
  if (options.skip_flat_regions && options.skip_flat_gradient && !options.flood_from_origin_only &&
      static_cast<double>(input.cols) * input.rows > kGradientTestMinFraction * image.width() * image.height()) {
    if (!BlurAndCannyOnCandidateBox(input, options, buffers, result, stats, &canny_ms)) {
      ClearKeepingStorage(result);  // no pixel can be an edge
      return;
    }
  } else {
    BlurAndCannyOnWindow(input, options, buffers, result, stats, &canny_ms);
  }
  // Step 1d: the texture gate.
  const auto start_gate = std::chrono::steady_clock::now();
  int cleared = 0;
  const int tiles = ClearTexturedTiles(result.floodfill, options.texture_tile_px,
                                       options.max_tile_edge_density, &cleared);
  if (stats) {
    stats->textured_tiles = tiles;
    stats->textured_edge_pixels = cleared;
    stats->canny_ms = canny_ms + MsSince(start_gate);
    const ImageU8& f = result.floodfill;
    stats->edge_pixels = cv::countNonZero(cv::Mat(f.height(), f.width(), CV_8UC1, const_cast<uint8_t*>(f.data())));
  }
  // Step 1e: one-pixel gaps in the Canny curves.
  if (options.close_gaps) {
    const int closed = CloseCurveGaps(result.floodfill, options.close_gaps_to_sides, &buffers.gaps);
    if (stats) stats->gaps_closed = closed;
  }
  const auto start_flood = std::chrono::steady_clock::now();
  FloodBackground(options, result);
  if (stats) stats->flood_ms = MsSince(start_flood);
}

}  // namespace ringsim
