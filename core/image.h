// A single-channel image with row-major storage.
//
// Pixel convention (DESIGN §2): the centre of pixel (x, y) sits at integer coordinates
// (x, y); pixel (0, 0) covers [-0.5, 0.5]^2. x runs right (columns), y runs down (rows).
#pragma once

#include <cstdint>
#include <vector>

#include "core/error.h"

namespace ringsim {

template <typename T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, T fill = T())
      : width_(width), height_(height),
        data_(static_cast<size_t>(width) * static_cast<size_t>(height), fill) {
    RINGSIM_CHECK_GE(width, 0);
    RINGSIM_CHECK_GE(height, 0);
  }

  // Makes the image width x height for a caller that writes every pixel next: the storage is
  // kept when it is large enough (pixel values are then unspecified), so a buffer reused from
  // call to call is not paged in again (RingScratch, detector/ring_edges.h).
  void Reshape(int width, int height) {
    RINGSIM_CHECK_GE(width, 0);
    RINGSIM_CHECK_GE(height, 0);
    width_ = width;
    height_ = height;
    data_.resize(static_cast<size_t>(width) * static_cast<size_t>(height));
  }

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return data_.empty(); }
  size_t size() const { return data_.size(); }

  bool Contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }

  T& operator()(int x, int y) { return data_[Index(x, y)]; }
  const T& operator()(int x, int y) const { return data_[Index(x, y)]; }

  T* row(int y) { return data_.data() + static_cast<size_t>(y) * width_; }
  const T* row(int y) const { return data_.data() + static_cast<size_t>(y) * width_; }
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  std::vector<T>& pixels() { return data_; }
  const std::vector<T>& pixels() const { return data_; }

 private:
  size_t Index(int x, int y) const {
    return static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x);
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<T> data_;
};

using ImageU8 = Image<uint8_t>;
using ImageU16 = Image<uint16_t>;
using ImageF = Image<float>;
using ImageI32 = Image<int32_t>;

// 16-bit grey to 8-bit as ringsim reads 16-bit PNGs everywhere: v / 257 rounded, so 0 and
// 65535 map to 0 and 255 (the in-memory sweep and the dataset reader must agree to the bit).
inline ImageU8 Grey16To8(const ImageU16& grey16) {
  ImageU8 out(grey16.width(), grey16.height());
  for (size_t i = 0; i < grey16.size(); ++i) {
    out.data()[i] = static_cast<uint8_t>((grey16.data()[i] + 128) / 257);
  }
  return out;
}

}  // namespace ringsim
