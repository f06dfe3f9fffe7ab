#include "calib/noise_spectrum.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "calib/board_stats.h"

namespace ringsim {

double BandResidualRms(const ImageU8& image, const std::vector<InteriorPixel>& interior, int box) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (interior.empty()) return kNaN;
  int x0 = interior[0].x, x1 = x0, y0 = interior[0].y, y1 = y0;
  for (const InteriorPixel& p : interior) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  // The interior as a mask over its bounding box: a box is used only when all k^2 of its
  // pixels are interior (k <= 5, so each box is summed directly).
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::vector<int> inside(static_cast<size_t>(w) * h, 0);
  for (const InteriorPixel& p : interior) inside[static_cast<size_t>(p.y - y0) * w + (p.x - x0)] = 1;
  const double inv_area = 1.0 / (box * box);
  double sum_squares = 0;
  long count = 0;
  for (int y = 0; y + box <= h; ++y) {
    for (int x = 0; x + box <= w; ++x) {
      bool full = true;
      double sum = 0;
      for (int dy = 0; dy < box && full; ++dy) {
        for (int dx = 0; dx < box; ++dx) {
          if (!inside[static_cast<size_t>(y + dy) * w + x + dx]) {
            full = false;
            break;
          }
          sum += image(x0 + x + dx, y0 + y + dy);
        }
      }
      if (!full) continue;
      const double r = image(x0 + x, y0 + y) - sum * inv_area;
      sum_squares += r * r;
      ++count;
    }
  }
  return count > 0 ? std::sqrt(sum_squares / count) : kNaN;
}

void FillLevelBins(const std::vector<SquareStats>& squares, NoiseSpectrum* spectrum) {
  std::vector<double> all_noise;
  for (const SquareStats& sq : squares) all_noise.push_back(sq.noise_dn);
  const double flat_max_dn = kNotFlatFactor * MedianOf(all_noise);
  for (int bin = 0; bin < kNoiseLevelBins; ++bin) {
    std::vector<double> noise;
    std::array<std::vector<double>, kNoiseBoxSizes.size()> bands;
    for (const SquareStats& sq : squares) {
      if (!(sq.noise_dn <= flat_max_dn)) continue;
      if (sq.median_dn >= kNoiseLevelEdges[bin] && sq.median_dn < kNoiseLevelEdges[bin + 1]) {
        noise.push_back(sq.noise_dn);
        for (size_t b = 0; b < bands.size(); ++b) {
          if (std::isfinite(sq.band_dn[b])) bands[b].push_back(sq.band_dn[b]);
        }
      }
    }
    spectrum->level_squares[bin] = static_cast<int>(noise.size());
    spectrum->level_dn[bin] = MedianOf(noise);
    for (size_t b = 0; b < bands.size(); ++b) spectrum->band_dn[bin][b] = MedianOf(bands[b]);
  }
}

std::string NoiseBandName(size_t band) {
  const int k = kNoiseBoxSizes.at(band);
  return std::to_string(k) + "x" + std::to_string(k);
}

std::string NoiseLevelBinName(size_t bin) {
  const int lo = static_cast<int>(kNoiseLevelEdges.at(bin));
  const int hi = static_cast<int>(kNoiseLevelEdges.at(bin + 1));
  return std::to_string(lo) + "-" + std::to_string(std::min(hi, 255) - (hi > 255 ? 0 : 1)) + " DN";
}

}  // namespace ringsim
