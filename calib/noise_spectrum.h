// The noise of a board image by spatial scale and by grey level, measured the same way on a
// photograph and on its twin: real noise is correlated over a few pixels (the Bayer mosaic's
// demosaicing, sharpening, JPEG) and depends on the level (the tone curve's slope, clipping),
// so one rms per square cannot tell a twin with the right noise from one with the right
// total only.
//
// Over each square's interior (calib/board_stats.h), for box size k the residual of a pixel is
// its DN minus the mean of the k x k box whose top-left pixel it is (every box pixel in the
// interior); a square's band-k noise is the rms of its residuals. For white noise of variance
// s^2 the band-k rms is s sqrt(1 - 1/k^2); noise correlated over two pixels lowers the small
// boxes' rms relative to the large ones'.
//
// Level bins group the squares by their median level; a bin's noise is the median over its
// squares of the plane-residual noise (SquareStats::noise_dn) and of each band. A square
// whose noise is over kNotFlatFactor x the median square's is not flat (an edge, a glare or
// an occluder in its interior: seen as 30-48 DN on a few squares of the bright OpenCV
// photos) and is left out.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/image.h"

namespace ringsim {

struct SquareStats;

inline constexpr std::array<int, 3> kNoiseBoxSizes = {2, 3, 5};
// Bin i holds levels in [kNoiseLevelEdges[i], kNoiseLevelEdges[i + 1]): ink, grey paper,
// near-white paper (where the tone curve flattens and the sensor clips).
inline constexpr std::array<double, 4> kNoiseLevelEdges = {0, 100, 240, 256};
inline constexpr int kNoiseLevelBins = 3;
inline constexpr double kNotFlatFactor = 4;
// A level bin is judged on a photo when photo and twin both have this many squares in it.
inline constexpr int kMinSquaresPerLevelBin = 3;

using NoiseBands = std::array<double, kNoiseBoxSizes.size()>;

struct NoiseSpectrum {
  std::array<NoiseBands, kNoiseLevelBins> band_dn{};  // [bin][band]; NaN for an empty bin
  std::array<double, kNoiseLevelBins> level_dn{};     // NaN for an empty bin
  std::array<int, kNoiseLevelBins> level_squares{};   // squares in each bin
};

// A pixel set of one square's interior: (x, y) and DN.
struct InteriorPixel {
  int x, y;
  double dn;
};

// The rms band-k residual over one interior; NaN when no k x k box fits in it.
double BandResidualRms(const ImageU8& image, const std::vector<InteriorPixel>& interior, int box);

// The level bins from measured squares (their median_dn, noise_dn and band_dn).
void FillLevelBins(const std::vector<SquareStats>& squares, NoiseSpectrum* spectrum);

// "2 px", "ink <100" ...: the column names of the report.
std::string NoiseBandName(size_t band);
std::string NoiseLevelBinName(size_t bin);

}  // namespace ringsim
