#include "export/mask_polygon.h"

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <utility>

namespace ringsim {
namespace {

// Directions on the pixel-corner lattice, clockwise on screen (y down): a right turn is +1.
constexpr int kDx[4] = {1, 0, -1, 0};  // east, south, west, north
constexpr int kDy[4] = {0, 1, 0, -1};

struct Loop {
  std::vector<std::pair<int, int>> corners;  // after step 3
  int64_t twice_area = 0;                    // > 0: outer (clockwise on screen), < 0: hole
  double probe_x = 0, probe_y = 0;           // a pixel centre just outside the set pixels (holes)
};

// Even-odd test of a point with half-integer coordinates (never on a lattice edge).
bool Inside(const std::vector<std::pair<int, int>>& polygon, double x, double y) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const double xi = polygon[i].first, yi = polygon[i].second;
    const double xj = polygon[j].first, yj = polygon[j].second;
    if ((yi > y) != (yj > y) && x < xj + (y - yj) * (xi - xj) / (yi - yj)) inside = !inside;
  }
  return inside;
}

using Polygon = std::vector<std::pair<int, int>>;

// The pixel-corner lattice of a mask: at each corner, one bit per direction of an outgoing
// boundary edge (the set pixel on the edge's right).
class CornerEdges {
 public:
  explicit CornerEdges(const ImageU8& mask)
      : stride_(mask.width() + 1), bits_(static_cast<size_t>(stride_) * (mask.height() + 1), 0) {
    const int w = mask.width(), h = mask.height();
    auto set = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && mask(x, y) != 0; };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (!set(x, y)) continue;
        if (!set(x, y - 1)) At(x, y) |= 1 << 0;          // top side, east
        if (!set(x + 1, y)) At(x + 1, y) |= 1 << 1;      // right side, south
        if (!set(x, y + 1)) At(x + 1, y + 1) |= 1 << 2;  // bottom side, west
        if (!set(x - 1, y)) At(x, y + 1) |= 1 << 3;      // left side, north
      }
    }
  }
  uint8_t& At(int x, int y) { return bits_[static_cast<size_t>(y * static_cast<int64_t>(stride_) + x)]; }
  uint8_t At(int x, int y) const { return bits_[static_cast<size_t>(y * static_cast<int64_t>(stride_) + x)]; }

 private:
  int stride_;
  std::vector<uint8_t> bits_;
};

// Step 2 for one loop: from the unused edge d0 at (x, y), follow right turn, straight on,
// left turn, clearing each edge from `unused`. That choice maps each incoming edge to one
// outgoing edge, so every edge is in one loop. Step 3: keep the corners where the direction
// changes.
Loop TraceLoop(int x, int y, int d0, const CornerEdges& edges, CornerEdges* unused) {
  Polygon points;
  std::vector<int> dirs;
  int cx = x, cy = y, d = d0;
  do {
    unused->At(cx, cy) &= static_cast<uint8_t>(~(1 << d));
    points.push_back({cx, cy});
    dirs.push_back(d);
    cx += kDx[d];
    cy += kDy[d];
    const uint8_t here = edges.At(cx, cy);
    for (const int turn : {1, 0, 3}) {
      if (here & (1 << ((d + turn) % 4))) {
        d = (d + turn) % 4;
        break;
      }
    }
  } while (!(cx == x && cy == y && d == d0));
  Loop loop;
  const size_t n = points.size();
  for (size_t i = 0; i < n; ++i) {
    if (dirs[i] != dirs[(i + n - 1) % n]) loop.corners.push_back(points[i]);
  }
  for (size_t i = 0; i < loop.corners.size(); ++i) {
    const auto& a = loop.corners[i];
    const auto& b = loop.corners[(i + 1) % loop.corners.size()];
    loop.twice_area += static_cast<int64_t>(a.first) * b.second - static_cast<int64_t>(b.first) * a.second;
  }
  // The pixel on the left of the first edge (the set pixel is on its right).
  const double left_dx[4] = {0.5, 0.5, -0.5, -0.5}, left_dy[4] = {-0.5, 0.5, 0.5, -0.5};
  loop.probe_x = points[0].first + left_dx[dirs[0]];
  loop.probe_y = points[0].second + left_dy[dirs[0]];
  return loop;
}

// Splices a hole into its outer polygon at their nearest pair of corners (a zero-width cut
// there and back), so that one polygon holds both.
void SpliceHole(const Polygon& hole, Polygon* polygon) {
  size_t pi = 0, hi = 0;
  int64_t nearest = std::numeric_limits<int64_t>::max();
  for (size_t i = 0; i < polygon->size(); ++i) {
    for (size_t j = 0; j < hole.size(); ++j) {
      const int64_t dx = (*polygon)[i].first - hole[j].first;
      const int64_t dy = (*polygon)[i].second - hole[j].second;
      if (dx * dx + dy * dy < nearest) {
        nearest = dx * dx + dy * dy;
        pi = i;
        hi = j;
      }
    }
  }
  Polygon spliced(polygon->begin(), polygon->begin() + static_cast<std::ptrdiff_t>(pi) + 1);
  for (size_t j = 0; j <= hole.size(); ++j) spliced.push_back(hole[(hi + j) % hole.size()]);
  spliced.insert(spliced.end(), polygon->begin() + static_cast<std::ptrdiff_t>(pi), polygon->end());
  *polygon = std::move(spliced);
}

// Step 4. The outer loops as polygons, each hole spliced into the smallest outer loop
// around it.
std::vector<Polygon> PolygonsWithHoles(const std::vector<Loop>& loops) {
  std::vector<size_t> outer;
  for (size_t i = 0; i < loops.size(); ++i) {
    if (loops[i].twice_area > 0) outer.push_back(i);
  }
  std::vector<Polygon> polygons;
  for (const size_t o : outer) polygons.push_back(loops[o].corners);
  for (const Loop& hole : loops) {
    if (hole.twice_area >= 0) continue;
    size_t best = outer.size();
    for (size_t k = 0; k < outer.size(); ++k) {
      if (!Inside(loops[outer[k]].corners, hole.probe_x, hole.probe_y)) continue;
      if (best == outer.size() || loops[outer[k]].twice_area < loops[outer[best]].twice_area) best = k;
    }
    if (best == outer.size()) continue;  // cannot happen: a hole lies inside its component
    SpliceHole(hole.corners, &polygons[best]);
  }
  return polygons;
}

}  // namespace

std::vector<std::vector<int>> MaskPolygons(const ImageU8& mask) {
  // Step 1. Outgoing boundary edges of each lattice corner.
  const CornerEdges edges(mask);
  CornerEdges unused = edges;
  std::vector<Loop> loops;
  for (int y = 0; y <= mask.height(); ++y) {
    for (int x = 0; x <= mask.width(); ++x) {
      while (unused.At(x, y)) {
        int d0 = 0;
        while (!(unused.At(x, y) & (1 << d0))) ++d0;
        loops.push_back(TraceLoop(x, y, d0, edges, &unused));
      }
    }
  }
  std::vector<std::vector<int>> flat;
  for (const auto& polygon : PolygonsWithHoles(loops)) {
    std::vector<int> xy;
    xy.reserve(2 * polygon.size());
    for (const auto& [x, y] : polygon) {
      xy.push_back(x);
      xy.push_back(y);
    }
    flat.push_back(std::move(xy));
  }
  return flat;
}

}  // namespace ringsim
