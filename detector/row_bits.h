#pragma once

// Rows of an 8-bit image as bitmasks, 64 columns a word. The ring detector's edge scans
// (CloseCurveGaps, ZeroRuns, SegmentEdges) test 64 pixels at a time this way and then visit
// only the pixels they need: on photographs (2-25 % edge pixels) a byte test or a memchr call
// per pixel was most of their time. Plain 64-bit arithmetic (no SIMD intrinsics), so it builds
// and is tested the same on every target; tests/row_bits_test.cc checks it against byte loops.

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace ringsim {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "RowMask reads 8 pixels as one little-endian word: pixel i is byte i");

// Words of a row mask of `width` columns.
inline int MaskWords(int width) { return (width + 63) / 64; }

// 0x80 in each byte of `word` that equals `value`, 0 in the others. Exact: no carry crosses a
// byte (Hacker's Delight, 2nd ed., 6-1).
inline uint64_t BytesEqual(uint64_t word, uint8_t value) {
  constexpr uint64_t kLow7 = 0x7F7F7F7F7F7F7F7Full;
  const uint64_t x = word ^ (0x0101010101010101ull * value);
  return ~(((x & kLow7) + kLow7) | x | kLow7);
}

// Bit i (0..7): the top bit of byte i of `marks`, whose bytes are 0x80 or 0. The multiply puts
// byte i's bit at 56 + i and no two partial products meet, so nothing carries.
inline uint64_t TopBits(uint64_t marks) { return ((marks >> 7) * 0x0102040810204080ull) >> 56; }

// Set bits of `x`. GCC's builtin is a library call without -mpopcnt, which the build does not
// assume (it targets plain x86-64): the SWAR count is a dozen inline instructions.
inline int PopCount(uint64_t x) {
#if defined(__POPCNT__)
  return __builtin_popcountll(x);
#else
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return static_cast<int>((x * 0x0101010101010101ull) >> 56);
#endif
}

// The index of the lowest set bit of a non-zero `x`.
inline int LowestBit(uint64_t x) { return __builtin_ctzll(x); }

// Bits [0, n) set, n in [0, 64].
inline uint64_t LowBits(int n) { return n >= 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1; }

// Bits 8 c .. 8 c + 7 of the mask word of pixels[0, 64) (8 c + 8 <= columns): 8 pixels a step.
inline uint64_t MaskOf8(const uint8_t* pixels, int c, uint8_t value) {
  uint64_t word;
  std::memcpy(&word, pixels + 8 * c, 8);
  return TopBits(BytesEqual(word, value)) << (8 * c);
}

// The mask word of the last, part word of a row (width % 64 != 0): through a zeroed copy, so
// that nothing past the row is read, and its bits past the width cleared (the copy's zero
// bytes match value 0).
inline uint64_t TailMask(const uint8_t* row, int width, uint8_t value) {
  const int start = width / 64 * 64, tail = width - start;
  uint8_t last[64] = {};
  std::memcpy(last, row + start, static_cast<size_t>(tail));
  uint64_t bits = 0;
  for (int c = 0; 8 * c < tail; ++c) bits |= MaskOf8(last, c, value);
  return bits & LowBits(tail);
}

// words[0, MaskWords(width)): bit x % 64 of word x / 64 is row[x] == value. Bits at and past
// `width` are 0.
inline void RowMask(const uint8_t* row, int width, uint8_t value, uint64_t* words) {
  const int full = width / 64;
  for (int k = 0; k < full; ++k) {
    uint64_t bits = 0;
    for (int c = 0; c < 8; ++c) bits |= MaskOf8(row + 64 * k, c, value);
    words[k] = bits;
  }
  if (width % 64 != 0) words[full] = TailMask(row, width, value);
}

// RowMask for two values at once, one read of the row.
inline void RowMasks(const uint8_t* row, int width, uint8_t value_a, uint64_t* words_a, uint8_t value_b,
                     uint64_t* words_b) {
  const int full = width / 64;
  for (int k = 0; k < full; ++k) {
    uint64_t a = 0, b = 0;
    for (int c = 0; c < 8; ++c) {
      uint64_t word;
      std::memcpy(&word, row + 64 * k + 8 * c, 8);
      a |= TopBits(BytesEqual(word, value_a)) << (8 * c);
      b |= TopBits(BytesEqual(word, value_b)) << (8 * c);
    }
    words_a[k] = a;
    words_b[k] = b;
  }
  if (width % 64 != 0) {
    words_a[full] = TailMask(row, width, value_a);
    words_b[full] = TailMask(row, width, value_b);
  }
}

// Calls visit(x) for every set bit x of a row mask of `words` words, in increasing order.
template <typename Visit>
void ForEachSetBit(const uint64_t* mask, int words, Visit&& visit) {
  for (int k = 0; k < words; ++k) {
    for (uint64_t m = mask[k]; m != 0; m &= m - 1) visit(64 * k + LowestBit(m));
  }
}

}  // namespace ringsim
