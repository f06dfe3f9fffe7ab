// The temporal noise's normal generator (ziggurat, render/sensor.cc) and the sensor's noise
// against the EMVA 1288 model it promises (render/sensor.h): moments, the Kolmogorov-Smirnov
// distance to the normal CDF and the tail frequencies of the generator as the sensor uses it
// (the first draws of per-pixel streams, and long runs of one stream); per-pixel DN mean and
// temporal variance of flat fields against black + K mu and K^2 sigma_d^2 + 1/12 + K^2 mu.
// Seeded: the numbers are the same on every run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "render/sensor.h"

namespace ringsim {
namespace {

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

struct Moments {
  double mean = 0, var = 0, skew = 0, excess_kurtosis = 0;
};

Moments MomentsOf(const std::vector<double>& v) {
  const double n = static_cast<double>(v.size());
  double s = 0;
  for (double x : v) s += x;
  Moments m;
  m.mean = s / n;
  double m2 = 0, m3 = 0, m4 = 0;
  for (double x : v) {
    const double d = x - m.mean;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
  }
  m2 /= n;
  m3 /= n;
  m4 /= n;
  m.var = m2;
  m.skew = m3 / std::pow(m2, 1.5);
  m.excess_kurtosis = m4 / (m2 * m2) - 3;
  return m;
}

// sup |F_n - Phi| over the sample.
double KsDistance(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  double d = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    const double f = NormalCdf(v[i]);
    d = std::max({d, std::abs(f - i / n), std::abs((i + 1) / n - f)});
  }
  return d;
}

void ExpectStandardNormal(const std::vector<double>& v, const char* what) {
  SCOPED_TRACE(what);
  const double n = static_cast<double>(v.size());
  const Moments m = MomentsOf(v);
  // 5 sigma of each estimator (sd of the mean 1/sqrt(n), of the variance sqrt(2/n), of the
  // skewness sqrt(6/n), of the excess kurtosis sqrt(24/n)).
  EXPECT_NEAR(m.mean, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(m.var, 1.0, 5 * std::sqrt(2 / n));
  EXPECT_NEAR(m.skew, 0.0, 5 * std::sqrt(6 / n));
  EXPECT_NEAR(m.excess_kurtosis, 0.0, 5 * std::sqrt(24 / n));
  // Kolmogorov-Smirnov at the 0.1 % level: sqrt(n) D < 1.95.
  EXPECT_LT(std::sqrt(n) * KsDistance(v), 1.95);
  // Tails, including beyond the ziggurat's base layer (R = 3.4426): the tail algorithm.
  for (const double t : {1.0, 2.0, 3.0, 3.4426, 4.0}) {
    double beyond = 0;
    for (double x : v) beyond += std::abs(x) > t ? 1 : 0;
    const double p = 2 * NormalCdf(-t);
    EXPECT_NEAR(beyond / n, p, 5 * std::sqrt(p * (1 - p) / n) + 1e-7) << "beyond " << t;
  }
  // Symmetry.
  double positive = 0;
  for (double x : v) positive += x > 0 ? 1 : 0;
  EXPECT_NEAR(positive / n, 0.5, 5 * 0.5 / std::sqrt(n));
}

TEST(SensorNoiseDistribution, ZigguratIsStandardNormalOnOneStream) {
  ExpectStandardNormal(TemporalNoiseNormals(14, 2000000), "one stream, 2e6 draws");
}

TEST(SensorNoiseDistribution, ZigguratIsStandardNormalOnFirstDrawsOfPixelStreams) {
  // As the sensor uses it: pixel i's stream seeded with DeriveSeed(frame_seed, i), one or two
  // draws each.
  std::vector<double> first, second;
  for (uint64_t i = 0; i < 1000000; ++i) {
    const std::vector<double> two = TemporalNoiseNormals(DeriveSeed(2026, i), 2);
    first.push_back(two[0]);
    second.push_back(two[1]);
  }
  ExpectStandardNormal(first, "first draws");
  ExpectStandardNormal(second, "second draws");
  // The two draws of a pixel are uncorrelated.
  double c = 0;
  for (size_t i = 0; i < first.size(); ++i) c += first[i] * second[i];
  EXPECT_NEAR(c / first.size(), 0.0, 5 / std::sqrt(static_cast<double>(first.size())));
}

SensorSettings FlatSensor() {
  SensorSettings s;
  s.full_well_e = 40000;
  s.read_noise_e = 13;
  s.dark_current_e_per_s = 0;
  s.dsnu_e = 0;
  s.prnu = 0;
  s.gain_dn_per_e = 0.25;
  s.black_level_dn = 100;
  s.bit_depth = 14;  // 100 + 0.25 * 40000 = 10100 < 16383
  s.output_bit_depth = 16;
  s.fixed_pattern_seed = 3;
  return s;
}

// Per-pixel mean and variance over `frames` frames of a flat field of `mu` electrons.
void FlatFieldStats(double mu, const SensorSettings& sensor, int frames, double* mean, double* var,
                    double* skew) {
  constexpr int kSize = 64;
  const ImageF electrons(kSize, kSize, static_cast<float>(mu));
  std::vector<double> values;
  for (int f = 0; f < frames; ++f) {
    const SensorOutput out = ApplySensor(electrons, sensor, 1000, DeriveSeed(99, static_cast<uint64_t>(f)), 1);
    for (size_t i = 0; i < out.raw_dn.size(); ++i) values.push_back(out.raw_dn.data()[i]);
  }
  const Moments m = MomentsOf(values);
  *mean = m.mean;
  *var = m.var;
  *skew = m.skew;
}

TEST(SensorNoiseDistribution, FlatFieldsFollowThePhotonTransferModel) {
  const SensorSettings sensor = FlatSensor();
  const double k = sensor.gain_dn_per_e;
  // Below and above kExactPoissonMaxMean (exact Poisson, then the rounded normal), and dark.
  for (const double mu : {0.0, 50.0, 900.0, 1500.0, 5000.0, 20000.0}) {
    SCOPED_TRACE(mu);
    double mean = 0, var = 0, skew = 0;
    FlatFieldStats(mu, sensor, 24, &mean, &var, &skew);  // 98304 samples
    const double n = 24.0 * 64 * 64;
    const double model_var = k * k * sensor.read_noise_e * sensor.read_noise_e + 1.0 / 12 + k * k * mu;
    EXPECT_NEAR(mean, sensor.black_level_dn + k * mu, 5 * std::sqrt(model_var / n) + 0.01);
    EXPECT_NEAR(var / model_var, 1.0, 5 * std::sqrt(2 / n) + 0.005);
    // Poisson's skewness 1/sqrt(mu) is diluted by the read noise: K^3 mu / sigma_y^3.
    const double model_skew = k * k * k * mu / std::pow(model_var, 1.5);
    EXPECT_NEAR(skew, mu > kExactPoissonMaxMean ? 0.0 : model_skew, 5 * std::sqrt(6 / n) + 0.002);
  }
}

}  // namespace
}  // namespace ringsim
