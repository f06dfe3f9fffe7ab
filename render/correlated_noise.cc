#include "render/correlated_noise.h"

#include <cmath>

#include <algorithm>

#include "core/error.h"

namespace ringsim {

std::vector<double> NoiseCorrelationKernel(double sigma_px) {
  RINGSIM_CHECK_GT(sigma_px, 0.0);
  const int radius = std::max(1, static_cast<int>(std::ceil(3 * sigma_px)));
  std::vector<double> g(2 * radius + 1);
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) {
    g[i + radius] = std::exp(-0.5 * i * i / (sigma_px * sigma_px));
    sum += g[i + radius];
  }
  for (double& v : g) v /= sum;
  return g;
}

double CorrelationAtLag(const std::vector<double>& kernel, int lag) {
  double same = 0, shifted = 0;
  for (size_t i = 0; i < kernel.size(); ++i) {
    same += kernel[i] * kernel[i];
    if (i + lag < kernel.size()) shifted += kernel[i] * kernel[i + lag];
  }
  return shifted / same;
}

ImageF CorrelatedNoiseField(int width, int height, double sigma_px, std::mt19937_64& rng) {
  const std::vector<double> g = NoiseCorrelationKernel(sigma_px);
  const int radius = static_cast<int>(g.size() / 2);
  double energy = 0;
  for (double v : g) energy += v * v;
  const double scale = 1.0 / energy;  // 2-D variance sum(g^2)^2 -> 1
  const int wide = width + 2 * radius, tall = height + 2 * radius;
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> white(static_cast<size_t>(wide) * tall);
  for (double& v : white) v = normal(rng);
  // Rows first (tall x width), then columns (height x width).
  std::vector<double> rows(static_cast<size_t>(tall) * width, 0.0);
  for (int y = 0; y < tall; ++y) {
    for (int x = 0; x < width; ++x) {
      double sum = 0;
      for (int i = 0; i < static_cast<int>(g.size()); ++i) sum += g[i] * white[static_cast<size_t>(y) * wide + x + i];
      rows[static_cast<size_t>(y) * width + x] = sum;
    }
  }
  ImageF out(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double sum = 0;
      for (int i = 0; i < static_cast<int>(g.size()); ++i) sum += g[i] * rows[static_cast<size_t>(y + i) * width + x];
      out(x, y) = static_cast<float>(sum * scale);
    }
  }
  return out;
}

}  // namespace ringsim
