#pragma once

// Canny edges from given 3x3 Sobel derivatives with the L1 magnitude |dx| + |dy|: the edge map
// that cv::Canny(dx, dy, edges, low, high, false) gives (OpenCV 4.6), pixel for pixel
// (tests/canny_test.cc compares them on random images and photographs).
//
// Written by hand for one reason: cv::Canny allocates its (w + 2) x (h + 2) state map and its
// stack on every call, and the ring detector runs it once per frame, so those fresh pages are
// faulted in every time (docs/decisions.md, "Ring detector front half"); here the map,
// magnitude rows and stack live in CannyScratch, which the ring detector keeps between calls. The algorithm is OpenCV's: non-maximum
// suppression along the gradient direction quantised by tan 22.5 deg in 15-bit fixed point,
// then hysteresis from the pixels above `high` through 8-connected pixels above `low`.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/image.h"

namespace ringsim {

struct CannyScratch {  // storage only; contents unspecified between calls
  std::vector<int> magnitude;  // three rows of w + 2
  std::vector<uint8_t> map;    // (w + 2) x (h + 2): 0 weak candidate, 1 not an edge, 2 edge
  std::vector<uint8_t> flags;  // one row of candidate flags
  std::vector<uint64_t> mask;  // and their row mask
  std::vector<int> stack;      // map indices of edges whose neighbours are still to be seen
};

// Edges (255, else 0) of the w x h image whose derivatives are dx and dy (row strides in
// elements). `edges` is reshaped to w x h. Thresholds as cv::Canny's: a pixel is a candidate
// when its magnitude m > floor(low), an edge seed when m > floor(high).
void CannyFromSobel(const int16_t* dx, size_t dx_stride, const int16_t* dy, size_t dy_stride, int width,
                    int height, double low, double high, ImageU8& edges, CannyScratch* scratch = nullptr);

}  // namespace ringsim
