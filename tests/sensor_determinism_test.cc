// Determinism of the sensor noise: same seed same bytes (any thread count); a different seed
// gives different noise with the same statistics; the fixed patterns belong to the camera
// (fixed_pattern_seed), not to the frame.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "render/sensor.h"

namespace ringsim {
namespace {

ImageF Gradient(int w, int h) {
  ImageF img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img(x, y) = static_cast<float>(50.0 + 40.0 * x + 7.0 * y);
  return img;
}

struct Moments {
  double mean = 0, var = 0;
};
Moments MomentsOf(const ImageU16& a, const ImageU16& b) {  // of a - b
  double s = 0, s2 = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = double(a.data()[i]) - double(b.data()[i]);
    s += d;
    s2 += d * d;
  }
  const double n = a.size();
  return {s / n, s2 / n - (s / n) * (s / n)};
}

double Correlation(const ImageF& a, const ImageF& b) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  const double n = a.size();
  for (size_t i = 0; i < a.size(); ++i) {
    const double x = a.data()[i], y = b.data()[i];
    sa += x; sb += y; saa += x * x; sbb += y * y; sab += x * y;
  }
  const double cov = sab / n - sa / n * sb / n;
  return cov / std::sqrt((saa / n - sa / n * sa / n) * (sbb / n - sb / n * sb / n));
}

TEST(SensorDeterminism, SameSeedSameBytesAnyThreadCount) {
  SensorSettings sensor;
  sensor.bit_depth = 12;
  sensor.output_bit_depth = 16;
  const ImageF electrons = Gradient(97, 61);  // odd sizes: uneven row blocks
  const SensorOutput one = ApplySensor(electrons, sensor, 1000, 42, 1);
  for (int threads : {2, 3, 7, 0}) {
    const SensorOutput other = ApplySensor(electrons, sensor, 1000, 42, threads);
    EXPECT_EQ(one.raw_dn.pixels(), other.raw_dn.pixels()) << threads << " threads";
    EXPECT_EQ(one.out16.pixels(), other.out16.pixels()) << threads << " threads";
  }
}

TEST(SensorDeterminism, DifferentSeedDifferentNoiseSameStatistics) {
  SensorSettings sensor;
  sensor.bit_depth = 12;
  sensor.gain_dn_per_e = 0.25;
  const ImageF electrons(128, 128, 3000.0f);
  const SensorOutput a = ApplySensor(electrons, sensor, 1000, 1);
  const SensorOutput b = ApplySensor(electrons, sensor, 1000, 2);
  const SensorOutput c = ApplySensor(electrons, sensor, 1000, 3);
  ASSERT_NE(a.raw_dn.pixels(), b.raw_dn.pixels());
  size_t equal = 0;
  for (size_t i = 0; i < a.raw_dn.size(); ++i) equal += a.raw_dn.data()[i] == b.raw_dn.data()[i];
  // Noise sigma ~ 0.25 * sqrt(3000 + 169) = 14 DN: two frames agree in a few % of pixels.
  EXPECT_LT(equal, a.raw_dn.size() / 10);
  // Same statistics: per-frame means agree within a few standard errors, and the
  // difference variance (2 K^2 (mu + sigma_d^2) + 2/12) is the same for two pairs.
  const Moments ab = MomentsOf(a.raw_dn, b.raw_dn);
  const Moments ac = MomentsOf(a.raw_dn, c.raw_dn);
  const double sigma2 = sensor.gain_dn_per_e * sensor.gain_dn_per_e *
                        (3000 + sensor.dark_current_e_per_s * 1e-3 + sensor.read_noise_e * sensor.read_noise_e) +
                        1.0 / 12;
  const double mean_tol = 5 * std::sqrt(2 * sigma2 / a.raw_dn.size());
  EXPECT_NEAR(ab.mean, 0.0, mean_tol);
  EXPECT_NEAR(ac.mean, 0.0, mean_tol);
  EXPECT_NEAR(ab.var / (2 * sigma2), 1.0, 0.05);
  EXPECT_NEAR(ac.var / (2 * sigma2), 1.0, 0.05);
}

TEST(SensorDeterminism, FixedPatternsBelongToTheCamera) {
  SensorSettings sensor;
  sensor.prnu = 0.05;  // 500 e- of pattern at 10000 e-: well above the 100 e- shot noise
  sensor.read_noise_e = 0;
  sensor.dark_current_e_per_s = 0;
  sensor.dsnu_e = 0;
  sensor.bit_depth = 16;
  sensor.gain_dn_per_e = 1.0;
  const ImageF electrons(64, 64, 10000.0f);
  auto frame = [&](uint64_t frame_seed, uint64_t pattern_seed) {
    SensorSettings s = sensor;
    s.fixed_pattern_seed = pattern_seed;
    const ImageU16 raw = ApplySensor(electrons, s, 1000, frame_seed).raw_dn;
    ImageF f(raw.width(), raw.height());
    for (size_t i = 0; i < raw.size(); ++i) f.data()[i] = raw.data()[i];
    return f;
  };
  // Same camera, two frames: the PRNU pattern dominates (expected correlation 25/26).
  EXPECT_GT(Correlation(frame(1, 9), frame(2, 9)), 0.9);
  // Another camera unit: unrelated patterns.
  EXPECT_LT(std::abs(Correlation(frame(1, 9), frame(2, 10))), 0.1);
  // The patterns themselves are N(0, 1).
  const ImageF p = FixedPattern(64, 64, 9, 0);
  double s = 0, s2 = 0;
  for (float v : p.pixels()) { s += v; s2 += v * v; }
  EXPECT_NEAR(s / p.size(), 0.0, 0.1);
  EXPECT_NEAR(s2 / p.size(), 1.0, 0.1);
}

}  // namespace
}  // namespace ringsim
