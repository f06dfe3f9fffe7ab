// The size of a PNG or JPEG image read from its header, before anything is decoded, so an
// image that claims 100000 x 100000 pixels is refused with one line instead of reaching a
// decoder's assertion or bad_alloc, and a truncated JPEG is refused instead of
// being decoded with a grey-filled bottom.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "core/option_check.h"

namespace ringsim {

enum class ImageFormat { kUnknown, kPng, kJpeg };

struct ImageHeader {
  ImageFormat format = ImageFormat::kUnknown;
  int64_t width = 0;   // px, as the header states it
  int64_t height = 0;  // px
  bool arithmetic = false;  // JPEG: arithmetic-coded (SOF9..SOF15), not Huffman
};

// Limits on what a decoder may be asked to allocate.
struct ImageLimits {
  // Largest width * height accepted (default 2^26 = 67 Mpx, 8192^2, the largest frame a scene
  // renders by default, render.max_pixels; a detector on a 16384^2 image took 3 GB). Range >= 1.
  int64_t max_pixels = int64_t{1} << 26;
  // Largest width or height accepted, px (default 65536, the camera limit). Range >= 1.
  int64_t max_side_px = int64_t{1} << 16;
  void CheckInto(OptionCheck* c) const;  // ThrowIfInvalid: limits may come from a scene file
};

// The format and size stated by the first bytes of `data`; format kUnknown when it is
// neither a PNG nor a JPEG, and throws Error(name, "", ...) for a PNG or JPEG whose header
// is cut short or malformed.
ImageHeader ReadImageHeader(const uint8_t* data, size_t size, const std::string& name);

// Throws Error(name, "", ...) unless `header` is a PNG or JPEG within `limits`, and, for a
// JPEG, unless `data` holds an end-of-image marker after its first scan (a truncated JPEG
// lacks it; libjpeg would decode it with grey fill and only warn).
void CheckImageBytes(const ImageHeader& header, const uint8_t* data, size_t size,
                     const ImageLimits& limits, const std::string& name);

}  // namespace ringsim
