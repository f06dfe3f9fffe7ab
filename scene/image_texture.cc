#include "scene/image_texture.h"

#include <png.h>

#include <cstdio>  // jpeglib.h needs FILE
#include <jpeglib.h>
#include <jerror.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <utility>

#include "core/error.h"
#include "core/file_io.h"

namespace ringsim {

ImageTexture::ImageTexture(const ImageF& values)
    : width_(values.width()), height_(values.height()), values_(values.pixels()) {
  RINGSIM_CHECK_GT(width_, 0);
  RINGSIM_CHECK_GT(height_, 0);
  const size_t stride = static_cast<size_t>(width_) + 1;
  sat_.assign(stride * (static_cast<size_t>(height_) + 1), 0.0);
  for (int j = 0; j < height_; ++j) {
    double row_sum = 0;
    for (int i = 0; i < width_; ++i) {
      const float v = values_[static_cast<size_t>(j) * width_ + i];
      RINGSIM_CHECK(v >= 0.0f && v <= 1.0f);
      row_sum += v;
      sat_[(j + 1) * stride + (i + 1)] = sat_[j * stride + (i + 1)] + row_sum;
    }
  }
}

double ImageTexture::At(double x, double y, double outside) const {
  const double i = std::floor(x + 0.5), j = std::floor(y + 0.5);
  if (!(i >= 0 && j >= 0 && i < width_ && j < height_)) return outside;
  return values_[static_cast<size_t>(j) * width_ + static_cast<size_t>(i)];
}

double ImageTexture::Integral(double x, double y) const {
  // Corner coordinates: texel edge k sits at k - 0.5, so the SAT index of x is x + 0.5.
  const double u = std::clamp(x + 0.5, 0.0, static_cast<double>(width_));
  const double v = std::clamp(y + 0.5, 0.0, static_cast<double>(height_));
  const int i = std::min(static_cast<int>(u), width_ - 1);
  const int j = std::min(static_cast<int>(v), height_ - 1);
  const double fu = u - i, fv = v - j;
  const size_t stride = static_cast<size_t>(width_) + 1;
  const double s00 = sat_[j * stride + i], s10 = sat_[j * stride + i + 1];
  const double s01 = sat_[(j + 1) * stride + i], s11 = sat_[(j + 1) * stride + i + 1];
  return (1 - fu) * (1 - fv) * s00 + fu * (1 - fv) * s10 + (1 - fu) * fv * s01 + fu * fv * s11;
}

double ImageTexture::BoxMean(double x0, double y0, double x1, double y1, double outside) const {
  RINGSIM_CHECK_LE(x0, x1);
  RINGSIM_CHECK_LE(y0, y1);
  const double area = (x1 - x0) * (y1 - y0);
  if (!(area > 0)) return At(0.5 * (x0 + x1), 0.5 * (y0 + y1), outside);
  const double inside = Integral(x1, y1) - Integral(x0, y1) - Integral(x1, y0) + Integral(x0, y0);
  // The box's area on the texture, for the part off it.
  const double cx0 = std::max(x0, -0.5), cx1 = std::min(x1, width_ - 0.5);
  const double cy0 = std::max(y0, -0.5), cy1 = std::min(y1, height_ - 0.5);
  const double on = std::max(0.0, cx1 - cx0) * std::max(0.0, cy1 - cy0);
  return (inside + (area - on) * outside) / area;
}

namespace {

struct PngSource {
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t offset = 0;
};

struct PngFailure {
  std::jmp_buf jump;
  std::string message;
};

void ReadBytes(png_structp png, png_bytep out, png_size_t count) {
  auto* source = static_cast<PngSource*>(png_get_io_ptr(png));
  if (count > source->size - source->offset) png_error(png, "the file ends early");
  std::memcpy(out, source->data + source->offset, count);
  source->offset += count;
}

void OnError(png_structp png, png_const_charp message) {
  auto* failure = static_cast<PngFailure*>(png_get_error_ptr(png));
  failure->message = message;
  std::longjmp(failure->jump, 1);
}

void OnWarning(png_structp, png_const_charp) {}

struct PngRows {
  bool grey = false;  // false: a colour PNG (not decoded)
  int width = 0, height = 0, channels = 0, bit_depth = 0;
  std::vector<uint8_t> pixels;
  std::vector<png_bytep> rows;
};

// The rows of a grey PNG, 1/2/4-bit expanded to 8, 16-bit in host order. libpng reports
// errors by longjmp to here: every object the jump crosses lives in the caller (no destructor
// is skipped, no local is clobbered). False on a decoding error (failure->message).
bool DecodeRows(png_structp png, png_infop info, PngSource* source, PngFailure* failure,
                PngRows* out) {
  if (setjmp(failure->jump) != 0) return false;
  png_set_read_fn(png, source, ReadBytes);
  png_read_info(png, info);
  const int color_type = png_get_color_type(png, info);
  out->bit_depth = png_get_bit_depth(png, info);
  out->grey = color_type == PNG_COLOR_TYPE_GRAY || color_type == PNG_COLOR_TYPE_GRAY_ALPHA;
  if (!out->grey) return true;
  if (out->bit_depth < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
    out->bit_depth = 8;
  }
  if (out->bit_depth == 16) png_set_swap(png);  // host order (little-endian machines)
  png_read_update_info(png, info);
  out->width = static_cast<int>(png_get_image_width(png, info));
  out->height = static_cast<int>(png_get_image_height(png, info));
  out->channels = png_get_channels(png, info);
  const size_t row_bytes = png_get_rowbytes(png, info);
  out->pixels.resize(row_bytes * static_cast<size_t>(out->height));
  out->rows.resize(static_cast<size_t>(out->height));
  for (int y = 0; y < out->height; ++y) out->rows[y] = out->pixels.data() + row_bytes * y;
  png_read_image(png, out->rows.data());
  return true;
}

// Runs `decode` (DecodeRows or DecodePhotoPng) on PNG bytes between libpng's read-struct
// set-up and tear-down, with our error handlers. False on a decoding error (failure->message).
using PngDecoder = bool (*)(png_structp, png_infop, PngSource*, PngFailure*, PngRows*);
bool DecodePng(const uint8_t* data, size_t size, PngDecoder decode, PngFailure* failure, PngRows* out) {
  PngSource source{data, size, 0};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, failure, OnError, OnWarning);
  RINGSIM_CHECK(png != nullptr);
  png_infop info = png_create_info_struct(png);
  RINGSIM_CHECK(info != nullptr);
  const bool ok = decode(png, info, &source, failure, out);
  png_destroy_read_struct(&png, &info, nullptr);
  return ok;
}

}  // namespace

ImageTexture ReadGreyPngTexture(const std::string& path, const std::string& file,
                                const std::string& key, const ImageLimits& limits) {
  auto fail = [&](const std::string& what) { throw Error(file, key, path + ": " + what); };
  if (!FileExists(path)) fail("no such file");
  const std::string bytes = ReadFileBytes(path);
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  ImageHeader header;
  try {
    header = ReadImageHeader(data, bytes.size(), path);
  } catch (const Error& e) {
    fail(e.what());
  }
  if (header.format != ImageFormat::kPng) fail("not a PNG file");
  try {
    CheckImageBytes(header, data, bytes.size(), limits, path);
  } catch (const Error& e) {
    fail(e.what());
  }

  PngFailure failure;
  PngRows decoded;
  if (!DecodePng(data, bytes.size(), DecodeRows, &failure, &decoded)) fail("cannot decode: " + failure.message);
  if (!decoded.grey) fail("a colour PNG; a marker image must be grey or black and white");

  const int width = decoded.width, height = decoded.height, channels = decoded.channels;
  const int bit_depth = decoded.bit_depth;
  const std::vector<png_bytep>& rows = decoded.rows;
  const double full = bit_depth == 16 ? 65535.0 : 255.0;
  ImageF values(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double grey = 0, alpha = full;
      if (bit_depth == 16) {
        const auto* p = reinterpret_cast<const uint16_t*>(rows[y]) + x * channels;
        grey = p[0];
        if (channels == 2) alpha = p[1];
      } else {
        const uint8_t* p = rows[y] + x * channels;
        grey = p[0];
        if (channels == 2) alpha = p[1];
      }
      if (alpha != full) {
        fail("pixel (" + std::to_string(x) + ", " + std::to_string(y) +
             ") is not opaque; a printed marker has no transparency");
      }
      values(x, y) = static_cast<float>(grey / full);
    }
  }
  return ImageTexture(values);
}

namespace {

// ---- Photographs: grey 8-bit from PNG or JPEG, reduced while decoding. -------------------
struct PhotoJpegError {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {};
};

void PhotoJpegErrorExit(j_common_ptr cinfo) {
  auto* error = reinterpret_cast<PhotoJpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, error->message);
  std::longjmp(error->jump, 1);
}

// Warnings that mean pixels were never decoded are errors; the rest are ignored.
void PhotoJpegMessage(j_common_ptr cinfo, int level) {
  if (level != -1) return;
  const int code = cinfo->err->msg_code;
  if (code == JWRN_JPEG_EOF || code == JWRN_HIT_MARKER || code == JWRN_MUST_RESYNC) PhotoJpegErrorExit(cinfo);
}

// Held outside the function that calls setjmp, so a longjmp leaves it defined.
struct PhotoJpegState {
  jpeg_decompress_struct cinfo;
  PhotoJpegError error;
  ImageU8 grey;
};

// False on a decoding error (state->error.message).
bool DecodePhotoJpeg(const uint8_t* data, size_t size, int64_t longer_side, int max_side_px,
                     PhotoJpegState* state) {
  jpeg_decompress_struct& cinfo = state->cinfo;
  cinfo.err = jpeg_std_error(&state->error.pub);
  state->error.pub.error_exit = &PhotoJpegErrorExit;
  state->error.pub.emit_message = &PhotoJpegMessage;
  if (setjmp(state->error.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
  jpeg_read_header(&cinfo, TRUE);
  if (cinfo.num_components == 4) {
    std::snprintf(state->error.message, sizeof(state->error.message), "a CMYK JPEG (not supported here)");
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  cinfo.out_color_space = JCS_GRAYSCALE;
  unsigned denom = 1;
  while (denom < 8 && longer_side / (2 * denom) >= max_side_px) denom *= 2;
  cinfo.scale_num = 1;
  cinfo.scale_denom = denom;
  jpeg_start_decompress(&cinfo);
  state->grey = ImageU8(static_cast<int>(cinfo.output_width), static_cast<int>(cinfo.output_height));
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = state->grey.row(static_cast<int>(cinfo.output_scanline));
    if (jpeg_read_scanlines(&cinfo, &row, 1) != 1) break;
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return true;
}

// Grey 8-bit rows of any PNG (palette, colour, alpha, 16-bit all reduced). False on a
// decoding error (failure->message).
bool DecodePhotoPng(png_structp png, png_infop info, PngSource* source, PngFailure* failure, PngRows* out) {
  if (setjmp(failure->jump) != 0) return false;
  png_set_read_fn(png, source, ReadBytes);
  png_read_info(png, info);
  const int colour = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (depth == 16) png_set_strip_16(png);
  png_set_strip_alpha(png);
  if (colour & PNG_COLOR_MASK_COLOR || colour == PNG_COLOR_TYPE_PALETTE) {
    png_set_rgb_to_gray_fixed(png, 1, -1, -1);  // the default (Rec. 709) weights
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out->width = static_cast<int>(png_get_image_width(png, info));
  out->height = static_cast<int>(png_get_image_height(png, info));
  out->channels = png_get_channels(png, info);
  if (out->channels != 1 || png_get_bit_depth(png, info) != 8) png_error(png, "unsupported pixel layout");
  const size_t row_bytes = png_get_rowbytes(png, info);
  out->pixels.resize(row_bytes * static_cast<size_t>(out->height));
  out->rows.resize(static_cast<size_t>(out->height));
  for (int y = 0; y < out->height; ++y) out->rows[y] = out->pixels.data() + row_bytes * y;
  png_read_image(png, out->rows.data());
  return true;
}

// The mean of each factor x factor block (the last partial blocks dropped).
ImageU8 BoxReduce(const ImageU8& image, int factor) {
  if (factor <= 1) return image;
  const int w = std::max(1, image.width() / factor), h = std::max(1, image.height() / factor);
  ImageU8 out(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int sum = 0, n = 0;
      for (int j = y * factor; j < std::min(image.height(), (y + 1) * factor); ++j) {
        for (int i = x * factor; i < std::min(image.width(), (x + 1) * factor); ++i) {
          sum += image(i, j);
          ++n;
        }
      }
      out(x, y) = static_cast<uint8_t>((sum + n / 2) / n);
    }
  }
  return out;
}

}  // namespace

ImageU8 ReadGreyPhoto(const std::string& path, const std::string& file, const std::string& key,
                      int max_side_px, const ImageLimits& limits) {
  RINGSIM_CHECK_GT(max_side_px, 0);
  auto fail = [&](const std::string& what) { throw Error(file, key, path + ": " + what); };
  if (!FileExists(path)) fail("no such file");
  const std::string bytes = ReadFileBytes(path);
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  ImageHeader header;
  try {
    header = ReadImageHeader(data, bytes.size(), path);
    if (header.format == ImageFormat::kUnknown) fail("neither a PNG nor a JPEG file");
    CheckImageBytes(header, data, bytes.size(), limits, path);
  } catch (const Error& e) {
    fail(e.what());
  }
  ImageU8 grey;
  if (header.format == ImageFormat::kJpeg) {
    PhotoJpegState state;
    if (!DecodePhotoJpeg(data, bytes.size(), std::max(header.width, header.height), max_side_px, &state)) {
      fail(std::string("cannot decode: ") + state.error.message);
    }
    grey = std::move(state.grey);
  } else {
    PngFailure failure;
    PngRows decoded;
    if (!DecodePng(data, bytes.size(), DecodePhotoPng, &failure, &decoded)) fail("cannot decode: " + failure.message);
    grey = ImageU8(decoded.width, decoded.height);
    for (int y = 0; y < decoded.height; ++y) std::memcpy(grey.row(y), decoded.rows[y], static_cast<size_t>(decoded.width));
  }
  return BoxReduce(grey, std::max(grey.width(), grey.height()) / max_side_px);
}

}  // namespace ringsim
