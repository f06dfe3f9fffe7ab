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
//   ringsim bench --detector ring,ring_paper,apriltag,aruco,checkerboard
//     --resolution 640x480,1280x1024,2048x2048 --noise clean,sensor --frames 20 [--json]
//
// With `--images FILE|DIR...` and/or `--manifest FILE` it times the detectors on real image
// files instead (tools/bench_images.h): median and max ms per megapixel over the images,
// false markers per image (on images known to show no marker of the detector's family:
// `--no-markers`, or the manifest's `shows:`), and each median as a ratio to the ring's,
// all from the same run.
//
//   ringsim bench --images /usr/share/doc/opencv-doc/examples/data --no-markers
//     --manifest tests/photos/manifest.yaml --timeout-s 60 [--camera FILE] [--json]
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/file_io.h"
#include "render/image_io.h"
#include "scene/physics_config.h"
#include "tools/bench_frames.h"
#include "tools/bench_images.h"
#include "tools/cli_args.h"
#include "validate/photo_set.h"
#include "tools/commands.h"

namespace ringsim::tools {
namespace {

struct BenchOptions {
  std::string detectors = "ring,apriltag,aruco,checkerboard";  // --detector
  std::string old_detectors;  // --detectors, the old spelling of --detector
  std::vector<std::string> detector_configs;
  std::string resolution = "2048x2048";
  std::string noise = "clean";
  int frames = 20;
  uint64_t seed = 1;
  double size_mm = 90;
  double distance_min_m = 2;
  double distance_max_m = 4;
  int samples_per_pixel = 4;
  std::string preset;  // old: --preset paper is ring_paper in --detector; "" when not given
  std::string camera_preset = "configs/cameras/ts4mcl_180m_25mm.yaml";
  double exposure_us = 6000;
  bool json = false;
  std::string save_frames;
  std::string frame_markers = "ring,apriltag,aruco,checkerboard";
  // Real images (tools/bench_images.h).
  std::vector<std::string> images;
  std::string manifest;
  bool no_markers = false;
  std::string camera;
  double timeout_s = 0;
  double budget_ms_per_mp = 100;
  int warmup = 1;
};

// Every detector, when --images is given without --detectors.
const char* const kImageDetectors = "ring,ring_paper,apriltag,aruco,checkerboard";
// Options that only one of the two modes reads; giving one to the other mode is an error
// rather than silently ignored.
const std::vector<std::string> kFrameOnlyOptions = {
    "--resolution", "--noise", "--frames", "--seed", "--distance-min-m", "--distance-max-m",
    "--spp", "--camera-preset", "--exposure-us", "--save-frames", "--frame-markers"};
const std::vector<std::string> kImageOnlyOptions = {"--no-markers", "--camera", "--timeout-s",
                                                    "--budget-ms-per-mp", "--warmup"};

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

// What the frame bench runs, every option checked: built before the first frame is rendered.
struct FrameBenchPlan {
  std::vector<bench::BenchDetector> detectors;
  std::vector<std::pair<int, int>> resolutions;
  std::vector<bench::NoiseSpec> noises;
  bool any_sensor = false;
  std::string preset_file;
  bench::FrameSetOptions frame_options;  // width, height and noise set per frame set
  std::vector<MarkerSpec> markers;
};

FrameBenchPlan PlanFrameBench(const BenchOptions& o, std::vector<std::string>* warnings) {
  if (!(o.size_mm > 0)) throw Error("", "--size-mm", "must be > 0");
  if (o.frames < 1) throw Error("", "--frames", "must be >= 1");
  if (!(o.exposure_us > 0)) throw Error("", "--exposure-us", "must be > 0");
  if (o.samples_per_pixel < 1) throw Error("", "--spp", "must be >= 1");
  if (!(o.distance_min_m > 0) || o.distance_max_m < o.distance_min_m) {
    throw Error("", "--distance-min-m", "need 0 < min <= max");
  }
  FrameBenchPlan plan;
  const double size_m = o.size_mm * 1e-3;
  plan.detectors = bench::MakeBenchDetectors(ParseDetectorOption(o.detectors, o.preset, warnings),
                                             o.detector_configs, size_m);
  for (const auto& r : SplitComma(o.resolution)) {
    int w = 0, h = 0;
    bench::ParseResolution(r, &w, &h);
    plan.resolutions.push_back({w, h});
  }
  for (const auto& n : SplitComma(o.noise)) {
    plan.noises.push_back(bench::ParseNoise(n));
    plan.any_sensor = plan.any_sensor || plan.noises.back().sensor;
  }
  if (!o.save_frames.empty()) EnsureWritableDirectory(o.save_frames);
  // A preset by name (configs/cameras/NAME.yaml under the working folder) or by path.
  plan.preset_file = ResolveCameraPreset(o.camera_preset, "configs/cameras", "");
  if (!FileExists(plan.preset_file)) {
    throw Error(plan.preset_file, "", "camera preset not found (--camera-preset; run from the "
                                      "repository root or give the path)");
  }
  bench::FrameSetOptions& f = plan.frame_options;
  f.preset_camera = LoadCameraFile(plan.preset_file);
  f.preset_camera.Check(plan.preset_file);
  if (plan.any_sensor) {
    f.preset_physics = LoadCameraPresetPhysics(plan.preset_file);
    if (!f.preset_physics.sensor) {
      throw Error(plan.preset_file, "sensor", "the camera preset has no sensor: section, which "
                                              "--noise sensor needs");
    }
  }
  f.frames = o.frames;
  f.seed = o.seed;
  f.distance_min_m = o.distance_min_m;
  f.distance_max_m = o.distance_max_m;
  f.samples_per_pixel = o.samples_per_pixel;
  f.exposure_us = o.exposure_us;
  f.families = bench::ParseFrameFamilies(SplitComma(o.frame_markers));
  plan.markers = bench::BenchMarkers(plan.detectors, size_m);
  return plan;
}

void PrintFrameBenchHeader(const BenchOptions& o, const FrameBenchPlan& plan) {
  const std::vector<MarkerSpec>& markers = plan.markers;
  std::printf("# ringsim bench: %d frames per resolution and noise; markers in view: %s (apriltag "
              "%s, aruco %s, checkerboard %dx%d squares) of %.0f mm at %.1f-%.1f m; %d spp; "
              "one thread (thread CPU time), detection + pose through the registry\n",
              o.frames, o.frame_markers.c_str(), markers[1].tag_family.c_str(),
              markers[2].dictionary.c_str(), markers[3].squares_x, markers[3].squares_y, o.size_mm,
              o.distance_min_m, o.distance_max_m, o.samples_per_pixel);
  for (const auto& d : plan.detectors) {
    if (!d.config_file.empty()) std::printf("# %s options: %s\n", d.label.c_str(), d.config_file.c_str());
  }
  if (plan.any_sensor) {
    std::printf("# sensor: %s, exposure %.0f us (sensor:G: gain x G, exposure / G)\n",
                plan.preset_file.c_str(), o.exposure_us);
  }
  std::printf("%-10s %-10s %-13s %10s %9s %9s %8s %6s %10s %11s %11s\n", "resolution", "noise",
              "detector", "median_ms", "min_ms", "max_ms", "found", "other", "ms/ring",
              "found/ring", "over_budget");
}

// The median of each step over a row's frames, in the detector's step order.
std::vector<std::pair<std::string, double>> MedianStepMs(const bench::TimingRow& r) {
  std::vector<std::pair<std::string, double>> out;
  if (r.step_ms.empty()) return out;
  for (size_t k = 0; k < r.step_ms.front().size(); ++k) {
    std::vector<double> v;
    for (const auto& s : r.step_ms) v.push_back(s[k].second);
    out.push_back({r.step_ms.front()[k].first, bench::Median(v)});
  }
  return out;
}

// One row of the frame bench (the JSON row; the table prints the same numbers).
nlohmann::json TimingRowJson(const bench::TimingRow& r, const bench::TimingRow* ring, const std::string& res,
                             const std::string& noise, double mean_grey) {
  const double ring_ms = ring ? bench::Median(ring->ms) : 0;
  const double med = bench::Median(r.ms);
  nlohmann::json j = {{"resolution", res},      {"noise", noise},
                      {"detector", r.detector}, {"median_ms", med},
                      {"min_ms", *std::min_element(r.ms.begin(), r.ms.end())},
                      {"max_ms", *std::max_element(r.ms.begin(), r.ms.end())},
                      {"found", r.found},       {"frames", r.frames},
                      {"other_detections", r.other}, {"mean_grey", mean_grey},
                      {"over_budget", r.over_budget}};
  j["ms_ratio_to_ring"] = ring_ms > 0 ? nlohmann::json(med / ring_ms) : nlohmann::json();
  j["found_ratio_to_ring"] = ring && ring->found > 0 ? nlohmann::json(static_cast<double>(r.found) / ring->found)
                                                     : nlohmann::json();
  if (!r.step_ms.empty()) {
    nlohmann::json steps = nlohmann::json::object();
    for (const auto& [name, ms] : MedianStepMs(r)) steps[name] = ms;
    j["median_step_ms"] = steps;
  }
  return j;
}

void PrintTimingRow(const nlohmann::json& j) {
  char ms_ratio[32] = "n/a", found_ratio[32] = "n/a";
  if (!j["ms_ratio_to_ring"].is_null()) {
    std::snprintf(ms_ratio, sizeof ms_ratio, "%.3f", j["ms_ratio_to_ring"].get<double>());
  }
  if (!j["found_ratio_to_ring"].is_null()) {
    std::snprintf(found_ratio, sizeof found_ratio, "%.3f", j["found_ratio_to_ring"].get<double>());
  }
  std::printf("%-10s %-10s %-13s %10.2f %9.2f %9.2f %4d/%-3d %6d %10s %11s %11d\n",
              j["resolution"].get<std::string>().c_str(), j["noise"].get<std::string>().c_str(),
              j["detector"].get<std::string>().c_str(), j["median_ms"].get<double>(), j["min_ms"].get<double>(),
              j["max_ms"].get<double>(), j["found"].get<int>(), j["frames"].get<int>(),
              j["other_detections"].get<int>(), ms_ratio, found_ratio, j["over_budget"].get<int>());
}

void PrintStepMedians(const std::vector<bench::TimingRow>& rows, double mean_grey) {
  for (const auto& r : rows) {
    if (r.step_ms.empty()) continue;
    std::printf("#   %s median step ms:", r.detector.c_str());
    for (const auto& [name, ms] : MedianStepMs(r)) std::printf(" %s %.2f", name.c_str(), ms);
    std::printf("\n");
  }
  std::printf("#   mean grey %.1f\n", mean_grey);
  std::fflush(stdout);
}

// Renders one frame set (a resolution and noise), times every detector on it, and prints its
// table rows or adds its JSON rows.
void BenchFrameSet(const BenchOptions& o, const FrameBenchPlan& plan, const bench::FrameSetOptions& frame_options,
                   nlohmann::json* json_rows) {
  const int width = frame_options.width, height = frame_options.height;
  const std::string& noise = frame_options.noise.name;
  std::fprintf(stderr, "bench: rendering %d frames %dx%d %s ...\n", o.frames, width, height, noise.c_str());
  const bench::FrameSet frames = bench::RenderFrameSet(frame_options, plan.markers);
  if (!o.save_frames.empty()) {
    WritePng8(o.save_frames + "/bench_" + std::to_string(width) + "x" + std::to_string(height) + "_" + noise + ".png",
              frames.frames.front());
  }
  std::vector<bench::TimingRow> rows;
  for (const auto& d : plan.detectors) rows.push_back(bench::TimeDetector(d, frames));
  const bench::TimingRow* ring = nullptr;
  for (const auto& r : rows) {
    if (r.detector == "ring") ring = &r;
  }
  const std::string res = std::to_string(width) + "x" + std::to_string(height);
  for (const auto& r : rows) {
    const nlohmann::json j = TimingRowJson(r, ring, res, noise, frames.mean_grey);
    if (o.json) {
      json_rows->push_back(j);
    } else {
      PrintTimingRow(j);
    }
  }
  if (!o.json) PrintStepMedians(rows, frames.mean_grey);
}

void RunBench(const BenchOptions& o, std::vector<std::string>* warnings) {
  // Everything is checked before the first frame is rendered.
  const FrameBenchPlan plan = PlanFrameBench(o, warnings);
  PrintWarnings("bench", *warnings);  // every check has passed
  if (!o.json) PrintFrameBenchHeader(o, plan);
  nlohmann::json json_rows = nlohmann::json::array();
  for (const auto& [width, height] : plan.resolutions) {
    for (const auto& noise : plan.noises) {
      bench::FrameSetOptions frame_options = plan.frame_options;
      frame_options.width = width;
      frame_options.height = height;
      frame_options.noise = noise;
      BenchFrameSet(o, plan, frame_options, &json_rows);
    }
  }
  if (!o.json) return;
  nlohmann::json out = {{"frames", o.frames},
                        {"seed", o.seed},
                        {"size_mm", o.size_mm},
                        {"distance_m", {o.distance_min_m, o.distance_max_m}},
                        {"samples_per_pixel", o.samples_per_pixel},
                        {"camera_preset", plan.preset_file},
                        {"exposure_us", o.exposure_us},
                        {"frame_markers", plan.frame_options.families},
                        {"time", "thread CPU time, one thread"},
                        {"rows", json_rows}};
  nlohmann::json configs = nlohmann::json::object();
  for (const auto& d : plan.detectors) configs[d.label] = d.config_file;
  out["detector_configs"] = configs;
  std::fputs((out.dump(2) + "\n").c_str(), stdout);
}

std::string FormatSeconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", s);
  return text;
}

// What the image bench's times are, for its table header and JSON.
std::string TimeText(int warmup) {
  return "thread CPU time of one Detect call in a child process, after " + std::to_string(warmup) +
         " untimed call" + (warmup == 1 ? "" : "s") +
         " on the same image (first_call: the child's first call)";
}

struct ImageSummary {
  std::string detector;
  int images = 0;
  double median_ms_per_mp = 0;
  double max_ms_per_mp = 0;
  std::string max_image;
  double median_first_call_ms_per_mp = 0;  // the first call in a fresh process
  double max_first_call_ms_per_mp = 0;
  int judged = 0;         // images whose families are known
  int false_markers = 0;  // over the judged images
  int images_with_false = 0;
  int timed_out = 0;
  int failed = 0;  // crashed or threw (timed-out calls not included)
  int over_budget = 0;           // calls over --budget-ms-per-mp
  int over_time_budget = 0;      // calls in which the detector used up its own time budget
  std::vector<std::pair<std::string, double>> median_step_ms;
};

ImageSummary Summarise(const std::string& label, size_t k, const std::vector<bench::ImageRow>& rows) {
  ImageSummary s;
  s.detector = label;
  std::vector<double> ms_per_mp, first_call_ms_per_mp;
  std::vector<std::string> step_names;
  std::map<std::string, std::vector<double>> steps;
  for (const auto& row : rows) {
    const bench::ImageResult& r = row.results[k];
    ++s.images;
    ms_per_mp.push_back(r.ms_per_mp);
    first_call_ms_per_mp.push_back(r.first_call_ms_per_mp);
    s.max_first_call_ms_per_mp = std::max(s.max_first_call_ms_per_mp, r.first_call_ms_per_mp);
    if (r.ms_per_mp >= s.max_ms_per_mp) {
      s.max_ms_per_mp = r.ms_per_mp;
      s.max_image = row.image.path;
    }
    if (r.false_markers >= 0) {
      ++s.judged;
      s.false_markers += r.false_markers;
      s.images_with_false += r.false_markers > 0 ? 1 : 0;
    }
    if (r.call.timed_out) {
      ++s.timed_out;
    } else if (!r.call.failure.empty()) {
      ++s.failed;
    }
    s.over_budget += r.over_budget ? 1 : 0;
    s.over_time_budget += r.call.over_time_budget ? 1 : 0;
    for (const auto& [name, ms] : r.call.step_ms) {
      if (!steps.count(name)) step_names.push_back(name);
      steps[name].push_back(ms);
    }
  }
  s.median_ms_per_mp = bench::Median(ms_per_mp);
  s.median_first_call_ms_per_mp = bench::Median(first_call_ms_per_mp);
  for (const auto& name : step_names) s.median_step_ms.emplace_back(name, bench::Median(steps[name]));
  return s;
}

// What the image bench runs, every option checked: built before the first image is read.
struct ImageBenchPlan {
  std::vector<bench::BenchDetector> detectors;
  bench::ImageBenchOptions image_options;
  PhotoSet set;
};

ImageBenchPlan PlanImageBench(const BenchOptions& o, const std::string& detector_list,
                              std::vector<std::string>* warnings) {
  if (!(o.size_mm > 0)) throw Error("", "--size-mm", "must be > 0");
  ImageBenchPlan plan;
  bench::ImageBenchOptions& image_options = plan.image_options;
  image_options.timeout_s = o.timeout_s;
  image_options.budget_ms_per_mp = o.budget_ms_per_mp;
  image_options.warmup_calls = o.warmup;
  image_options.progress = true;
  ThrowIfInvalid(image_options);
  plan.detectors = bench::MakeBenchDetectors(ParseDetectorOption(detector_list, o.preset, warnings),
                                             o.detector_configs, o.size_mm * 1e-3);
  if (!o.camera.empty()) {
    image_options.camera = LoadCameraFile(o.camera);
    image_options.camera->Check(o.camera);
    image_options.camera_file = o.camera;
  }
  std::optional<PhotoManifest> manifest;
  if (!o.manifest.empty()) manifest = LoadPhotoManifest(o.manifest);
  plan.set = BuildPhotoSet(o.images, manifest, o.no_markers);
  if (plan.set.images.empty()) throw Error(o.manifest, "images", "no image of the manifest is installed");
  for (const auto& m : plan.set.missing) {
    std::fprintf(stderr, "bench: %s not installed%s, skipped\n", m.path.c_str(),
                 m.package.empty() ? "" : (" (Debian package " + m.package + ")").c_str());
  }
  return plan;
}

// The image bench's results with what its table and JSON say about them.
struct ImageBenchResults {
  std::vector<bench::ImageRow> rows;
  std::vector<ImageSummary> summaries;
  const ImageSummary* ring = nullptr;  // into summaries; nullptr without the ring
  std::string camera_text;             // what camera the detectors were given
  std::string judged_by;               // what says which families an image shows
  // The median's ratio to the ring's; null without the ring.
  nlohmann::json RatioToRing(const ImageSummary& s) const {
    return ring && ring->median_ms_per_mp > 0 ? nlohmann::json(s.median_ms_per_mp / ring->median_ms_per_mp)
                                              : nlohmann::json();
  }
};

nlohmann::json ImageSummaryJson(const ImageSummary& s, const ImageBenchResults& results) {
  nlohmann::json j = {{"detector", s.detector},
                      {"images", s.images},
                      {"median_ms_per_mp", s.median_ms_per_mp},
                      {"max_ms_per_mp", s.max_ms_per_mp},
                      {"max_image", s.max_image},
                      {"median_first_call_ms_per_mp", s.median_first_call_ms_per_mp},
                      {"max_first_call_ms_per_mp", s.max_first_call_ms_per_mp},
                      {"judged_images", s.judged},
                      {"false_markers", s.false_markers},
                      {"images_with_false_markers", s.images_with_false},
                      {"timed_out", s.timed_out},
                      {"failed", s.failed},
                      {"over_budget", s.over_budget},
                      {"over_time_budget", s.over_time_budget}};
  j["false_markers_per_image"] =
      s.judged > 0 ? nlohmann::json(static_cast<double>(s.false_markers) / s.judged) : nlohmann::json();
  j["ms_per_mp_ratio_to_ring"] = results.RatioToRing(s);
  if (!s.median_step_ms.empty()) {
    nlohmann::json steps = nlohmann::json::object();
    for (const auto& [name, ms] : s.median_step_ms) steps[name] = ms;
    j["median_step_ms"] = steps;
  }
  return j;
}

nlohmann::json ImageRowJson(const bench::ImageRow& row, const std::vector<bench::BenchDetector>& detectors) {
  nlohmann::json results = nlohmann::json::object();
  for (size_t k = 0; k < detectors.size(); ++k) {
    const bench::ImageResult& r = row.results[k];
    results[detectors[k].label] = {
        {"cpu_ms", r.call.cpu_ms},
        {"ms_per_mp", r.ms_per_mp},
        {"first_call_cpu_ms", r.call.first_call_cpu_ms},
        {"first_call_ms_per_mp", r.first_call_ms_per_mp},
        {"detections", r.call.families.size()},
        {"families", r.call.families},
        {"false_markers", r.false_markers >= 0 ? nlohmann::json(r.false_markers) : nlohmann::json()},
        {"timed_out", r.call.timed_out},
        {"failure", r.call.failure},
        {"over_budget", r.over_budget},
        {"over_time_budget", r.call.over_time_budget}};
  }
  return {{"path", row.image.path},
          {"package", row.image.package},
          {"width", row.width},
          {"height", row.height},
          {"megapixels", row.megapixels},
          {"shows", row.image.shows ? nlohmann::json(*row.image.shows) : nlohmann::json()},
          {"results", results}};
}

void PrintImageBenchJson(const BenchOptions& o, const ImageBenchPlan& plan, const ImageBenchResults& results) {
  nlohmann::json json_rows = nlohmann::json::array();
  for (const auto& s : results.summaries) json_rows.push_back(ImageSummaryJson(s, results));
  nlohmann::json images = nlohmann::json::array();
  for (const auto& row : results.rows) images.push_back(ImageRowJson(row, plan.detectors));
  nlohmann::json missing = nlohmann::json::array();
  for (const auto& m : plan.set.missing) missing.push_back({{"path", m.path}, {"package", m.package}});
  nlohmann::json configs = nlohmann::json::object();
  for (const auto& d : plan.detectors) configs[d.label] = d.config_file;
  const nlohmann::json out = {{"mode", "images"},
                              {"camera", results.camera_text},
                              {"manifest", o.manifest},
                              {"no_markers", o.no_markers},
                              {"judged_by", results.judged_by},
                              {"timeout_s", o.timeout_s},
                              {"budget_ms_per_mp", o.budget_ms_per_mp},
                              {"size_mm", o.size_mm},
                              {"warmup_calls", o.warmup},
                              {"time", TimeText(o.warmup)},
                              {"detector_configs", configs},
                              {"missing", missing},
                              {"rows", json_rows},
                              {"images", images}};
  std::fputs((out.dump(2) + "\n").c_str(), stdout);
}

void PrintImageBenchHeader(const BenchOptions& o, const ImageBenchPlan& plan, const ImageBenchResults& results) {
  const std::vector<bench::ImageRow>& rows = results.rows;
  double min_mp = rows.front().megapixels, max_mp = min_mp;
  for (const auto& row : rows) {
    min_mp = std::min(min_mp, row.megapixels);
    max_mp = std::max(max_mp, row.megapixels);
  }
  std::printf("# ringsim bench --images: %zu images, %.2f-%.2f MP%s\n", rows.size(), min_mp, max_mp,
              plan.set.missing.empty() ? "" : (", " + std::to_string(plan.set.missing.size()) +
                                               " manifest entries not installed (see stderr)").c_str());
  std::printf("# camera: %s\n", results.camera_text.c_str());
  std::printf("# one thread, %s; timeout %s; budget %.0f ms/MP\n", TimeText(o.warmup).c_str(),
              o.timeout_s > 0 ? (FormatSeconds(o.timeout_s) + " s per call").c_str() : "none",
              o.budget_ms_per_mp);
  std::printf("# false markers: detections of a family the image does not show, judged by %s\n",
              results.judged_by.c_str());
  for (const auto& d : plan.detectors) {
    if (!d.config_file.empty()) std::printf("# %s options: %s\n", d.label.c_str(), d.config_file.c_str());
  }
}

void PrintImageSummaries(const ImageBenchResults& results) {
  std::printf("%-13s %6s %12s %10s %10s %6s %6s %11s %9s %6s %11s %16s %10s  %s\n", "detector", "images",
              "median_ms/MP", "max_ms/MP", "first_call", "false", "judged", "false/image", "timed_out", "failed",
              "over_budget", "over_time_budget", "ms/MP/ring", "max_image");
  for (const auto& s : results.summaries) {
    char per_image[32] = "n/a", to_ring[32] = "n/a";
    if (s.judged > 0) {
      std::snprintf(per_image, sizeof per_image, "%.3f", static_cast<double>(s.false_markers) / s.judged);
    }
    const nlohmann::json r = results.RatioToRing(s);
    if (!r.is_null()) std::snprintf(to_ring, sizeof to_ring, "%.3f", r.get<double>());
    std::printf("%-13s %6d %12.1f %10.1f %10.1f %6d %6d %11s %9d %6d %11d %16d %10s  %s\n",
                s.detector.c_str(), s.images, s.median_ms_per_mp, s.max_ms_per_mp,
                s.median_first_call_ms_per_mp, s.false_markers, s.judged, per_image,
                s.timed_out, s.failed, s.over_budget, s.over_time_budget, to_ring, s.max_image.c_str());
  }
  for (const auto& s : results.summaries) {
    if (s.median_step_ms.empty()) continue;
    std::printf("#   %s median step ms:", s.detector.c_str());
    for (const auto& [name, ms] : s.median_step_ms) std::printf(" %s %.2f", name.c_str(), ms);
    std::printf("\n");
  }
}

void PrintImageRows(const std::vector<bench::BenchDetector>& detectors, const std::vector<bench::ImageRow>& rows) {
  std::printf("# per image: ms/MP and detections (false ones in brackets; T timed out, X failed)\n");
  std::printf("%-11s %6s", "size", "MP");
  for (const auto& d : detectors) std::printf(" %17s", d.label.c_str());
  std::printf("  image\n");
  for (const auto& row : rows) {
    std::printf("%-11s %6.2f", (std::to_string(row.width) + "x" + std::to_string(row.height)).c_str(),
                row.megapixels);
    for (const auto& r : row.results) {
      char cell[64];
      const char* mark = r.call.timed_out ? "T" : (r.call.failure.empty() ? "" : "X");
      if (r.false_markers >= 0) {
        std::snprintf(cell, sizeof cell, "%.0f%s %zu(%d)", r.ms_per_mp, mark, r.call.families.size(),
                      r.false_markers);
      } else {
        std::snprintf(cell, sizeof cell, "%.0f%s %zu", r.ms_per_mp, mark, r.call.families.size());
      }
      std::printf(" %17s", cell);
    }
    std::printf("  %s\n", row.image.path.c_str());
  }
}

void RunImageBench(const BenchOptions& o, const std::string& detector_list,
                   std::vector<std::string>* warnings) {
  // Everything is checked before the first image is read.
  const ImageBenchPlan plan = PlanImageBench(o, detector_list, warnings);
  PrintWarnings("bench", *warnings);  // every check has passed
  ImageBenchResults results;
  results.rows = bench::BenchImages(plan.detectors, plan.set, plan.image_options);
  for (size_t k = 0; k < plan.detectors.size(); ++k) {
    results.summaries.push_back(Summarise(plan.detectors[k].label, k, results.rows));
  }
  for (const auto& s : results.summaries) {
    if (s.detector == "ring") results.ring = &s;
  }
  results.camera_text = o.camera.empty() ? "pinhole with f = image width and the principal point at the image "
                                           "centre (a photograph has no calibration; poses are not judged)"
                                         : o.camera;
  results.judged_by = "the manifest's shows:";
  if (o.manifest.empty()) results.judged_by = o.no_markers ? "--no-markers" : "nothing (no image is judged)";
  if (!o.manifest.empty() && o.no_markers) results.judged_by += ", --no-markers for the other images";
  if (o.json) {
    PrintImageBenchJson(o, plan, results);
    return;
  }
  PrintImageBenchHeader(o, plan, results);
  PrintImageSummaries(results);
  PrintImageRows(plan.detectors, results.rows);
}

// --detector, its old spelling and --detector-config (both modes).
void AddBenchDetectorOptions(CLI::App* cmd, BenchOptions* options) {
  cmd->add_option("--detector", options->detectors,
                  "Comma list: ring, ring_paper, apriltag, aruco, checkerboard")
      ->capture_default_str();
  cmd->add_option("--detectors", options->old_detectors, "Old spelling of --detector");
  cmd->add_option("--detector-config", options->detector_configs,
                  "YAML options of one detector, naming it with `detector: NAME` "
                  "(configs/detectors/); repeatable")
      ->take_all();
}

// The rendered frames' options (and --json, --save-frames), in --help's order.
void AddFrameBenchOptions(CLI::App* cmd, BenchOptions* options) {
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
  cmd->add_option("--preset", options->preset,
                  "Old spelling: --preset paper makes the `ring` row ring_paper");
  cmd->add_option("--camera-preset", options->camera_preset,
                  "Camera preset, by path or by name in configs/cameras/: intrinsics (scaled to "
                  "each resolution) and, for sensor noise, its optics and sensor sections")
      ->capture_default_str();
  cmd->add_option("--exposure-us", options->exposure_us, "Exposure of the sensor frames")
      ->capture_default_str();
  cmd->add_flag("--json", options->json, "Print one JSON document instead of the table");
  cmd->add_option("--save-frames", options->save_frames,
                  "Folder to write the first frame of each resolution and noise to (PNG)");
}

// The image files' options (tools/bench_images.h).
void AddImageBenchOptions(CLI::App* cmd, BenchOptions* options) {
  cmd->add_option("--images", options->images,
                  "Time the detectors on these image files instead of rendered frames; a folder "
                  "means its PNG/JPEG files, sorted (default detectors then: all five)")
      ->take_all();
  cmd->add_option("--manifest", options->manifest,
                  "Photo-set YAML (tests/photos/manifest.yaml): more images, and which marker "
                  "families each shows (for the false-marker count)");
  cmd->add_flag("--no-markers", options->no_markers,
                "The --images (those the manifest does not label) show no marker: every "
                "detection on them is false");
  cmd->add_option("--camera", options->camera,
                  "Camera file for every image (as `ringsim detect --camera`); default: a "
                  "pinhole with f = image width, centre at the image centre");
  cmd->add_option("--timeout-s", options->timeout_s,
                  "Wall-clock limit of one detector on one image, s (0: none)")
      ->capture_default_str();
  cmd->add_option("--budget-ms-per-mp", options->budget_ms_per_mp,
                  "Flag a detector call over this CPU time per megapixel")
      ->capture_default_str();
  cmd->add_option("--warmup", options->warmup,
                  "Untimed Detect calls on each image before the timed one (0-100): 1 gives the "
                  "steady state of a program that detects frame after frame, 0 the first call of "
                  "a fresh process (lazy symbol binding, OpenCV's first-use set-up, fresh pages); "
                  "the first call's time is reported either way")
      ->capture_default_str();
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto options = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Time every detector (through the registry) on identical rendered frames, or on "
             "image files (--images)");
  AddBenchDetectorOptions(cmd, options.get());
  AddFrameBenchOptions(cmd, options.get());
  AddImageBenchOptions(cmd, options.get());
  cmd->callback([options, cmd] {
    const bool images = !options->images.empty() || !options->manifest.empty();
    for (const auto& name : images ? kFrameOnlyOptions : kImageOnlyOptions) {
      if (cmd->count(name) > 0) {
        throw Error("", name, images ? "not used with --images/--manifest (rendered frames only)"
                                     : "needs --images or --manifest");
      }
    }
    std::vector<std::string> warnings;
    if (cmd->count("--detectors") > 0) {
      if (cmd->count("--detector") > 0) throw Error("", "--detectors", "give --detector only");
      options->detectors = options->old_detectors;
      warnings.push_back("--detectors is the old spelling of --detector; it still works");
    }
    const bool listed = cmd->count("--detector") + cmd->count("--detectors") > 0;
    // The warnings go out before the frames are rendered (which takes a while), once the
    // detector list has been read.
    if (!images) {
      RunBench(*options, &warnings);
    } else {
      RunImageBench(*options, listed ? options->detectors : kImageDetectors, &warnings);
    }
  });
}

}  // namespace ringsim::tools
