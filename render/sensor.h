// Image sensor: mean electrons per pixel -> digital numbers (EMVA 1288 linear model).
//
// Per pixel i, with mu_i the mean photo-electrons from the optics (render/optics.h) and t the
// exposure time:
//   1. PRNU:   mu_i' = mu_i * (1 + prnu * P_i),              P_i ~ N(0, 1) fixed pattern
//   2. shot:   n_i = Poisson(mu_i' + dark_current_e_per_s * t)   (photo and dark electrons)
//   3. clip:   n_i = min(n_i, full_well_e)                    (saturation capacity)
//   4. offset: v_i = n_i + dsnu_e * D_i + N(0, read_noise_e^2),  D_i ~ N(0, 1) fixed pattern
//   5. ADC:    y_i = clamp(round(black_level_dn + gain_dn_per_e * v_i), 0, 2^bit_depth - 1)
//   6. output: out_i = round(y_i * (2^output_bit_depth - 1) / (2^bit_depth - 1))
// so that, as EMVA 1288 writes it, mean(y) = black + K (mu' + mu_dark) and the temporal
// variance sigma_y^2 = K^2 sigma_d^2 + 1/12 + K (mean(y) - black) below saturation.
//
// Randomness: the fixed patterns P, D come from SensorSettings::fixed_pattern_seed (the same
// camera unit in every frame); the temporal noise of pixel i comes from a generator seeded
// with DeriveSeed(frame_seed, i), so the bytes do not depend on the thread count or on how
// the image is split. Poisson draws are exact (std::poisson_distribution) up to a mean of
// kExactPoissonMaxMean electrons, a rounded normal N(mu, mu) above (its error in any moment
// the tests measure is far below the shot noise itself). The temporal noise's normals come
// from a ziggurat generator (exact in distribution); they used to come from
// Box-Muller on the same per-pixel streams, so frames (and every result published before
// then) differ from today's in their noise values, not in their statistics. The fixed
// patterns still use Box-Muller: a camera unit keeps its P and D.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/image.h"
#include "scene/physics_config.h"

namespace ringsim {

constexpr double kExactPoissonMaxMean = 1000.0;

struct SensorOutput {
  ImageU16 raw_dn;   // ADC output, [0, 2^bit_depth - 1]
  ImageU8 out8;      // filled when output_bit_depth == 8
  ImageU16 out16;    // filled when output_bit_depth == 16
};

struct SensorCounters {
  int64_t saturated_pixels = 0;  // pixels clipped at the full well
  int64_t adc_clipped_pixels = 0;  // pixels clipped at 0 or 2^bit_depth - 1
};

// `mean_electrons`: expected photo-electrons per pixel over the exposure (before PRNU), >= 0.
// `exposure_us` sets the dark signal. `threads` 0 means all cores; the result is identical
// for every value.
SensorOutput ApplySensor(const ImageF& mean_electrons, const SensorSettings& sensor,
                         double exposure_us, uint64_t frame_seed, int threads = 0,
                         SensorCounters* stats = nullptr);

// Step 6 alone: ADC counts at `bit_depth` scaled to 8 or 16 bit full scale.
ImageU8 ScaleDnTo8(const ImageU16& raw_dn, int bit_depth);
ImageU16 ScaleDnTo16(const ImageU16& raw_dn, int bit_depth);

// `count` draws of the temporal noise's standard normal generator from the stream seeded
// with `seed` (the per-pixel streams are seeded with DeriveSeed(frame_seed, i)): for tests
// of its distribution.
std::vector<double> TemporalNoiseNormals(uint64_t seed, size_t count);

// The fixed patterns (P for PRNU, D for DSNU) of a width x height sensor, N(0, 1) per pixel.
ImageF FixedPattern(int width, int height, uint64_t fixed_pattern_seed, int which /*0: P, 1: D*/);

}  // namespace ringsim
