#include "calib/jpeg_quality.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>

#include "core/error.h"
#include "core/file_io.h"

namespace ringsim {
namespace {

// ITU-T T.81 Table K.1, natural order.
constexpr std::array<int, 64> kStdLuminance = {
    16, 11, 10, 16, 24,  40,  51,  61,  12, 12, 14, 19, 26,  58,  60,  55,
    14, 13, 16, 24, 40,  57,  69,  56,  14, 17, 22, 29, 51,  87,  80,  62,
    18, 22, 37, 56, 68,  109, 103, 77,  24, 35, 55, 64, 81,  104, 113, 92,
    49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99};

// Zig-zag position k -> natural index (T.81 Figure A.6): DQT stores tables in zig-zag order.
constexpr std::array<int, 64> kZigzagToNatural = {
    0,  1,  8,  16, 9,  2,  3,  10, 17, 24, 32, 25, 18, 11, 4,  5,  12, 19, 26, 33, 40, 48,
    41, 34, 27, 20, 13, 6,  7,  14, 21, 28, 35, 42, 49, 56, 57, 50, 43, 36, 29, 22, 15, 23,
    30, 37, 44, 51, 58, 59, 52, 45, 38, 31, 39, 46, 53, 60, 61, 54, 47, 55, 62, 63};

// The luminance table (id 0) of the first DQT segment holding it, natural order.
std::optional<std::array<int, 64>> LuminanceTable(const std::vector<uint8_t>& b) {
  if (b.size() < 4 || b[0] != 0xFF || b[1] != 0xD8) return std::nullopt;  // no SOI
  size_t i = 2;
  while (i + 4 <= b.size()) {
    if (b[i] != 0xFF) return std::nullopt;
    const uint8_t marker = b[i + 1];
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01 || marker == 0xFF) {
      i += marker == 0xFF ? 1 : 2;
      continue;
    }
    if (marker == 0xDA || marker == 0xD9) return std::nullopt;  // scan data: no table before it
    const size_t length = (static_cast<size_t>(b[i + 2]) << 8) | b[i + 3];
    if (length < 2 || i + 2 + length > b.size()) return std::nullopt;
    if (marker == 0xDB) {
      size_t p = i + 4;
      const size_t end = i + 2 + length;
      while (p < end) {
        const int precision = b[p] >> 4, id = b[p] & 0x0F;
        const size_t entry_bytes = precision ? 2 : 1;
        if (p + 1 + 64 * entry_bytes > end) return std::nullopt;
        std::array<int, 64> table{};
        for (int k = 0; k < 64; ++k) {
          const size_t q = p + 1 + k * entry_bytes;
          table[kZigzagToNatural[k]] = precision ? (b[q] << 8 | b[q + 1]) : b[q];
        }
        if (id == 0) return table;
        p += 1 + 64 * entry_bytes;
      }
    }
    i += 2 + length;
  }
  return std::nullopt;
}

}  // namespace

std::vector<int> IjgLuminanceTable(int quality) {
  RINGSIM_CHECK(quality >= 1 && quality <= 100);
  const long scale = quality < 50 ? 5000 / quality : 200 - 2 * quality;
  std::vector<int> table(64);
  for (int i = 0; i < 64; ++i) {
    table[i] = static_cast<int>(std::clamp((kStdLuminance[i] * scale + 50) / 100, 1L, 255L));
  }
  return table;
}

std::optional<JpegQualityEstimate> JpegQualityFromBytes(const std::vector<uint8_t>& bytes) {
  const auto table = LuminanceTable(bytes);
  if (!table) return std::nullopt;
  JpegQualityEstimate best;
  best.table_error = std::numeric_limits<double>::infinity();
  for (int q = 1; q <= 100; ++q) {
    const std::vector<int> scaled = IjgLuminanceTable(q);
    double error = 0;
    for (int i = 0; i < 64; ++i) error += std::abs(scaled[i] - (*table)[i]);
    error /= 64;
    if (error < best.table_error) best = {q, error};
  }
  return best;
}

std::optional<JpegQualityEstimate> JpegQualityFromFile(const std::string& path) {
  const std::string text = ReadFileBytes(path);  // folders and read errors as one-line Errors
  return JpegQualityFromBytes(std::vector<uint8_t>(text.begin(), text.end()));
}

}  // namespace ringsim
