// `ringsim bench`: detection speed of every detector on the same rendered frames, one
// thread, median ms per frame, found/frames, and both as ratios to the ring detector.
//
// Frames (tools/bench_frames.h): one marker of each family in view at 2-4 m, rendered once
// per resolution and noise level before any timing. Every detector runs through the
// registry (detector/detector.h), the code path of `ringsim detect` and the sweeps, with its
// pose; `--detector-config FILE` (repeatable) sets a detector's options, the file naming its
// detector with `detector: NAME`. Times are the thread's CPU time (CLOCK_THREAD_CPUTIME_ID),
// not wall clock: the machines are shared. OpenCV's threads are off and libapriltag runs
// with nthreads 1.
//
//   ringsim bench --detectors ring,ring-paper,apriltag,aruco,checkerboard
//     --resolution 640x480,1280x1024,2048x2048 --noise clean,sensor --frames 20 [--json]
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/file_io.h"
#include "render/image_io.h"
#include "scene/physics_config.h"
#include "tools/bench_frames.h"
#include "tools/commands.h"

namespace ringsim::tools {
namespace {

struct BenchOptions {
  std::string detectors = "ring,apriltag,aruco,checkerboard";
  std::vector<std::string> detector_configs;
  std::string resolution = "2048x2048";
  std::string noise = "clean";
  int frames = 20;
  uint64_t seed = 1;
  double size_mm = 90;
  double distance_min_m = 2;
  double distance_max_m = 4;
  int samples_per_pixel = 4;
  std::string preset = "default";
  std::string camera_preset = "configs/cameras/ts4mcl_180m_25mm.yaml";
  double exposure_us = 6000;
  bool json = false;
  std::string save_frames;
  std::string frame_markers = "ring,apriltag,aruco,checkerboard";
};

std::vector<std::string> SplitComma(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t end = s.find(',', start);
    out.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

void RunBench(const BenchOptions& o) {
  // Everything is checked before the first frame is rendered.
  if (!(o.size_mm > 0)) throw Error("", "--size-mm", "must be > 0");
  if (o.frames < 1) throw Error("", "--frames", "must be >= 1");
  if (!(o.exposure_us > 0)) throw Error("", "--exposure-us", "must be > 0");
  if (o.samples_per_pixel < 1) throw Error("", "--spp", "must be >= 1");
  if (!(o.distance_min_m > 0) || o.distance_max_m < o.distance_min_m) {
    throw Error("", "--distance-min-m", "need 0 < min <= max");
  }
  if (o.preset != "paper" && o.preset != "default") {
    throw Error("", "--preset", "expected paper or default, got '" + o.preset + "'");
  }
  const double size_m = o.size_mm * 1e-3;
  const std::vector<bench::BenchDetector> detectors =
      bench::MakeBenchDetectors(SplitComma(o.detectors), o.detector_configs, size_m, o.preset);
  std::vector<std::pair<int, int>> resolutions;
  for (const auto& r : SplitComma(o.resolution)) {
    int w = 0, h = 0;
    bench::ParseResolution(r, &w, &h);
    resolutions.push_back({w, h});
  }
  std::vector<bench::NoiseSpec> noises;
  bool any_sensor = false;
  for (const auto& n : SplitComma(o.noise)) {
    noises.push_back(bench::ParseNoise(n));
    any_sensor = any_sensor || noises.back().sensor;
  }
  if (!o.save_frames.empty()) EnsureWritableDirectory(o.save_frames);
  if (!FileExists(o.camera_preset)) {
    throw Error(o.camera_preset, "", "camera preset not found (--camera-preset; run from the "
                                     "repository root or give the path)");
  }
  bench::FrameSetOptions frame_options;
  frame_options.preset_camera = LoadCameraFile(o.camera_preset);
  frame_options.preset_camera.Check(o.camera_preset);
  if (any_sensor) {
    frame_options.preset_physics = LoadCameraPresetPhysics(o.camera_preset);
    if (!frame_options.preset_physics.sensor) {
      throw Error(o.camera_preset, "sensor", "the camera preset has no sensor: section, which "
                                             "--noise sensor needs");
    }
  }
  frame_options.frames = o.frames;
  frame_options.seed = o.seed;
  frame_options.distance_min_m = o.distance_min_m;
  frame_options.distance_max_m = o.distance_max_m;
  frame_options.samples_per_pixel = o.samples_per_pixel;
  frame_options.exposure_us = o.exposure_us;
  frame_options.families = bench::ParseFrameFamilies(SplitComma(o.frame_markers));
  const std::vector<MarkerSpec> markers = bench::BenchMarkers(detectors, size_m);

  nlohmann::json json_rows = nlohmann::json::array();
  if (!o.json) {
    std::printf("# ringsim bench: %d frames per resolution and noise; markers in view: %s (apriltag "
                "%s, aruco %s, checkerboard %dx%d squares) of %.0f mm at %.1f-%.1f m; %d spp; "
                "one thread (thread CPU time), detection + pose through the registry\n",
                o.frames, o.frame_markers.c_str(), markers[1].tag_family.c_str(),
                markers[2].dictionary.c_str(), markers[3].squares_x, markers[3].squares_y, o.size_mm,
                o.distance_min_m, o.distance_max_m, o.samples_per_pixel);
    for (const auto& d : detectors) {
      if (!d.config_file.empty()) std::printf("# %s options: %s\n", d.label.c_str(), d.config_file.c_str());
    }
    if (any_sensor) {
      std::printf("# sensor: %s, exposure %.0f us (sensor:G: gain x G, exposure / G)\n",
                  o.camera_preset.c_str(), o.exposure_us);
    }
    std::printf("%-10s %-10s %-13s %10s %9s %9s %8s %6s %10s %11s\n", "resolution", "noise",
                "detector", "median_ms", "min_ms", "max_ms", "found", "other", "ms/ring",
                "found/ring");
  }
  for (const auto& [width, height] : resolutions) {
    for (const auto& noise : noises) {
      frame_options.width = width;
      frame_options.height = height;
      frame_options.noise = noise;
      std::fprintf(stderr, "bench: rendering %d frames %dx%d %s ...\n", o.frames, width, height,
                   noise.name.c_str());
      const bench::FrameSet frames = bench::RenderFrameSet(frame_options, markers);
      if (!o.save_frames.empty()) {
        WritePng8(o.save_frames + "/bench_" + std::to_string(width) + "x" +
                      std::to_string(height) + "_" + noise.name + ".png",
                  frames.frames.front());
      }
      std::vector<bench::TimingRow> rows;
      for (const auto& d : detectors) rows.push_back(bench::TimeDetector(d, frames));
      const bench::TimingRow* ring = nullptr;
      for (const auto& r : rows) {
        if (r.detector == "ring") ring = &r;
      }
      const double ring_ms = ring ? bench::Median(ring->ms) : 0;
      const std::string res = std::to_string(width) + "x" + std::to_string(height);
      for (const auto& r : rows) {
        const double med = bench::Median(r.ms);
        const double lo = *std::min_element(r.ms.begin(), r.ms.end());
        const double hi = *std::max_element(r.ms.begin(), r.ms.end());
        nlohmann::json j = {{"resolution", res},      {"noise", noise.name},
                            {"detector", r.detector}, {"median_ms", med},
                            {"min_ms", lo},           {"max_ms", hi},
                            {"found", r.found},       {"frames", r.frames},
                            {"other_detections", r.other}, {"mean_grey", frames.mean_grey}};
        j["ms_ratio_to_ring"] = ring_ms > 0 ? nlohmann::json(med / ring_ms) : nlohmann::json();
        j["found_ratio_to_ring"] =
            ring && ring->found > 0 ? nlohmann::json(static_cast<double>(r.found) / ring->found)
                                    : nlohmann::json();
        if (!r.step_ms.empty()) {
          nlohmann::json steps = nlohmann::json::object();
          for (size_t k = 0; k < r.step_ms.front().size(); ++k) {
            std::vector<double> v;
            for (const auto& s : r.step_ms) v.push_back(s[k].second);
            steps[r.step_ms.front()[k].first] = bench::Median(v);
          }
          j["median_step_ms"] = steps;
        }
        if (o.json) {
          json_rows.push_back(j);
          continue;
        }
        char ms_ratio[32] = "n/a", found_ratio[32] = "n/a";
        if (!j["ms_ratio_to_ring"].is_null()) {
          std::snprintf(ms_ratio, sizeof ms_ratio, "%.3f", j["ms_ratio_to_ring"].get<double>());
        }
        if (!j["found_ratio_to_ring"].is_null()) {
          std::snprintf(found_ratio, sizeof found_ratio, "%.3f",
                        j["found_ratio_to_ring"].get<double>());
        }
        std::printf("%-10s %-10s %-13s %10.2f %9.2f %9.2f %4d/%-3d %6d %10s %11s\n", res.c_str(),
                    noise.name.c_str(), r.detector.c_str(), med, lo, hi, r.found, r.frames,
                    r.other, ms_ratio, found_ratio);
      }
      if (!o.json) {
        for (const auto& r : rows) {
          if (r.step_ms.empty()) continue;
          std::printf("#   %s median step ms:", r.detector.c_str());
          for (size_t k = 0; k < r.step_ms.front().size(); ++k) {
            std::vector<double> v;
            for (const auto& s : r.step_ms) v.push_back(s[k].second);
            std::printf(" %s %.2f", r.step_ms.front()[k].first.c_str(), bench::Median(v));
          }
          std::printf("\n");
        }
        std::printf("#   mean grey %.1f\n", frames.mean_grey);
        std::fflush(stdout);
      }
    }
  }
  if (o.json) {
    nlohmann::json out = {{"frames", o.frames},
                          {"seed", o.seed},
                          {"size_mm", o.size_mm},
                          {"distance_m", {o.distance_min_m, o.distance_max_m}},
                          {"samples_per_pixel", o.samples_per_pixel},
                          {"camera_preset", o.camera_preset},
                          {"exposure_us", o.exposure_us},
                          {"frame_markers", frame_options.families},
                          {"time", "thread CPU time, one thread"},
                          {"rows", json_rows}};
    nlohmann::json configs = nlohmann::json::object();
    for (const auto& d : detectors) configs[d.label] = d.config_file;
    out["detector_configs"] = configs;
    std::fputs((out.dump(2) + "\n").c_str(), stdout);
  }
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto options = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Time every detector (through the registry) on identical rendered frames");
  cmd->add_option("--detectors", options->detectors,
                  "Comma-separated: ring, ring-paper, apriltag, aruco, checkerboard")
      ->capture_default_str();
  cmd->add_option("--detector-config", options->detector_configs,
                  "YAML options of one detector, naming it with `detector: NAME` "
                  "(configs/detectors/); repeatable")
      ->take_all();
  cmd->add_option("--resolution", options->resolution,
                  "Comma-separated WIDTHxHEIGHT list, e.g. 640x480,1280x1024,2048x2048")
      ->capture_default_str();
  cmd->add_option("--noise", options->noise,
                  "Comma-separated: clean | sensor (the camera preset's sensor model) | "
                  "sensor:G (gain x G, exposure / G)")
      ->capture_default_str();
  cmd->add_option("--frames", options->frames, "Frames per resolution and noise")
      ->capture_default_str();
  cmd->add_option("--seed", options->seed, "Seed of the poses, the sample jitter and the noise")
      ->capture_default_str();
  cmd->add_option("--size-mm", options->size_mm, "Marker size (family rules)")->capture_default_str();
  cmd->add_option("--distance-min-m", options->distance_min_m, "Nearest marker distance")
      ->capture_default_str();
  cmd->add_option("--distance-max-m", options->distance_max_m, "Farthest marker distance")
      ->capture_default_str();
  cmd->add_option("--frame-markers", options->frame_markers,
                  "Comma-separated families the frames show (ring, apriltag, aruco, checkerboard), each in "
                  "its grid cell; a detector whose family is not shown finds nothing")
      ->capture_default_str();
  cmd->add_option("--spp", options->samples_per_pixel, "Samples per pixel of the renders")
      ->capture_default_str();
  cmd->add_option("--preset", options->preset, "Ring preset of the `ring` row: paper | default")
      ->capture_default_str();
  cmd->add_option("--camera-preset", options->camera_preset,
                  "Camera preset YAML: intrinsics (scaled to each resolution) and, for sensor "
                  "noise, its optics and sensor sections")
      ->capture_default_str();
  cmd->add_option("--exposure-us", options->exposure_us, "Exposure of the sensor frames")
      ->capture_default_str();
  cmd->add_flag("--json", options->json, "Print one JSON document instead of the table");
  cmd->add_option("--save-frames", options->save_frames,
                  "Folder to write the first frame of each resolution and noise to (PNG)");
  cmd->callback([options] { RunBench(*options); });
}

}  // namespace ringsim::tools
