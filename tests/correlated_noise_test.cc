// The noise stages of the fitted camera model against their analytic effect on seeded
// synthetic images: the correlated noise field (render/correlated_noise.h) keeps variance 1
// and has the lag correlation its kernel predicts; through ApplyCameraModel the noise's
// correlation lowers the fine band of calib/noise_spectrum.h as predicted, and a model with
// noise_correlation_px 0 draws white noise of the band ratio white noise has.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calib/noise_spectrum.h"
#include "render/camera_response.h"
#include "render/correlated_noise.h"
#include "scene/camera_model.h"

namespace ringsim {
namespace {

struct Moments {
  double variance = 0, lag_x = 0, lag_y = 0, lag_diag = 0;
};

Moments FieldMoments(const ImageF& f) {
  double sum = 0, sum2 = 0, sx = 0, sy = 0, sd = 0;
  long n = 0;
  for (int y = 0; y + 1 < f.height(); ++y) {
    for (int x = 0; x + 1 < f.width(); ++x) {
      const double v = f(x, y);
      sum += v;
      sum2 += v * v;
      sx += v * f(x + 1, y);
      sy += v * f(x, y + 1);
      sd += v * f(x + 1, y + 1);
      ++n;
    }
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  return {var, (sx / n - mean * mean) / var, (sy / n - mean * mean) / var, (sd / n - mean * mean) / var};
}

TEST(CorrelatedNoiseTest, UnitVarianceAndTheKernelsLagCorrelation) {
  std::mt19937_64 seeds(20261225);
  for (int trial = 0; trial < 4; ++trial) {
    const double sigma = std::uniform_real_distribution<double>(0.3, 2.0)(seeds);
    std::mt19937_64 rng(seeds());
    const ImageF field = CorrelatedNoiseField(400, 300, sigma, rng);
    const Moments m = FieldMoments(field);
    const std::vector<double> g = NoiseCorrelationKernel(sigma);
    const double c1 = CorrelationAtLag(g, 1);
    // 1.2e5 samples of a field correlated over ~sigma px: the estimates' spread is ~1e-2.
    EXPECT_NEAR(m.variance, 1.0, 0.03 + 0.02 * sigma) << "sigma " << sigma;
    EXPECT_NEAR(m.lag_x, c1, 0.02) << "sigma " << sigma;
    EXPECT_NEAR(m.lag_y, c1, 0.02) << "sigma " << sigma;
    EXPECT_NEAR(m.lag_diag, c1 * c1, 0.02) << "sigma " << sigma;  // separable
  }
}

TEST(CorrelatedNoiseTest, KernelLagCorrelationOfAGaussian) {
  // For a wide sampled Gaussian, c(d) -> exp(-d^2 / (4 sigma^2)) (the autocorrelation of a
  // Gaussian is a Gaussian of sigma sqrt(2)).
  for (double sigma : {2.0, 3.0, 4.5}) {
    const std::vector<double> g = NoiseCorrelationKernel(sigma);
    for (int d : {1, 2, 3}) EXPECT_NEAR(CorrelationAtLag(g, d), std::exp(-d * d / (4 * sigma * sigma)), 2e-3);
  }
}

// Band-k rms over a flat grey image through the model (no blur, linear, no JPEG).
double FlatBand(const CameraModel& model, int box, uint64_t seed) {
  CameraIntrinsics camera;
  camera.width = 300;
  camera.height = 200;
  camera.fx = camera.fy = 400;
  camera.cx = 149.5;
  camera.cy = 99.5;
  ImageF flat(camera.width, camera.height);
  for (size_t i = 0; i < flat.size(); ++i) flat.data()[i] = 0.5f;
  const ImageU8 out = ApplyCameraModel(flat, camera, model, seed);
  std::vector<InteriorPixel> all;
  for (int y = 0; y < out.height(); ++y) {
    for (int x = 0; x < out.width(); ++x) all.push_back({x, y, static_cast<double>(out(x, y))});
  }
  return BandResidualRms(out, all, box);
}

// Var(x - mean of a k x k box starting at x) for a field of unit variance, correlation c(dx) c(dy).
double PredictedBandVariance(const std::vector<double>& g, int k) {
  auto c = [&](int d) { return d == 0 ? 1.0 : CorrelationAtLag(g, std::abs(d)); };
  double cross = 0, box = 0;
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      cross += c(i) * c(j);
      for (int p = 0; p < k; ++p) {
        for (int q = 0; q < k; ++q) box += c(i - p) * c(j - q);
      }
    }
  }
  return 1 - 2 * cross / (k * k) + box / (k * k * k * k);
}

TEST(CorrelatedNoiseTest, ModelNoiseBandsFollowTheCorrelation) {
  CameraModel model;
  model.read_noise_dn = 6;  // well above the 1/12 DN^2 of rounding
  model.white_level_dn = 200;
  for (double sigma : {0.0, 0.5, 0.9}) {
    model.noise_correlation_px = sigma;
    for (int k : {2, 3, 5}) {
      const double rms = FlatBand(model, k, 77 + k);
      const double predicted = sigma == 0 ? std::sqrt(1 - 1.0 / (k * k))
                                          : std::sqrt(PredictedBandVariance(NoiseCorrelationKernel(sigma), k));
      const double rounding = 1.0 / 12;  // DN^2, white
      const double expected = std::sqrt(36 * predicted * predicted + rounding * (1 - 1.0 / (k * k)));
      EXPECT_NEAR(rms, expected, 0.03 * expected) << "sigma " << sigma << " k " << k;
    }
  }
}

}  // namespace
}  // namespace ringsim
