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

}  // namespace

std::vector<std::vector<int>> MaskPolygons(const ImageU8& mask) {
  const int w = mask.width(), h = mask.height();
  const int64_t stride = w + 1;
  auto set = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && mask(x, y) != 0; };
  // Step 1. Outgoing boundary edges of each lattice corner, one bit per direction.
  std::vector<uint8_t> out(static_cast<size_t>(stride) * (h + 1), 0);
  auto corner = [&](int x, int y) -> uint8_t& { return out[static_cast<size_t>(y * stride + x)]; };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!set(x, y)) continue;
      if (!set(x, y - 1)) corner(x, y) |= 1 << 0;          // top side, east
      if (!set(x + 1, y)) corner(x + 1, y) |= 1 << 1;      // right side, south
      if (!set(x, y + 1)) corner(x + 1, y + 1) |= 1 << 2;  // bottom side, west
      if (!set(x - 1, y)) corner(x, y + 1) |= 1 << 3;      // left side, north
    }
  }
  // Step 2. Loops: from each unused edge, follow right turn, straight on, left turn. That
  // choice maps each incoming edge to one outgoing edge, so every edge is in one loop.
  const std::vector<uint8_t> edges = out;  // `out` keeps the unused ones
  std::vector<Loop> loops;
  for (int y = 0; y <= h; ++y) {
    for (int x = 0; x <= w; ++x) {
      while (corner(x, y)) {
        int d0 = 0;
        while (!(corner(x, y) & (1 << d0))) ++d0;
        std::vector<std::pair<int, int>> points;
        std::vector<int> dirs;
        int cx = x, cy = y, d = d0;
        do {
          corner(cx, cy) &= static_cast<uint8_t>(~(1 << d));
          points.push_back({cx, cy});
          dirs.push_back(d);
          cx += kDx[d];
          cy += kDy[d];
          const uint8_t here = edges[static_cast<size_t>(cy * stride + cx)];
          for (const int turn : {1, 0, 3}) {
            if (here & (1 << ((d + turn) % 4))) {
              d = (d + turn) % 4;
              break;
            }
          }
        } while (!(cx == x && cy == y && d == d0));
        // Step 3. Keep the corners where the direction changes.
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
        loops.push_back(std::move(loop));
      }
    }
  }
  // Step 4. Each hole into the smallest outer loop around it.
  std::vector<size_t> outer;
  for (size_t i = 0; i < loops.size(); ++i) {
    if (loops[i].twice_area > 0) outer.push_back(i);
  }
  std::vector<std::vector<std::pair<int, int>>> polygons;
  for (const size_t o : outer) polygons.push_back(loops[o].corners);
  for (const Loop& hole : loops) {
    if (hole.twice_area >= 0) continue;
    size_t best = outer.size();
    for (size_t k = 0; k < outer.size(); ++k) {
      if (!Inside(loops[outer[k]].corners, hole.probe_x, hole.probe_y)) continue;
      if (best == outer.size() || loops[outer[k]].twice_area < loops[outer[best]].twice_area) best = k;
    }
    if (best == outer.size()) continue;  // cannot happen: a hole lies inside its component
    std::vector<std::pair<int, int>>& polygon = polygons[best];
    size_t pi = 0, hi = 0;
    int64_t nearest = std::numeric_limits<int64_t>::max();
    for (size_t i = 0; i < polygon.size(); ++i) {
      for (size_t j = 0; j < hole.corners.size(); ++j) {
        const int64_t dx = polygon[i].first - hole.corners[j].first;
        const int64_t dy = polygon[i].second - hole.corners[j].second;
        if (dx * dx + dy * dy < nearest) {
          nearest = dx * dx + dy * dy;
          pi = i;
          hi = j;
        }
      }
    }
    std::vector<std::pair<int, int>> spliced(polygon.begin(), polygon.begin() + static_cast<std::ptrdiff_t>(pi) + 1);
    for (size_t j = 0; j <= hole.corners.size(); ++j) spliced.push_back(hole.corners[(hi + j) % hole.corners.size()]);
    spliced.insert(spliced.end(), polygon.begin() + static_cast<std::ptrdiff_t>(pi), polygon.end());
    polygon = std::move(spliced);
  }
  std::vector<std::vector<int>> flat;
  for (const auto& polygon : polygons) {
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
