#include "scene/halton.h"

#include "core/error.h"

namespace ringsim {

double RadicalInverse(uint64_t index, int base) {
  RINGSIM_CHECK_GE(base, 2);
  const double inv_base = 1.0 / base;
  double scale = inv_base;
  double value = 0.0;
  while (index > 0) {
    value += static_cast<double>(index % base) * scale;
    index /= base;
    scale *= inv_base;
  }
  return value;
}

std::vector<int> FirstPrimes(int dimension) {
  RINGSIM_CHECK_GE(dimension, 1);
  RINGSIM_CHECK_LE(dimension, 32);
  std::vector<int> primes;
  for (int n = 2; static_cast<int>(primes.size()) < dimension; ++n) {
    bool prime = true;
    for (int p : primes) {
      if (p * p > n) break;
      if (n % p == 0) {
        prime = false;
        break;
      }
    }
    if (prime) primes.push_back(n);
  }
  return primes;
}

std::vector<double> HaltonPoint(uint64_t index, int dimension) {
  std::vector<double> point;
  for (int base : FirstPrimes(dimension)) point.push_back(RadicalInverse(index, base));
  return point;
}

}  // namespace ringsim
