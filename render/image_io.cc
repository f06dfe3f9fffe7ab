#include "render/image_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <png.h>

#include <cmath>
#include <csetjmp>
#include <cstring>
#include <exception>
#include <string>

#include "core/error.h"
#include "core/file_io.h"

namespace ringsim {
namespace {

// ---------------------------------------------------------------------------------------
// PNG: encode into memory, then WriteFileAtomic, so a failed encode leaves no file.

struct PngErrorState {
  std::jmp_buf jump;
  std::string message;
};

void PngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  state->message = message ? message : "unknown libpng error";
  std::longjmp(state->jump, 1);
}
void PngWarning(png_structp, png_const_charp) {}

void PngWriteToString(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), length);
}
void PngFlush(png_structp) {}

// `rows` point at big-endian sample data of `bit_depth` bits, one grey channel.
std::string EncodePng(const std::string& path, int width, int height, int bit_depth,
                      const std::vector<const png_byte*>& rows, const ImageMetadata& metadata,
                      double dpi) {
  if (width <= 0 || height <= 0) throw Error(path, "", "cannot write an empty image");
  std::string bytes;
  PngErrorState state;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, PngError, PngWarning);
  if (!png) throw Error(path, "", "libpng: out of memory");
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw Error(path, "", "libpng: out of memory");
  }
  // Everything that may longjmp lives below; locals used after the jump are not modified
  // between setjmp and the jump (only `bytes`, whose content we discard on error).
  std::vector<png_text> texts;
  texts.reserve(metadata.size());
  for (const auto& [key, value] : metadata) {
    png_text text;
    std::memset(&text, 0, sizeof(text));
    text.compression = value.size() > 1000 ? PNG_TEXT_COMPRESSION_zTXt : PNG_TEXT_COMPRESSION_NONE;
    // libpng limits keywords to 1..79 Latin-1 characters.
    text.key = const_cast<char*>(key.c_str());
    text.text = const_cast<char*>(value.c_str());
    text.text_length = value.size();
    texts.push_back(text);
  }
  for (const auto& [key, value] : metadata) {
    if (key.empty() || key.size() > 79) {
      png_destroy_write_struct(&png, &info);
      throw Error(path, "", "PNG metadata key must have 1..79 characters: '" + key + "'");
    }
  }
  if (setjmp(state.jump)) {
    png_destroy_write_struct(&png, &info);
    throw Error(path, "", "libpng: " + state.message);
  }
  png_set_write_fn(png, &bytes, PngWriteToString, PngFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               bit_depth, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (dpi > 0) {
    const auto pixels_per_metre = static_cast<png_uint_32>(std::lround(dpi / 0.0254));
    png_set_pHYs(png, info, pixels_per_metre, pixels_per_metre, PNG_RESOLUTION_METER);
  }
  if (!texts.empty()) png_set_text(png, info, texts.data(), static_cast<int>(texts.size()));
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, rows[static_cast<size_t>(y)]);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return bytes;
}

std::string EncodePng8(const std::string& path, const ImageU8& image,
                       const ImageMetadata& metadata, double dpi) {
  std::vector<const png_byte*> rows(static_cast<size_t>(image.height()));
  for (int y = 0; y < image.height(); ++y) rows[static_cast<size_t>(y)] = image.row(y);
  return EncodePng(path, image.width(), image.height(), 8, rows, metadata, dpi);
}

// ---------------------------------------------------------------------------------------
// OpenEXR: write into an in-memory stream, then WriteFileAtomic.

class MemoryOStream : public Imf::OStream {
 public:
  MemoryOStream() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    const size_t end = position_ + static_cast<size_t>(n);
    if (end > bytes_.size()) bytes_.resize(end);
    std::memcpy(&bytes_[position_], c, static_cast<size_t>(n));
    position_ = end;
  }
  uint64_t tellp() override { return position_; }
  void seekp(uint64_t pos) override { position_ = static_cast<size_t>(pos); }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
  size_t position_ = 0;
};

}  // namespace

void WritePng8(const std::string& path, const ImageU8& image, const ImageMetadata& metadata) {
  WriteFileAtomic(path, EncodePng8(path, image, metadata, 0.0));
}

void WritePng8WithDpi(const std::string& path, const ImageU8& image, double dpi) {
  WriteFileAtomic(path, EncodePng8(path, image, {}, dpi));
}

void WritePng16(const std::string& path, const ImageU16& image, const ImageMetadata& metadata) {
  // PNG stores 16-bit samples big-endian.
  std::vector<png_byte> big_endian(image.size() * 2);
  for (size_t i = 0; i < image.size(); ++i) {
    const uint16_t v = image.data()[i];
    big_endian[2 * i] = static_cast<png_byte>(v >> 8);
    big_endian[2 * i + 1] = static_cast<png_byte>(v & 0xff);
  }
  std::vector<const png_byte*> rows(static_cast<size_t>(image.height()));
  for (int y = 0; y < image.height(); ++y) {
    rows[static_cast<size_t>(y)] = big_endian.data() + static_cast<size_t>(y) * image.width() * 2;
  }
  WriteFileAtomic(path, EncodePng(path, image.width(), image.height(), 16, rows, metadata, 0.0));
}

void WriteExr(const std::string& path, const std::vector<ExrChannel>& channels,
              const ImageMetadata& metadata) {
  if (channels.empty()) throw Error(path, "", "EXR needs at least one channel");
  const ImageF* first = channels.front().image;
  RINGSIM_CHECK(first != nullptr);
  const int width = first->width(), height = first->height();
  if (width <= 0 || height <= 0) throw Error(path, "", "cannot write an empty image");
  std::string bytes;
  try {
    Imf::Header header(width, height);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const auto& [key, value] : metadata) {
      header.insert(key, Imf::StringAttribute(value));
    }
    Imf::FrameBuffer frame_buffer;
    for (const ExrChannel& channel : channels) {
      RINGSIM_CHECK(channel.image != nullptr);
      RINGSIM_CHECK_EQ(channel.image->width(), width);
      RINGSIM_CHECK_EQ(channel.image->height(), height);
      header.channels().insert(channel.name, Imf::Channel(Imf::FLOAT));
      // OpenEXR's slice API takes a non-const base pointer but only reads on output.
      char* base = reinterpret_cast<char*>(const_cast<float*>(channel.image->data()));
      frame_buffer.insert(channel.name, Imf::Slice(Imf::FLOAT, base, sizeof(float),
                                                   sizeof(float) * static_cast<size_t>(width)));
    }
    MemoryOStream stream;
    {
      // Single-threaded encode: the caller already renders on all cores.
      Imf::OutputFile file(stream, header, /*numThreads=*/0);
      file.setFrameBuffer(frame_buffer);
      file.writePixels(height);
    }
    bytes = stream.bytes();
  } catch (const std::exception& e) {
    throw Error(path, "", std::string("OpenEXR: ") + e.what());
  }
  WriteFileAtomic(path, bytes);
}

ImageF ReadExrChannel(const std::string& path, const std::string& name) {
  try {
    Imf::InputFile file(path.c_str(), /*numThreads=*/0);
    const Imath::Box2i window = file.header().dataWindow();
    const int width = window.max.x - window.min.x + 1, height = window.max.y - window.min.y + 1;
    if (!file.header().channels().findChannel(name)) throw Error(path, name, "no such EXR channel");
    ImageF image(width, height);
    Imf::FrameBuffer frame_buffer;
    char* base = reinterpret_cast<char*>(image.data()) -
                 (static_cast<ptrdiff_t>(window.min.x) + static_cast<ptrdiff_t>(window.min.y) * width) *
                     static_cast<ptrdiff_t>(sizeof(float));
    frame_buffer.insert(name, Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * static_cast<size_t>(width)));
    file.setFrameBuffer(frame_buffer);
    file.readPixels(window.min.y, window.max.y);
    return image;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path, name, std::string("OpenEXR: ") + e.what());
  }
}

ImageMetadata ReadExrMetadata(const std::string& path) {
  try {
    Imf::InputFile file(path.c_str(), /*numThreads=*/0);
    ImageMetadata metadata;
    for (auto it = file.header().begin(); it != file.header().end(); ++it) {
      if (const auto* text = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) {
        metadata[it.name()] = text->value();
      }
    }
    return metadata;
  } catch (const std::exception& e) {
    throw Error(path, "", std::string("OpenEXR: ") + e.what());
  }
}

}  // namespace ringsim
