// Steps 1-2 of the Circular-ring detector (Yu et al. 2021, sections 4.1-4.2):
// preprocessing (Gaussian blur, Canny, flood fill from a corner) and union-find edge
// segmentation with the characteristic value G (eqs. 3-4) and the eight-region
// continuity test (eq. 5).
//
// Reading of section 4.2 (the paper is terse; eqs. 3-4 and the offsets 0.0511/-0.0285 are
// AprilTag 3's `do_gradient_clusters` / `fit_quad`, so we read them the AprilTag way):
//  - the "Floodfill image" holds 255 on Canny edges, 127 where the flood fill reached and
//    0 in regions the fill could not reach (regions enclosed by closed edges);
//  - union-find joins equal neighbours: 255-pixels 8-connected (Canny curves are 8-connected),
//    0-pixels 4-connected (a thin 8-connected curve separates only 4-connected regions, and the
//    flood fill is 4-connected too, so the two agree); 127 takes no part ("removed");
//  - every neighbour pair (x, y), (x + i, y + j) with f + f' = 255 (one edge pixel, one
//    enclosed pixel; (i, j) in {(1,0), (0,1), (-1,1), (1,1)} so each pair is seen once) gives
//    an edge point at the pair's midpoint, stored doubled (X, Y) = (2x + i, 2y + j);
//  - an "edge" is the set of points sharing the same (enclosed region, edge curve) pair, so
//    one ring yields one edge inside its outer curve (G > 0) and one outside its inner curve
//    (G < 0): the two boundaries of the black annulus;
//  - G = sum((X - Xbar) g_x + (Y - Ybar) g_y) with g pointing from the 0-pixel to the
//    255-pixel; the paper clamps negative g_x, g_y to 0 (kept as an option: with the clamp only
//    half the points count but every counted term has the sign of the whole sum).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "detector/canny.h"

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
  // bounding box of the other tiles from those same derivatives. Sensor noise of 2 DN makes
  // every tile fail the range test (8 R >= canny_low) while the Sobel magnitude of the
  // blurred background stays near 20: without this the whole frame is processed.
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
  // On by default: the same frames missed markers at 56, 64, 68 deg and 1300 us, where a gap
  // let the flood fill into ring C's annulus.
  bool close_gaps = true;  // paper preset: false
  bool close_gaps_to_sides = false;
  // Texture gate: the Canny edges of a tile of texture_tile_px (aligned to the processed
  // window) are cleared when they are more than max_tile_edge_density of its pixels. A ring
  // marker's thin Canny curves never fill a tile like that: the worst 32 px window over a
  // marker of r_o 5-20 px, tilt 0-76 deg, noise 0-8 DN and blur 0-4 px holds 17 % edge
  // pixels (tests/ring_texture_test.cc measures it on renders and synthetic markers), while
  // random noise, foliage and fabric hold 30-50 %, and each of their edge pixels costs the
  // flood fill, the segmentation and the ellipse fits (4000 x 3000 noise: 15 s without the
  // gate). 1 turns the gate off (the paper has none). (0, 1].
  // The default is twice the densest window measured on markers (0.17).
  double max_tile_edge_density = 0.34;  // paper preset: 1.0
  int texture_tile_px = 32;  // [8, 256]
  void CheckInto(OptionCheck* check) const;  // first out-of-range field, by name
  bool Check() const;
};

struct RingPreprocessStats {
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

// Union-find over element indices (pixels, or runs of pixels) with path halving and union by
// size. Public so that the test can compare it with a brute-force labelling.
class UnionFind {
 public:
  explicit UnionFind(int size = 0);
  void Reset(int size);  // `size` singletons again, keeping the storage
  int Find(int a);
  void Union(int a, int b);
  int SetSize(int a) { return size_[Find(a)]; }

 private:
  std::vector<int32_t> parent_;
  std::vector<int32_t> size_;
};

// The 0-pixels of an image as runs along rows, and their 4-connected components: the runs
// of consecutive rows that share a column are one component. (BuildOf and BuildFromMasks make
// the same of other pixels, the edge pixels' 8-connected runs among them.)
struct ZeroRuns {
  ZeroRuns() = default;
  explicit ZeroRuns(const ImageU8& f) { Build(f); }
  void Build(const ImageU8& f);  // the runs of f (storage kept from an earlier Build)
  // The same for the pixels equal to `value`, 4- or 8-connected (for the edge pixels' runs).
  void BuildOf(const ImageU8& f, uint8_t value, bool eight_connected);
  // The same from row masks made already (detector/row_bits.h): row y's `words` words at
  // masks + y * words, for `height` rows.
  void BuildFromMasks(const uint64_t* masks, int words, int height, bool eight_connected);
  void Clear() {                 // no rows (storage kept)
    runs.clear();
    row_start.clear();
    root.clear();
  }
  struct Run {
    int a, b;  // columns [a, b] of a row
  };
  std::vector<Run> runs;       // row by row, left to right
  std::vector<int> row_start;  // row y's runs are [row_start[y], row_start[y + 1])
  std::vector<int> root;       // a component id of each run (a run index)
  // Working storage of Build (row_mask: the image's row masks) and FloodFromBorder (flags),
  // kept so that a ZeroRuns reused from call to call allocates nothing (see SegmentScratch);
  // contents unspecified.
  UnionFind uf;
  std::vector<uint64_t> row_mask;
  std::vector<uint8_t> flags;
};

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

// Sets every 0-pixel that is 4-connected to the image's border to 127 (flooded): what
// cv::floodFill with value 127, 4-connectivity and zero tolerance gives from every 0-pixel of
// the border (RingPreprocessOptions::flood_from_origin_only = false). `enclosed` (may be null)
// gets the 0-runs left, which are ZeroRuns of the flooded image (the same runs, the same
// components; ids are the runs' ids before the flood), so that SegmentEdges need not scan the
// image for them again.
void FloodFromBorder(ImageU8& f, ZeroRuns* enclosed = nullptr);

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
// after frame keeps one (the registry's ring detector does, and DetectRings takes one). Fresh
// derivative images, blurred windows and edge maps were paged in on every call, and those page
// faults were about a third of a warm call's time on photographs (docs/decisions.md, "Ring
// detector: buffers reused between calls"). Any size works; contents between calls are
// unspecified.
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
                                        RingPreprocessStats* stats = nullptr);
// The same into `result`, reusing its images' storage and `scratch`'s buffers (either may hold
// anything from an earlier call, of any size); scratch may be null.
void PreprocessForRingsInto(const ImageU8& image, const RingPreprocessOptions& options,
                            RingPreprocessResult& result, RingPreprocessStats* stats, RingScratch* scratch);

// One edge: points of one (enclosed region, edge curve) pair.
struct EdgeSegment {
  std::vector<Eigen::Vector2i> doubled_points;  // (X, Y) = 2 * pixel midpoint
  std::vector<Eigen::Vector2i> edge_pixels;     // the 255-pixel of each pair (repeats allowed)
  double g = 0;                                 // characteristic value G of eq. 4
  Eigen::Vector2d centre_doubled = Eigen::Vector2d::Zero();  // (Xbar, Ybar) of eq. 4
};

struct EdgeSegmentationOptions {
  int min_points = 7;                // rule (1): more than six points, [1, inf)
  // rule (2): fewer points than max_points_ratio * image perimeter 2 (W + H), (0, inf).
  double max_points_ratio = 1.0;
  // true: eq. 3 as written (see the header comment).
  bool clamp_negative_gradient = false;  // paper preset: true
  double centre_offset_x = 0.0511;      // delta-x of eq. 4, doubled px, |.| < 1
  double centre_offset_y = -0.0285;     // delta-y of eq. 4, doubled px, |.| < 1
  // Continuity (eq. 5): eight sectors starting at k * 45 deg, each sector_width_deg wide,
  // must each hold an edge point. (0, 45].
  // The default, eight 45-degree sectors, covers the whole circle (no gap wider than 45 deg):
  // at the 5 px outer radius we must find, the inner curve has ~20 edge points and the
  // paper's 10-degree sectors (0.5 px of arc) are often empty.
  double sector_width_deg = 45;  // paper preset: 10
  // false: the union-find below (the paper's step); true: cv::connectedComponents for the same
  // labelling (identical segments, faster on big enclosed regions such as other markers' cells,
  // slower where most pixels are flooded, which the union-find skips). No preset uses it now:
  // run_labelling is faster than both.
  bool opencv_labelling = false;
  // true (takes precedence over opencv_labelling): the same partition from runs instead of
  // pixels. 0-pixels are joined as horizontal runs (4-connected runs of consecutive rows that
  // share a column), edge pixels through per-row lists of their columns; both are union-finds
  // over a few thousand elements instead of one over every pixel of the window (two w x h
  // int32 arrays, whose fresh pages alone cost ~1 ms per 2048 x 2048 frame here).
  bool run_labelling = true;  // paper preset: false
  // A Canny curve with a gap (one missing pixel on a noisy edge is enough) no longer separates
  // the regions on its two sides, so one (region, curve) pair holds the points of both sides:
  // two concentric sheets about 1 px apart whose G terms have opposite signs, fitted as one
  // ellipse of the mean radius that pairs with nothing. true: such a segment, when the
  // minority sign holds at least split_min_fraction of its points, is split by the sign of
  // each point's term (X - Xbar) g_x + (Y - Ybar) g_y into the two sides, each screened
  // alone. (Seen on the physical-camera frames of the section 5.1 sweeps: 8, 12 and 76 deg.)
  bool split_two_sided = true;  // paper preset: false
  double split_min_fraction = 0.25;  // (0, 0.5]
  void CheckInto(OptionCheck* check) const;  // first out-of-range field, by name
  bool Check() const;
};

struct EdgeSegmentationStats {
  double union_find_ms = 0;
  double cluster_ms = 0;
  int segments = 0;               // (region, curve) pairs found
  int rejected_too_few = 0;       // rule (1)
  int rejected_too_many = 0;      // rule (2)
  int rejected_discontinuous = 0; // eq. 5
  int split_two_sided = 0;        // segments split into their two sides (split_two_sided)
  int accepted = 0;
};

// SegmentEdges' working arrays (the pairs, their sort, the row masks and labels), kept from
// one call to the next by a caller that segments frame after frame (RingBuffers holds one).
// Only their storage is reused; results never depend on it. In a second call, fresh arrays
// cost ~150 page faults per 0.3 MP photograph, a third of that call's time, in a program with
// glibc's default malloc settings (it returns large freed blocks to the kernel, and on these
// machines a fault costs microseconds); docs/decisions.md, "Working arrays kept between calls".
class SegmentScratch {
 public:
  SegmentScratch();
  ~SegmentScratch();
  SegmentScratch(SegmentScratch&&) noexcept;
  SegmentScratch& operator=(SegmentScratch&&) noexcept;
  struct Arrays;  // defined in ring_edges.cc
  Arrays& arrays() { return *arrays_; }

 private:
  std::unique_ptr<Arrays> arrays_;
};

std::vector<EdgeSegment> SegmentEdges(const ImageU8& floodfill,
                                      const EdgeSegmentationOptions& options,
                                      EdgeSegmentationStats* stats = nullptr);
// Same on a window of an image_width x image_height image whose top-left pixel is `origin`:
// points come out in whole-image coordinates, rule (2) uses the whole image's perimeter.
// `enclosed_runs` (may be null): ZeroRuns(floodfill), when the caller has them already
// (RingPreprocessResult::enclosed_runs); run_labelling then uses them instead of a new scan.
std::vector<EdgeSegment> SegmentEdges(const ImageU8& floodfill, const Eigen::Vector2i& origin,
                                      int image_width, int image_height,
                                      const EdgeSegmentationOptions& options,
                                      EdgeSegmentationStats* stats = nullptr,
                                      const ZeroRuns* enclosed_runs = nullptr);
// The same into `segments`, reusing its elements' storage and `scratch`'s arrays (may be null):
// a caller that segments frame after frame keeps both (RingBuffers).
void SegmentEdgesInto(const ImageU8& floodfill, const Eigen::Vector2i& origin, int image_width,
                      int image_height, const EdgeSegmentationOptions& options,
                      EdgeSegmentationStats* stats, const ZeroRuns* enclosed_runs,
                      SegmentScratch* scratch, std::vector<EdgeSegment>& segments);

// Component labels of the floodfill image by the connectivity rules above (255: 8-connected,
// 0: 4-connected, 127: label -1). Labels are union-find roots (pixel indices).
ImageI32 LabelFloodfillComponents(const ImageU8& floodfill);

}  // namespace ringsim
