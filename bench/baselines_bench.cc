// Every detector (ring, apriltag, aruco, checkerboard) on the frames of `ringsim bench`
// (tools/bench_frames.h: one marker of each family at 2-4 m, rendered once per resolution and
// noise level), as a Google Benchmark: the same frames, the same registry detectors and the
// same sensor model as `ringsim bench`, which prints the table with found/frames and the
// ratios to ring; this harness adds Google Benchmark's repetitions, statistics, filters and
// its JSON/CSV reporters.
//
// Noise levels: clean; sensor (the TS4MCL-180M preset's EMVA 1288 sensor,
// configs/cameras/ts4mcl_180m_25mm.yaml, at 6000 us); sensor:4 and sensor:16 (gain x 4 / x 16
// at a quarter / a sixteenth of the exposure: the same brightness from fewer photons), which
// is where AprilTag's and ArUco's segmentation grows with noise.
//
// Usage: build/bench/baselines_bench [--benchmark_filter=apriltag] [--benchmark_repetitions=5]
// Names: <detector>/<W>x<H>/<noise>; one iteration detects one frame (cycling through the
// frames), CPU time is what matters (the harness is single-threaded, OpenCV's threads off).
// Counters: found = share of frames on which the detector found its own marker.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/camera_io.h"
#include "scene/physics_config.h"
#include "tools/bench_frames.h"

namespace ringsim {
namespace {

constexpr int kFrames = 8;
const std::string kPreset = std::string(RINGSIM_SOURCE_DIR) + "/configs/cameras/ts4mcl_180m_25mm.yaml";

const std::vector<bench::BenchDetector>& Detectors() {
  static const auto* detectors = new std::vector<bench::BenchDetector>(bench::MakeBenchDetectors(
      ParseDetectorList("ring,apriltag,aruco,checkerboard", "", "", nullptr), {}, 0.09));
  return *detectors;
}

// Frames are rendered the first time a benchmark asks for them (outside its timed loop).
const bench::FrameSet& Frames(int width, int height, const std::string& noise) {
  static auto* cache = new std::map<std::string, bench::FrameSet>();
  const std::string key = std::to_string(width) + "x" + std::to_string(height) + "/" + noise;
  auto it = cache->find(key);
  if (it == cache->end()) {
    bench::FrameSetOptions o;
    o.width = width;
    o.height = height;
    o.frames = kFrames;
    o.noise = bench::ParseNoise(noise);
    o.preset_camera = LoadCameraFile(kPreset);
    o.preset_physics = LoadCameraPresetPhysics(kPreset);
    it = cache->emplace(key, bench::RenderFrameSet(o, bench::BenchMarkers(Detectors(), 0.09))).first;
  }
  return it->second;
}

void BM_Detect(benchmark::State& state, size_t detector_index, int width, int height,
               std::string noise) {
  const bench::FrameSet& frames = Frames(width, height, noise);
  const bench::BenchDetector& d = Detectors()[detector_index];
  // found/frames once, outside the timed loop (TimeDetector is `ringsim bench`'s own loop).
  const bench::TimingRow row = bench::TimeDetector(d, frames);
  const std::unique_ptr<Detector> detector = CreateDetector(d.request);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector->Detect(frames.frames[i], frames.camera));
    i = (i + 1) % frames.frames.size();
  }
  state.counters["found"] = static_cast<double>(row.found) / row.frames;
  state.counters["mean_grey"] = frames.mean_grey;
}

const bool kRegistered = [] {
  for (size_t k = 0; k < Detectors().size(); ++k) {
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{640, 480}, {1280, 1024}, {2048, 2048}}) {
      for (const std::string noise : {"clean", "sensor", "sensor:4", "sensor:16"}) {
        const std::string name = Detectors()[k].label + "/" + std::to_string(w) + "x" +
                                 std::to_string(h) + "/" + noise;
        benchmark::RegisterBenchmark(name.c_str(), BM_Detect, k, w, h, noise)
            ->Unit(benchmark::kMillisecond)
            ->MinTime(0.5);
      }
    }
  }
  return true;
}();

}  // namespace
}  // namespace ringsim

BENCHMARK_MAIN();
