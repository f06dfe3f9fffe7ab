#include "detector/ring_edges.h"

#include "detector/canny.h"
#include "core/option_check.h"
#include "detector/row_bits.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>

#include <opencv2/imgproc.hpp>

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

void EdgeSegmentationOptions::CheckInto(OptionCheck* c) const {
  c->AtLeast("min_points", min_points, 1);
  c->Above("max_points_ratio", max_points_ratio, 0.0);
  c->Below("centre_offset_x", std::abs(centre_offset_x), 1.0);
  c->Below("centre_offset_y", std::abs(centre_offset_y), 1.0);
  c->Above("sector_width_deg", sector_width_deg, 0.0);
  c->AtMost("sector_width_deg", sector_width_deg, 45.0);
  c->Above("split_min_fraction", split_min_fraction, 0.0);
  c->AtMost("split_min_fraction", split_min_fraction, 0.5);
}

bool EdgeSegmentationOptions::Check() const {
  OptionCheck check;
  CheckInto(&check);
  return check.ok();
}

namespace {

// Open-addressing map from 64-bit keys to dense indices (linear probing, power-of-two table
// grown at half load). std::unordered_map allocated a node per key: on noise, where nearly
// every (region, curve) pair is new, that was most of the segmentation's time.
class FlatKeyIndex {
 public:
  // The index stored for `key`, or `next` after storing it.
  int FindOrInsert(uint64_t key, int next) {
    if (2 * (size_ + 1) > slots_.size()) Grow();
    size_t i = Hash(key) & (slots_.size() - 1);
    while (true) {
      Slot& s = slots_[i];
      if (s.index < 0) {
        s = {key, next};
        ++size_;
        return next;
      }
      if (s.key == key) return s.index;
      i = (i + 1) & (slots_.size() - 1);
    }
  }

 private:
  struct Slot {
    uint64_t key;
    int index;
  };
  static size_t Hash(uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return static_cast<size_t>(k);
  }
  void Grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(std::max<size_t>(64, 2 * old.size()), Slot{0, -1});
    size_ = 0;
    for (const Slot& s : old) {
      if (s.index >= 0) FindOrInsert(s.key, s.index);
    }
  }
  std::vector<Slot> slots_;
  size_t size_ = 0;
};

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

UnionFind::UnionFind(int size) { Reset(size); }

void UnionFind::Reset(int size) {
  parent_.resize(size);
  std::iota(parent_.begin(), parent_.end(), 0);
  size_.assign(size, 1);
}

int UnionFind::Find(int a) {
  while (parent_[a] != a) {
    parent_[a] = parent_[parent_[a]];
    a = parent_[a];
  }
  return a;
}

void UnionFind::Union(int a, int b) {
  a = Find(a);
  b = Find(b);
  if (a == b) return;
  if (size_[a] < size_[b]) std::swap(a, b);
  parent_[b] = a;
  size_[a] += size_[b];
}

namespace {

// Joins equal neighbours: 255 8-connected, 0 4-connected, 127 never.
void UnionPixels(const ImageU8& f, UnionFind& uf) {
  const int w = f.width(), h = f.height();
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = f.row(y);
    const uint8_t* next = y + 1 < h ? f.row(y + 1) : nullptr;
    for (int x = 0; x < w; ++x) {
      const uint8_t v = row[x];
      if (v == kFlooded) continue;
      const int p = y * w + x;
      if (x + 1 < w && row[x + 1] == v) uf.Union(p, p + 1);
      if (!next) continue;
      if (next[x] == v) uf.Union(p, p + w);
      if (v == kEdge) {
        if (x > 0 && next[x - 1] == v) uf.Union(p, p + w - 1);
        if (x + 1 < w && next[x + 1] == v) uf.Union(p, p + w + 1);
      }
    }
  }
}

}  // namespace

ImageI32 LabelFloodfillComponents(const ImageU8& floodfill) {
  const int w = floodfill.width(), h = floodfill.height();
  UnionFind uf(w * h);
  UnionPixels(floodfill, uf);
  ImageI32 labels(w, h, -1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (floodfill(x, y) != kFlooded) labels(x, y) = uf.Find(y * w + x);
    }
  }
  return labels;
}

void ZeroRuns::Build(const ImageU8& f) { BuildOf(f, 0, false); }

void ZeroRuns::BuildOf(const ImageU8& f, uint8_t value, bool eight_connected) {
  const int words = MaskWords(f.width());
  row_mask.resize(static_cast<size_t>(words) * f.height());
  for (int y = 0; y < f.height(); ++y) RowMask(f.row(y), f.width(), value, &row_mask[static_cast<size_t>(y) * words]);
  BuildFromMasks(row_mask.data(), words, f.height(), eight_connected);
}

void ZeroRuns::BuildFromMasks(const uint64_t* masks, int words, int height, bool eight_connected) {
  const int h = height;
  Clear();
  row_start.reserve(static_cast<size_t>(h) + 1);
  // A run starts at a pixel whose left neighbour is not one and ends at one whose right
  // neighbour is not one; starts and ends alternate along the row.
  for (int y = 0; y < h; ++y) {
    row_start.push_back(static_cast<int>(runs.size()));
    const uint64_t* mask = masks + static_cast<size_t>(y) * words;
    size_t open = runs.size();  // the first run without its end
    for (int k = 0; k < words; ++k) {
      const uint64_t z = mask[k];
      const uint64_t left = (z << 1) | (k > 0 ? mask[k - 1] >> 63 : 0);
      const uint64_t right = (z >> 1) | (k + 1 < words ? mask[k + 1] << 63 : 0);
      for (uint64_t starts = z & ~left; starts != 0; starts &= starts - 1) {
        runs.push_back({64 * k + LowestBit(starts), -1});
      }
      for (uint64_t ends = z & ~right; ends != 0; ends &= ends - 1) runs[open++].b = 64 * k + LowestBit(ends);
    }
  }
  row_start.push_back(static_cast<int>(runs.size()));
  // Runs of consecutive rows that share a column (4-connected), or that touch at a corner too
  // (8-connected: [a - 1, b + 1] meets the other run).
  const int reach = eight_connected ? 1 : 0;
  uf.Reset(static_cast<int>(runs.size()));
  for (int y = 0; y + 1 < h; ++y) {
    int k = row_start[y + 1];
    for (int i = row_start[y]; i < row_start[y + 1]; ++i) {
      while (k < row_start[y + 2] && runs[k].b < runs[i].a - reach) ++k;
      for (int m = k; m < row_start[y + 2] && runs[m].a <= runs[i].b + reach; ++m) uf.Union(i, m);
    }
  }
  // Roots once, so that lookups are array reads.
  root.resize(runs.size());
  for (size_t i = 0; i < runs.size(); ++i) root[i] = uf.Find(static_cast<int>(i));
}

void FloodFromBorder(ImageU8& f, ZeroRuns* enclosed) {
  const int w = f.width(), h = f.height();
  ZeroRuns local;
  // The runs of f, then (in place) only the enclosed ones: a run of the flooded image is a
  // whole run of the image (two 0-pixels side by side are one component), and so is its
  // component.
  ZeroRuns& zero = enclosed ? *enclosed : local;
  zero.Build(f);
  if (f.empty()) return;
  std::vector<uint8_t>& touches = zero.flags;  // by root
  touches.assign(zero.runs.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int i = zero.row_start[y]; i < zero.row_start[y + 1]; ++i) {
      const ZeroRuns::Run& r = zero.runs[i];
      if (y == 0 || y == h - 1 || r.a == 0 || r.b == w - 1) touches[zero.root[i]] = 1;
    }
  }
  int kept = 0;
  for (int y = 0; y < h; ++y) {
    uint8_t* row = f.row(y);
    const int first = zero.row_start[y], last = zero.row_start[y + 1];
    zero.row_start[y] = kept;
    for (int i = first; i < last; ++i) {
      const ZeroRuns::Run r = zero.runs[i];
      const int root = zero.root[i];
      if (touches[root]) {
        std::memset(row + r.a, kFlooded, static_cast<size_t>(r.b - r.a + 1));
        continue;
      }
      zero.runs[kept] = r;
      zero.root[kept] = root;
      ++kept;
    }
  }
  zero.row_start[h] = kept;
  zero.runs.resize(kept);
  zero.root.resize(kept);
}

namespace {

// The edge (255) and 0-pixels of a floodfill image as row masks (detector/row_bits.h), with
// what a pixel's rank needs: the number of edge pixels, and of 0-runs started, in the rows and
// words before each word. An edge pixel's index among the image's edge pixels in raster order,
// and the index of the 0-run that holds a 0-pixel in ZeroRuns' order, are then a prefix count
// and one popcount: no search, no cursor.
class FloodfillBits {
 public:
  void Build(const ImageU8& f) {
    words_ = MaskWords(f.width());
    height_ = f.height();
    // One row more, empty: the row below the last, which the pair scan reads as "no pixels".
    const size_t n = static_cast<size_t>(words_) * (height_ + 1);
    edge_.assign(n, 0);
    zero_.assign(n, 0);
    start_.assign(n, 0);
    edge_start_.assign(n, 0);
    edge_starts_before_.assign(n, 0);
    starts_before_.assign(n, 0);
    int edges = 0, starts = 0, edge_starts = 0;
    for (int y = 0; y < height_; ++y) {
      uint64_t* e = &edge_[Word(0, y)];
      uint64_t* z = &zero_[Word(0, y)];
      RowMasks(f.row(y), f.width(), kEdge, e, 0, z);
      for (int k = 0; k < words_; ++k) {
        const size_t i = Word(64 * k, y);
        start_[i] = z[k] & ~((z[k] << 1) | (k > 0 ? z[k - 1] >> 63 : 0));
        edge_start_[i] = e[k] & ~((e[k] << 1) | (k > 0 ? e[k - 1] >> 63 : 0));
        starts_before_[i] = starts;
        edge_starts_before_[i] = edge_starts;
        edges += PopCount(e[k]);
        starts += PopCount(start_[i]);
        edge_starts += PopCount(edge_start_[i]);
      }
    }
    edge_count_ = edges;
  }

  int Words() const { return words_; }
  int Height() const { return height_; }
  // Row y's masks, y in [0, height]; row `height` is empty. Rows are consecutive (Words() apart).
  const uint64_t* Edge(int y) const { return &edge_[Word(0, y)]; }
  const uint64_t* Zero(int y) const { return &zero_[Word(0, y)]; }
  int EdgeCount() const { return edge_count_; }
  // The index of the 0-run / edge run that holds the 0-pixel / edge pixel (x, y), in raster
  // order (ZeroRuns' order): the runs started at or before it, less one.
  int RunIndex(int x, int y) const {
    const size_t i = Word(x, y);
    return starts_before_[i] + PopCount(start_[i] & LowBits(x % 64 + 1)) - 1;
  }
  int EdgeRunIndex(int x, int y) const {
    const size_t i = Word(x, y);
    return edge_starts_before_[i] + PopCount(edge_start_[i] & LowBits(x % 64 + 1)) - 1;
  }

 private:
  size_t Word(int x, int y) const { return static_cast<size_t>(y) * words_ + x / 64; }
  int words_ = 0, height_ = 0;
  int edge_count_ = 0;
  // Masks: edge pixels, 0-pixels, starts of 0-runs and of edge runs.
  std::vector<uint64_t> edge_, zero_, start_, edge_start_;
  // Per word: the run starts in the rows and words before.
  std::vector<int> starts_before_, edge_starts_before_;
};

// EdgeSegmentationOptions::run_labelling: component ids of 0-pixels (4-connected) and of
// edge pixels (8-connected) from runs along rows, the same partition as
// LabelFloodfillComponents (tests/ring_preprocess_test.cc compares them). Union-finds over
// runs instead of pixels: a Canny curve's run along a row is one element however long, and
// the per-pixel unions of edge pixels were a tenth of a call on photographs.
class RunLabels {
 public:
  // `zero`: ZeroRuns of the image if the caller has them, else null. The runs come from the
  // masks of `bits` (the image's), which must outlive the lookups.
  void Build(const FloodfillBits& bits, const ZeroRuns* zero) {
    bits_ = &bits;
    if (!zero) own_zero_.BuildFromMasks(bits.Zero(0), bits.Words(), bits.Height(), /*eight_connected=*/false);
    zero_ = zero ? zero : &own_zero_;
    edge_runs_.BuildFromMasks(bits.Edge(0), bits.Words(), bits.Height(), /*eight_connected=*/true);
  }

  // Ids of the 0-pixel / edge pixel at (x, y) (which must be one).
  int ZeroId(int x, int y) const { return zero_->root[bits_->RunIndex(x, y)]; }
  int EdgeId(int x, int y) const { return edge_runs_.root[bits_->EdgeRunIndex(x, y)]; }

 private:
  const FloodfillBits* bits_ = nullptr;
  ZeroRuns own_zero_;
  const ZeroRuns* zero_ = nullptr;
  ZeroRuns edge_runs_;  // runs of edge pixels, 8-connected
};

// One (0-pixel, edge pixel) pair of SegmentEdges' scan, 16 bytes: the pixel (x, y), which of
// the four offsets its partner is at, its value, and the (raw) segment it belongs to; the point,
// edge pixel and g are derived again when the segments are gathered.
struct PairPoint {
  int raw;
  int x, y;
  uint8_t offset, value;
};

}  // namespace

struct SegmentScratch::Arrays {
  FloodfillBits bits;
  RunLabels labels;
  std::vector<PairPoint> pair_points;
  std::vector<int> raw_size, raw_slot, order;
};

SegmentScratch::SegmentScratch() : arrays_(std::make_unique<Arrays>()) {}
SegmentScratch::~SegmentScratch() = default;
SegmentScratch::SegmentScratch(SegmentScratch&&) noexcept = default;
SegmentScratch& SegmentScratch::operator=(SegmentScratch&&) noexcept = default;

std::vector<EdgeSegment> SegmentEdges(const ImageU8& f, const EdgeSegmentationOptions& options,
                                      EdgeSegmentationStats* stats) {
  return SegmentEdges(f, Eigen::Vector2i::Zero(), f.width(), f.height(), options, stats);
}

std::vector<EdgeSegment> SegmentEdges(const ImageU8& f, const Eigen::Vector2i& origin,
                                      int image_width, int image_height,
                                      const EdgeSegmentationOptions& options,
                                      EdgeSegmentationStats* stats, const ZeroRuns* enclosed_runs) {
  std::vector<EdgeSegment> segments;
  SegmentEdgesInto(f, origin, image_width, image_height, options, stats, enclosed_runs, nullptr, segments);
  return segments;
}

void SegmentEdgesInto(const ImageU8& f, const Eigen::Vector2i& origin, int image_width, int image_height,
                      const EdgeSegmentationOptions& options, EdgeSegmentationStats* stats,
                      const ZeroRuns* enclosed_runs, SegmentScratch* scratch,
                      std::vector<EdgeSegment>& segments) {
  RINGSIM_CHECK(options.Check());
  const int w = f.width(), h = f.height();
  if (f.empty()) {
    segments.clear();
    return;
  }
  auto start = std::chrono::steady_clock::now();
  // Component id of each non-flooded pixel: a union-find root, or with opencv_labelling the
  // label of cv::connectedComponents (4-connected on the 0-pixels, 8-connected on the
  // 255-pixels: the same partition, so the same segments in the same order).
  std::optional<UnionFind> uf;
  SegmentScratch local_scratch;
  SegmentScratch::Arrays& arrays = (scratch ? *scratch : local_scratch).arrays();
  FloodfillBits& bits = arrays.bits;
  bits.Build(f);
  const RunLabels* runs = nullptr;
  cv::Mat zero_labels, edge_labels;
  if (options.run_labelling) {
    if (enclosed_runs) RINGSIM_CHECK_EQ(enclosed_runs->row_start.size(), static_cast<size_t>(h) + 1);
    arrays.labels.Build(bits, enclosed_runs);
    runs = &arrays.labels;
  } else if (options.opencv_labelling) {
    const cv::Mat fm(h, w, CV_8UC1, const_cast<uint8_t*>(f.data()));
    cv::connectedComponents(fm == 0, zero_labels, 4, CV_32S);
    cv::connectedComponents(fm == kEdge, edge_labels, 8, CV_32S);
  } else {
    uf.emplace(w * h);
    UnionPixels(f, *uf);
  }
  auto root = [&](int x, int y, bool edge) -> int {
    if (runs) return edge ? runs->EdgeId(x, y) : runs->ZeroId(x, y);
    if (uf) return uf->Find(y * w + x);
    return edge ? edge_labels.at<int32_t>(y, x) : zero_labels.at<int32_t>(y, x);
  };
  if (stats) stats->union_find_ms = MsSince(start);

  start = std::chrono::steady_clock::now();
  // Every pair's point goes to a flat array first (with its segment's index); only the
  // segments with an acceptable number of points are gathered afterwards, by a stable counting
  // sort into one array: on text and dense clutter most segments are a few points, and growing
  // vectors for each cost more than the scan itself (digits.png: ~70 % of this step in malloc).
  std::vector<PairPoint>& pair_points = arrays.pair_points;
  pair_points.clear();
  int raw_count = 0;
  FlatKeyIndex index_of;
  static constexpr int kOffsets[4][2] = {{1, 0}, {0, 1}, {-1, 1}, {1, 1}};
  // The keys of the last few pairs: a curve's pixels pair with the regions on both of its
  // sides in turn, so one remembered key still sends most pairs to the hash map.
  constexpr int kRecentKeys = 4;
  uint64_t recent_key[kRecentKeys];
  int recent_index[kRecentKeys];
  std::fill(recent_key, recent_key + kRecentKeys, ~uint64_t{0});
  int recent_next = 0;
  // Room for three pairs an edge pixel (digits.png: 2.6; an edge pixel has eight neighbours),
  // so that the array rarely grows: copying it as it doubled was 5 % of digits.png. Pages
  // reserved and never written cost nothing.
  pair_points.reserve(3 * static_cast<size_t>(bits.EdgeCount()));
  // A pair is one 0-pixel and one edge pixel, (x, y) and (x, y) + kOffsets[oi] in some order.
  // For 64 pixels (x, y) at a time, pairs[oi] has bit x set when the pair at offset oi is one:
  // the row masks of rows y and y + 1, shifted by a column where the offset has one. Pixels
  // outside the image are in no mask, which is why the masks' bits past the width are 0.
  // The set bits are visited in raster order, each pixel's offsets in kOffsets' order: the
  // order of a scan of every pixel, so segments and their points come out the same.
  const int words = bits.Words();
  for (int y = 0; y < h; ++y) {
    const uint64_t* e0 = bits.Edge(y);
    const uint64_t* z0 = bits.Zero(y);
    const uint64_t* e1 = bits.Edge(y + 1);
    const uint64_t* z1 = bits.Zero(y + 1);
    for (int k = 0; k < words; ++k) {
      // Bit x of `from_right(m)` is bit x + 1 of m, of `from_left(m)` bit x - 1.
      auto from_right = [&](const uint64_t* m) { return (m[k] >> 1) | (k + 1 < words ? m[k + 1] << 63 : 0); };
      auto from_left = [&](const uint64_t* m) { return (m[k] << 1) | (k > 0 ? m[k - 1] >> 63 : 0); };
      const uint64_t pairs[4] = {
          (e0[k] & from_right(z0)) | (z0[k] & from_right(e0)),  // (1, 0)
          (e0[k] & z1[k]) | (z0[k] & e1[k]),                    // (0, 1)
          (e0[k] & from_left(z1)) | (z0[k] & from_left(e1)),    // (-1, 1)
          (e0[k] & from_right(z1)) | (z0[k] & from_right(e1)),  // (1, 1)
      };
      for (uint64_t any = pairs[0] | pairs[1] | pairs[2] | pairs[3]; any != 0; any &= any - 1) {
        const int bit = LowestBit(any);
        const int x = 64 * k + bit;
        const bool edge_first = (e0[k] >> bit) & 1;
        for (int oi = 0; oi < 4; ++oi) {
          if (!((pairs[oi] >> bit) & 1)) continue;
          const int xn = x + kOffsets[oi][0], yn = y + kOffsets[oi][1];
          const int zero_root = edge_first ? root(xn, yn, false) : root(x, y, false);
          const int edge_root = edge_first ? root(x, y, true) : root(xn, yn, true);
          const uint64_t key = (static_cast<uint64_t>(zero_root) << 32) |
                               static_cast<uint32_t>(edge_root);
          int index = -1;
          for (int r = 0; r < kRecentKeys; ++r) {
            if (recent_key[r] == key) index = recent_index[r];
          }
          if (index < 0) {
            index = index_of.FindOrInsert(key, raw_count);
            if (index == raw_count) ++raw_count;
            recent_key[recent_next] = key;
            recent_index[recent_next] = index;
            recent_next = (recent_next + 1) % kRecentKeys;
          }
          pair_points.push_back({index, x, y, static_cast<uint8_t>(oi), edge_first ? kEdge : uint8_t{0}});
        }
      }
    }
  }
  if (stats) stats->segments = raw_count;

  const size_t max_points =
      static_cast<size_t>(options.max_points_ratio * 2.0 *
                          (static_cast<double>(image_width) + image_height));
  // Segments outside [min_points, max_points) are counted here and never gathered; the others
  // get consecutive slots of `order` (indices into pair_points: 4 bytes a point, where the
  // derived point, pixel and g are 24, and writing fresh pages is most of this step's cost),
  // in segment order, each in scan order: a stable counting sort.
  struct SegmentPoint {
    Eigen::Vector2i point;       // doubled midpoint (X, Y)
    Eigen::Vector2i edge_pixel;  // the 255-pixel of the pair
    Eigen::Vector2i g;           // (g_x, g_y) of eq. 3 before the clamp, / 255
  };
  auto segment_point = [&](const PairPoint& p) {
    const auto& o = kOffsets[p.offset];
    const int xn = p.x + o[0], yn = p.y + o[1];
    const int sign = p.value == 0 ? 1 : -1;  // eq. 3 / 255: (neighbour - pixel) / 255
    return SegmentPoint{
        Eigen::Vector2i(2 * (p.x + origin.x()) + o[0], 2 * (p.y + origin.y()) + o[1]),
        Eigen::Vector2i((p.value == 0 ? xn : p.x) + origin.x(), (p.value == 0 ? yn : p.y) + origin.y()),
        Eigen::Vector2i(o[0] * sign, o[1] * sign)};
  };
  std::vector<int>& raw_size = arrays.raw_size;
  raw_size.assign(raw_count, 0);
  for (const PairPoint& p : pair_points) ++raw_size[p.raw];
  std::vector<int>& raw_slot = arrays.raw_slot;  // write position of each kept segment's next point
  raw_slot.assign(raw_count, -1);
  std::vector<std::pair<int, int>> kept;     // [begin, end) in `order`
  int total = 0;
  for (int r = 0; r < raw_count; ++r) {
    if (raw_size[r] < options.min_points) {
      if (stats) ++stats->rejected_too_few;
      continue;
    }
    if (static_cast<size_t>(raw_size[r]) >= max_points) {
      if (stats) ++stats->rejected_too_many;
      continue;
    }
    raw_slot[r] = total;
    kept.emplace_back(total, total + raw_size[r]);
    total += raw_size[r];
  }
  std::vector<int>& order = arrays.order;  // every slot is written below
  if (order.size() < static_cast<size_t>(total)) order.resize(static_cast<size_t>(total));
  for (size_t i = 0; i < pair_points.size(); ++i) {
    const int slot = raw_slot[pair_points[i].raw];
    if (slot < 0) continue;
    order[slot] = static_cast<int>(i);
    ++raw_slot[pair_points[i].raw];
  }
  size_t accepted = 0;  // segments[0, accepted) are this call's
  // Parts of split segments are screened after all the others (not split again), in the
  // order they were split.
  std::vector<std::vector<SegmentPoint>> split_parts;
  // One segment's points: n of them, the k-th is point_at(k).
  auto screen = [&](size_t n, const auto& point_at, bool may_split) {
    if (static_cast<int>(n) < options.min_points) {
      if (stats) ++stats->rejected_too_few;
      return;
    }
    if (n >= max_points) {
      if (stats) ++stats->rejected_too_many;
      return;
    }
    int x_min = point_at(0).point.x(), x_max = x_min, y_min = point_at(0).point.y(), y_max = y_min;
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector2i q = point_at(k).point;
      x_min = std::min(x_min, q.x());
      x_max = std::max(x_max, q.x());
      y_min = std::min(y_min, q.y());
      y_max = std::max(y_max, q.y());
    }
    const double cx = 0.5 * (x_max + x_min) + options.centre_offset_x;
    const double cy = 0.5 * (y_max + y_min) + options.centre_offset_y;
    auto positive_term = [&](const SegmentPoint& p) {
      return (p.point.x() - cx) * p.g.x() + (p.point.y() - cy) * p.g.y() > 0;
    };
    if (options.split_two_sided && may_split) {
      // Both sides of one curve (see EdgeSegmentationOptions::split_two_sided): split by the
      // sign of each point's unclamped G term.
      size_t positive = 0;
      for (size_t k = 0; k < n; ++k) positive += positive_term(point_at(k));
      const size_t minority = std::min(positive, n - positive);
      if (minority >= options.split_min_fraction * n && static_cast<int>(minority) >= options.min_points) {
        std::vector<SegmentPoint> parts[2];
        parts[0].reserve(positive);
        parts[1].reserve(n - positive);
        for (size_t k = 0; k < n; ++k) parts[positive_term(point_at(k)) ? 0 : 1].push_back(point_at(k));
        if (stats) ++stats->split_two_sided;
        split_parts.push_back(std::move(parts[0]));
        split_parts.push_back(std::move(parts[1]));
        return;
      }
    }
    // Continuity: a point in each of the eight sectors [45 k, 45 k + width) deg.
    unsigned sectors = 0;
    double g = 0;
    for (size_t k = 0; k < n; ++k) {
      const SegmentPoint pk = point_at(k);
      const double dx = pk.point.x() - cx, dy = pk.point.y() - cy;
      double gx = pk.g.x(), gy = pk.g.y();
      if (options.clamp_negative_gradient) {
        gx = std::max(0.0, gx);
        gy = std::max(0.0, gy);
      }
      g += 255.0 * (dx * gx + dy * gy);
      if (options.sector_width_deg >= 45) {
        // Sectors cover the circle: the octant of (dx, dy) without atan2 (boundaries go to
        // the sector that starts there, as [45 k, 45 k + 45) does).
        int octant;
        if (dy >= 0) {
          octant = dx > 0 ? (dy < dx ? 0 : 1) : (dy > -dx ? 2 : 3);
          if (dy == 0) octant = dx < 0 ? 4 : 0;  // atan2(0, -1) = 180 deg
        } else {
          octant = dx < 0 ? (-dy < -dx ? 4 : 5) : (-dy > dx ? 6 : 7);
        }
        sectors |= 1u << octant;
        continue;
      }
      double theta_deg = std::atan2(dy, dx) * (180.0 / M_PI);
      if (theta_deg < 0) theta_deg += 360.0;
      const int sector = static_cast<int>(theta_deg / 45.0) & 7;
      if (theta_deg - 45.0 * std::floor(theta_deg / 45.0) < options.sector_width_deg) {
        sectors |= 1u << sector;
      }
    }
    if (sectors != 0xFFu) {
      if (stats) ++stats->rejected_discontinuous;
      return;
    }
    // The next slot of `segments`, whose vectors keep their storage from an earlier call.
    if (accepted == segments.size()) segments.emplace_back();
    EdgeSegment& segment = segments[accepted++];
    segment.doubled_points.resize(n);
    segment.edge_pixels.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const SegmentPoint pk = point_at(k);
      segment.doubled_points[k] = pk.point;
      segment.edge_pixels[k] = pk.edge_pixel;
    }
    segment.g = g;
    segment.centre_doubled = Eigen::Vector2d(cx, cy);
  };
  for (const std::pair<int, int>& span : kept) {
    const int* first = order.data() + span.first;
    screen(static_cast<size_t>(span.second - span.first),
           [&](size_t k) { return segment_point(pair_points[first[k]]); }, true);
  }
  for (const auto& part : split_parts) {
    screen(part.size(), [&](size_t k) { return part[k]; }, false);
  }
  segments.resize(accepted);
  if (stats) {
    stats->accepted = static_cast<int>(segments.size());
    stats->cluster_ms = MsSince(start);
  }
}

}  // namespace ringsim
