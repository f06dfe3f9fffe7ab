// Grey PNG and JPEG decoding, and grey JPEG encoding, with libpng and libjpeg directly.
// The ringsim binary does not link OpenCV's imgcodecs: it brings most of the binary's shared
// libraries (GDAL, GDCM, HEIF, Poppler ...) and most of each process's start-up time in the
// dynamic loader (docs/decisions.md, start-up). These functions give the
// pixels cv::imdecode / cv::imencode gave (tests/image_codec_test.cc compares them), with
// the libraries' messages turned into one Error line and nothing printed on stderr.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/image_header.h"

namespace ringsim {

// A decoded grey image: 8-bit in grey8, or 16-bit in grey16 (bit_depth 16).
struct DecodedGrey {
  int bit_depth = 8;
  ImageU8 grey8;
  ImageU16 grey16;
};

// Decodes a PNG or JPEG whose header (ReadImageHeader) is `header` to grey: colour by
// OpenCV's grey weights (cv::cvtColor RGB2GRAY for PNG, libjpeg's luminance for JPEG, CMYK
// as OpenCV converts it), palettes expanded, alpha dropped, no EXIF rotation. A 16-bit PNG
// stays 16-bit when `keep_16bit` (cv::IMREAD_ANYDEPTH), else it keeps its high bytes (what
// cv::imread(IMREAD_GRAYSCALE) does). Throws Error(name, "", "cannot decode ...") on corrupt
// data. The caller checks sizes against limits first (CheckImageBytes).
DecodedGrey DecodeGreyPngOrJpeg(const uint8_t* data, size_t size, const ImageHeader& header,
                                const std::string& name, bool keep_16bit);

// Baseline JPEG of a grey image at IJG `quality` in [1, 100]: the bytes of
// cv::imencode(".jpg", image, {IMWRITE_JPEG_QUALITY, quality}).
std::vector<uint8_t> EncodeGreyJpeg(const ImageU8& image, int quality);

// The JPEG in `data` decoded to 8-bit grey (cv::imdecode(IMREAD_GRAYSCALE)).
ImageU8 DecodeGreyJpeg(const uint8_t* data, size_t size, const std::string& name);

}  // namespace ringsim
