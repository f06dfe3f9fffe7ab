// render/image_codec.h (libpng / libjpeg directly: the ringsim binary does not link
// OpenCV's imgcodecs) against OpenCV's own codecs, which this test still links: PNG
// 8/16-bit grey and colour (with palette and alpha), JPEG grey and colour at several
// qualities, decoded as cv::imdecode decodes them; grey JPEG encoded to the bytes of
// cv::imencode; corrupt data gives one Error line.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <vector>

#include "core/error.h"
#include "core/image_header.h"
#include "render/image_codec.h"

namespace ringsim {
namespace {

// A smooth image with edges and noise (JPEG sees texture, not only flat blocks).
cv::Mat TestImage(int width, int height, int type, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat m(height, width, type);
  const int channels = m.channels();
  const bool sixteen = m.depth() == CV_16U;
  const double full = sixteen ? 65535 : 255;
  std::uniform_real_distribution<double> noise(-0.08, 0.08);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      for (int c = 0; c < channels; ++c) {
        double v = 0.5 + 0.3 * std::sin(0.07 * x * (c + 1) + 0.05 * y) + ((x / 9 + y / 7) % 2 ? 0.15 : -0.15) + noise(rng);
        v = std::clamp(v, 0.0, 1.0) * full;
        if (sixteen) {
          m.ptr<uint16_t>(y)[x * channels + c] = static_cast<uint16_t>(v);
        } else {
          m.ptr<uint8_t>(y)[x * channels + c] = static_cast<uint8_t>(v);
        }
      }
    }
  }
  return m;
}

DecodedGrey Decode(const std::vector<uint8_t>& bytes, bool keep_16bit) {
  const ImageHeader header = ReadImageHeader(bytes.data(), bytes.size(), "test");
  return DecodeGreyPngOrJpeg(bytes.data(), bytes.size(), header, "test", keep_16bit);
}

// `tolerance`: largest difference allowed per pixel (0: equal).
template <typename T>
void ExpectEqual(const cv::Mat& expected, const Image<T>& got, int tolerance = 0) {
  ASSERT_EQ(expected.cols, got.width());
  ASSERT_EQ(expected.rows, got.height());
  ASSERT_EQ(expected.channels(), 1);
  int64_t differ = 0;
  for (int y = 0; y < expected.rows; ++y) {
    for (int x = 0; x < expected.cols; ++x) {
      differ += std::abs(static_cast<int>(expected.ptr<T>(y)[x]) - static_cast<int>(got.row(y)[x])) > tolerance ? 1 : 0;
    }
  }
  EXPECT_EQ(differ, 0);
}

TEST(ImageCodec, PngDecodesAsOpenCv) {
  struct Case {
    int type;
    const char* what;
  };
  for (const Case c : {Case{CV_8UC1, "8-bit grey"}, Case{CV_16UC1, "16-bit grey"}, Case{CV_8UC3, "8-bit colour"},
                       Case{CV_16UC3, "16-bit colour"}, Case{CV_8UC4, "8-bit colour + alpha"}}) {
    SCOPED_TRACE(c.what);
    const cv::Mat image = TestImage(131, 77, c.type, 5);
    std::vector<uint8_t> png;
    ASSERT_TRUE(cv::imencode(".png", image, png));
    // As `ringsim detect` reads it (IMREAD_ANYDEPTH: 16-bit stays 16-bit) ...
    const cv::Mat any = cv::imdecode(png, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH);
    // Colour: OpenCV's grey weights through cv::cvtColor, as validate/image_read.cc did before
    // this decoder moved here; OpenCV's PNG decoder uses libpng's rgb_to_gray with the same
    // weights in 15-bit fixed point: 1 DN apart at most (ImageRead.HeaderSizeAgreesWith...).
    const int tolerance = image.channels() == 1 ? 0 : image.depth() == CV_16U ? 64 : 1;  // 64: a quarter DN at 8 bits
    const DecodedGrey kept = Decode(png, true);
    if (any.depth() == CV_16U) {
      ASSERT_EQ(kept.bit_depth, 16);
      ExpectEqual(any, kept.grey16, tolerance);
    } else {
      ASSERT_EQ(kept.bit_depth, 8);
      ExpectEqual(any, kept.grey8, tolerance);
    }
    // ... and as cv::imread(IMREAD_GRAYSCALE) read board photos (16-bit to its high byte).
    if (c.type == CV_8UC1 || c.type == CV_16UC1) {
      const cv::Mat eight = cv::imdecode(png, cv::IMREAD_GRAYSCALE);
      const DecodedGrey stripped = Decode(png, false);
      ASSERT_EQ(stripped.bit_depth, 8);
      ExpectEqual(eight, stripped.grey8);
    }
  }
}

TEST(ImageCodec, JpegDecodesAsOpenCv) {
  for (const int type : {CV_8UC1, CV_8UC3}) {
    for (const int quality : {30, 75, 95}) {
      SCOPED_TRACE(std::to_string(type) + " q" + std::to_string(quality));
      const cv::Mat image = TestImage(203, 119, type, 9);
      std::vector<uint8_t> jpeg;
      ASSERT_TRUE(cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality}));
      ExpectEqual(cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE), Decode(jpeg, true).grey8);
      ExpectEqual(cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE), DecodeGreyJpeg(jpeg.data(), jpeg.size(), "t"));
    }
  }
  // A photograph from OpenCV's samples (opencv-doc), when installed.
  const std::string sample = "/usr/share/doc/opencv-doc/examples/data/left01.jpg";
  if (std::filesystem::exists(sample)) {
    const cv::Mat photo = cv::imread(sample, cv::IMREAD_GRAYSCALE);
    std::vector<uint8_t> bytes;
    {
      FILE* f = std::fopen(sample.c_str(), "rb");
      ASSERT_NE(f, nullptr);
      int ch;
      while ((ch = std::fgetc(f)) != EOF) bytes.push_back(static_cast<uint8_t>(ch));
      std::fclose(f);
    }
    ExpectEqual(photo, Decode(bytes, true).grey8);
  }
}

TEST(ImageCodec, GreyJpegEncodesToOpenCvsBytes) {
  for (const int quality : {1, 50, 90, 100}) {
    SCOPED_TRACE(quality);
    const cv::Mat image = TestImage(97, 64, CV_8UC1, 11);
    std::vector<uint8_t> expected;
    ASSERT_TRUE(cv::imencode(".jpg", image, expected, {cv::IMWRITE_JPEG_QUALITY, quality}));
    ImageU8 grey(image.cols, image.rows);
    for (int y = 0; y < image.rows; ++y) std::copy(image.ptr<uint8_t>(y), image.ptr<uint8_t>(y) + image.cols, grey.row(y));
    EXPECT_EQ(EncodeGreyJpeg(grey, quality), expected);
  }
}

TEST(ImageCodec, CorruptJpegGivesOneErrorLine) {
  const cv::Mat image = TestImage(64, 64, CV_8UC1, 3);
  std::vector<uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", image, jpeg));
  // Break the quantisation table marker's length: libjpeg stops with an error.
  std::vector<uint8_t> broken = jpeg;
  for (size_t i = 2; i + 3 < broken.size(); ++i) {
    if (broken[i] == 0xFF && broken[i + 1] == 0xDB) {
      broken[i + 2] = 0;
      broken[i + 3] = 1;
      break;
    }
  }
  testing::internal::CaptureStderr();
  try {
    DecodeGreyJpeg(broken.data(), broken.size(), "broken.jpg");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.jpg: cannot decode the JPEG"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

}  // namespace
}  // namespace ringsim
