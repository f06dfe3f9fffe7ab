#include "detector/ring_segment.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "core/option_check.h"
#include "core/timing.h"
#include "detector/row_bits.h"

namespace ringsim {

void EdgeSegmentationOptions::CheckInto(OptionCheck* c) const {
  c->AtLeast("min_points", min_points, 1);
  c->Above("max_points_ratio", max_points_ratio, 0.0);
  c->Below("centre_offset_x", std::abs(centre_offset_x), 1.0);
  c->Below("centre_offset_y", std::abs(centre_offset_y), 1.0);
  c->Above("sector_width_deg", sector_width_deg, 0.0);
  c->AtMost("sector_width_deg", sector_width_deg, 45.0);
  c->Above("split_min_fraction", split_min_fraction, 0.0);
  c->AtMost("split_min_fraction", split_min_fraction, 0.5);
}

namespace {

// Open-addressing map from 64-bit keys to dense indices (linear probing, power-of-two table
// grown at half load). std::unordered_map allocated a node per key: on noise, where nearly
// every (region, curve) pair is new, that was most of the segmentation's time.
class FlatKeyIndex {
 public:
  // The index stored for `key`, or `next` after storing it.
  int FindOrInsert(uint64_t key, int next) {
    if (2 * (size_ + 1) > slots_.size()) Grow();
    size_t i = Hash(key) & (slots_.size() - 1);
    while (true) {
      Slot& s = slots_[i];
      if (s.index < 0) {
        s = {key, next};
        ++size_;
        return next;
      }
      if (s.key == key) return s.index;
      i = (i + 1) & (slots_.size() - 1);
    }
  }

 private:
  struct Slot {
    uint64_t key;
    int index;
  };
  static size_t Hash(uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return static_cast<size_t>(k);
  }
  void Grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(std::max<size_t>(64, 2 * old.size()), Slot{0, -1});
    size_ = 0;
    for (const Slot& s : old) {
      if (s.index >= 0) FindOrInsert(s.key, s.index);
    }
  }
  std::vector<Slot> slots_;
  size_t size_ = 0;
};

// Joins equal neighbours: 255 8-connected, 0 4-connected, 127 never.
void UnionPixels(const ImageU8& f, UnionFind& uf) {
  const int w = f.width(), h = f.height();
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = f.row(y);
    const uint8_t* next = y + 1 < h ? f.row(y + 1) : nullptr;
    for (int x = 0; x < w; ++x) {
      const uint8_t v = row[x];
      if (v == kFlooded) continue;
      const int p = y * w + x;
      if (x + 1 < w && row[x + 1] == v) uf.Union(p, p + 1);
      if (!next) continue;
      if (next[x] == v) uf.Union(p, p + w);
      if (v == kEdge) {
        if (x > 0 && next[x - 1] == v) uf.Union(p, p + w - 1);
        if (x + 1 < w && next[x + 1] == v) uf.Union(p, p + w + 1);
      }
    }
  }
}

}  // namespace

ImageI32 LabelFloodfillComponents(const ImageU8& floodfill) {
  const int w = floodfill.width(), h = floodfill.height();
  UnionFind uf(w * h);
  UnionPixels(floodfill, uf);
  ImageI32 labels(w, h, -1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (floodfill(x, y) != kFlooded) labels(x, y) = uf.Find(y * w + x);
    }
  }
  return labels;
}

namespace {

// The edge (255) and 0-pixels of a floodfill image as row masks (detector/row_bits.h), with
// what a pixel's rank needs: the number of edge pixels, and of 0-runs started, in the rows and
// words before each word. An edge pixel's index among the image's edge pixels in raster order,
// and the index of the 0-run that holds a 0-pixel in ZeroRuns' order, are then a prefix count
// and one popcount: no search, no cursor.
class FloodfillBits {
 public:
  void Build(const ImageU8& f) {
    words_ = MaskWords(f.width());
    height_ = f.height();
    // One row more, empty: the row below the last, which the pair scan reads as "no pixels".
    const size_t n = static_cast<size_t>(words_) * (height_ + 1);
    edge_.assign(n, 0);
    zero_.assign(n, 0);
    start_.assign(n, 0);
    edge_start_.assign(n, 0);
    edge_starts_before_.assign(n, 0);
    starts_before_.assign(n, 0);
    int edges = 0, starts = 0, edge_starts = 0;
    for (int y = 0; y < height_; ++y) {
      uint64_t* e = &edge_[Word(0, y)];
      uint64_t* z = &zero_[Word(0, y)];
      RowMasks(f.row(y), f.width(), kEdge, e, 0, z);
      for (int k = 0; k < words_; ++k) {
        const size_t i = Word(64 * k, y);
        start_[i] = z[k] & ~((z[k] << 1) | (k > 0 ? z[k - 1] >> 63 : 0));
        edge_start_[i] = e[k] & ~((e[k] << 1) | (k > 0 ? e[k - 1] >> 63 : 0));
        starts_before_[i] = starts;
        edge_starts_before_[i] = edge_starts;
        edges += PopCount(e[k]);
        starts += PopCount(start_[i]);
        edge_starts += PopCount(edge_start_[i]);
      }
    }
    edge_count_ = edges;
  }

  int Words() const { return words_; }
  int Height() const { return height_; }
  // Row y's masks, y in [0, height]; row `height` is empty. Rows are consecutive (Words() apart).
  const uint64_t* Edge(int y) const { return &edge_[Word(0, y)]; }
  const uint64_t* Zero(int y) const { return &zero_[Word(0, y)]; }
  int EdgeCount() const { return edge_count_; }
  // The index of the 0-run / edge run that holds the 0-pixel / edge pixel (x, y), in raster
  // order (ZeroRuns' order): the runs started at or before it, less one.
  int RunIndex(int x, int y) const {
    const size_t i = Word(x, y);
    return starts_before_[i] + PopCount(start_[i] & LowBits(x % 64 + 1)) - 1;
  }
  int EdgeRunIndex(int x, int y) const {
    const size_t i = Word(x, y);
    return edge_starts_before_[i] + PopCount(edge_start_[i] & LowBits(x % 64 + 1)) - 1;
  }

 private:
  size_t Word(int x, int y) const { return static_cast<size_t>(y) * words_ + x / 64; }
  int words_ = 0, height_ = 0;
  int edge_count_ = 0;
  // Masks: edge pixels, 0-pixels, starts of 0-runs and of edge runs.
  std::vector<uint64_t> edge_, zero_, start_, edge_start_;
  // Per word: the run starts in the rows and words before.
  std::vector<int> starts_before_, edge_starts_before_;
};

// EdgeSegmentationOptions::run_labelling: component ids of 0-pixels (4-connected) and of
// edge pixels (8-connected) from runs along rows, the same partition as
// LabelFloodfillComponents (tests/ring_preprocess_test.cc compares them). Union-finds over
// runs instead of pixels: a Canny curve's run along a row is one element however long, and
// the per-pixel unions of edge pixels were a tenth of a call on photographs.
class RunLabels {
 public:
  // `zero`: ZeroRuns of the image if the caller has them, else null. The runs come from the
  // masks of `bits` (the image's), which must outlive the lookups.
  void Build(const FloodfillBits& bits, const ZeroRuns* zero) {
    bits_ = &bits;
    if (!zero) own_zero_.BuildFromMasks(bits.Zero(0), bits.Words(), bits.Height(), /*eight_connected=*/false);
    zero_ = zero ? zero : &own_zero_;
    edge_runs_.BuildFromMasks(bits.Edge(0), bits.Words(), bits.Height(), /*eight_connected=*/true);
  }

  // Ids of the 0-pixel / edge pixel at (x, y) (which must be one).
  int ZeroId(int x, int y) const { return zero_->root[bits_->RunIndex(x, y)]; }
  int EdgeId(int x, int y) const { return edge_runs_.root[bits_->EdgeRunIndex(x, y)]; }

 private:
  const FloodfillBits* bits_ = nullptr;
  ZeroRuns own_zero_;
  const ZeroRuns* zero_ = nullptr;
  ZeroRuns edge_runs_;  // runs of edge pixels, 8-connected
};

// One (0-pixel, edge pixel) pair of SegmentEdges' scan, 16 bytes: the pixel (x, y), which of
// the four offsets its partner is at, its value, and the (raw) segment it belongs to; the point,
// edge pixel and g are derived again when the segments are gathered.
struct PairPoint {
  int raw;
  int x, y;
  uint8_t offset, value;
};

// The partner of pixel (x, y) in a pair is (x, y) + kPairOffsets[offset]: every neighbour pair
// is seen once, from its first pixel in raster order.
constexpr int kPairOffsets[4][2] = {{1, 0}, {0, 1}, {-1, 1}, {1, 1}};

}  // namespace

struct SegmentScratch::Arrays {
  FloodfillBits bits;
  RunLabels labels;
  std::vector<PairPoint> pair_points;
  std::vector<int> raw_size, raw_slot, order;
};

SegmentScratch::SegmentScratch() : arrays_(std::make_unique<Arrays>()) {}
SegmentScratch::~SegmentScratch() = default;
SegmentScratch::SegmentScratch(SegmentScratch&&) noexcept = default;
SegmentScratch& SegmentScratch::operator=(SegmentScratch&&) noexcept = default;

std::vector<EdgeSegment> SegmentEdges(const ImageU8& f, const EdgeSegmentationOptions& options,
                                      EdgeSegmentationCounters* stats) {
  return SegmentEdges(f, Eigen::Vector2i::Zero(), f.width(), f.height(), options, stats);
}

std::vector<EdgeSegment> SegmentEdges(const ImageU8& f, const Eigen::Vector2i& origin,
                                      int image_width, int image_height,
                                      const EdgeSegmentationOptions& options,
                                      EdgeSegmentationCounters* stats, const ZeroRuns* enclosed_runs) {
  std::vector<EdgeSegment> segments;
  SegmentEdgesInto(f, origin, image_width, image_height, options, stats, enclosed_runs, nullptr, segments);
  return segments;
}

namespace {

// Step 2a, labels: the component id of each non-flooded pixel. With run_labelling the ids of
// RunLabels; with opencv_labelling the labels of cv::connectedComponents (4-connected on the
// 0-pixels, 8-connected on the 255-pixels); else the roots of a union-find over pixels. All
// three are the same partition, so the same segments come out in the same order.
class ComponentIds {
 public:
  ComponentIds(const ImageU8& f, const FloodfillBits& bits, const EdgeSegmentationOptions& options,
               const ZeroRuns* enclosed_runs, RunLabels& labels)
      : width_(f.width()) {
    if (options.run_labelling) {
      if (enclosed_runs) RINGSIM_CHECK_EQ(enclosed_runs->row_start.size(), static_cast<size_t>(f.height()) + 1);
      labels.Build(bits, enclosed_runs);
      runs_ = &labels;
    } else if (options.opencv_labelling) {
      const cv::Mat fm(f.height(), f.width(), CV_8UC1, const_cast<uint8_t*>(f.data()));
      cv::connectedComponents(fm == 0, zero_labels_, 4, CV_32S);
      cv::connectedComponents(fm == kEdge, edge_labels_, 8, CV_32S);
    } else {
      uf_.emplace(f.width() * f.height());
      UnionPixels(f, *uf_);
    }
  }

  // The id of the 0-pixel (edge = false) or edge pixel (edge = true) at (x, y).
  int Id(int x, int y, bool edge) {
    if (runs_) return edge ? runs_->EdgeId(x, y) : runs_->ZeroId(x, y);
    if (uf_) return uf_->Find(y * width_ + x);
    return edge ? edge_labels_.at<int32_t>(y, x) : zero_labels_.at<int32_t>(y, x);
  }

 private:
  int width_;
  const RunLabels* runs_ = nullptr;
  std::optional<UnionFind> uf_;
  cv::Mat zero_labels_, edge_labels_;
};

// Dense segment indices of (0-component, edge component) keys. The keys of the last few pairs
// are looked at first: a curve's pixels pair with the regions on both of its sides in turn,
// so a few remembered keys keep most pairs away from the hash map.
class SegmentIndex {
 public:
  SegmentIndex() { std::fill(recent_key_, recent_key_ + kRecentKeys, ~uint64_t{0}); }

  int IndexOf(int zero_id, int edge_id) {
    const uint64_t key = (static_cast<uint64_t>(zero_id) << 32) | static_cast<uint32_t>(edge_id);
    int index = -1;
    for (int r = 0; r < kRecentKeys; ++r) {
      if (recent_key_[r] == key) index = recent_index_[r];
    }
    if (index >= 0) return index;
    index = index_of_.FindOrInsert(key, count_);
    if (index == count_) ++count_;
    recent_key_[recent_next_] = key;
    recent_index_[recent_next_] = index;
    recent_next_ = (recent_next_ + 1) % kRecentKeys;
    return index;
  }
  int count() const { return count_; }  // segments seen so far

 private:
  static constexpr int kRecentKeys = 4;
  uint64_t recent_key_[kRecentKeys];
  int recent_index_[kRecentKeys] = {};
  int recent_next_ = 0;
  int count_ = 0;
  FlatKeyIndex index_of_;
};

// For the 64 pixels (x, y) of word k of row y: bit x of mask oi is set when (x, y) and
// (x, y) + kPairOffsets[oi] are one 0-pixel and one edge pixel, in either order. These are
// the row masks of rows y and y + 1, shifted by a column where the offset has one; pixels
// outside the image are in no mask, which is why the masks' bits past the width are 0.
std::array<uint64_t, 4> PairMasksOfWord(const FloodfillBits& bits, int y, int k) {
  const int words = bits.Words();
  const uint64_t* e0 = bits.Edge(y);
  const uint64_t* z0 = bits.Zero(y);
  const uint64_t* e1 = bits.Edge(y + 1);
  const uint64_t* z1 = bits.Zero(y + 1);
  // Bit x of `from_right(m)` is bit x + 1 of m, of `from_left(m)` bit x - 1.
  auto from_right = [&](const uint64_t* m) { return (m[k] >> 1) | (k + 1 < words ? m[k + 1] << 63 : 0); };
  auto from_left = [&](const uint64_t* m) { return (m[k] << 1) | (k > 0 ? m[k - 1] >> 63 : 0); };
  return {
      (e0[k] & from_right(z0)) | (z0[k] & from_right(e0)),  // (1, 0)
      (e0[k] & z1[k]) | (z0[k] & e1[k]),                    // (0, 1)
      (e0[k] & from_left(z1)) | (z0[k] & from_left(e1)),    // (-1, 1)
      (e0[k] & from_right(z1)) | (z0[k] & from_right(e1)),  // (1, 1)
  };
}

// Step 2b, pairs: every (0-pixel, edge pixel) neighbour pair into `pair_points`, with the index
// of its segment, the (0-component, edge component) pair it belongs to. Pixels are visited in
// raster order, each pixel's offsets in kPairOffsets' order: the order of a scan of every
// pixel, so segments and their points come out the same as from one. Returns the number of
// segments. Points go to one flat array, and only the segments that pass the point-count rules
// are gathered afterwards: on text and dense clutter most segments are a few points, and a
// growing vector for each costs more than the scan itself.
int CollectPairs(const FloodfillBits& bits, ComponentIds& ids, std::vector<PairPoint>& pair_points) {
  pair_points.clear();
  // Room for three pairs an edge pixel (an edge pixel has eight neighbours), so that the array
  // rarely grows; pages reserved and never written cost nothing.
  pair_points.reserve(3 * static_cast<size_t>(bits.EdgeCount()));
  SegmentIndex index;
  for (int y = 0; y < bits.Height(); ++y) {
    const uint64_t* e0 = bits.Edge(y);
    for (int k = 0; k < bits.Words(); ++k) {
      const std::array<uint64_t, 4> pairs = PairMasksOfWord(bits, y, k);
      for (uint64_t any = pairs[0] | pairs[1] | pairs[2] | pairs[3]; any != 0; any &= any - 1) {
        const int bit = LowestBit(any);
        const int x = 64 * k + bit;
        const bool edge_first = (e0[k] >> bit) & 1;
        for (int oi = 0; oi < 4; ++oi) {
          if (!((pairs[oi] >> bit) & 1)) continue;
          const int xn = x + kPairOffsets[oi][0], yn = y + kPairOffsets[oi][1];
          const int zero_id = edge_first ? ids.Id(xn, yn, false) : ids.Id(x, y, false);
          const int edge_id = edge_first ? ids.Id(x, y, true) : ids.Id(xn, yn, true);
          pair_points.push_back({index.IndexOf(zero_id, edge_id), x, y, static_cast<uint8_t>(oi),
                                 edge_first ? kEdge : uint8_t{0}});
        }
      }
    }
  }
  return index.count();
}

// A segment's point as the screen sees it.
struct SegmentPoint {
  Eigen::Vector2i point;       // doubled midpoint (X, Y)
  Eigen::Vector2i edge_pixel;  // the 255-pixel of the pair
  Eigen::Vector2i g;           // (g_x, g_y) of eq. 3 before the clamp, / 255
};

SegmentPoint SegmentPointOf(const PairPoint& p, const Eigen::Vector2i& origin) {
  const auto& o = kPairOffsets[p.offset];
  const int xn = p.x + o[0], yn = p.y + o[1];
  const int sign = p.value == 0 ? 1 : -1;  // eq. 3 / 255: (neighbour - pixel) / 255
  return SegmentPoint{
      Eigen::Vector2i(2 * (p.x + origin.x()) + o[0], 2 * (p.y + origin.y()) + o[1]),
      Eigen::Vector2i((p.value == 0 ? xn : p.x) + origin.x(), (p.value == 0 ? yn : p.y) + origin.y()),
      Eigen::Vector2i(o[0] * sign, o[1] * sign)};
}

// A segment's points in `order`: [begin, end).
struct SegmentSpan {
  int begin, end;
};

// Step 2c, gather: the segments with [min_points, max_points) points, each as consecutive
// slots of arrays.order (indices into arrays.pair_points, in scan order; segments in index
// order: a stable counting sort). The others are counted in the stats and never gathered.
// Indices rather than points: 4 bytes a point where the derived point, pixel and g are 24, and
// writing fresh pages is most of this step's cost.
std::vector<SegmentSpan> GatherSegments(int raw_count, int min_points, size_t max_points,
                                        SegmentScratch::Arrays& arrays, EdgeSegmentationCounters* stats) {
  const std::vector<PairPoint>& pair_points = arrays.pair_points;
  std::vector<int>& raw_size = arrays.raw_size;
  raw_size.assign(raw_count, 0);
  for (const PairPoint& p : pair_points) ++raw_size[p.raw];
  std::vector<int>& raw_slot = arrays.raw_slot;  // write position of each kept segment's next point
  raw_slot.assign(raw_count, -1);
  std::vector<SegmentSpan> kept;
  int total = 0;
  for (int r = 0; r < raw_count; ++r) {
    if (raw_size[r] < min_points) {
      if (stats) ++stats->rejected_too_few;
      continue;
    }
    if (static_cast<size_t>(raw_size[r]) >= max_points) {
      if (stats) ++stats->rejected_too_many;
      continue;
    }
    raw_slot[r] = total;
    kept.push_back({total, total + raw_size[r]});
    total += raw_size[r];
  }
  std::vector<int>& order = arrays.order;  // every slot is written below
  if (order.size() < static_cast<size_t>(total)) order.resize(static_cast<size_t>(total));
  for (size_t i = 0; i < pair_points.size(); ++i) {
    const int slot = raw_slot[pair_points[i].raw];
    if (slot < 0) continue;
    order[slot] = static_cast<int>(i);
    ++raw_slot[pair_points[i].raw];
  }
  return kept;
}

// The centre (Xbar, Ybar) of eq. 4: the middle of the points' bounding box plus the offsets.
// A segment's points are n, the k-th is point_at(k).
template <typename PointAt>
Eigen::Vector2d SegmentCentre(size_t n, const PointAt& point_at, const EdgeSegmentationOptions& options) {
  int x_min = point_at(0).point.x(), x_max = x_min, y_min = point_at(0).point.y(), y_max = y_min;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2i q = point_at(k).point;
    x_min = std::min(x_min, q.x());
    x_max = std::max(x_max, q.x());
    y_min = std::min(y_min, q.y());
    y_max = std::max(y_max, q.y());
  }
  return Eigen::Vector2d(0.5 * (x_max + x_min) + options.centre_offset_x,
                         0.5 * (y_max + y_min) + options.centre_offset_y);
}

// Both sides of one curve (EdgeSegmentationOptions::split_two_sided): when the minority sign
// of the points' unclamped G terms holds enough points, the two sides by that sign (positive
// first) into `parts`; true when split.
template <typename PointAt>
bool SplitTwoSided(size_t n, const PointAt& point_at, const Eigen::Vector2d& centre,
                   const EdgeSegmentationOptions& options, std::vector<std::vector<SegmentPoint>>& parts) {
  const double cx = centre.x(), cy = centre.y();
  auto positive_term = [&](const SegmentPoint& p) {
    return (p.point.x() - cx) * p.g.x() + (p.point.y() - cy) * p.g.y() > 0;
  };
  size_t positive = 0;
  for (size_t k = 0; k < n; ++k) positive += positive_term(point_at(k));
  const size_t minority = std::min(positive, n - positive);
  if (!(minority >= options.split_min_fraction * n && static_cast<int>(minority) >= options.min_points)) {
    return false;
  }
  std::vector<SegmentPoint> sides[2];
  sides[0].reserve(positive);
  sides[1].reserve(n - positive);
  for (size_t k = 0; k < n; ++k) sides[positive_term(point_at(k)) ? 0 : 1].push_back(point_at(k));
  parts.push_back(std::move(sides[0]));
  parts.push_back(std::move(sides[1]));
  return true;
}

// The octant [45 k, 45 k + 45) deg of (dx, dy) without atan2; a boundary goes to the octant
// that starts there.
int Octant(double dx, double dy) {
  int octant;
  if (dy >= 0) {
    octant = dx > 0 ? (dy < dx ? 0 : 1) : (dy > -dx ? 2 : 3);
    if (dy == 0) octant = dx < 0 ? 4 : 0;  // atan2(0, -1) = 180 deg
  } else {
    octant = dx < 0 ? (-dy < -dx ? 4 : 5) : (-dy > dx ? 6 : 7);
  }
  return octant;
}

// G of eq. 4 and the continuity of eq. 5: bit k of `sectors` is set when a point lies in the
// sector [45 k, 45 k + sector_width_deg) deg around the centre.
struct Continuity {
  unsigned sectors = 0;
  double g = 0;
};

template <typename PointAt>
Continuity GAndSectors(size_t n, const PointAt& point_at, const Eigen::Vector2d& centre,
                       const EdgeSegmentationOptions& options) {
  Continuity out;
  for (size_t k = 0; k < n; ++k) {
    const SegmentPoint pk = point_at(k);
    const double dx = pk.point.x() - centre.x(), dy = pk.point.y() - centre.y();
    double gx = pk.g.x(), gy = pk.g.y();
    if (options.clamp_negative_gradient) {
      gx = std::max(0.0, gx);
      gy = std::max(0.0, gy);
    }
    out.g += 255.0 * (dx * gx + dy * gy);
    if (options.sector_width_deg >= 45) {  // the sectors cover the circle
      out.sectors |= 1u << Octant(dx, dy);
      continue;
    }
    double theta_deg = std::atan2(dy, dx) * (180.0 / M_PI);
    if (theta_deg < 0) theta_deg += 360.0;
    const int sector = static_cast<int>(theta_deg / 45.0) & 7;
    if (theta_deg - 45.0 * std::floor(theta_deg / 45.0) < options.sector_width_deg) {
      out.sectors |= 1u << sector;
    }
  }
  return out;
}

// What the screen of step 2d writes: the accepted segments (segments[0, accepted); the
// vectors' storage is kept from an earlier call) and the parts of split segments.
struct ScreenOutput {
  std::vector<EdgeSegment>& segments;
  size_t accepted = 0;
  std::vector<std::vector<SegmentPoint>> split_parts;
};

// One segment through rules (1), (2), the two-sided split (may_split) and eq. 5; an accepted
// segment goes to the next slot of out.segments.
template <typename PointAt>
void ScreenSegment(size_t n, const PointAt& point_at, bool may_split, const EdgeSegmentationOptions& options,
                   size_t max_points, EdgeSegmentationCounters* stats, ScreenOutput& out) {
  if (static_cast<int>(n) < options.min_points) {
    if (stats) ++stats->rejected_too_few;
    return;
  }
  if (n >= max_points) {
    if (stats) ++stats->rejected_too_many;
    return;
  }
  const Eigen::Vector2d centre = SegmentCentre(n, point_at, options);
  if (options.split_two_sided && may_split && SplitTwoSided(n, point_at, centre, options, out.split_parts)) {
    if (stats) ++stats->split_two_sided;
    return;
  }
  const Continuity continuity = GAndSectors(n, point_at, centre, options);
  if (continuity.sectors != 0xFFu) {
    if (stats) ++stats->rejected_discontinuous;
    return;
  }
  if (out.accepted == out.segments.size()) out.segments.emplace_back();
  EdgeSegment& segment = out.segments[out.accepted++];
  segment.doubled_points.resize(n);
  segment.edge_pixels.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const SegmentPoint pk = point_at(k);
    segment.doubled_points[k] = pk.point;
    segment.edge_pixels[k] = pk.edge_pixel;
  }
  segment.g = continuity.g;
  segment.centre_doubled = centre;
}

// Step 2d, screen: the gathered segments, then the parts of the split ones (not split again,
// in the order they were split), into `segments`, which ends up holding the accepted ones.
void ScreenSegments(const SegmentScratch::Arrays& arrays, const std::vector<SegmentSpan>& kept,
                    const Eigen::Vector2i& origin, const EdgeSegmentationOptions& options,
                    size_t max_points, EdgeSegmentationCounters* stats, std::vector<EdgeSegment>& segments) {
  ScreenOutput out{segments, 0, {}};
  for (const SegmentSpan& span : kept) {
    const int* first = arrays.order.data() + span.begin;
    auto point_at = [&](size_t k) { return SegmentPointOf(arrays.pair_points[first[k]], origin); };
    ScreenSegment(static_cast<size_t>(span.end - span.begin), point_at, true, options, max_points, stats, out);
  }
  for (size_t i = 0; i < out.split_parts.size(); ++i) {
    const std::vector<SegmentPoint>& part = out.split_parts[i];
    ScreenSegment(part.size(), [&](size_t k) { return part[k]; }, false, options, max_points, stats, out);
  }
  segments.resize(out.accepted);
}

}  // namespace

void SegmentEdgesInto(const ImageU8& f, const Eigen::Vector2i& origin, int image_width, int image_height,
                      const EdgeSegmentationOptions& options, EdgeSegmentationCounters* stats,
                      const ZeroRuns* enclosed_runs, SegmentScratch* scratch,
                      std::vector<EdgeSegment>& segments) {
  RINGSIM_CHECK_OPTIONS(options);
  if (f.empty()) {
    segments.clear();
    return;
  }
  auto start = std::chrono::steady_clock::now();
  SegmentScratch local_scratch;
  SegmentScratch::Arrays& arrays = (scratch ? *scratch : local_scratch).arrays();
  arrays.bits.Build(f);
  ComponentIds ids(f, arrays.bits, options, enclosed_runs, arrays.labels);
  if (stats) stats->union_find_ms = MsSince(start);

  start = std::chrono::steady_clock::now();
  const int raw_count = CollectPairs(arrays.bits, ids, arrays.pair_points);
  if (stats) stats->segments = raw_count;
  const size_t max_points =
      static_cast<size_t>(options.max_points_ratio * 2.0 *
                          (static_cast<double>(image_width) + image_height));
  const std::vector<SegmentSpan> kept = GatherSegments(raw_count, options.min_points, max_points, arrays, stats);
  ScreenSegments(arrays, kept, origin, options, max_points, stats, segments);
  if (stats) {
    stats->accepted = static_cast<int>(segments.size());
    stats->cluster_ms = MsSince(start);
  }
}

}  // namespace ringsim
