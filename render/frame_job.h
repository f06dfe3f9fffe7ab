// One frame from scene to files: render, map to grey, write PNG (+ EXR) and the label.
// Shared by `ringsim render` and anything that renders datasets (sweeps).
//
// Files, for frame index i in folder DIR: DIR/<i, 6 digits>.png, .json and, with EXR on,
// .exr. Each file is written through a temporary and rename (no half-written files).
// The PNG carries the label JSON in a tEXt chunk "ringsim.label"; the EXR carries it as the
// string attribute "ringsim.label", and holds the channels
//   Y            linear radiance (ideal: reflectance), float
//   Z            depth: camera-frame z of the surface hit by the pixel-centre ray, m; 0: none
//   marker_index index into the label's "markers", -1: no marker
//   marker_id    the marker's id, -1: no marker
//   u, v         marker-plane coordinates of that hit, m; NaN off markers
//   E_lux        (scenes with optics/light/sensor) irradiance at the pixel after lens and PSF, lx
//   electrons    (scenes with a sensor) mean photo-electrons before noise
// and Y is then the scene radiance in cd/m^2 (render/physical_camera.h).
#pragma once

#include <cstdint>
#include <string>

#include "render/renderer.h"
#include "scene/scene.h"

namespace ringsim {

struct FrameJobOptions {
  bool write_exr = false;
  int threads = -1;  // >= 0 overrides the scene's render.threads (0: all cores)
};

struct FrameJobResult {
  std::string image_path;
  std::string label_path;
  std::string exr_path;  // empty without EXR
  RenderStats stats;
};

// Renders frame `frame_index` of `scene` with seed `frame_seed` (the caller derives it,
// DeriveSeed(sweep seed, i)). `out_dir` must exist. Throws Error on write failures.
FrameJobResult RenderFrameToFiles(const Scene& scene, const std::string& out_dir, int frame_index,
                                  uint64_t frame_seed, const FrameJobOptions& options);

// "000042"
std::string FrameStem(int frame_index);

}  // namespace ringsim
