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

#include "render/frame_truth.h"
#include "render/physical_camera.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace ringsim {

struct FrameJobOptions {
  bool write_exr = false;
  int threads = -1;  // >= 0 overrides the scene's render.threads (0: all cores)
  // Render the auxiliary buffers (depth, marker index and id, u, v: RenderedFrame), which
  // only the EXR holds; write_exr turns them on whatever this says. A sweep that writes no
  // EXR leaves them out (80 MB of buffers a 2048 x 2048 frame, and a centre ray a pixel).
  bool auxiliary = true;
};

struct FrameJobResult {
  std::string image_path;
  std::string label_path;
  std::string exr_path;  // empty without EXR
  RenderCounters stats;
};

// One frame in memory: exactly what RenderFrameToFiles writes, before it is written.
struct FrameInMemory {
  std::string stem;        // FrameStem(frame_index)
  CameraFrame camera;      // grey8 or grey16 (the PNG's pixels, one of the two), the EXR's buffers
  FrameTruth truth;        // the label (the .json file holds FrameTruthToJson(truth).dump(2) + "\n")
  RenderCounters stats;
  bool sixteen_bit() const { return !camera.grey16.empty(); }
};

// Renders frame `frame_index` of `scene` with seed `frame_seed` to memory (no file is
// touched). RenderFrameToFiles is this followed by WriteFrameFiles.
FrameInMemory RenderFrameToMemory(const Scene& scene, int frame_index, uint64_t frame_seed,
                                  const FrameJobOptions& options);

// Writes a frame rendered to memory as RenderFrameToFiles does (PNG, optional EXR, then the
// label). `truth` replaces frame.truth when given (callers that add keys beyond the contract).
FrameJobResult WriteFrameFiles(const FrameInMemory& frame, const std::string& out_dir,
                               const FrameJobOptions& options, const FrameTruth* truth = nullptr);

// The frame's image as 8-bit grey, as a reader of the PNG sees it: 8-bit as is, 16-bit
// through Grey16To8 (core/image.h).
ImageU8 GreyU8(const FrameInMemory& frame);

// Renders frame `frame_index` of `scene` with seed `frame_seed` (the caller derives it,
// DeriveSeed(sweep seed, i)). `out_dir` must exist. Throws Error on write failures.
FrameJobResult RenderFrameToFiles(const Scene& scene, const std::string& out_dir, int frame_index,
                                  uint64_t frame_seed, const FrameJobOptions& options);

// "000042"
std::string FrameStem(int frame_index);

}  // namespace ringsim
