// Row runs of equal pixels and their connected components: the union-find that the ring
// detector's flood fill (FloodFromBorder) and edge segmentation (ring_segment.h) share.
#pragma once

#include <cstdint>
#include <vector>

#include "core/image.h"

namespace ringsim {

// The values of the ring detector's edge map (steps 1-2): an edge pixel, and a pixel the
// flood from the border reached; every other pixel is 0.
inline constexpr uint8_t kEdge = 255;
inline constexpr uint8_t kFlooded = 127;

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

// Sets every 0-pixel that is 4-connected to the image's border to 127 (flooded): what
// cv::floodFill with value 127, 4-connectivity and zero tolerance gives from every 0-pixel of
// the border (RingPreprocessOptions::flood_from_origin_only = false). `enclosed` (may be null)
// gets the 0-runs left, which are ZeroRuns of the flooded image (the same runs, the same
// components; ids are the runs' ids before the flood), so that SegmentEdges need not scan the
// image for them again.
void FloodFromBorder(ImageU8& f, ZeroRuns* enclosed = nullptr);

}  // namespace ringsim
