#include "validate/image_read.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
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
