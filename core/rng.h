// Seeded random numbers. Every draw in ringsim comes from a seed recorded in the output
// (DESIGN §2); frame i of a sweep uses DeriveSeed(sweep_seed, i) so it can be redone alone.
#pragma once

#include <cstdint>
#include <random>

namespace ringsim {

// SplitMix64 mix of (seed, index): well spread, independent of how work is sharded.
uint64_t DeriveSeed(uint64_t seed, uint64_t index);

// mt19937_64 with the distributions ringsim needs. libstdc++'s distributions are fixed
// algorithms, so the same seed gives the same numbers on every run of this build.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  double Uniform(double lo = 0.0, double hi = 1.0) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  int UniformInt(int lo, int hi) {  // inclusive
    return std::uniform_int_distribution<int>(lo, hi)(engine_);
  }
  double Normal(double mean = 0.0, double sigma = 1.0) {
    return std::normal_distribution<double>(mean, sigma)(engine_);
  }
  uint64_t Next() { return engine_(); }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace ringsim
