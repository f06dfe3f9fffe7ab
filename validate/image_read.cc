#include "validate/image_read.h"

#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"

namespace ringsim {
namespace {

ImageHeader CheckBytes(const std::string& bytes, const std::string& name, const ImageLimits& limits) {
  limits.Check();
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  const ImageHeader header = ReadImageHeader(data, bytes.size(), name);
  CheckImageBytes(header, data, bytes.size(), limits, name);
  return header;
}

// PNG through libpng with our own error handlers: OpenCV's decoder leaves libpng's default
// ones, which print "libpng error: ..." on stderr before our line (issue 16, item 8).
struct PngReadState {
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t pos = 0;
  std::string error;
};

void PngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngReadState*>(png_get_error_ptr(png));
  state->error = message;
  png_longjmp(png, 1);
}

void PngWarning(png_structp, png_const_charp) {}  // e.g. a bad CRC in an ancillary chunk

void PngRead(png_structp png, png_bytep out, png_size_t length) {
  auto* state = static_cast<PngReadState*>(png_get_io_ptr(png));
  if (length > state->size - state->pos) png_error(png, "read past the end of the file");
  std::memcpy(out, state->data + state->pos, length);
  state->pos += length;
}

// 8-bit grey, or 16-bit grey in `grey16`; colour goes to grey by OpenCV's weights, as
// cv::imread(IMREAD_GRAYSCALE) did.
ImageU8 DecodePng(const std::string& bytes, const ImageHeader& header, const std::string& name) {
  PngReadState state;
  state.data = reinterpret_cast<const uint8_t*>(bytes.data());
  state.size = bytes.size();
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, &PngError, &PngWarning);
  if (!png) throw Error(name, "", "cannot start the PNG decoder");
  png_infop info = png_create_info_struct(png);
  cv::Mat decoded;  // declared before setjmp: no object with a destructor is created after it
  std::vector<png_bytep> rows;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    throw Error(name, "", "cannot decode the PNG: " + (state.error.empty() ? std::string("unknown error") : state.error));
  }
  png_set_read_fn(png, &state, &PngRead);
  png_set_user_limits(png, static_cast<png_uint_32>(header.width), static_cast<png_uint_32>(header.height));
  png_read_info(png, info);
  const int bit_depth = png_get_bit_depth(png, info);
  const int colour = png_get_color_type(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  png_set_strip_alpha(png);
  if (bit_depth == 16) png_set_swap(png);  // host order (little-endian x86)
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int depth = png_get_bit_depth(png, info);
  if ((channels != 1 && channels != 3) || (depth != 8 && depth != 16)) {
    png_error(png, "unsupported pixel layout");
  }
  decoded.create(static_cast<int>(header.height), static_cast<int>(header.width),
                 CV_MAKETYPE(depth == 16 ? CV_16U : CV_8U, channels));
  if (png_get_rowbytes(png, info) != decoded.step[0]) png_error(png, "unexpected row size");
  rows.resize(decoded.rows);
  for (int y = 0; y < decoded.rows; ++y) rows[y] = decoded.ptr<png_byte>(y);
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  if (channels == 3) cv::cvtColor(decoded, decoded, cv::COLOR_RGB2GRAY);
  if (decoded.depth() == CV_16U) {
    ImageU16 grey16(decoded.cols, decoded.rows);
    for (int y = 0; y < decoded.rows; ++y) {
      std::copy(decoded.ptr<uint16_t>(y), decoded.ptr<uint16_t>(y) + decoded.cols, grey16.row(y));
    }
    return Grey16To8(grey16);
  }
  ImageU8 image(decoded.cols, decoded.rows);
  for (int y = 0; y < decoded.rows; ++y) {
    std::copy(decoded.ptr<uint8_t>(y), decoded.ptr<uint8_t>(y) + decoded.cols, image.row(y));
  }
  return image;
}

}  // namespace

ImageHeader CheckImageFile(const std::string& path, const ImageLimits& limits) {
  if (!FileExists(path)) throw Error(path, "", "image file not found");
  return CheckBytes(ReadFileBytes(path), path, limits);
}

void CheckImageSize(const ImageHeader& header, int width, int height, const std::string& path,
                    const std::string& camera) {
  if (header.width != width || header.height != height) {
    throw Error(path, "", "image is " + std::to_string(header.width) + "x" + std::to_string(header.height) +
                              " but the camera (" + camera + ") is " + std::to_string(width) + "x" +
                              std::to_string(height));
  }
}

ImageU8 DecodeGreyImage(const std::string& bytes, const std::string& name, const ImageLimits& limits) {
  const ImageHeader header = CheckBytes(bytes, name, limits);
  if (header.format == ImageFormat::kPng) return DecodePng(bytes, header, name);
  // Any depth: a 16-bit frame goes to 8 bits by Grey16To8, as the sweep converts it
  // (OpenCV's own 16-to-8 is a shift, 1 DN off for ~half the values).
  const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat grey;
  try {
    grey = cv::imdecode(raw, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception& e) {
    throw Error(name, "", "cannot decode the image: " + e.msg);
  }
  if (grey.empty()) throw Error(name, "", "cannot decode the image (corrupt data)");
  if (grey.cols != header.width || grey.rows != header.height) {
    throw Error(name, "", "decoded size differs from the header's");
  }
  if (grey.type() == CV_16UC1) {
    ImageU16 grey16(grey.cols, grey.rows);
    for (int y = 0; y < grey.rows; ++y) {
      std::copy(grey.ptr<uint16_t>(y), grey.ptr<uint16_t>(y) + grey.cols, grey16.row(y));
    }
    return Grey16To8(grey16);
  }
  if (grey.type() != CV_8UC1) throw Error(name, "", "unsupported pixel format (8- or 16-bit expected)");
  ImageU8 image(grey.cols, grey.rows);
  for (int y = 0; y < grey.rows; ++y) {
    std::copy(grey.ptr<uint8_t>(y), grey.ptr<uint8_t>(y) + grey.cols, image.row(y));
  }
  return image;
}

ImageU8 ReadGreyImageFile(const std::string& path, const ImageLimits& limits) {
  if (!FileExists(path)) throw Error(path, "", "image file not found");
  return DecodeGreyImage(ReadFileBytes(path), path, limits);
}

}  // namespace ringsim
