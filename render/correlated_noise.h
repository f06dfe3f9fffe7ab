// Spatially correlated Gaussian noise: a white field of unit normals blurred by a sampled
// Gaussian g of sigma s (separable, radius ceil(3 s), weights summing to 1) and divided by
// sum(g_i^2), so every pixel keeps variance 1 and the correlation at lag (dx, dy) is
// c(dx) c(dy), c(d) = sum_i g_i g_{i+d} / sum_i g_i^2 (CorrelationAtLag). A colour camera's
// demosaicing interpolates each pixel's missing colours from neighbours over ~2 px, which is
// what this stands in for in a grey image.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "core/image.h"

namespace ringsim {

// The sampled, normalised kernel g (odd length).
std::vector<double> NoiseCorrelationKernel(double sigma_px);
// c(lag) of the field along one axis (c(0) = 1).
double CorrelationAtLag(const std::vector<double>& kernel, int lag);

// A width x height field of unit-variance noise correlated by sigma_px (> 0), its white
// normals drawn from `rng` in raster order over the image grown by the kernel's radius (so
// the border pixels are correlated like the rest).
ImageF CorrelatedNoiseField(int width, int height, double sigma_px, std::mt19937_64& rng);

}  // namespace ringsim
