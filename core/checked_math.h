// Arithmetic on numbers read from files. A file's counts, strides and sizes must never wrap
// a size_t (a glTF accessor count of 6148914691236517206 wraps `count * 3` to 2, which
// passes a bounds check and overflows the heap), so every product or sum of such numbers
// that sizes a loop or an allocation goes through these.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

namespace ringsim {

// a * b, or nullopt when it does not fit a size_t.
inline std::optional<size_t> CheckedMul(size_t a, size_t b) {
  size_t out;
  if (__builtin_mul_overflow(a, b, &out)) return std::nullopt;
  return out;
}

// a + b, or nullopt when it does not fit a size_t.
inline std::optional<size_t> CheckedAdd(size_t a, size_t b) {
  size_t out;
  if (__builtin_add_overflow(a, b, &out)) return std::nullopt;
  return out;
}

// a * b * c, or nullopt.
inline std::optional<size_t> CheckedMul(size_t a, size_t b, size_t c) {
  const auto ab = CheckedMul(a, b);
  return ab ? CheckedMul(*ab, c) : std::nullopt;
}

}  // namespace ringsim
