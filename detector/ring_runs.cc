#include "detector/ring_runs.h"

#include <cstring>
#include <numeric>

#include "detector/row_bits.h"

namespace ringsim {

UnionFind::UnionFind(int size) { Reset(size); }

void UnionFind::Reset(int size) {
  parent_.resize(size);
  std::iota(parent_.begin(), parent_.end(), 0);
  size_.assign(size, 1);
}

int UnionFind::Find(int a) {
  while (parent_[a] != a) {
    parent_[a] = parent_[parent_[a]];
    a = parent_[a];
  }
  return a;
}

void UnionFind::Union(int a, int b) {
  a = Find(a);
  b = Find(b);
  if (a == b) return;
  if (size_[a] < size_[b]) std::swap(a, b);
  parent_[b] = a;
  size_[a] += size_[b];
}

void ZeroRuns::Build(const ImageU8& f) { BuildOf(f, 0, false); }

void ZeroRuns::BuildOf(const ImageU8& f, uint8_t value, bool eight_connected) {
  const int words = MaskWords(f.width());
  row_mask.resize(static_cast<size_t>(words) * f.height());
  for (int y = 0; y < f.height(); ++y) RowMask(f.row(y), f.width(), value, &row_mask[static_cast<size_t>(y) * words]);
  BuildFromMasks(row_mask.data(), words, f.height(), eight_connected);
}

void ZeroRuns::BuildFromMasks(const uint64_t* masks, int words, int height, bool eight_connected) {
  const int h = height;
  Clear();
  row_start.reserve(static_cast<size_t>(h) + 1);
  // A run starts at a pixel whose left neighbour is not one and ends at one whose right
  // neighbour is not one; starts and ends alternate along the row.
  for (int y = 0; y < h; ++y) {
    row_start.push_back(static_cast<int>(runs.size()));
    const uint64_t* mask = masks + static_cast<size_t>(y) * words;
    size_t open = runs.size();  // the first run without its end
    for (int k = 0; k < words; ++k) {
      const uint64_t z = mask[k];
      const uint64_t left = (z << 1) | (k > 0 ? mask[k - 1] >> 63 : 0);
      const uint64_t right = (z >> 1) | (k + 1 < words ? mask[k + 1] << 63 : 0);
      for (uint64_t starts = z & ~left; starts != 0; starts &= starts - 1) {
        runs.push_back({64 * k + LowestBit(starts), -1});
      }
      for (uint64_t ends = z & ~right; ends != 0; ends &= ends - 1) runs[open++].b = 64 * k + LowestBit(ends);
    }
  }
  row_start.push_back(static_cast<int>(runs.size()));
  // Runs of consecutive rows that share a column (4-connected), or that touch at a corner too
  // (8-connected: [a - 1, b + 1] meets the other run).
  const int reach = eight_connected ? 1 : 0;
  uf.Reset(static_cast<int>(runs.size()));
  for (int y = 0; y + 1 < h; ++y) {
    int k = row_start[y + 1];
    for (int i = row_start[y]; i < row_start[y + 1]; ++i) {
      while (k < row_start[y + 2] && runs[k].b < runs[i].a - reach) ++k;
      for (int m = k; m < row_start[y + 2] && runs[m].a <= runs[i].b + reach; ++m) uf.Union(i, m);
    }
  }
  // Roots once, so that lookups are array reads.
  root.resize(runs.size());
  for (size_t i = 0; i < runs.size(); ++i) root[i] = uf.Find(static_cast<int>(i));
}

void FloodFromBorder(ImageU8& f, ZeroRuns* enclosed) {
  const int w = f.width(), h = f.height();
  ZeroRuns local;
  // The runs of f, then (in place) only the enclosed ones: a run of the flooded image is a
  // whole run of the image (two 0-pixels side by side are one component), and so is its
  // component.
  ZeroRuns& zero = enclosed ? *enclosed : local;
  zero.Build(f);
  if (f.empty()) return;
  std::vector<uint8_t>& touches = zero.flags;  // by root
  touches.assign(zero.runs.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int i = zero.row_start[y]; i < zero.row_start[y + 1]; ++i) {
      const ZeroRuns::Run& r = zero.runs[i];
      if (y == 0 || y == h - 1 || r.a == 0 || r.b == w - 1) touches[zero.root[i]] = 1;
    }
  }
  int kept = 0;
  for (int y = 0; y < h; ++y) {
    uint8_t* row = f.row(y);
    const int first = zero.row_start[y], last = zero.row_start[y + 1];
    zero.row_start[y] = kept;
    for (int i = first; i < last; ++i) {
      const ZeroRuns::Run r = zero.runs[i];
      const int root = zero.root[i];
      if (touches[root]) {
        std::memset(row + r.a, kFlooded, static_cast<size_t>(r.b - r.a + 1));
        continue;
      }
      zero.runs[kept] = r;
      zero.root[kept] = root;
      ++kept;
    }
  }
  zero.row_start[h] = kept;
  zero.runs.resize(kept);
  zero.root.resize(kept);
}

}  // namespace ringsim
