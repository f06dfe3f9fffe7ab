// Step 2 of the Circular-ring detector (Yu et al. 2021, section 4.2): union-find edge
// segmentation with the characteristic value G (eqs. 3-4) and the eight-region continuity
// test (eq. 5), read as ring_edges.h describes.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "detector/ring_runs.h"

namespace ringsim {

class OptionCheck;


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
  // int32 arrays, whose fresh pages alone cost more than the runs' union-find).
  bool run_labelling = true;  // paper preset: false
  // A Canny curve with a gap (one missing pixel on a noisy edge is enough) no longer separates
  // the regions on its two sides, so one (region, curve) pair holds the points of both sides:
  // two concentric sheets about 1 px apart whose G terms have opposite signs, fitted as one
  // ellipse of the mean radius that pairs with nothing. true: such a segment, when the
  // minority sign holds at least split_min_fraction of its points, is split by the sign of
  // each point's term (X - Xbar) g_x + (Y - Ybar) g_y into the two sides, each screened
  // alone (docs/decisions.md, "Ring detector front half").
  bool split_two_sided = true;  // paper preset: false
  double split_min_fraction = 0.25;  // (0, 0.5]
  void CheckInto(OptionCheck* check) const;  // first out-of-range field, by name
};

struct EdgeSegmentationCounters {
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
// Only their storage is reused; results never depend on it. Fresh arrays are page faults on
// every call under glibc's default malloc settings, which return large freed blocks to the
// kernel (docs/decisions.md, "Working arrays kept between calls").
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
                                      EdgeSegmentationCounters* stats = nullptr);
// Same on a window of an image_width x image_height image whose top-left pixel is `origin`:
// points come out in whole-image coordinates, rule (2) uses the whole image's perimeter.
// `enclosed_runs` (may be null): ZeroRuns(floodfill), when the caller has them already
// (RingPreprocessResult::enclosed_runs); run_labelling then uses them instead of a new scan.
std::vector<EdgeSegment> SegmentEdges(const ImageU8& floodfill, const Eigen::Vector2i& origin,
                                      int image_width, int image_height,
                                      const EdgeSegmentationOptions& options,
                                      EdgeSegmentationCounters* stats = nullptr,
                                      const ZeroRuns* enclosed_runs = nullptr);
// The same into `segments`, reusing its elements' storage and `scratch`'s arrays (may be null):
// a caller that segments frame after frame keeps both (RingBuffers).
void SegmentEdgesInto(const ImageU8& floodfill, const Eigen::Vector2i& origin, int image_width,
                      int image_height, const EdgeSegmentationOptions& options,
                      EdgeSegmentationCounters* stats, const ZeroRuns* enclosed_runs,
                      SegmentScratch* scratch, std::vector<EdgeSegment>& segments);

// Component labels of the floodfill image by the connectivity rules above (255: 8-connected,
// 0: 4-connected, 127: label -1). Labels are union-find roots (pixel indices).
ImageI32 LabelFloodfillComponents(const ImageU8& floodfill);

}  // namespace ringsim
