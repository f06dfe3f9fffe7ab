// detector/row_bits.h against byte-by-byte loops: the bit scans of the ring detector's edge
// stages are only right if every mask, count and run they build is.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/rng.h"
#include "detector/ring_edges.h"
#include "detector/row_bits.h"
#include "ring_synth.h"

namespace ringsim {
namespace {

// Every pattern of equal / unequal bytes in a word, for values whose neighbours in the word
// differ from them by one bit or by the top bit (where a carry or borrow between bytes would
// show).
TEST(RowBits, BytesEqualAndTopBitsMarkExactlyTheEqualBytes) {
  for (int value : {0, 1, 127, 128, 254, 255}) {
    for (int others : {value ^ 1, value ^ 0x80, value ^ 0xFF, (value + 1) & 0xFF}) {
      for (int pattern = 0; pattern < 256; ++pattern) {
        uint64_t word = 0;
        for (int i = 0; i < 8; ++i) {
          const uint64_t byte = (pattern >> i) & 1 ? value : others;
          word |= byte << (8 * i);
        }
        ASSERT_EQ(TopBits(BytesEqual(word, static_cast<uint8_t>(value))), static_cast<uint64_t>(pattern))
            << "value " << value << " others " << others;
      }
    }
  }
}

TEST(RowBits, PopCountAndLowBits) {
  Rng rng(41);
  for (int trial = 0; trial < 2000; ++trial) {
    const uint64_t x = (static_cast<uint64_t>(rng.UniformInt(0, 1 << 30)) << 34) ^
                       (static_cast<uint64_t>(rng.UniformInt(0, 1 << 30)) << 4) ^
                       static_cast<uint64_t>(rng.UniformInt(0, 15));
    int count = 0;
    for (int i = 0; i < 64; ++i) count += (x >> i) & 1;
    ASSERT_EQ(PopCount(x), count);
    const int n = trial % 65;
    for (int i = 0; i < 64; ++i) ASSERT_EQ((LowBits(n) >> i) & 1, i < n ? 1u : 0u);
  }
}

// Rows of every width from 1 to 200 px (whole words, part words, tails under 8 px) with the
// floodfill values: the masks equal the byte tests, bits past the width are 0, and the set
// bits come out in increasing order.
TEST(RowBits, RowMaskAndForEachSetBitEqualByteLoops) {
  Rng rng(42);
  for (int width = 1; width <= 200; ++width) {
    const ImageU8 f = testing::RandomFloodfill(rng, width, 1, rng.Uniform(0.0, 0.9), rng.Uniform(0.0, 0.3));
    for (uint8_t value : {uint8_t{0}, uint8_t{127}, uint8_t{255}}) {
      // One word more than needed, preset to ones: RowMask must write exactly MaskWords words.
      std::vector<uint64_t> mask(MaskWords(width) + 1, ~uint64_t{0});
      RowMask(f.row(0), width, value, mask.data());
      ASSERT_EQ(mask.back(), ~uint64_t{0}) << "wrote past its words, width " << width;
      std::vector<int> expected, visited;
      for (int x = 0; x < 64 * MaskWords(width); ++x) {
        const bool set = (mask[x / 64] >> (x % 64)) & 1;
        ASSERT_EQ(set, x < width && f(x, 0) == value) << "width " << width << " x " << x;
        if (x < width && f(x, 0) == value) expected.push_back(x);
      }
      ForEachSetBit(mask.data(), MaskWords(width), [&](int x) { visited.push_back(x); });
      ASSERT_EQ(visited, expected);
    }
    // Two masks in one read: the same as one at a time.
    std::vector<uint64_t> edges(MaskWords(width)), zeros(MaskWords(width)), edges1(MaskWords(width)),
        zeros1(MaskWords(width));
    RowMasks(f.row(0), width, 255, edges.data(), 0, zeros.data());
    RowMask(f.row(0), width, 255, edges1.data());
    RowMask(f.row(0), width, 0, zeros1.data());
    ASSERT_EQ(edges, edges1);
    ASSERT_EQ(zeros, zeros1);
  }
}

// ZeroRuns' runs are the maximal runs of 0-pixels of each row, found here pixel by pixel,
// on images from sparse to dense, across word boundaries.
TEST(RowBits, ZeroRunsAreTheMaximalZeroRunsOfEachRow) {
  Rng rng(43);
  for (int trial = 0; trial < 300; ++trial) {
    const int w = rng.UniformInt(1, 200), h = rng.UniformInt(1, 6);
    const ImageU8 f = testing::RandomFloodfill(rng, w, h, rng.Uniform(0.0, 0.6), rng.Uniform(0.0, 0.3));
    const ZeroRuns runs(f);
    ASSERT_EQ(runs.row_start.size(), static_cast<size_t>(h) + 1);
    for (int y = 0; y < h; ++y) {
      std::vector<std::pair<int, int>> expected;
      for (int x = 0; x < w; ++x) {
        if (f(x, y) != 0) continue;
        if (x == 0 || f(x - 1, y) != 0) expected.emplace_back(x, x);
        expected.back().second = x;
      }
      std::vector<std::pair<int, int>> got;
      for (int i = runs.row_start[y]; i < runs.row_start[y + 1]; ++i) got.emplace_back(runs.runs[i].a, runs.runs[i].b);
      ASSERT_EQ(got, expected) << "trial " << trial << " row " << y;
    }
  }
}

}  // namespace
}  // namespace ringsim
