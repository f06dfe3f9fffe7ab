#include "core/image_header.h"

#include <algorithm>
#include <cstring>

#include "core/error.h"

namespace ringsim {
namespace {

uint32_t Be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
uint16_t Be16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

bool IsStartOfFrame(uint8_t marker) {
  // SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC).
  return marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
}

}  // namespace

void ImageLimits::CheckInto(OptionCheck* c) const {
  c->AtLeast("max_pixels", max_pixels, int64_t{1});
  c->AtLeast("max_side_px", max_side_px, int64_t{1});
}

ImageHeader ReadImageHeader(const uint8_t* data, size_t size, const std::string& name) {
  ImageHeader h;
  static const uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (size >= 8 && std::memcmp(data, kPngSignature, 8) == 0) {
    h.format = ImageFormat::kPng;
    // The IHDR chunk comes first: length (13), "IHDR", width, height.
    if (size < 8 + 8 + 13 || std::memcmp(data + 12, "IHDR", 4) != 0) {
      throw Error(name, "", "malformed PNG: no IHDR chunk at the start");
    }
    h.width = Be32(data + 16);
    h.height = Be32(data + 20);
    if (h.width == 0 || h.height == 0 || h.width > 0x7FFFFFFF || h.height > 0x7FFFFFFF) {
      throw Error(name, "", "malformed PNG: IHDR states " + std::to_string(h.width) + "x" +
                                std::to_string(h.height) + " pixels");
    }
    return h;
  }
  if (size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF) {
    h.format = ImageFormat::kJpeg;
    // Walk the marker segments to the first start-of-frame.
    size_t pos = 2;
    while (pos + 4 <= size) {
      if (data[pos] != 0xFF) throw Error(name, "", "malformed JPEG: expected a marker at byte " + std::to_string(pos));
      const uint8_t marker = data[pos + 1];
      if (marker == 0xFF) {  // fill byte
        ++pos;
        continue;
      }
      if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
        pos += 2;
        continue;
      }
      if (marker == 0xD9 || marker == 0xDA) break;  // end of image or scan before any frame
      const size_t length = Be16(data + pos + 2);
      if (length < 2) throw Error(name, "", "malformed JPEG: segment length < 2");
      if (IsStartOfFrame(marker)) {
        if (pos + 2 + length > size || length < 7) {
          throw Error(name, "", "malformed JPEG: start-of-frame segment cut short");
        }
        h.height = Be16(data + pos + 5);
        h.width = Be16(data + pos + 7);
        h.arithmetic = marker >= 0xC9;
        if (h.width == 0 || h.height == 0) {
          throw Error(name, "", "unsupported JPEG: zero width or height in the frame header");
        }
        return h;
      }
      pos += 2 + length;
    }
    throw Error(name, "", "malformed JPEG: no frame header (file truncated?)");
  }
  return h;
}

namespace {

// Walks a PNG's chunks to IEND, so a cut file is refused here rather than by libpng, which
// prints its own line on stderr before ours.
void CheckPngBytes(const ImageHeader& header, const uint8_t* data, size_t size, const std::string& dims,
                   const std::string& name) {
  size_t pos = 8;
  bool has_data = false;
  uint64_t idat_bytes = 0;
  for (;;) {
    if (pos + 12 > size) throw Error(name, "", "truncated PNG: no IEND chunk");
    const size_t length = Be32(data + pos);
    if (length > size - pos - 12) throw Error(name, "", "truncated PNG: a chunk runs past the end of the file");
    if (std::memcmp(data + pos + 4, "IDAT", 4) == 0) {
      has_data = true;
      idat_bytes += length;
    }
    if (std::memcmp(data + pos + 4, "IEND", 4) == 0) break;
    pos += 12 + length;
  }
  if (!has_data) throw Error(name, "", "malformed PNG: no image data (IDAT)");
  // Deflate codes at most 258 bytes in one 1-bit code of a fixed block, so no zlib stream
  // inflates more than 1032-fold (zlib's FAQ; the code 0 + distance 0 of ~ 2 bits each gives
  // the bound). A PNG whose IDAT is smaller than its rows / 1032 cannot hold them: refused
  // here, before the decoder allocates for them (a 69-byte PNG claimed 16384^2 RGBA16).
  // The smallest row is 1 filter byte + width bits of a 1-bit grey image.
  const uint64_t min_raw = static_cast<uint64_t>(header.height) * (1 + (static_cast<uint64_t>(header.width) + 7) / 8);
  if (idat_bytes * 1032 + 64 < min_raw) {
    throw Error(name, "", "truncated PNG: " + std::to_string(idat_bytes) + " bytes of image data cannot hold " +
                              dims + " pixels");
  }
}

void CheckJpegBytes(const ImageHeader& header, const uint8_t* data, size_t size, const std::string& dims,
                    const std::string& name) {
  // In entropy-coded data 0xFF is followed by 0x00 (stuffing) or a restart marker, so an
  // FF D9 after the first start-of-scan is the end-of-image marker.
  const uint8_t kSos[2] = {0xFF, 0xDA};
  const uint8_t* end = data + size;
  const uint8_t* sos = std::search(data, end, kSos, kSos + 2);
  const uint8_t kEoi[2] = {0xFF, 0xD9};
  const uint8_t* eoi = sos == end ? end : std::search(sos, end, kEoi, kEoi + 2);
  if (eoi == end) {
    throw Error(name, "", "truncated JPEG: no end-of-image marker after the image data");
  }
  // Huffman coding spends at least one bit on each 8 x 8 block of the luma (its DC
  // difference and end-of-block together take at least two), so Huffman-coded data shorter
  // than blocks / 8 bytes is a cut file with an end marker appended (libjpeg would decode
  // it with grey fill), refused before anything is allocated for its pixels. Arithmetic
  // coding can spend less, and is left to the decoder's own checks.
  const uint64_t blocks = static_cast<uint64_t>((header.width + 7) / 8) * static_cast<uint64_t>((header.height + 7) / 8);
  const uint64_t scan_bytes = static_cast<uint64_t>(end - sos);
  if (!header.arithmetic && scan_bytes * 8 < blocks) {
    throw Error(name, "", "truncated JPEG: " + std::to_string(scan_bytes) + " bytes of image data cannot hold " +
                              dims + " pixels");
  }
}

}  // namespace

void CheckImageBytes(const ImageHeader& header, const uint8_t* data, size_t size,
                     const ImageLimits& limits, const std::string& name) {
  if (header.format == ImageFormat::kUnknown) throw Error(name, "", "not a PNG or JPEG image");
  const std::string dims = std::to_string(header.width) + "x" + std::to_string(header.height);
  if (header.width > limits.max_side_px || header.height > limits.max_side_px ||
      header.width * header.height > limits.max_pixels) {  // both <= 2^31: no overflow
    throw Error(name, "", "image is " + dims + " pixels, above the limit of " +
                              std::to_string(limits.max_side_px) + " per side and " +
                              std::to_string(limits.max_pixels) + " pixels in all");
  }
  if (header.format == ImageFormat::kPng) CheckPngBytes(header, data, size, dims, name);
  if (header.format == ImageFormat::kJpeg) CheckJpegBytes(header, data, size, dims, name);
}

}  // namespace ringsim
