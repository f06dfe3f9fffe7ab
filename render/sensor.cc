#include "render/sensor.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "core/rng.h"
#include "render/optics.h"

namespace ringsim {
namespace {

// A counter-seeded SplitMix64 stream: seeding one per pixel costs a few cycles (an
// mt19937_64 per pixel would cost more than the noise itself). Satisfies
// UniformRandomBitGenerator so std:: distributions (fixed algorithms in libstdc++) can use it.
class PixelRng {
 public:
  using result_type = uint64_t;
  explicit PixelRng(uint64_t seed) : state_(seed) {}
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  uint64_t state_;
};

// Standard normal from two uniforms (Box-Muller): one draw, no cached state, so each
// pixel's stream is used the same way whatever else happens.
double StandardNormal(PixelRng& rng) {
  constexpr double kTwoPi = 6.283185307179586;
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;  // (0, 1)
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

// Standard normal by the ziggurat method (Marsaglia and Tsang 2000, in Doornik's 2005 form
// ZIGNOR: 128 layers, R = 3.442619855899, V = 9.91256303526217e-3), exact in distribution
// like Box-Muller: one 64-bit draw (7 bits pick the layer, 53 the abscissa) is accepted in
// about 98.8 % of calls with no log, sqrt or cos; the wedges take one exp, the tail two logs.
// The temporal noise uses it (Box-Muller cost a third of the sweep's sensor stage).
class Ziggurat {
 public:
  static const Ziggurat& Get() {
    static const Ziggurat table;
    return table;
  }
  double Draw(PixelRng& rng) const {
    for (;;) {
      const uint64_t bits = rng();
      const int i = static_cast<int>(bits & 0x7f);
      const double u = static_cast<double>(bits >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
      if (std::abs(u) < ratio_[i]) return u * x_[i];  // inside the layer's rectangle
      if (i == 0) return Tail(rng, u < 0);
      const double x = u * x_[i];
      if (f_[i + 1] + Uniform(rng) * (f_[i] - f_[i + 1]) < std::exp(-0.5 * x * x)) return x;
    }
  }

 private:
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899;
  static constexpr double kV = 9.91256303526217e-3;
  Ziggurat() {
    double f = std::exp(-0.5 * kR * kR);
    x_[0] = kV / f;  // the base layer (rectangle and tail) as a rectangle of area V
    x_[1] = kR;
    x_[kLayers] = 0;
    for (int i = 2; i < kLayers; ++i) {
      x_[i] = std::sqrt(-2 * std::log(kV / x_[i - 1] + f));
      f = std::exp(-0.5 * x_[i] * x_[i]);
    }
    for (int i = 0; i < kLayers; ++i) ratio_[i] = x_[i + 1] / x_[i];
    for (int i = 0; i <= kLayers; ++i) f_[i] = std::exp(-0.5 * x_[i] * x_[i]);
  }
  static double Uniform(PixelRng& rng) { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)
  static double Tail(PixelRng& rng, bool negative) {  // |x| > R (Marsaglia 1964)
    double x, y;
    do {
      x = std::log(Uniform(rng)) / kR;
      y = std::log(Uniform(rng));
    } while (-2 * y < x * x);
    return negative ? x - kR : kR - x;
  }
  double x_[kLayers + 1];
  double ratio_[kLayers];
  double f_[kLayers + 1];
};

double TemporalNormal(PixelRng& rng) { return Ziggurat::Get().Draw(rng); }

double PoissonDraw(double mean, PixelRng& rng) {
  if (mean <= 0) return 0;
  if (mean <= kExactPoissonMaxMean) {
    return static_cast<double>(std::poisson_distribution<int64_t>(mean)(rng));
  }
  return std::max(0.0, std::round(mean + std::sqrt(mean) * TemporalNormal(rng)));
}

// Separate streams for the two patterns and the temporal noise.
constexpr uint64_t kPrnuStream = 0x5052'4E55ull;  // "PRNU"
constexpr uint64_t kDsnuStream = 0x4453'4E55ull;  // "DSNU"

double PatternValue(uint64_t pattern_seed, uint64_t stream, uint64_t pixel) {
  PixelRng rng(DeriveSeed(DeriveSeed(pattern_seed, stream), pixel));
  return StandardNormal(rng);
}

// The fixed patterns of the last sensor size and seed, computed once (a sweep renders many
// frames with the same camera): both N(0, 1) images, P then D.
struct PatternPair {
  int width = 0, height = 0;
  uint64_t seed = 0;
  ImageF prnu, dsnu;
};
std::shared_ptr<const PatternPair> CachedPatterns(int width, int height, uint64_t seed, int threads) {
  static std::mutex mutex;
  static std::shared_ptr<const PatternPair> cached;
  std::lock_guard<std::mutex> lock(mutex);
  if (cached && cached->width == width && cached->height == height && cached->seed == seed) {
    return cached;
  }
  auto pair = std::make_shared<PatternPair>();
  pair->width = width;
  pair->height = height;
  pair->seed = seed;
  pair->prnu = ImageF(width, height);
  pair->dsnu = ImageF(width, height);
  internal::ParallelRows(height, threads, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < width; ++x) {
        const uint64_t i = static_cast<uint64_t>(y) * width + x;
        pair->prnu(x, y) = static_cast<float>(PatternValue(seed, kPrnuStream, i));
        pair->dsnu(x, y) = static_cast<float>(PatternValue(seed, kDsnuStream, i));
      }
    }
  });
  cached = pair;
  return cached;
}

}  // namespace

std::vector<double> TemporalNoiseNormals(uint64_t seed, size_t count) {
  PixelRng rng(seed);
  std::vector<double> out(count);
  for (double& v : out) v = TemporalNormal(rng);
  return out;
}

ImageF FixedPattern(int width, int height, uint64_t fixed_pattern_seed, int which) {
  RINGSIM_CHECK(which == 0 || which == 1);
  const uint64_t stream = which == 0 ? kPrnuStream : kDsnuStream;
  ImageF out(width, height);
  for (size_t i = 0; i < out.size(); ++i) {
    out.data()[i] = static_cast<float>(PatternValue(fixed_pattern_seed, stream, i));
  }
  return out;
}

SensorOutput ApplySensor(const ImageF& mean_electrons, const SensorSettings& sensor,
                         double exposure_us, uint64_t frame_seed, int threads,
                         SensorCounters* stats) {
  sensor.Check();
  RINGSIM_CHECK_GE(exposure_us, 0.0);
  const int width = mean_electrons.width();
  const int height = mean_electrons.height();
  const double dark_e = sensor.dark_current_e_per_s * exposure_us * 1e-6;
  const double max_dn = std::ldexp(1.0, sensor.bit_depth) - 1;
  const bool use_prnu = sensor.prnu > 0;
  const bool use_dsnu = sensor.dsnu_e > 0;

  std::shared_ptr<const PatternPair> patterns;
  if (use_prnu || use_dsnu) patterns = CachedPatterns(width, height, sensor.fixed_pattern_seed, threads);

  SensorOutput out;
  out.raw_dn = ImageU16(width, height);
  std::atomic<int64_t> saturated{0};
  std::atomic<int64_t> adc_clipped{0};
  internal::ParallelRows(height, threads, [&](int y0, int y1) {
    int64_t local_saturated = 0;
    int64_t local_clipped = 0;
    for (int y = y0; y < y1; ++y) {
      const float* in = mean_electrons.row(y);
      uint16_t* dst = out.raw_dn.row(y);
      for (int x = 0; x < width; ++x) {
        const uint64_t i = static_cast<uint64_t>(y) * width + x;
        double mu = std::max(0.0f, in[x]);
        if (use_prnu) mu *= std::max(0.0, 1.0 + sensor.prnu * patterns->prnu(x, y));
        PixelRng rng(DeriveSeed(frame_seed, i));
        double n = PoissonDraw(mu + dark_e, rng);
        if (n > sensor.full_well_e) {
          n = sensor.full_well_e;
          ++local_saturated;
        }
        double v = n + sensor.read_noise_e * TemporalNormal(rng);
        if (use_dsnu) v += sensor.dsnu_e * patterns->dsnu(x, y);
        double dn = std::round(sensor.black_level_dn + sensor.gain_dn_per_e * v);
        if (dn < 0 || dn > max_dn) {
          dn = std::clamp(dn, 0.0, max_dn);
          ++local_clipped;
        }
        dst[x] = static_cast<uint16_t>(dn);
      }
    }
    saturated += local_saturated;
    adc_clipped += local_clipped;
  });
  if (stats) {
    stats->saturated_pixels = saturated;
    stats->adc_clipped_pixels = adc_clipped;
  }
  if (sensor.output_bit_depth == 8) {
    out.out8 = ScaleDnTo8(out.raw_dn, sensor.bit_depth);
  } else {
    out.out16 = ScaleDnTo16(out.raw_dn, sensor.bit_depth);
  }
  return out;
}

namespace {
// out = min(full, round(dn * full / (2^bit_depth - 1))) for every dn by one table of the same
// expression (the same values as computing it per pixel, at a fraction of the cost).
template <typename T>
Image<T> ScaleDn(const ImageU16& raw_dn, int bit_depth, double full) {
  RINGSIM_CHECK(bit_depth >= 1 && bit_depth <= 16);
  const double scale = full / (std::ldexp(1.0, bit_depth) - 1);
  std::vector<T> table(65536);
  for (size_t v = 0; v < table.size(); ++v) {
    table[v] = static_cast<T>(std::min(full, std::round(static_cast<double>(v) * scale)));
  }
  Image<T> out(raw_dn.width(), raw_dn.height());
  for (size_t i = 0; i < raw_dn.size(); ++i) out.data()[i] = table[raw_dn.data()[i]];
  return out;
}
}  // namespace

ImageU8 ScaleDnTo8(const ImageU16& raw_dn, int bit_depth) { return ScaleDn<uint8_t>(raw_dn, bit_depth, 255.0); }

ImageU16 ScaleDnTo16(const ImageU16& raw_dn, int bit_depth) {
  return ScaleDn<uint16_t>(raw_dn, bit_depth, 65535.0);
}

}  // namespace ringsim
