// detector/canny.h against cv::Canny on the same derivatives: the ring detector's edges must
// stay pixel for pixel what OpenCV's Canny gives (every segmentation test and the recorded
// detections rest on them).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/rng.h"
#include "detector/canny.h"

namespace ringsim {
namespace {

// Both Cannys on the 3x3 Sobel of `grey` blurred as the ring detector blurs it, over the
// window `inner` of the derivatives (a submatrix, as the detector passes it); the number of
// edge pixels.
int ExpectSameEdges(const cv::Mat& grey, const cv::Rect& inner, double low, double high, CannyScratch* scratch,
                    const std::string& what) {
  cv::Mat blurred, dx, dy, expected;
  cv::GaussianBlur(grey, blurred, cv::Size(3, 3), 0.8, 0.8, cv::BORDER_REPLICATE);
  cv::spatialGradient(blurred, dx, dy, 3, cv::BORDER_REPLICATE);
  const cv::Mat wdx = dx(inner), wdy = dy(inner);
  cv::Canny(wdx, wdy, expected, low, high, /*L2gradient=*/false);
  ImageU8 ours;
  CannyFromSobel(wdx.ptr<int16_t>(), wdx.step1(), wdy.ptr<int16_t>(), wdy.step1(), wdx.cols, wdx.rows, low, high,
                 ours, scratch);
  EXPECT_EQ(ours.width(), expected.cols);
  EXPECT_EQ(ours.height(), expected.rows);
  int differ = 0, edges = 0;
  for (int y = 0; y < expected.rows; ++y) {
    for (int x = 0; x < expected.cols; ++x) {
      differ += ours(x, y) != expected.at<uint8_t>(y, x);
      edges += expected.at<uint8_t>(y, x) != 0;
    }
  }
  EXPECT_EQ(differ, 0) << what << ": " << differ << " pixels differ of " << edges << " edges";
  return edges;
}

// Random images from flat noise to dense steps and blobs, sizes from 1 px strips up, the
// thresholds from the presets' (40, 100) to equal ones, one scratch reused throughout (as the
// detector does) so that left-over state would show.
TEST(Canny, EqualsOpenCvCannyOnRandomImages) {
  Rng rng(91);
  CannyScratch scratch;
  int edges = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = rng.UniformInt(1, 140), h = rng.UniformInt(1, 120);
    cv::Mat grey(h, w, CV_8UC1);
    const int kind = trial % 3;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) grey.at<uint8_t>(y, x) = static_cast<uint8_t>(rng.UniformInt(0, kind == 0 ? 30 : 255));
    }
    if (kind == 2) {  // shapes: long curves, plateaus and ties in the magnitude
      grey.setTo(cv::Scalar(rng.UniformInt(0, 255)));
      for (int k = 0; k < 6; ++k) {
        cv::circle(grey, cv::Point(rng.UniformInt(0, w), rng.UniformInt(0, h)), rng.UniformInt(1, 40),
                   cv::Scalar(rng.UniformInt(0, 255)), rng.UniformInt(-1, 3));
        cv::line(grey, cv::Point(rng.UniformInt(0, w), rng.UniformInt(0, h)),
                 cv::Point(rng.UniformInt(0, w), rng.UniformInt(0, h)), cv::Scalar(rng.UniformInt(0, 255)), 1);
      }
    }
    const double low = trial % 5 == 0 ? 100.0 : rng.Uniform(1.0, 120.0);
    const double high = trial % 5 == 0 ? 100.0 : low + rng.Uniform(0.0, 200.0);
    const int x0 = rng.UniformInt(0, w - 1), y0 = rng.UniformInt(0, h - 1);
    const cv::Rect inner(x0, y0, rng.UniformInt(1, w - x0), rng.UniformInt(1, h - y0));
    edges += ExpectSameEdges(grey, trial % 2 ? inner : cv::Rect(0, 0, w, h), low, high, &scratch,
                             "trial " + std::to_string(trial));
    if (HasFailure()) return;
  }
  EXPECT_GT(edges, 10000);
}

// Real photographs (Debian's opencv-doc sample images), whole, at the default thresholds.
TEST(Canny, EqualsOpenCvCannyOnPhotographs) {
  const std::string dir = "/usr/share/doc/opencv-doc/examples/data/";
  CannyScratch scratch;
  int images = 0;
  for (const char* name : {"left01.jpg", "building.jpg", "box.png", "sudoku.png", "starry_night.jpg",
                           "digits.png", "imageTextN.png", "board.jpg", "baboon.jpg"}) {
    const cv::Mat grey = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) continue;
    ExpectSameEdges(grey, cv::Rect(0, 0, grey.cols, grey.rows), 40, 100, &scratch, name);
    ++images;
  }
  if (images == 0) GTEST_SKIP() << "no opencv-doc sample images in " << dir;
}

}  // namespace
}  // namespace ringsim
