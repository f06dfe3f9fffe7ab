#include "render/image_codec.h"

// libjpeg's header needs FILE and size_t declared first.
#include <cstdio>
#include <jpeglib.h>
#include <jerror.h>
#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ringsim {
namespace {

// ---- PNG: libpng with our own error handlers (OpenCV's decoder left libpng's default ones,
// which print "libpng error: ..." on stderr before our line).
struct PngReadState {
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t pos = 0;
  std::string error;
  // Filled after setjmp; held here (not as locals of the decoding function) so that a
  // longjmp leaves them in a defined state.
  std::vector<uint8_t> pixels;
  std::vector<png_bytep> rows;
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

DecodedGrey DecodePng(const uint8_t* data, size_t size, const ImageHeader& header,
                      const std::string& name, bool keep_16bit) {
  PngReadState state;
  state.data = data;
  state.size = size;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, &PngError, &PngWarning);
  if (!png) throw Error(name, "", "cannot start the PNG decoder");
  png_infop info = png_create_info_struct(png);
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
  if (bit_depth == 16) {
    if (keep_16bit) {
      png_set_swap(png);  // host order (little-endian x86)
    } else {
      png_set_strip_16(png);  // the high byte, as cv::imread without IMREAD_ANYDEPTH
    }
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int depth = png_get_bit_depth(png, info);
  if ((channels != 1 && channels != 3) || (depth != 8 && depth != 16)) {
    png_error(png, "unsupported pixel layout");
  }
  const size_t width = static_cast<size_t>(header.width), height = static_cast<size_t>(header.height);
  const size_t row_bytes = width * static_cast<size_t>(channels) * (depth == 16 ? 2 : 1);
  if (png_get_rowbytes(png, info) != row_bytes) png_error(png, "unexpected row size");
  state.pixels.resize(row_bytes * height);
  state.rows.resize(height);
  for (size_t y = 0; y < height; ++y) state.rows[y] = state.pixels.data() + y * row_bytes;
  png_read_image(png, state.rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);

  const int w = static_cast<int>(width), h = static_cast<int>(height);
  cv::Mat decoded(h, w, CV_MAKETYPE(depth == 16 ? CV_16U : CV_8U, channels), state.pixels.data(), row_bytes);
  cv::Mat grey = decoded;
  if (channels == 3) cv::cvtColor(decoded, grey, cv::COLOR_RGB2GRAY);
  DecodedGrey out;
  if (depth == 16) {
    out.bit_depth = 16;
    out.grey16 = ImageU16(w, h);
    for (int y = 0; y < h; ++y) std::copy(grey.ptr<uint16_t>(y), grey.ptr<uint16_t>(y) + w, out.grey16.row(y));
  } else {
    out.grey8 = ImageU8(w, h);
    for (int y = 0; y < h; ++y) std::copy(grey.ptr<uint8_t>(y), grey.ptr<uint8_t>(y) + w, out.grey8.row(y));
  }
  return out;
}

// ---- JPEG: libjpeg (libjpeg-turbo) with an error manager that jumps back instead of
// exiting and prints nothing (warnings such as "Corrupt JPEG data" are dropped; OpenCV's
// decoder printed them and kept the image, and so does this one, without the print).
struct JpegError {
  jpeg_error_mgr pub;
  jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {};
};

void JpegErrorExit(j_common_ptr cinfo) {
  auto* error = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, error->message);
  std::longjmp(error->jump, 1);
}

// libjpeg reports missing or damaged data as warnings and fills the rest of the image with
// grey; those that mean pixels were never decoded (data ran out, a marker inside the data,
// a lost restart) are errors here. Trace messages (level > 0) and other warnings, such as
// extraneous bytes that some cameras write, are ignored.
void JpegEmitMessage(j_common_ptr cinfo, int level) {
  if (level != -1) return;
  const int code = cinfo->err->msg_code;
  if (code == JWRN_JPEG_EOF || code == JWRN_HIT_MARKER || code == JWRN_MUST_RESYNC) {
    JpegErrorExit(cinfo);
  }
}

struct JpegDecodeState {
  jpeg_decompress_struct cinfo;
  JpegError error;
  std::vector<uint8_t> row;
  ImageU8 grey;
};

// OpenCV's CMYK to grey (icvCvt_CMYK2Gray_8u_C4C1R, imgcodecs/utils.cpp): Adobe's inverted
// CMYK as libjpeg hands it over, weights 0.299 / 0.587 / 0.114 in 14-bit fixed point.
uint8_t CmykToGrey(const uint8_t* p) {
  constexpr int kR = 4899, kG = 9617, kB = 1868;  // round(0.299, 0.587, 0.114 * 2^14)
  const int k = p[3];
  const int c = k - ((255 - p[0]) * k >> 8);
  const int m = k - ((255 - p[1]) * k >> 8);
  const int y = k - ((255 - p[2]) * k >> 8);
  return static_cast<uint8_t>((y * kB + m * kG + c * kR + (1 << 13)) >> 14);
}

}  // namespace

ImageU8 DecodeGreyJpeg(const uint8_t* data, size_t size, const std::string& name) {
  JpegDecodeState state;
  jpeg_decompress_struct& cinfo = state.cinfo;
  cinfo.err = jpeg_std_error(&state.error.pub);
  state.error.pub.error_exit = &JpegErrorExit;
  state.error.pub.emit_message = &JpegEmitMessage;
  if (setjmp(state.error.jump)) {
    jpeg_destroy_decompress(&cinfo);
    throw Error(name, "", std::string("cannot decode the JPEG: ") + state.error.message);
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
  jpeg_read_header(&cinfo, TRUE);
  const bool cmyk = cinfo.num_components == 4;
  cinfo.out_color_space = cmyk ? JCS_CMYK : JCS_GRAYSCALE;
  jpeg_start_decompress(&cinfo);
  const int width = static_cast<int>(cinfo.output_width), height = static_cast<int>(cinfo.output_height);
  const int components = cinfo.output_components;
  if (components != (cmyk ? 4 : 1)) {
    jpeg_destroy_decompress(&cinfo);
    throw Error(name, "", "cannot decode the JPEG: unsupported colour layout");
  }
  state.grey = ImageU8(width, height);
  state.row.resize(static_cast<size_t>(width) * static_cast<size_t>(components));
  while (cinfo.output_scanline < cinfo.output_height) {
    const int y = static_cast<int>(cinfo.output_scanline);
    JSAMPROW row = cmyk ? state.row.data() : state.grey.row(y);
    if (jpeg_read_scanlines(&cinfo, &row, 1) != 1) break;
    if (cmyk) {
      uint8_t* out = state.grey.row(y);
      for (int x = 0; x < width; ++x) out[x] = CmykToGrey(state.row.data() + 4 * x);
    }
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return std::move(state.grey);
}

std::vector<uint8_t> EncodeGreyJpeg(const ImageU8& image, int quality) {
  RINGSIM_CHECK(quality >= 1 && quality <= 100);
  RINGSIM_CHECK(image.width() > 0 && image.height() > 0);
  struct State {
    jpeg_compress_struct cinfo;
    JpegError error;
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
  } state;
  jpeg_compress_struct& cinfo = state.cinfo;
  cinfo.err = jpeg_std_error(&state.error.pub);
  state.error.pub.error_exit = &JpegErrorExit;
  state.error.pub.emit_message = &JpegEmitMessage;
  if (setjmp(state.error.jump)) {
    jpeg_destroy_compress(&cinfo);
    std::free(state.buffer);
    throw Error("", "", std::string("cannot encode the JPEG: ") + state.error.message);
  }
  jpeg_create_compress(&cinfo);
  jpeg_mem_dest(&cinfo, &state.buffer, &state.size);
  cinfo.image_width = static_cast<JDIMENSION>(image.width());
  cinfo.image_height = static_cast<JDIMENSION>(image.height());
  cinfo.input_components = 1;
  cinfo.in_color_space = JCS_GRAYSCALE;
  // OpenCV's JpegEncoder with its default parameters: no restart interval, baseline
  // quantisation tables, no progression, no optimised Huffman tables.
  jpeg_set_defaults(&cinfo);
  cinfo.restart_interval = 0;
  jpeg_set_quality(&cinfo, quality, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<uint8_t*>(image.row(static_cast<int>(cinfo.next_scanline)));
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  std::vector<uint8_t> bytes(state.buffer, state.buffer + state.size);
  jpeg_destroy_compress(&cinfo);
  std::free(state.buffer);
  return bytes;
}

DecodedGrey DecodeGreyPngOrJpeg(const uint8_t* data, size_t size, const ImageHeader& header,
                                const std::string& name, bool keep_16bit) {
  if (header.format == ImageFormat::kPng) return DecodePng(data, size, header, name, keep_16bit);
  if (header.format != ImageFormat::kJpeg) throw Error(name, "", "not a PNG or JPEG image");
  DecodedGrey out;
  out.grey8 = DecodeGreyJpeg(data, size, name);
  if (out.grey8.width() != header.width || out.grey8.height() != header.height) {
    throw Error(name, "", "decoded size differs from the header's");
  }
  return out;
}

}  // namespace ringsim
