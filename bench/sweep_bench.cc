// One frame of a physical-camera sweep through the whole pipeline, stage by stage, against the
// bare Embree loop on the same rays and the detectors alone on the same image: where a
// sweep's time goes.
//
// Frame: frame --frame (default 0: 2 m, 1000 us) of --config (default the 12-frame
// sweep, bench/configs/physical_sweep_12.yaml: four 90 mm markers on one board, the paper's
// 2048 x 2048 camera with f/4 defocus, Airy PSF, cos^4 and the CMV4000 sensor). Everything on
// this thread, timed in thread CPU time (the machine is shared; other processes do not
// inflate it), in one run:
//   whole        what a sweep worker does for the frame: RenderFrameToMemory (render, optics,
//                sensor, label) then every detector of the experiment;
//   stages       the same frame's stages one by one (render, irradiance, PSF, electrons,
//                sensor, label, each detector);
//   bare Embree  the render's first-pass rays (same sample positions, same thin-lens
//                generator, samples_per_pixel per pixel), rtcIntersect16 packets, no shading;
//   detectors    each detector alone on the frame's 8-bit image.
// Prints each stage's ms and its share of the whole, then the ratios whole / bare Embree,
// render / bare Embree and detectors / whole. Benchmarks compare ratios within one run.
//
// Usage: sweep_bench [--config FILE] [--frame I] [--repeats N]   (N default 2: best of two)
#include <embree3/rtcore.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "detector/detector.h"
#include "render/embree_scene.h"
#include "render/frame_job.h"
#include "render/label.h"
#include "render/optics.h"
#include "render/physical_camera.h"
#include "render/renderer.h"
#include "render/sensor.h"
#include "validate/experiment.h"

namespace ringsim {
namespace {

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// The lowest of `repeats` runs of fn, thread CPU ms.
double BestMs(int repeats, const std::function<void()>& fn) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const double start = ThreadCpuMs();
    fn();
    best = std::min(best, ThreadCpuMs() - start);
  }
  return best;
}

// The render's first pass without the renderer: the same positions through the same ray
// generator, 16-wide packets against the marker scene, nothing shaded. Returns the hits.
long long BareEmbreeFirstPass(const Scene& scene, const RenderOptions& options,
                              const RayGenerator& generator) {
  const EmbreeScene embree(scene);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const int spp = options.samples_per_pixel;
  long long hits = 0;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  int lane = 0;
  auto flush = [&] {
    for (int l = lane; l < 16; ++l) valid[l] = 0;
    rtcIntersect16(valid, embree.handle(), &context, &rh);
    for (int l = 0; l < lane; ++l) hits += valid[l] && rh.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID;
    lane = 0;
  };
  for (int y = 0; y < scene.camera.height; ++y) {
    for (int x = 0; x < scene.camera.width; ++x) {
      for (int s = 0; s < spp; ++s) {
        CameraRay ray;
        if (!generator.Generate(SamplePosition(x, y, s, spp, 0, options.jitter, options.sample_seed), &ray)) continue;
        valid[lane] = -1;
        SetPacketRay(&rh, lane, ray.origin_cam, ray.direction_cam, 0.5f);
        if (++lane == 16) flush();
      }
    }
  }
  if (lane > 0) flush();
  return hits;
}

// Detectors as a sweep worker holds them: one per entry, the frame's marker size.
std::vector<std::unique_ptr<Detector>> ExperimentDetectors(const Experiment& e, const Scene& scene,
                                                           std::vector<std::string>* labels) {
  std::vector<std::unique_ptr<Detector>> detectors;
  for (const ExperimentDetector& d : e.detectors) {
    DetectorRequest request;
    request.name = d.name;
    request.preset = d.preset;
    request.options = d.options;
    for (const MarkerInstance& m : scene.markers) {
      if (m.model->family() == d.name) request.size_m = m.model->size_m();
    }
    detectors.push_back(CreateDetector(request));
    labels->push_back(d.label);
  }
  return detectors;
}

struct Stage {
  std::string name;
  double ms;
};

// The frame's stages one by one, as RenderCameraFrame runs them for a static scene with
// optics and a sensor, then each detector on `image`. Also times the bare Embree first pass
// on the render's rays (*bare_ms).
std::vector<Stage> TimeStages(const Scene& scene, uint64_t seed, int repeats, const ImageU8& image,
                              const std::vector<std::unique_ptr<Detector>>& detectors,
                              const std::vector<std::string>& labels, RenderCounters* stats, RenderOptions* options_out,
                              double* bare_ms) {
  RINGSIM_CHECK(scene.physics.sensor.has_value());
  RenderOptions options = RenderOptionsFromScene(scene);
  options.threads = 1;
  options.auxiliary = false;
  const LightSettings light = EffectiveLight(scene);
  const OpticsSettings optics = EffectiveOptics(scene);
  const SensorSettings& sensor = *scene.physics.sensor;
  const double exposure_us = scene.physics.exposure_or_default_us();
  const PhysicalShader shader(light);
  const ThinLensRayGenerator lens(scene.camera, optics);
  const PinholeRayGenerator pinhole(scene.camera);
  const RayGenerator& rays = optics.defocus ? static_cast<const RayGenerator&>(lens) : pinhole;
  RenderedFrame rendered;
  ImageF irradiance, blurred, electrons;
  std::vector<Stage> stages;
  stages.push_back({"render (rays, shading, refinement)", BestMs(repeats, [&] {
                      rendered = RenderFrame(scene, options, rays, shader, stats);
                    })});
  stages.push_back({"irradiance (lens, cos^4)", BestMs(repeats, [&] {
                      irradiance = RadianceToIrradiance(rendered.radiance, scene.camera, optics, 1);
                    })});
  const PsfKernel kernel = MakePsfKernel(optics);
  stages.push_back({"PSF", BestMs(repeats, [&] {
                      blurred = ConvolvePsfWhereVarying(irradiance, rendered.radiance, kernel, 1);
                    })});
  stages.push_back({"electrons", BestMs(repeats, [&] {
                      electrons = IrradianceToElectrons(blurred, light, optics, sensor, exposure_us);
                    })});
  stages.push_back({"sensor noise and ADC", BestMs(repeats, [&] {
                      ApplySensor(electrons, sensor, exposure_us, DeriveSeed(seed, 1), 1);
                    })});
  stages.push_back({"label (visible fractions)", BestMs(repeats, [&] {
                      FrameLabelInfo info;
                      info.visible_fraction = VisibleFractions(scene);
                      info.render = options;
                      MakeFrameLabel(scene, info);
                    })});
  for (size_t i = 0; i < detectors.size(); ++i) {
    stages.push_back({"detector " + labels[i], BestMs(repeats, [&] { detectors[i]->Detect(image, scene.camera); })});
  }
  *bare_ms = BestMs(repeats, [&] { BareEmbreeFirstPass(scene, options, rays); });
  *options_out = options;
  return stages;
}

void PrintStages(const std::vector<Stage>& stages, size_t num_detectors, double whole_ms, double bare_ms,
                 const Scene& scene, const RenderOptions& options, const RenderCounters& stats) {
  double stages_ms = 0, detectors_ms = 0;
  for (const Stage& s : stages) stages_ms += s.ms;
  for (size_t i = stages.size() - num_detectors; i < stages.size(); ++i) detectors_ms += stages[i].ms;
  std::printf("%-38s %10s %7s\n", "stage", "ms", "share");
  for (const Stage& s : stages) std::printf("%-38s %10.1f %6.1f%%\n", s.name.c_str(), s.ms, 100 * s.ms / stages_ms);
  std::printf("%-38s %10.1f\n", "sum of the stages", stages_ms);
  std::printf("%-38s %10.1f  (RenderFrameToMemory + detectors)\n", "whole frame", whole_ms);
  std::printf("%-38s %10.1f  (%lld px x %d rays, no shading)\n", "bare Embree, first-pass rays", bare_ms,
              static_cast<long long>(scene.camera.width) * scene.camera.height, options.samples_per_pixel);
  std::printf("render: %lld primary rays, %lld edge pixels, %lld defocus pixels, %lld flat pixels\n",
              static_cast<long long>(stats.primary_rays), static_cast<long long>(stats.edge_pixels),
              static_cast<long long>(stats.defocus_pixels), static_cast<long long>(stats.flat_pixels));
  std::printf("ratio whole / bare Embree:      %6.2f\n", whole_ms / bare_ms);
  std::printf("ratio render / bare Embree:     %6.2f\n", stages[0].ms / bare_ms);
  std::printf("ratio detectors / whole:        %6.2f\n", detectors_ms / whole_ms);
  std::printf("ratio render / whole:           %6.2f\n", stages[0].ms / whole_ms);
}

}  // namespace
}  // namespace ringsim

int main(int argc, char** argv) {
  using namespace ringsim;
  std::string config = std::string(RINGSIM_SOURCE_DIR) + "/bench/configs/physical_sweep_12.yaml";
  int64_t frame_index = 0;
  int repeats = 2;  // the first run also pays one-off costs (fixed patterns, heap growth)
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config = argv[++i];
    else if (!std::strcmp(argv[i], "--frame") && i + 1 < argc) frame_index = std::atoll(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: sweep_bench [--config FILE] [--frame I] [--repeats N]\n");
      return 2;
    }
  }
  try {
    const Experiment e = LoadExperiment(config);
    const FramePlan plan = PlanFrame(e, frame_index);
    std::vector<Rigid3d> commanded;
    Scene scene = BuildFrameScene(e, plan, &commanded);
    scene.seed = plan.seed;
    std::printf("%s frame %lld: %dx%d, %zu markers, seed %llu, best of %d, thread CPU ms\n", e.name.c_str(),
                static_cast<long long>(frame_index), scene.camera.width, scene.camera.height,
                scene.markers.size(), static_cast<unsigned long long>(plan.seed), repeats);
    std::vector<std::string> labels;
    const std::vector<std::unique_ptr<Detector>> detectors = ExperimentDetectors(e, scene, &labels);

    // Whole: what the sweep does for this frame (pipeline.cc), on this thread.
    FrameJobOptions job;
    job.threads = 1;
    job.auxiliary = false;
    ImageU8 image;
    const double whole_ms = BestMs(repeats, [&] {
      const FrameInMemory rendered = RenderFrameToMemory(scene, static_cast<int>(frame_index), plan.seed, job);
      image = GreyU8(rendered);
      for (auto& d : detectors) d->Detect(image, scene.camera);
    });
    RenderCounters stats;
    RenderOptions options;
    double bare_ms = 0;
    const std::vector<Stage> stages =
        TimeStages(scene, plan.seed, repeats, image, detectors, labels, &stats, &options, &bare_ms);
    PrintStages(stages, detectors.size(), whole_ms, bare_ms, scene, options, stats);
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "sweep_bench: %s\n", ex.what());
    return 2;
  }
  return 0;
}
