// Step 1 of the Circular-ring detector (Yu et al. 2021, section 4.1): Gaussian blur, Canny,
// flood fill from the border, with the exact shortcuts that skip flat and textured regions.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "detector/canny.h"
#include "detector/ring_runs.h"

namespace ringsim {

class OptionCheck;

struct RingPreprocessOptions {
  // Gaussian kernel side, odd, [1, 31] (1 disables the blur), and sigma, px, (0, 10]. Less
  // blur than the paper's 5 x 5, sigma 1: at 5 px outer radius and 60 deg tilt the white disc
  // inside a ring is 2.5 px across its minor axis, which the paper's blur all but erases.
  int blur_kernel_px = 3;      // paper preset: 5
  double blur_sigma_px = 0.8;  // paper preset: 1.0
  double canny_low = 40;        // Canny hysteresis low threshold (Sobel 3x3 units), (0, 1000]
  double canny_high = 100;      // Canny high threshold, [canny_low, 1000]
  // true: flood fill from pixel (0, 0) only (the paper); false: from every non-edge pixel
  // on the image border, so a corner edge pixel or a closed curve touching (0, 0) does not
  // leave the whole background enclosed.
  bool flood_from_origin_only = false;  // paper preset: true
  // Skip flat regions (needs flood_from_origin_only = false): tiles of flat_tile_px whose raw
  // grey range R over the tile grown by the blur radius + 1 has 8 R < canny_low cannot hold
  // a Canny edge (the 3x3 Sobel L1 magnitude is at most 8 R), so blur, Canny, flood fill and
  // union-find run on the bounding box of the other tiles only. Exact, not a heuristic: the
  // edge image is the same as the whole-image one.
  bool skip_flat_regions = true;  // paper preset: false
  int flat_tile_px = 16;  // [4, 256]
  // With skip_flat_regions, a second exact test on what the range test keeps: tiles whose
  // largest Canny magnitude |g_x| + |g_y| (3x3 Sobel of the blurred window, the values Canny
  // itself uses) is <= canny_low hold no edge pixel either, and Canny then runs on the
  // bounding box of the other tiles from those same derivatives. Sensor noise makes every
  // tile fail the range test (8 R >= canny_low) while the Sobel magnitude of the blurred
  // background stays below canny_low: without this the whole frame is processed.
  bool skip_flat_gradient = true;  // paper preset: false
  // Close one-pixel gaps in Canny curves: a curve end (an edge pixel whose 1-3 edge
  // neighbours form one group) with another end 2 px (Chebyshev) ahead of it, within 66 deg
  // of the direction away from its neighbours and facing back, gets the pixel between them
  // set. A gap lets the flood fill or a neighbouring region into a ring (its curves' segments
  // are then lost or two-sided); noisy edges of a saturated white sheet break often (the
  // physical-camera frames of the section 5.1 sweeps). Closed curves have no ends, so two of
  // them 1 px apart are not joined.
  // close_gaps_to_sides: the pixel ahead may also be the side of a curve (the branch a noisy
  // edge split from). Closes more gaps, but a spur can then bridge the 2-3 px annulus of a
  // ring seen at 70+ deg: the ring detector uses it only for a retry (ring_detector.cc).
  // close_gaps is on by default because those frames miss markers where a gap lets the flood
  // fill into a ring's annulus (docs/decisions.md, "Ring detector front half").
  bool close_gaps = true;  // paper preset: false
  bool close_gaps_to_sides = false;
  // Texture gate: the Canny edges of a tile of texture_tile_px (aligned to the processed
  // window) are cleared when they are more than max_tile_edge_density of its pixels. A ring
  // marker's thin Canny curves never fill a tile like that (tests/ring_texture_test.cc
  // measures the densest window on renders and synthetic markers), while random noise,
  // foliage and fabric fill it about twice as densely, and each of their edge pixels costs the
  // flood fill, the segmentation and the ellipse fits. 1 turns the gate off (the paper has
  // none). (0, 1]. The default is twice the densest window measured on markers
  // (docs/decisions.md, "Ring detector front half").
  double max_tile_edge_density = 0.34;  // paper preset: 1.0
  int texture_tile_px = 32;  // [8, 256]
  void CheckInto(OptionCheck* check) const;  // first out-of-range field, by name
};

struct RingPreprocessCounters {
  double blur_ms = 0;
  double canny_ms = 0;
  double flood_ms = 0;
  int edge_pixels = 0;
  int gaps_closed = 0;  // pixels set by close_gaps
  int textured_tiles = 0;         // tiles whose edges the texture gate cleared
  int textured_edge_pixels = 0;   // edge pixels it cleared (not in edge_pixels)
};

// RingPreprocessOptions' texture gate on a Canny image (255 edge, 0 else): clears the edges of
// every tile_px tile whose edge pixels exceed max_density of its pixels (edge tiles: of the
// pixels inside the image). Returns the tiles cleared; *cleared_pixels gets the pixels.
int ClearTexturedTiles(ImageU8& edges, int tile_px, double max_density, int* cleared_pixels = nullptr);

struct RingPreprocessResult {
  // Both images cover the processed window [origin, origin + size) of the input (the whole
  // image unless skip_flat_regions found flat margins; empty when everything is flat).
  Eigen::Vector2i origin = Eigen::Vector2i::Zero();
  ImageU8 blurred;    // the Gaussian-blurred input (kept for sub-pixel edge refinement)
  ImageU8 floodfill;  // 255 edge, 127 flooded (removed), 0 enclosed
  // With flood_from_origin_only = false: the 0-runs of floodfill (FloodFromBorder's `enclosed`),
  // for SegmentEdges; empty otherwise.
  bool has_enclosed_runs = false;
  ZeroRuns enclosed_runs;
};

// CloseCurveGaps' working arrays: storage only, kept between calls by RingScratch (see
// SegmentScratch for why).
struct CurveGapScratch {
  struct End {
    int x, y;
    double ax, ay;  // the direction from the end's neighbours to the end
  };
  std::vector<End> ends;
  std::vector<uint64_t> edge_mask, end_mask;
  std::vector<int> ends_before;
  std::vector<Eigen::Vector2i> fill;
};

// RingPreprocessOptions::close_gaps (to_sides: close_gaps_to_sides) on a Canny image (255 edge,
// 0 else); returns the pixels set. `scratch` may be null.
int CloseCurveGaps(ImageU8& edges, bool to_sides, CurveGapScratch* scratch = nullptr);

// Buffers that the preprocessing reuses from one call to the next: a detector that runs frame
// after frame keeps one (the registry's ring detector does, and DetectRings takes one), so
// that derivative images, blurred windows and edge maps are not paged in again on every call
// (docs/decisions.md, "Ring detector: buffers reused between calls"). Any size works;
// contents between calls are unspecified.
struct RingScratch {
  Image<int16_t> dx, dy;   // 3x3 Sobel of the blurred window (grown by the blur radius + 1)
  ImageU8 grown_blurred;   // that blurred window
  ImageU8 window_copy;     // the contiguous copy of the window of non-flat tiles
  CurveGapScratch gaps;
  CannyScratch canny;
  // The gradient test's bands of rows: input, blurred, 3x3 Sobel.
  ImageU8 band_in, band_blurred;
  Image<int16_t> band_dx, band_dy;
};

RingPreprocessResult PreprocessForRings(const ImageU8& image, const RingPreprocessOptions& options,
                                        RingPreprocessCounters* stats = nullptr);
// The same into `result`, reusing its images' storage and `scratch`'s buffers (either may hold
// anything from an earlier call, of any size); scratch may be null.
void PreprocessForRingsInto(const ImageU8& image, const RingPreprocessOptions& options,
                            RingPreprocessResult& result, RingPreprocessCounters* stats, RingScratch* scratch);
}  // namespace ringsim
