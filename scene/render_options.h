// How a scene is rendered: the scene file's `render:` section and the renderer's own knobs in
// one struct. It lives in scene/ because a Scene carries it (the scene file sets part of it)
// and render/ builds on scene/; the renderer (render/renderer.h) reads it as it is.
#pragma once

#include <cstdint>

#include "core/option_check.h"

namespace ringsim {

struct RenderOptions {
  // Samples per pixel, n * n for an n x n stratified grid; [1, 1024]. 16 = 4 x 4.
  int samples_per_pixel = 16;
  // Samples for pixels an edge runs through (their first samples disagree on surface or
  // ink), a perfect square >= samples_per_pixel, <= 4096; 0 turns refinement off.
  // 256 (16 x 16) puts the jitter noise of an edge's position below 0.01 px per pixel.
  // Not a scene-file key: RenderOptionsFromScene turns it off when samples_per_pixel
  // already reaches it.
  int edge_samples_per_pixel = 256;
  // Strongly defocused pixels (see "Defocus policy" in renderer.cc): a pixel whose blur disk
  // (RayGenerator::BlurDiameterPx at the depth its first samples saw) is at least
  // defocus_threshold_px wide, and that has an edge of the first pass within its blur disk, is
  // re-rendered with defocus_samples_per_pixel samples stratified over the aperture instead of
  // the edge pass. 0 for either turns the policy off (every pixel is treated as in focus).
  // Pinhole cameras have no blur, so the ideal renderer never uses it.
  // 8 px: below it the edge band is narrow (the edge pass is cheap there) and a pixel value's
  // 1/N steps of the shared aperture pattern would weigh on the line-spread tails.
  double defocus_threshold_px = 8.0;   // >= 0
  // 0 or a perfect square in [1, 4096]; the policy is off unless it exceeds samples_per_pixel.
  int defocus_samples_per_pixel = 64;
  // Jitter each sample inside its stratum (true), or use stratum centres (false: a regular
  // grid, which biases axis-aligned edges by up to half a stratum).
  bool jitter = true;
  // Seeds the jitter hash (and the lens / time numbers); RenderOptionsFromScene sets it to
  // the scene's seed.
  uint64_t sample_seed = 0;
  int threads = 0;           // worker threads; 0: all cores. Output does not depend on it.
  int tile_size_px = 32;     // square tiles handed to the workers, [4, 1024]
  bool auxiliary = true;     // compute depth / marker / u, v buffers (one ray per pixel centre)
  // Tiles that can see no marker sheet take each pixel's radiance from its centre ray when
  // the centre rays of the tile and its one-pixel ring all see one surface ("Flat background"
  // in renderer.cc: bit-identical on the backdrop and with the ideal shader; under a light the
  // background plane's midpoint value instead of the samples' mean). false: every pixel gets
  // samples_per_pixel samples.
  bool flat_background = true;
  double paper_reflectance = 0.9;  // white paper, [0, 1]
  double ink_reflectance = 0.05;   // black ink, [0, paper_reflectance)
  // The ideal grey mapping's PNG depth, 8 or 16 (a physical sensor brings its own).
  int bit_depth = 8;
  // Work and memory limits, checked when a scene or experiment is loaded, so a huge camera or
  // marker count fails at once with its key instead of in bad_alloc or a run with no output
  // (docs/decisions.md). Raise them in the scene's `render:` section to go further.
  // Largest camera width * height, px; >= 1. 2^26 (8192^2): the renderer keeps ~60 bytes
  // per pixel of buffers, so about 4 GB.
  int64_t max_pixels = int64_t{1} << 26;
  int max_markers = 10000;  // largest number of markers in a scene, >= 1

  // The first value out of range under its scene key ("render.<key>"); the scene loader and
  // the renderer throw it through ThrowIfInvalid naming the scene file.
  void CheckInto(OptionCheck* c) const;
};

// n's integer square root when n is a perfect square (1, 4, 9, ...), else -1.
int ExactSqrt(int n);

}  // namespace ringsim
