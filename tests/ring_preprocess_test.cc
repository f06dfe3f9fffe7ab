// Step 1 of the ring detector with flat regions skipped (RingPreprocessOptions::
// skip_flat_regions and skip_flat_gradient): the window it processes must give exactly the
// whole image's edge and flood-fill images, and on sensor-noise frames the gradient test must
// shrink the window to the markers (the range test alone keeps the whole frame).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/rng.h"
#include "detector/ring_detector.h"
#include "detector/ring_edges.h"
#include "tests/ring_synth.h"

namespace ringsim {
namespace {

// A random frame: 0-3 ring markers at random poses (some cut by the border), 0-2 grey
// rectangles of random contrast (straight edges, corners, weak edges near the Canny
// thresholds), Gaussian noise of `noise_dn`.
ImageU8 RandomFrame(uint64_t seed, double noise_dn, const CameraIntrinsics& camera) {
  Rng rng(seed);
  std::vector<testing::SynthSheet> sheets;
  const int markers = static_cast<int>(rng.Uniform(0, 3.99));
  for (int i = 0; i < markers; ++i) {
    const double distance = rng.Uniform(1.2, 4);
    // The 400 x 300 crop spans +-0.044 x +-0.033 of the distance.
    const double x = rng.Uniform(-0.035, 0.035) * distance, y = rng.Uniform(-0.025, 0.025) * distance;
    sheets.push_back(testing::RingMarkerSheet(0, 0.09,
                                     testing::FacingPose(distance, rng.Uniform(0, 1.0), rng.Uniform(0, M_PI),
                                                rng.Uniform(0, 2 * M_PI), x, y)));
  }
  const int rectangles = static_cast<int>(rng.Uniform(0, 2.99));
  for (int i = 0; i < rectangles; ++i) {
    testing::SynthSheet sheet;
    sheet.half_extent_m = Eigen::Vector2d(rng.Uniform(0.02, 0.08), rng.Uniform(0.02, 0.08));
    const double ink_fraction = rng.Uniform(0, 1);
    // Reflectance steps of 0.02-0.4 (5-100 grey levels): some below Canny's thresholds.
    sheet.is_ink = [ink_fraction](const Eigen::Vector2d& p) { return p.x() < (ink_fraction - 0.5) * 0.1; };
    const double distance = rng.Uniform(1.5, 4);
    sheet.cam_from_marker = testing::FacingPose(distance, rng.Uniform(0, 0.8), rng.Uniform(0, M_PI),
                                       rng.Uniform(0, 2 * M_PI), rng.Uniform(-0.04, 0.04) * distance,
                                       rng.Uniform(-0.03, 0.03) * distance);
    sheets.push_back(sheet);
  }
  testing::SynthOptions synth;
  synth.samples_per_side = 2;
  synth.background = rng.Uniform(0.2, 0.7);
  synth.paper = std::min(0.95, synth.background + rng.Uniform(0.02, 0.4));
  synth.ink = rng.Uniform(0.02, 0.15);
  synth.noise_sigma_dn = noise_dn;
  synth.seed = seed + 7;
  return testing::RenderSheets(camera, sheets, synth);
}

TEST(RingPreprocess, SkippedRegionsGiveTheWholeImageEdges) {
  const CameraIntrinsics camera = testing::PaperCameraCrop(1024 - 200, 1024 - 150, 400, 300);
  int compared = 0, shrunk = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const double noise_dn = std::vector<double>{0, 0.7, 2, 4, 8}[seed % 5];
    const ImageU8 image = RandomFrame(seed, noise_dn, camera);
    for (int variant = 0; variant < 4; ++variant) {
      // The paper's preprocessing (no skipping, no texture gate), flooded from the border.
      RingPreprocessOptions whole_options = RingDetectorOptions::Paper().preprocess;
      whole_options.flood_from_origin_only = false;
      whole_options.blur_kernel_px = variant % 2 ? 5 : 3;
      whole_options.blur_sigma_px = variant % 2 ? 1.0 : 0.8;
      whole_options.close_gaps = variant >= 2;
      RingPreprocessOptions skip_options = whole_options;
      skip_options.skip_flat_regions = true;
      skip_options.skip_flat_gradient = variant != 1;  // variant 1: the range test alone
      const RingPreprocessResult whole = PreprocessForRings(image, whole_options);
      const RingPreprocessResult skip = PreprocessForRings(image, skip_options);
      ASSERT_EQ(whole.origin, Eigen::Vector2i::Zero());
      const Eigen::Vector2i o = skip.origin;
      const int w = skip.floodfill.width(), h = skip.floodfill.height();
      if (w * h < image.width() * image.height()) ++shrunk;
      ++compared;
      // Inside the window: the same values; outside: no edge and nothing enclosed.
      int mismatches = 0, outside = 0, blur_mismatches = 0;
      for (int y = 0; y < image.height(); ++y) {
        for (int x = 0; x < image.width(); ++x) {
          const uint8_t expected = whole.floodfill(x, y);
          const int xw = x - o.x(), yw = y - o.y();
          if (xw >= 0 && yw >= 0 && xw < w && yw < h) {
            mismatches += skip.floodfill(xw, yw) != expected;
          } else {
            outside += expected != 127;
          }
        }
      }
      // The blurred image where the sub-pixel refinement reads it: within 3 px of an edge.
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          if (skip.floodfill(x, y) != 255) continue;
          for (int dy = -3; dy <= 3; ++dy) {
            for (int dx = -3; dx <= 3; ++dx) {
              if (!skip.blurred.Contains(x + dx, y + dy)) continue;
              blur_mismatches += skip.blurred(x + dx, y + dy) != whole.blurred(x + dx + o.x(), y + dy + o.y());
            }
          }
        }
      }
      EXPECT_EQ(mismatches, 0) << "seed " << seed << " variant " << variant;
      EXPECT_EQ(outside, 0) << "seed " << seed << " variant " << variant;
      EXPECT_EQ(blur_mismatches, 0) << "seed " << seed << " variant " << variant;
    }
  }
  std::printf("[ring preprocess] %d frames compared, %d processed a smaller window\n", compared, shrunk);
  EXPECT_GT(shrunk, compared / 3);  // the test exercises the skipping, not only whole frames
}

// With 2 DN of noise every 16 px tile has a grey range over 5 DN, so the range test keeps the
// whole frame; the gradient test keeps the marker's box.
TEST(RingPreprocess, GradientTestSkipsNoisyBackground) {
  const CameraIntrinsics camera = testing::PaperCameraCrop(1024 - 320, 1024 - 240, 640, 480);
  testing::SynthOptions synth;
  synth.noise_sigma_dn = 2;
  const testing::SynthSheet sheet = testing::RingMarkerSheet(0, 0.09, testing::FacingPose(3, 0.4, 0.3, 0.2));
  const ImageU8 image = testing::RenderSheets(camera, {sheet}, synth);
  RingPreprocessOptions range_only = RingDetectorOptions::Default().preprocess;
  range_only.skip_flat_gradient = false;
  const RingPreprocessOptions gradient = RingDetectorOptions::Default().preprocess;
  ASSERT_TRUE(gradient.skip_flat_gradient);
  const RingPreprocessResult a = PreprocessForRings(image, range_only);
  const RingPreprocessResult b = PreprocessForRings(image, gradient);
  const double image_area = static_cast<double>(image.width()) * image.height();
  const double range_fraction = a.floodfill.width() * a.floodfill.height() / image_area;
  const double gradient_fraction = b.floodfill.width() * b.floodfill.height() / image_area;
  // The sheet: 0.09 m at 3 m is ~136 px across, ~6 % of the frame (its box up to ~10 %).
  std::printf("[ring preprocess] window: range test %.3f of the frame, gradient test %.3f\n",
              range_fraction, gradient_fraction);
  EXPECT_GT(range_fraction, 0.95);
  EXPECT_LT(gradient_fraction, 0.12);
}

// End to end: the default detector with and without skipping gives the same detections on
// noisy frames with markers (to 1e-9 px: window coordinates are shifted back in floating point).
TEST(RingPreprocess, DetectionsUnchangedBySkipping) {
  const CameraIntrinsics camera = testing::PaperCameraCrop(1024 - 260, 1024 - 160, 520, 320);
  RingDetectorOptions whole = RingDetectorOptions::Default();
  whole.preprocess.skip_flat_regions = false;
  const RingDetectorOptions skip = RingDetectorOptions::Default();
  int found = 0;
  for (uint64_t seed = 100; seed < 112; ++seed) {
    // Two markers, one in each half of the frame (centres 254 px apart), 2.2-3.2 m (sheets of
    // 128-186 px), tilted up to 45 deg.
    Rng rng(seed);
    std::vector<testing::SynthSheet> sheets;
    for (double side : {-1.0, 1.0}) {
      const double distance = rng.Uniform(2.2, 3.2);
      sheets.push_back(testing::RingMarkerSheet(0, 0.09, testing::FacingPose(distance, rng.Uniform(0, 0.8), rng.Uniform(0, M_PI),
                                                           rng.Uniform(0, 2 * M_PI), side * 0.028 * distance,
                                                           rng.Uniform(-0.01, 0.01) * distance)));
    }
    testing::SynthOptions synth;
    synth.samples_per_side = 2;
    synth.noise_sigma_dn = seed % 2 ? 2.0 : 0.0;
    synth.seed = seed;
    const ImageU8 image = testing::RenderSheets(camera, sheets, synth);
    const auto a = DetectRings(image, camera, whole);
    const auto b = DetectRings(image, camera, skip);
    ASSERT_EQ(a.size(), b.size()) << "seed " << seed;
    for (size_t i = 0; i < a.size(); ++i) {
      ++found;
      EXPECT_EQ(a[i].id, b[i].id);
      ASSERT_EQ(a[i].keypoints.size(), b[i].keypoints.size());
      for (size_t k = 0; k < a[i].keypoints.size(); ++k) {
        EXPECT_LT((a[i].keypoints[k].image_px - b[i].keypoints[k].image_px).norm(), 1e-9) << "seed " << seed;
      }
    }
  }
  std::printf("[ring preprocess] %d detections compared\n", found);
  EXPECT_GE(found, 20);  // of 24
}

// Step 2 visits only the pixels next to edge pixels: every segment it accepts must be, point
// for point and in order, a group of the full raster scan of all (0, 255) neighbour pairs
// keyed by the brute-force component labels, and the segments must come in the groups' order.
// Each of the three labellings (pixel union-find, OpenCV, runs) is checked this way.
TEST(RingPreprocess, SegmentsEqualTheFullScan) {
  Rng rng(4242);
  static constexpr int kOffsets[4][2] = {{1, 0}, {0, 1}, {-1, 1}, {1, 1}};
  int compared = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const int w = rng.UniformInt(8, 70), h = rng.UniformInt(8, 60);
    const double p_edge = rng.Uniform(0.02, 0.5), p_flood = rng.Uniform(0.0, 0.4);
    const ImageU8 f = testing::RandomFloodfill(rng, w, h, p_edge, p_flood);
    const ImageI32 labels = LabelFloodfillComponents(f);
    std::vector<std::pair<std::pair<int, int>, std::vector<Eigen::Vector2i>>> groups;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        for (const auto& o : kOffsets) {
          const int xn = x + o[0], yn = y + o[1];
          if (!f.Contains(xn, yn) || f(x, y) + f(xn, yn) != 255) continue;
          const bool zero_first = f(x, y) == 0;
          const std::pair<int, int> key = zero_first ? std::make_pair(labels(x, y), labels(xn, yn))
                                                     : std::make_pair(labels(xn, yn), labels(x, y));
          auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == key; });
          if (it == groups.end()) it = groups.insert(groups.end(), {key, {}});
          it->second.emplace_back(2 * x + o[0], 2 * y + o[1]);
        }
      }
    }
    // The paper's segmentation: the full scan keeps both sides of a curve as one group.
    EdgeSegmentationOptions options = RingDetectorOptions::Paper().segmentation;
    options.min_points = 1;
    options.sector_width_deg = 45;
    options.opencv_labelling = trial % 3 == 1;
    options.run_labelling = trial % 3 == 2;
    const auto segments = SegmentEdges(f, options);
    size_t next_group = 0;
    for (const EdgeSegment& segment : segments) {
      while (next_group < groups.size() && groups[next_group].second != segment.doubled_points) ++next_group;
      ASSERT_LT(next_group, groups.size()) << "trial " << trial << ": a segment is no group of the full scan (or out of order)";
      ++next_group;
      ++compared;
    }
  }
  EXPECT_GT(compared, 60);
}

// FloodFromBorder must give exactly what cv::floodFill (value 127, 4-connected, zero
// tolerance) from every 0-pixel of the border gives: random edge images from sparse to dense,
// 1-pixel strips included, with and without long background runs.
TEST(RingPreprocess, BorderFloodEqualsOpenCvFloodFill) {
  Rng rng(777);
  int flooded = 0, enclosed = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int w = rng.UniformInt(1, 90), h = rng.UniformInt(1, 70);
    const double p_edge = rng.Uniform(0.0, 0.7);
    ImageU8 ours = testing::RandomFloodfill(rng, w, h, p_edge, 0.0);
    // Some frames get edge lines across them, so that enclosed regions are large.
    if (trial % 2 == 0 && w > 4 && h > 4) {
      const int x = rng.UniformInt(1, w - 2), y = rng.UniformInt(1, h - 2);
      for (int i = 0; i < w; ++i) ours(i, y) = 255;
      for (int j = 0; j < h; ++j) ours(x, j) = 255;
    }
    ImageU8 expected = ours;
    cv::Mat m(h, w, CV_8UC1, expected.data());
    auto fill_from = [&](int x, int y) {
      if (expected(x, y) != 0) return;
      cv::floodFill(m, cv::Point(x, y), cv::Scalar(127), nullptr, cv::Scalar(0), cv::Scalar(0), 4);
    };
    for (int x = 0; x < w; ++x) {
      fill_from(x, 0);
      fill_from(x, h - 1);
    }
    for (int y = 0; y < h; ++y) {
      fill_from(0, y);
      fill_from(w - 1, y);
    }
    ZeroRuns left;
    FloodFromBorder(ours, &left);
    ASSERT_EQ(ours.pixels(), expected.pixels()) << "trial " << trial << " " << w << "x" << h;
    // The runs it leaves are those of the flooded image, with the same components (ids may
    // differ: compare the partitions through a map both ways).
    const ZeroRuns scanned(ours);
    ASSERT_EQ(left.row_start, scanned.row_start) << "trial " << trial;
    ASSERT_EQ(left.runs.size(), scanned.runs.size());
    std::map<int, int> left_to_scanned, scanned_to_left;
    for (size_t i = 0; i < left.runs.size(); ++i) {
      ASSERT_EQ(left.runs[i].a, scanned.runs[i].a);
      ASSERT_EQ(left.runs[i].b, scanned.runs[i].b);
      const auto a = left_to_scanned.emplace(left.root[i], scanned.root[i]).first;
      const auto b = scanned_to_left.emplace(scanned.root[i], left.root[i]).first;
      ASSERT_EQ(a->second, scanned.root[i]) << "trial " << trial << " run " << i;
      ASSERT_EQ(b->second, left.root[i]) << "trial " << trial << " run " << i;
    }
    for (uint8_t v : ours.pixels()) {
      flooded += v == 127;
      enclosed += v == 0;
    }
  }
  // Both kinds of 0-pixel occur often enough for the comparison to mean something.
  EXPECT_GT(flooded, 100000);
  EXPECT_GT(enclosed, 20000);
}

}  // namespace
}  // namespace ringsim
