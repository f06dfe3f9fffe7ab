#include "validate/image_read.h"

#include <algorithm>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "render/image_codec.h"

namespace ringsim {
namespace {

ImageHeader CheckBytes(const std::string& bytes, const std::string& name, const ImageLimits& limits) {
  ThrowIfInvalid(limits);
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  const ImageHeader header = ReadImageHeader(data, bytes.size(), name);
  CheckImageBytes(header, data, bytes.size(), limits, name);
  return header;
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
  // libpng / libjpeg directly (render/image_codec.h). Any depth: a 16-bit frame goes to 8
  // bits by Grey16To8, as the sweep converts it (OpenCV's own 16-to-8 is a shift, 1 DN off
  // for ~half the values).
  DecodedGrey grey = DecodeGreyPngOrJpeg(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(),
                                         header, name, /*keep_16bit=*/true);
  if (grey.bit_depth == 16) return Grey16To8(grey.grey16);
  return std::move(grey.grey8);
}

ImageU8 ReadGreyImageFile(const std::string& path, const ImageLimits& limits) {
  if (!FileExists(path)) throw Error(path, "", "image file not found");
  return DecodeGreyImage(ReadFileBytes(path), path, limits);
}

}  // namespace ringsim
