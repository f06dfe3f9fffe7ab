// The ring detector's texture gate (RingPreprocessOptions::max_tile_edge_density): the tile
// rule itself, the measurement behind its threshold (the densest window of Canny edges over
// rendered markers, printed), that it costs no marker, and that it clears texture.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/marker_geometry.h"
#include "core/rng.h"
#include "detector/ring_detector.h"
#include "detector/ring_edges.h"
#include "tests/ring_synth.h"

namespace ringsim {
namespace {

using testing::RenderSheets;
using testing::RingMarkerSheet;
using testing::SynthOptions;

// Tiles of random densities on both sides of the threshold (and partial tiles at the right and
// bottom): a tile is cleared exactly when its edge pixels exceed max_density of its pixels,
// and nothing outside the cleared tiles changes.
TEST(TextureGate, ClearsExactlyTheTilesAboveTheDensity) {
  Rng rng(404);
  for (int trial = 0; trial < 40; ++trial) {
    const int tile = 8 << (trial % 3);
    const int w = static_cast<int>(rng.Uniform(1, 7) * tile) + 3, h = static_cast<int>(rng.Uniform(1, 5) * tile) + 5;
    const double max_density = rng.Uniform(0.1, 0.6);
    ImageU8 edges(w, h);
    const int tiles_x = (w + tile - 1) / tile, tiles_y = (h + tile - 1) / tile;
    std::vector<double> p(tiles_x * tiles_y);
    for (double& v : p) v = std::clamp(max_density + rng.Uniform(-0.15, 0.15), 0.0, 1.0);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) edges(x, y) = rng.Uniform() < p[(y / tile) * tiles_x + x / tile] ? 255 : 0;
    }
    std::vector<bool> dense(tiles_x * tiles_y);
    int expected_tiles = 0, expected_pixels = 0;
    for (int ty = 0; ty < tiles_y; ++ty) {
      for (int tx = 0; tx < tiles_x; ++tx) {
        int n = 0, area = 0;
        for (int y = ty * tile; y < std::min(h, (ty + 1) * tile); ++y) {
          for (int x = tx * tile; x < std::min(w, (tx + 1) * tile); ++x) {
            n += edges(x, y) == 255;
            ++area;
          }
        }
        dense[ty * tiles_x + tx] = n > max_density * area;
        expected_tiles += dense[ty * tiles_x + tx];
        if (dense[ty * tiles_x + tx]) expected_pixels += n;
      }
    }
    ImageU8 gated = edges;
    int cleared = 0;
    EXPECT_EQ(ClearTexturedTiles(gated, tile, max_density, &cleared), expected_tiles) << "trial " << trial;
    EXPECT_EQ(cleared, expected_pixels) << "trial " << trial;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const bool in_dense = dense[(y / tile) * tiles_x + x / tile];
        ASSERT_EQ(gated(x, y), in_dense ? 0 : edges(x, y)) << "trial " << trial << " (" << x << ", " << y << ")";
      }
    }
  }
}

// Largest share of edge pixels in any tile_px x tile_px window (every offset, not only the
// aligned tiles the gate uses, so the figure bounds them all).
double DensestWindow(const ImageU8& floodfill, int tile_px) {
  cv::Mat edges(floodfill.height(), floodfill.width(), CV_8UC1, const_cast<uint8_t*>(floodfill.data()));
  cv::Mat ones = (edges == 255) / 255, sums;
  cv::integral(ones, sums, CV_32S);
  int best = 0;
  for (int y = 0; y + tile_px <= edges.rows; ++y) {
    for (int x = 0; x + tile_px <= edges.cols; ++x) {
      best = std::max(best, sums.at<int>(y + tile_px, x + tile_px) - sums.at<int>(y, x + tile_px) -
                                sums.at<int>(y + tile_px, x) + sums.at<int>(y, x));
    }
  }
  // A crop smaller than a tile: its whole area is the window.
  if (edges.rows < tile_px || edges.cols < tile_px) {
    return cv::countNonZero(edges == 255) / static_cast<double>(tile_px * tile_px);
  }
  return best / static_cast<double>(tile_px * tile_px);
}

// The measurement behind the threshold: markers at 0.6-8 m on the paper's camera (outer
// radius ~5-70 px), tilt 0-76 deg, noise 0-8 DN, blur sigma 0-4 px, lens distortion on a third.
// The densest window of the default preset's Canny edges stays below the threshold with a
// margin of 1.5 (the threshold is twice the measured worst), and the gate changes no
// detection: the same ids at the same centres with the gate on and off.
TEST(TextureGate, MarkersStayWellBelowTheThresholdAndKeepTheirDetections) {
  Rng rng(9191);
  const RingDetectorOptions gated = RingDetectorOptions::Default();
  RingDetectorOptions ungated = gated;
  ungated.preprocess.max_tile_edge_density = 1.0;
  RingPreprocessOptions measure = ungated.preprocess;
  measure.skip_flat_regions = false;  // the whole crop, edges exactly as the detector sees them
  const double threshold = gated.preprocess.max_tile_edge_density;
  const int tile = gated.preprocess.texture_tile_px;
  ASSERT_LT(threshold, 1.0) << "the default preset has the gate on";
  double worst = 0;
  int found = 0, frames = 0;
  for (int trial = 0; trial < 96; ++trial) {
    // Every id the default decodes.
    const testing::MarkerTrial t = testing::RandomMarkerTrial(rng, trial, gated.decode.code_book_size);
    const double distance = t.distance_m, tilt_deg = t.tilt_deg;
    const int id = t.id;
    const Rigid3d& pose = t.pose;
    const CameraIntrinsics& crop = t.camera;
    SynthOptions synth;
    synth.samples_per_side = 3;
    synth.noise_sigma_dn = rng.Uniform(0, 8);
    synth.seed = 700 + trial;
    ImageU8 image = RenderSheets(crop, {RingMarkerSheet(id, 0.09, pose)}, synth);
    const double blur = trial % 4 == 3 ? rng.Uniform(0.5, 4.0) : 0;
    testing::GaussianBlurInPlace(&image, blur);
    ++frames;
    const double density = DensestWindow(PreprocessForRings(image, measure).floodfill, tile);
    worst = std::max(worst, density);
    EXPECT_LT(density, threshold / 1.5) << "trial " << trial << ": distance " << distance << " m, tilt "
                                        << tilt_deg << " deg, noise " << synth.noise_sigma_dn << ", blur " << blur;
    const auto with_gate = DetectRings(image, crop, gated);
    const auto without_gate = DetectRings(image, crop, ungated);
    ASSERT_EQ(with_gate.size(), without_gate.size()) << "trial " << trial;
    for (size_t i = 0; i < with_gate.size(); ++i) {
      EXPECT_EQ(with_gate[i].id, without_gate[i].id) << "trial " << trial;
      EXPECT_LT((with_gate[i].centre_px - without_gate[i].centre_px).norm(), 1e-9) << "trial " << trial;
      found += with_gate[i].id == id;
    }
  }
  std::printf("texture gate: densest %d px window of edges over %d rendered markers: %.3f (threshold %.2f); "
              "%d found, the same with the gate off\n", tile, frames, worst, threshold, found);
  EXPECT_GE(found, frames * 8 / 10);  // the sample holds markers the detector finds
}

// Uniform noise (every pixel's neighbours unrelated): every tile is texture. The gate clears
// nearly all edges, and the segmentation has next to nothing left to do.
TEST(TextureGate, ClearsUniformNoise) {
  Rng rng(77);
  ImageU8 noise(640, 480);
  for (auto& v : noise.pixels()) v = static_cast<uint8_t>(rng.Uniform(0, 256));
  const RingDetectorOptions options = RingDetectorOptions::Default();
  RingDetectorCounters stats;
  EXPECT_TRUE(DetectRings(noise, testing::PaperCameraCrop(0, 0, 640, 480), options, &stats).empty());
  const RingPassCounters& first = stats.attempts.at(0).pass;
  const int tiles = (640 / options.preprocess.texture_tile_px) * (480 / options.preprocess.texture_tile_px);
  std::printf("noise 640 x 480: %d of %d tiles cleared, %d edge pixels cleared, %d kept, %d segments\n",
              first.preprocess.textured_tiles, tiles, first.preprocess.textured_edge_pixels,
              first.preprocess.edge_pixels, first.segmentation.segments);
  EXPECT_GE(first.preprocess.textured_tiles, tiles * 9 / 10);
  EXPECT_LT(first.preprocess.edge_pixels, first.preprocess.textured_edge_pixels / 50);
}

}  // namespace
}  // namespace ringsim
