#include "detector/ring_segment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "core/option_check.h"
#include "detector/row_bits.h"

namespace ringsim {
namespace {

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

constexpr uint8_t kEdge = 255;
constexpr uint8_t kFlooded = 127;

}  // namespace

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

bool EdgeSegmentationOptions::Check() const {
  OptionCheck check;
  CheckInto(&check);
  return check.ok();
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
                                      EdgeSegmentationStats* stats) {
  return SegmentEdges(f, Eigen::Vector2i::Zero(), f.width(), f.height(), options, stats);
}

std::vector<EdgeSegment> SegmentEdges(const ImageU8& f, const Eigen::Vector2i& origin,
                                      int image_width, int image_height,
                                      const EdgeSegmentationOptions& options,
                                      EdgeSegmentationStats* stats, const ZeroRuns* enclosed_runs) {
  std::vector<EdgeSegment> segments;
  SegmentEdgesInto(f, origin, image_width, image_height, options, stats, enclosed_runs, nullptr, segments);
  return segments;
}

void SegmentEdgesInto(const ImageU8& f, const Eigen::Vector2i& origin, int image_width, int image_height,
                      const EdgeSegmentationOptions& options, EdgeSegmentationStats* stats,
                      const ZeroRuns* enclosed_runs, SegmentScratch* scratch,
                      std::vector<EdgeSegment>& segments) {
  RINGSIM_CHECK(options.Check());
  const int w = f.width(), h = f.height();
  if (f.empty()) {
    segments.clear();
    return;
  }
  auto start = std::chrono::steady_clock::now();
  // Component id of each non-flooded pixel: a union-find root, or with opencv_labelling the
  // label of cv::connectedComponents (4-connected on the 0-pixels, 8-connected on the
  // 255-pixels: the same partition, so the same segments in the same order).
  std::optional<UnionFind> uf;
  SegmentScratch local_scratch;
  SegmentScratch::Arrays& arrays = (scratch ? *scratch : local_scratch).arrays();
  FloodfillBits& bits = arrays.bits;
  bits.Build(f);
  const RunLabels* runs = nullptr;
  cv::Mat zero_labels, edge_labels;
  if (options.run_labelling) {
    if (enclosed_runs) RINGSIM_CHECK_EQ(enclosed_runs->row_start.size(), static_cast<size_t>(h) + 1);
    arrays.labels.Build(bits, enclosed_runs);
    runs = &arrays.labels;
  } else if (options.opencv_labelling) {
    const cv::Mat fm(h, w, CV_8UC1, const_cast<uint8_t*>(f.data()));
    cv::connectedComponents(fm == 0, zero_labels, 4, CV_32S);
    cv::connectedComponents(fm == kEdge, edge_labels, 8, CV_32S);
  } else {
    uf.emplace(w * h);
    UnionPixels(f, *uf);
  }
  auto root = [&](int x, int y, bool edge) -> int {
    if (runs) return edge ? runs->EdgeId(x, y) : runs->ZeroId(x, y);
    if (uf) return uf->Find(y * w + x);
    return edge ? edge_labels.at<int32_t>(y, x) : zero_labels.at<int32_t>(y, x);
  };
  if (stats) stats->union_find_ms = MsSince(start);

  start = std::chrono::steady_clock::now();
  // Every pair's point goes to a flat array first (with its segment's index); only the
  // segments with an acceptable number of points are gathered afterwards, by a stable counting
  // sort into one array: on text and dense clutter most segments are a few points, and growing
  // vectors for each cost more than the scan itself (digits.png: ~70 % of this step in malloc).
  std::vector<PairPoint>& pair_points = arrays.pair_points;
  pair_points.clear();
  int raw_count = 0;
  FlatKeyIndex index_of;
  static constexpr int kOffsets[4][2] = {{1, 0}, {0, 1}, {-1, 1}, {1, 1}};
  // The keys of the last few pairs: a curve's pixels pair with the regions on both of its
  // sides in turn, so one remembered key still sends most pairs to the hash map.
  constexpr int kRecentKeys = 4;
  uint64_t recent_key[kRecentKeys];
  int recent_index[kRecentKeys];
  std::fill(recent_key, recent_key + kRecentKeys, ~uint64_t{0});
  int recent_next = 0;
  // Room for three pairs an edge pixel (digits.png: 2.6; an edge pixel has eight neighbours),
  // so that the array rarely grows: copying it as it doubled was 5 % of digits.png. Pages
  // reserved and never written cost nothing.
  pair_points.reserve(3 * static_cast<size_t>(bits.EdgeCount()));
  // A pair is one 0-pixel and one edge pixel, (x, y) and (x, y) + kOffsets[oi] in some order.
  // For 64 pixels (x, y) at a time, pairs[oi] has bit x set when the pair at offset oi is one:
  // the row masks of rows y and y + 1, shifted by a column where the offset has one. Pixels
  // outside the image are in no mask, which is why the masks' bits past the width are 0.
  // The set bits are visited in raster order, each pixel's offsets in kOffsets' order: the
  // order of a scan of every pixel, so segments and their points come out the same.
  const int words = bits.Words();
  for (int y = 0; y < h; ++y) {
    const uint64_t* e0 = bits.Edge(y);
    const uint64_t* z0 = bits.Zero(y);
    const uint64_t* e1 = bits.Edge(y + 1);
    const uint64_t* z1 = bits.Zero(y + 1);
    for (int k = 0; k < words; ++k) {
      // Bit x of `from_right(m)` is bit x + 1 of m, of `from_left(m)` bit x - 1.
      auto from_right = [&](const uint64_t* m) { return (m[k] >> 1) | (k + 1 < words ? m[k + 1] << 63 : 0); };
      auto from_left = [&](const uint64_t* m) { return (m[k] << 1) | (k > 0 ? m[k - 1] >> 63 : 0); };
      const uint64_t pairs[4] = {
          (e0[k] & from_right(z0)) | (z0[k] & from_right(e0)),  // (1, 0)
          (e0[k] & z1[k]) | (z0[k] & e1[k]),                    // (0, 1)
          (e0[k] & from_left(z1)) | (z0[k] & from_left(e1)),    // (-1, 1)
          (e0[k] & from_right(z1)) | (z0[k] & from_right(e1)),  // (1, 1)
      };
      for (uint64_t any = pairs[0] | pairs[1] | pairs[2] | pairs[3]; any != 0; any &= any - 1) {
        const int bit = LowestBit(any);
        const int x = 64 * k + bit;
        const bool edge_first = (e0[k] >> bit) & 1;
        for (int oi = 0; oi < 4; ++oi) {
          if (!((pairs[oi] >> bit) & 1)) continue;
          const int xn = x + kOffsets[oi][0], yn = y + kOffsets[oi][1];
          const int zero_root = edge_first ? root(xn, yn, false) : root(x, y, false);
          const int edge_root = edge_first ? root(x, y, true) : root(xn, yn, true);
          const uint64_t key = (static_cast<uint64_t>(zero_root) << 32) |
                               static_cast<uint32_t>(edge_root);
          int index = -1;
          for (int r = 0; r < kRecentKeys; ++r) {
            if (recent_key[r] == key) index = recent_index[r];
          }
          if (index < 0) {
            index = index_of.FindOrInsert(key, raw_count);
            if (index == raw_count) ++raw_count;
            recent_key[recent_next] = key;
            recent_index[recent_next] = index;
            recent_next = (recent_next + 1) % kRecentKeys;
          }
          pair_points.push_back({index, x, y, static_cast<uint8_t>(oi), edge_first ? kEdge : uint8_t{0}});
        }
      }
    }
  }
  if (stats) stats->segments = raw_count;

  const size_t max_points =
      static_cast<size_t>(options.max_points_ratio * 2.0 *
                          (static_cast<double>(image_width) + image_height));
  // Segments outside [min_points, max_points) are counted here and never gathered; the others
  // get consecutive slots of `order` (indices into pair_points: 4 bytes a point, where the
  // derived point, pixel and g are 24, and writing fresh pages is most of this step's cost),
  // in segment order, each in scan order: a stable counting sort.
  struct SegmentPoint {
    Eigen::Vector2i point;       // doubled midpoint (X, Y)
    Eigen::Vector2i edge_pixel;  // the 255-pixel of the pair
    Eigen::Vector2i g;           // (g_x, g_y) of eq. 3 before the clamp, / 255
  };
  auto segment_point = [&](const PairPoint& p) {
    const auto& o = kOffsets[p.offset];
    const int xn = p.x + o[0], yn = p.y + o[1];
    const int sign = p.value == 0 ? 1 : -1;  // eq. 3 / 255: (neighbour - pixel) / 255
    return SegmentPoint{
        Eigen::Vector2i(2 * (p.x + origin.x()) + o[0], 2 * (p.y + origin.y()) + o[1]),
        Eigen::Vector2i((p.value == 0 ? xn : p.x) + origin.x(), (p.value == 0 ? yn : p.y) + origin.y()),
        Eigen::Vector2i(o[0] * sign, o[1] * sign)};
  };
  std::vector<int>& raw_size = arrays.raw_size;
  raw_size.assign(raw_count, 0);
  for (const PairPoint& p : pair_points) ++raw_size[p.raw];
  std::vector<int>& raw_slot = arrays.raw_slot;  // write position of each kept segment's next point
  raw_slot.assign(raw_count, -1);
  std::vector<std::pair<int, int>> kept;     // [begin, end) in `order`
  int total = 0;
  for (int r = 0; r < raw_count; ++r) {
    if (raw_size[r] < options.min_points) {
      if (stats) ++stats->rejected_too_few;
      continue;
    }
    if (static_cast<size_t>(raw_size[r]) >= max_points) {
      if (stats) ++stats->rejected_too_many;
      continue;
    }
    raw_slot[r] = total;
    kept.emplace_back(total, total + raw_size[r]);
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
  size_t accepted = 0;  // segments[0, accepted) are this call's
  // Parts of split segments are screened after all the others (not split again), in the
  // order they were split.
  std::vector<std::vector<SegmentPoint>> split_parts;
  // One segment's points: n of them, the k-th is point_at(k).
  auto screen = [&](size_t n, const auto& point_at, bool may_split) {
    if (static_cast<int>(n) < options.min_points) {
      if (stats) ++stats->rejected_too_few;
      return;
    }
    if (n >= max_points) {
      if (stats) ++stats->rejected_too_many;
      return;
    }
    int x_min = point_at(0).point.x(), x_max = x_min, y_min = point_at(0).point.y(), y_max = y_min;
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector2i q = point_at(k).point;
      x_min = std::min(x_min, q.x());
      x_max = std::max(x_max, q.x());
      y_min = std::min(y_min, q.y());
      y_max = std::max(y_max, q.y());
    }
    const double cx = 0.5 * (x_max + x_min) + options.centre_offset_x;
    const double cy = 0.5 * (y_max + y_min) + options.centre_offset_y;
    auto positive_term = [&](const SegmentPoint& p) {
      return (p.point.x() - cx) * p.g.x() + (p.point.y() - cy) * p.g.y() > 0;
    };
    if (options.split_two_sided && may_split) {
      // Both sides of one curve (see EdgeSegmentationOptions::split_two_sided): split by the
      // sign of each point's unclamped G term.
      size_t positive = 0;
      for (size_t k = 0; k < n; ++k) positive += positive_term(point_at(k));
      const size_t minority = std::min(positive, n - positive);
      if (minority >= options.split_min_fraction * n && static_cast<int>(minority) >= options.min_points) {
        std::vector<SegmentPoint> parts[2];
        parts[0].reserve(positive);
        parts[1].reserve(n - positive);
        for (size_t k = 0; k < n; ++k) parts[positive_term(point_at(k)) ? 0 : 1].push_back(point_at(k));
        if (stats) ++stats->split_two_sided;
        split_parts.push_back(std::move(parts[0]));
        split_parts.push_back(std::move(parts[1]));
        return;
      }
    }
    // Continuity: a point in each of the eight sectors [45 k, 45 k + width) deg.
    unsigned sectors = 0;
    double g = 0;
    for (size_t k = 0; k < n; ++k) {
      const SegmentPoint pk = point_at(k);
      const double dx = pk.point.x() - cx, dy = pk.point.y() - cy;
      double gx = pk.g.x(), gy = pk.g.y();
      if (options.clamp_negative_gradient) {
        gx = std::max(0.0, gx);
        gy = std::max(0.0, gy);
      }
      g += 255.0 * (dx * gx + dy * gy);
      if (options.sector_width_deg >= 45) {
        // Sectors cover the circle: the octant of (dx, dy) without atan2 (boundaries go to
        // the sector that starts there, as [45 k, 45 k + 45) does).
        int octant;
        if (dy >= 0) {
          octant = dx > 0 ? (dy < dx ? 0 : 1) : (dy > -dx ? 2 : 3);
          if (dy == 0) octant = dx < 0 ? 4 : 0;  // atan2(0, -1) = 180 deg
        } else {
          octant = dx < 0 ? (-dy < -dx ? 4 : 5) : (-dy > dx ? 6 : 7);
        }
        sectors |= 1u << octant;
        continue;
      }
      double theta_deg = std::atan2(dy, dx) * (180.0 / M_PI);
      if (theta_deg < 0) theta_deg += 360.0;
      const int sector = static_cast<int>(theta_deg / 45.0) & 7;
      if (theta_deg - 45.0 * std::floor(theta_deg / 45.0) < options.sector_width_deg) {
        sectors |= 1u << sector;
      }
    }
    if (sectors != 0xFFu) {
      if (stats) ++stats->rejected_discontinuous;
      return;
    }
    // The next slot of `segments`, whose vectors keep their storage from an earlier call.
    if (accepted == segments.size()) segments.emplace_back();
    EdgeSegment& segment = segments[accepted++];
    segment.doubled_points.resize(n);
    segment.edge_pixels.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const SegmentPoint pk = point_at(k);
      segment.doubled_points[k] = pk.point;
      segment.edge_pixels[k] = pk.edge_pixel;
    }
    segment.g = g;
    segment.centre_doubled = Eigen::Vector2d(cx, cy);
  };
  for (const std::pair<int, int>& span : kept) {
    const int* first = order.data() + span.first;
    screen(static_cast<size_t>(span.second - span.first),
           [&](size_t k) { return segment_point(pair_points[first[k]]); }, true);
  }
  for (const auto& part : split_parts) {
    screen(part.size(), [&](size_t k) { return part[k]; }, false);
  }
  segments.resize(accepted);
  if (stats) {
    stats->accepted = static_cast<int>(segments.size());
    stats->cluster_ms = MsSince(start);
  }
}

}  // namespace ringsim
