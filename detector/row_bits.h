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

// words[0, MaskWords(width)): bit x % 64 of word x / 64 is row[x] == value. Bits at and past
// `width` are 0.
inline void RowMask(const uint8_t* row, int width, uint8_t value, uint64_t* words) {
  const int n = MaskWords(width);
  for (int k = 0; k < n; ++k) {
    const int x0 = 64 * k;
    const int columns = std::min(64, width - x0);
    uint64_t bits = 0;
    for (int c = 0; 8 * c < columns; ++c) {
      uint64_t word = 0;
      std::memcpy(&word, row + x0 + 8 * c, static_cast<size_t>(std::min(8, columns - 8 * c)));
      bits |= TopBits(BytesEqual(word, value)) << (8 * c);
    }
    words[k] = bits & LowBits(columns);  // the zero bytes past the row matched value 0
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
