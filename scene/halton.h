// Halton low-discrepancy points (Halton 1960): coordinate d of point i is the radical
// inverse of i in the d-th prime base, so every prefix of the sequence covers the unit cube
// evenly (each base-b coordinate of the first b^k points falls once in each of b^k
// equal strata).
#pragma once

#include <cstdint>
#include <vector>

namespace ringsim {

// The radical inverse of `index` in `base` (>= 2): the base-b digits of index mirrored
// about the point, e.g. base 2: 1 -> 0.5, 2 -> 0.25, 3 -> 0.75. In [0, 1).
double RadicalInverse(uint64_t index, int base);

// The first `dimension` primes (2, 3, 5, ...), dimension in [1, 32].
std::vector<int> FirstPrimes(int dimension);

// Point `index` of the `dimension`-D Halton sequence (bases FirstPrimes(dimension)).
// Index 0 is the origin; callers usually skip it (start at 1).
std::vector<double> HaltonPoint(uint64_t index, int dimension);

}  // namespace ringsim
