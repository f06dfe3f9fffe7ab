#include "scene/render_options.h"

#include <cmath>
#include <string>

namespace ringsim {

int ExactSqrt(int n) {
  const int r = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
  return r * r == n ? r : -1;
}

void RenderOptions::CheckInto(OptionCheck* c) const {
  auto fail = [&](const std::string& key, const std::string& what) { c->Fail("render." + key, what); };
  if (samples_per_pixel < 1 || samples_per_pixel > 1024 || ExactSqrt(samples_per_pixel) < 0) {
    fail("samples_per_pixel", "must be a perfect square (1, 4, 9, 16, ...) in [1, 1024], got " +
                                  std::to_string(samples_per_pixel));
  }
  if (edge_samples_per_pixel != 0 &&
      (edge_samples_per_pixel < samples_per_pixel || edge_samples_per_pixel > 4096 ||
       ExactSqrt(edge_samples_per_pixel) < 0)) {
    fail("edge_samples_per_pixel", "must be 0 or a perfect square in [samples_per_pixel, 4096], got " +
                                       std::to_string(edge_samples_per_pixel));
  }
  if (!(defocus_threshold_px >= 0)) fail("defocus_threshold_px", "must be >= 0");
  if (defocus_samples_per_pixel != 0 &&
      (defocus_samples_per_pixel < 1 || defocus_samples_per_pixel > 4096 ||
       ExactSqrt(defocus_samples_per_pixel) < 0)) {
    fail("defocus_samples_per_pixel",
         "must be 0 or a perfect square in [1, 4096], got " +
             std::to_string(defocus_samples_per_pixel));
  }
  c->Within("render.threads", threads, 0, 1024);
  c->Within("render.tile_size_px", tile_size_px, 4, 1024);
  c->Within("render.paper_reflectance", paper_reflectance, 0.0, 1.0);
  if (!(ink_reflectance >= 0 && ink_reflectance < paper_reflectance)) {
    fail("ink_reflectance", "must be in [0, paper_reflectance) = [0, " +
                                std::to_string(paper_reflectance) + "), got " +
                                std::to_string(ink_reflectance));
  }
  if (bit_depth != 8 && bit_depth != 16) {
    fail("bit_depth", "must be 8 or 16, got " + std::to_string(bit_depth));
  }
  c->AtLeast("render.max_pixels", max_pixels, int64_t{1});
  c->AtLeast("render.max_markers", max_markers, 1);
}

}  // namespace ringsim
