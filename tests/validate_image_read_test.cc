// Image reading with the header checked first: the header's size
// agrees with OpenCV's decoder on random images; a truncated JPEG, a truncated PNG and a
// header claiming 100000^2 pixels are refused with one line before any decoder runs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "core/error.h"
#include "core/image_header.h"
#include "tests/test_util.h"
#include "validate/image_read.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;
using testing::ErrorOf;

std::string Encode(const cv::Mat& image, const std::string& ext) {
  std::vector<uint8_t> bytes;
  cv::imencode(ext, image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

ImageHeader HeaderOf(const std::string& bytes) {
  return ReadImageHeader(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "x");
}

TEST(ImageRead, HeaderSizeAgreesWithTheDecoderOnRandomImages) {
  std::mt19937 rng(16);
  for (int trial = 0; trial < 40; ++trial) {
    const int width = 1 + static_cast<int>(rng() % 300), height = 1 + static_cast<int>(rng() % 300);
    const bool sixteen = trial % 3 == 0;
    cv::Mat image(height, width, sixteen ? CV_16UC1 : CV_8UC1);
    cv::randu(image, 0, sixteen ? 65535 : 255);
    for (const std::string ext : {".png", ".jpg"}) {
      if (sixteen && ext == ".jpg") continue;
      const std::string bytes = Encode(image, ext);
      const ImageHeader header = HeaderOf(bytes);
      EXPECT_EQ(header.format, ext == ".png" ? ImageFormat::kPng : ImageFormat::kJpeg);
      EXPECT_EQ(header.width, width) << ext;
      EXPECT_EQ(header.height, height) << ext;
      const ImageU8 grey = DecodeGreyImage(bytes, "x" + ext);
      ASSERT_EQ(grey.width(), width);
      ASSERT_EQ(grey.height(), height);
      // Our PNG decoder (libpng with our error handlers) against OpenCV's on the same bytes.
      const cv::Mat cv_grey = cv::imdecode(std::vector<uint8_t>(bytes.begin(), bytes.end()),
                                           cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH);
      int differing = 0;
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          const int expected = sixteen ? Grey16To8(ImageU16(1, 1, cv_grey.at<uint16_t>(y, x)))(0, 0)
                                       : cv_grey.at<uint8_t>(y, x);
          differing += grey(x, y) != expected;
        }
      }
      EXPECT_EQ(differing, 0) << ext << " " << width << "x" << height;
    }
  }
  // Colour PNGs go to grey by OpenCV's weights, as cv::imread(IMREAD_GRAYSCALE) does.
  cv::Mat colour(37, 53, CV_8UC3);
  cv::randu(colour, 0, 255);
  const std::string bytes = Encode(colour, ".png");
  const ImageU8 grey = DecodeGreyImage(bytes, "colour.png");
  const cv::Mat cv_grey = cv::imdecode(std::vector<uint8_t>(bytes.begin(), bytes.end()), cv::IMREAD_GRAYSCALE);
  int differing = 0;
  for (int y = 0; y < colour.rows; ++y) {
    for (int x = 0; x < colour.cols; ++x) differing += std::abs(grey(x, y) - cv_grey.at<uint8_t>(y, x)) > 1;
  }
  EXPECT_EQ(differing, 0);
}

// A PNG whose chunks are whole but whose compressed data is corrupt: our error, and nothing
// from libpng on stderr (it used to print its own line before ours).
TEST(ImageRead, CorruptPngDataGivesOnlyOurError) {
  cv::Mat image(40, 50, CV_8UC1);
  cv::randu(image, 0, 255);
  std::string png = Encode(image, ".png");
  const size_t idat = png.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  for (size_t i = idat + 6; i < idat + 16; ++i) png[i] = static_cast<char>(0xFF);
  // Fix the chunk's CRC, so that only the deflate data is wrong.
  const uint32_t length = (uint8_t(png[idat - 4]) << 24) | (uint8_t(png[idat - 3]) << 16) |
                          (uint8_t(png[idat - 2]) << 8) | uint8_t(png[idat - 1]);
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = idat; i < idat + 4 + length; ++i) {
    crc ^= uint8_t(png[i]);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1)));
  }
  crc ^= 0xFFFFFFFFu;
  for (int k = 0; k < 4; ++k) png[idat + 4 + length + k] = static_cast<char>(crc >> (24 - 8 * k));
  ::testing::internal::CaptureStderr();
  const std::string error = ErrorOf([&] { DecodeGreyImage(png, "corrupt.png"); });
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(error, HasSubstr("corrupt.png: cannot decode the PNG"));
  EXPECT_EQ(printed, "");
}

TEST(ImageRead, TruncatedAndOversizedImagesAreRefusedBeforeDecoding) {
  cv::Mat image(64, 80, CV_8UC1);
  cv::randu(image, 0, 255);
  const std::string jpeg = Encode(image, ".jpg");
  const std::string png = Encode(image, ".png");
  // Every cut of the JPEG past its headers: libjpeg alone decodes these with grey fill.
  for (size_t keep = jpeg.size() / 4; keep + 2 <= jpeg.size(); keep += 7) {
    const std::string error = ErrorOf([&] { DecodeGreyImage(jpeg.substr(0, keep), "cut.jpg"); });
    EXPECT_THAT(error, HasSubstr("cut.jpg: ")) << keep;
    EXPECT_NE(error, "<no error>") << keep;
  }
  for (size_t keep = 8; keep < png.size(); keep += 11) {
    EXPECT_THAT(ErrorOf([&] { DecodeGreyImage(png.substr(0, keep), "cut.png"); }), HasSubstr("cut.png: ")) << keep;
  }
  std::string huge = png;
  for (int offset : {16, 20}) {  // IHDR width, height: 100000
    huge[offset] = 0;
    huge[offset + 1] = 0x01;
    huge[offset + 2] = static_cast<char>(0x86);
    huge[offset + 3] = static_cast<char>(0xA0);
  }
  EXPECT_THAT(ErrorOf([&] { DecodeGreyImage(huge, "huge.png"); }),
              HasSubstr("huge.png: image is 100000x100000 pixels, above the limit"));
  EXPECT_THAT(ErrorOf([&] { DecodeGreyImage("GIF89a....", "x.gif"); }), HasSubstr("not a PNG or JPEG"));
  ImageLimits small;
  small.max_pixels = 80 * 64 - 1;
  EXPECT_THAT(ErrorOf([&] { DecodeGreyImage(png, "limit.png", small); }), HasSubstr("above the limit"));
}

}  // namespace
}  // namespace ringsim
