#include "detector/canny.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "detector/row_bits.h"

namespace ringsim {
namespace {

// tan(22.5 deg) in 15-bit fixed point, rounded: OpenCV's TG22 and CANNY_SHIFT.
constexpr int kShift = 15;
constexpr int kTan22 = 13573;

constexpr uint8_t kWeak = 0, kNotEdge = 1, kEdgeSeen = 2;

// Row y's L1 magnitudes |dx| + |dy| into m[1, w] (m[0] and m[w + 1] stay 0: outside the image).
void FillMagnitudeRow(const int16_t* dx, size_t dx_stride, const int16_t* dy, size_t dy_stride, int w, int y,
                      int* m) {
  const int16_t* gx = dx + static_cast<size_t>(y) * dx_stride;
  const int16_t* gy = dy + static_cast<size_t>(y) * dy_stride;
  for (int x = 0; x < w; ++x) m[x + 1] = std::abs(static_cast<int>(gx[x])) + std::abs(static_cast<int>(gy[x]));
}

// Non-maximum suppression of one row: each candidate (m > low) that is a maximum along its
// gradient direction, quantised by tan 22.5 deg, becomes a weak candidate of the map, or an
// edge seen (pushed on the stack) when m > high. prev, cur, next: the magnitude rows y - 1,
// y, y + 1 (index x + 1); map_row: row y of the map (index x + 1), at map_index in the map.
void SuppressNonMaximaInRow(const int16_t* gx, const int16_t* gy, const int* prev, const int* cur,
                            const int* next, int w, int low, int high, uint8_t* map_row, size_t map_index,
                            CannyScratch& s) {
  // Candidates as a row mask: most pixels of a photograph are none.
  for (int x = 0; x < w; ++x) s.flags[x] = cur[x + 1] > low ? 1 : 0;
  RowMask(s.flags.data(), w, 1, s.mask.data());
  ForEachSetBit(s.mask.data(), MaskWords(w), [&](int x) {
    const int m = cur[x + 1];
    const int xs = gx[x], ys = gy[x];
    const int ax = std::abs(xs);
    const int ay = std::abs(ys) << kShift;
    const int tg22x = ax * kTan22;
    bool maximum;
    if (ay < tg22x) {  // gradient within 22.5 deg of horizontal
      maximum = m > cur[x] && m >= cur[x + 2];
    } else {
      const int64_t tg67x = tg22x + (int64_t{ax} << (kShift + 1));
      if (ay > tg67x) {  // within 22.5 deg of vertical
        maximum = m > prev[x + 1] && m >= next[x + 1];
      } else {  // diagonal: the two neighbours along the gradient's diagonal
        const int d = (xs ^ ys) < 0 ? -1 : 1;
        maximum = m > prev[x + 1 - d] && m > next[x + 1 + d];
      }
    }
    if (!maximum) return;
    if (m > high) {
      map_row[x + 1] = kEdgeSeen;
      s.stack.push_back(static_cast<int>(map_index + x + 1));
    } else {
      map_row[x + 1] = kWeak;
    }
  });
}

// Hysteresis: every weak candidate 8-connected to an edge on the stack becomes one. The map's
// border is "not an edge", so the search never leaves the image.
void Hysteresis(uint8_t* map, size_t map_stride, std::vector<int>& stack) {
  const int st = static_cast<int>(map_stride);
  const int neighbours[8] = {-1, 1, -st - 1, -st, -st + 1, st - 1, st, st + 1};
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int n : neighbours) {
      if (map[i + n] == kWeak) {
        map[i + n] = kEdgeSeen;
        stack.push_back(i + n);
      }
    }
  }
}

}  // namespace

void CannyFromSobel(const int16_t* dx, size_t dx_stride, const int16_t* dy, size_t dy_stride, int width,
                    int height, double low_threshold, double high_threshold, ImageU8& edges,
                    CannyScratch* scratch) {
  RINGSIM_CHECK_GE(width, 0);
  RINGSIM_CHECK_GE(height, 0);
  edges.Reshape(width, height);
  if (width == 0 || height == 0) return;
  CannyScratch local;
  CannyScratch& s = scratch ? *scratch : local;
  const int low = static_cast<int>(std::floor(low_threshold));
  const int high = static_cast<int>(std::floor(high_threshold));
  const int w = width, h = height;
  const size_t map_stride = static_cast<size_t>(w) + 2;
  s.map.resize(map_stride * (static_cast<size_t>(h) + 2));
  s.magnitude.assign(3 * map_stride, 0);
  s.flags.resize(static_cast<size_t>(w));
  s.mask.resize(static_cast<size_t>(MaskWords(w)));
  s.stack.clear();
  uint8_t* map = s.map.data();
  std::memset(map, kNotEdge, map_stride);
  std::memset(map + (static_cast<size_t>(h) + 1) * map_stride, kNotEdge, map_stride);

  // Magnitude rows y - 1, y, y + 1 (index x + 1; 0 outside the image), rotated as y advances.
  int* rows[3] = {s.magnitude.data(), s.magnitude.data() + map_stride, s.magnitude.data() + 2 * map_stride};
  FillMagnitudeRow(dx, dx_stride, dy, dy_stride, w, 0, rows[1]);
  if (h > 1) FillMagnitudeRow(dx, dx_stride, dy, dy_stride, w, 1, rows[2]);
  for (int y = 0; y < h; ++y) {
    const size_t map_index = (static_cast<size_t>(y) + 1) * map_stride;
    std::memset(map + map_index, kNotEdge, map_stride);
    SuppressNonMaximaInRow(dx + static_cast<size_t>(y) * dx_stride, dy + static_cast<size_t>(y) * dy_stride,
                           rows[0], rows[1], rows[2], w, low, high, map + map_index, map_index, s);
    std::rotate(rows, rows + 1, rows + 3);
    if (y + 2 < h) {
      FillMagnitudeRow(dx, dx_stride, dy, dy_stride, w, y + 2, rows[2]);
    } else {
      std::fill(rows[2], rows[2] + map_stride, 0);
    }
  }
  Hysteresis(map, map_stride, s.stack);
  for (int y = 0; y < h; ++y) {
    const uint8_t* map_row = map + (static_cast<size_t>(y) + 1) * map_stride + 1;
    uint8_t* out = edges.row(y);
    for (int x = 0; x < w; ++x) out[x] = static_cast<uint8_t>(-(map_row[x] >> 1));  // 2 -> 255
  }
}

}  // namespace ringsim
