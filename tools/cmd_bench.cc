// `ringsim bench`: detection speed of the ring detector against OpenCV ArUco and libapriltag
// on the same synthetic frames, one thread, median ms per frame and the ratio to ring.
//
// Frames are rendered once (the ideal renderer, render/renderer.h) before any timing: each
// frame holds one ring marker, one ArUco tag (DICT_4X4_50) and one AprilTag (tag36h11), all
// of the same size, side by side at a random distance in [--distance-min-m, --distance-max-m]
// with a random tilt up to 30 deg, so every detector runs on identical pixels. Times are the
// thread's CPU time (CLOCK_THREAD_CPUTIME_ID), not wall clock: the machines are shared. The baselines
// are called directly (cv::aruco::detectMarkers with default parameters, libapriltag with its
// default options and nthreads = 1): what is timed is the library, not a wrapper.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/rng.h"
#include "detector/ring_detector.h"
#include "render/renderer.h"
#include "scene/marker_model.h"
#include "scene/scene.h"
#include "tools/commands.h"

namespace ringsim::tools {
namespace {

struct BenchOptions {
  std::string detectors = "ring,aruco,apriltag";
  std::string resolution = "2048x2048";
  int frames = 20;
  uint64_t seed = 1;
  double size_mm = 90;
  double distance_min_m = 2;
  double distance_max_m = 4;
  int samples_per_pixel = 4;
  std::string preset = "default";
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

Rigid3d RandomFacingPose(Rng& rng, double distance_m, double x_m, double y_m) {
  const Eigen::Vector3d axis(std::cos(rng.Uniform(0, 2 * M_PI)), std::sin(rng.Uniform(0, 2 * M_PI)), 0);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(rng.Uniform(0, 30 * M_PI / 180), axis.normalized()).toRotationMatrix() *
      Eigen::AngleAxisd(rng.Uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Rigid3d(r, Eigen::Vector3d(x_m, y_m, distance_m));
}

// CPU time of this thread, ms. The machines the benchmark runs on are shared, so wall-clock
// time measures the neighbours; a single-threaded detector's CPU time does not.
double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void RunBench(const BenchOptions& o) {
  int width = 0, height = 0;
  if (std::sscanf(o.resolution.c_str(), "%dx%d", &width, &height) != 2 || width < 64 ||
      height < 64 || width > 16384 || height > 16384) {
    throw Error("", "--resolution", "expected WIDTHxHEIGHT with sides in [64, 16384], got '" +
                                        o.resolution + "'");
  }
  if (o.frames < 1) throw Error("", "--frames", "must be >= 1");
  if (!(o.size_mm > 0)) throw Error("", "--size-mm", "must be > 0");
  if (!(o.distance_min_m > 0) || o.distance_max_m < o.distance_min_m) {
    throw Error("", "--distance-min-m", "need 0 < min <= max");
  }
  const std::vector<std::string> names = SplitComma(o.detectors);
  for (const auto& n : names) {
    if (n != "ring" && n != "ring-paper" && n != "aruco" && n != "apriltag") {
      throw Error("", "--detectors", "unknown detector '" + n +
                                         "' (expected ring, ring-paper, aruco, apriltag)");
    }
  }
  const RingDetectorOptions ring_options = RingDetectorOptions::Preset(o.preset);

  // The paper's camera scaled to the requested sensor: 25 mm lens, 5.5 um pixels.
  CameraIntrinsics camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = 4545.45 * width / 2048.0;
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);

  // Render every frame first.
  const double size_m = o.size_mm / 1000.0;
  Rng rng(o.seed);
  std::vector<ImageU8> frames;
  std::fprintf(stderr, "bench: rendering %d frames %dx%d ...\n", o.frames, width, height);
  for (int f = 0; f < o.frames; ++f) {
    Scene scene;
    scene.camera = camera;
    scene.render.samples_per_pixel = o.samples_per_pixel;
    scene.render.threads = 0;
    const double z = rng.Uniform(o.distance_min_m, o.distance_max_m);
    const double spacing = 1.6 * size_m;
    const char* families[3] = {"ring", "aruco", "apriltag"};
    for (int k = 0; k < 3; ++k) {
      MarkerSpec spec;
      spec.family = families[k];
      spec.id = 0;
      spec.size_m = size_m;
      MarkerInstance instance;
      instance.model = CreateMarkerModel(spec, "bench");
      instance.cam_from_marker = RandomFacingPose(rng, z, (k - 1) * spacing, 0.0);
      scene.markers.push_back(instance);
    }
    RenderOptions render_options = RenderOptionsFromScene(scene);
    render_options.auxiliary = false;
    render_options.sample_seed = DeriveSeed(o.seed, f);
    frames.push_back(IdealGrey8(RenderFrame(scene, render_options).radiance));
  }

  // Time each detector, one thread.
  cv::setNumThreads(1);
  struct Row {
    std::string name;
    std::vector<double> ms;
    int found = 0;
    std::vector<std::array<double, 9>> stage_ms;  // ring: per-step times of each frame
  };
  std::vector<Row> rows;
  for (const auto& name : names) {
    Row row;
    row.name = name;
    apriltag_family_t* family = nullptr;
    apriltag_detector_t* at = nullptr;
    if (name == "apriltag") {
      family = tag36h11_create();
      at = apriltag_detector_create();
      apriltag_detector_add_family(at, family);
      at->nthreads = 1;
    }
    const cv::Ptr<cv::aruco::Dictionary> dictionary =
        cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
    const cv::Ptr<cv::aruco::DetectorParameters> parameters =
        cv::aruco::DetectorParameters::create();
    RingDetectorOptions options = ring_options;
    if (name == "ring-paper") options = RingDetectorOptions::Paper();
    options.size_m = size_m;
    options.estimate_pose = false;  // the baselines below do not solve poses either
    for (const ImageU8& frame : frames) {
      const double start_cpu_ms = ThreadCpuMs();
      int found = 0;
      if (name == "ring" || name == "ring-paper") {
        RingDetectorStats stats;
        found = static_cast<int>(DetectRings(frame, camera, options, &stats).size());
        row.stage_ms.push_back({stats.preprocess.blur_ms, stats.preprocess.canny_ms,
                                stats.preprocess.flood_ms, stats.segmentation.union_find_ms,
                                stats.segmentation.cluster_ms, stats.fit.fit_ms,
                                stats.pairing.pair_ms, stats.centre_ms, stats.decode.decode_ms});
      } else if (name == "aruco") {
        const cv::Mat mat(frame.height(), frame.width(), CV_8UC1, const_cast<uint8_t*>(frame.data()));
        std::vector<std::vector<cv::Point2f>> corners;
        std::vector<int> ids;
        cv::aruco::detectMarkers(mat, dictionary, corners, ids, parameters);
        found = static_cast<int>(ids.size());
      } else {
        image_u8_t im = {frame.width(), frame.height(), frame.width(),
                         const_cast<uint8_t*>(frame.data())};
        zarray_t* detections = apriltag_detector_detect(at, &im);
        found = zarray_size(detections);
        apriltag_detections_destroy(detections);
      }
      row.ms.push_back(ThreadCpuMs() - start_cpu_ms);
      row.found += found > 0 ? 1 : 0;
    }
    if (at) {
      apriltag_detector_destroy(at);
      tag36h11_destroy(family);
    }
    rows.push_back(std::move(row));
  }
  double ring_median = 0;
  for (const auto& r : rows) {
    if (r.name == "ring") ring_median = Median(r.ms);
  }
  std::printf("# ringsim bench: %d frames %dx%d, one ring + one aruco + one apriltag of %.0f mm "
              "at %.1f-%.1f m, %d spp, one thread (thread CPU time), ring preset %s\n",
              o.frames, width, height, o.size_mm, o.distance_min_m, o.distance_max_m,
              o.samples_per_pixel, o.preset.c_str());
  std::printf("%-11s %10s %10s %10s %8s %14s\n", "detector", "median_ms", "min_ms", "max_ms",
              "found", "ratio_to_ring");
  for (const auto& r : rows) {
    const double med = Median(r.ms);
    std::printf("%-11s %10.2f %10.2f %10.2f %4d/%-3d %14s\n", r.name.c_str(), med,
                *std::min_element(r.ms.begin(), r.ms.end()),
                *std::max_element(r.ms.begin(), r.ms.end()), r.found, o.frames,
                ring_median > 0 ? std::to_string(med / ring_median).c_str() : "n/a");
  }
  static const char* kStages[9] = {"blur", "canny", "flood", "union_find", "clusters",
                                   "ellipse_fit", "pairing", "centres", "decode"};
  for (const auto& r : rows) {
    if (r.stage_ms.empty()) continue;
    std::printf("# %s median step ms:", r.name.c_str());
    for (int k = 0; k < 9; ++k) {
      std::vector<double> v;
      for (const auto& s : r.stage_ms) v.push_back(s[k]);
      std::printf(" %s %.2f", kStages[k], Median(v));
    }
    std::printf("\n");
  }
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto options = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Time the ring detector against ArUco and AprilTag on identical rendered frames");
  cmd->add_option("--detectors", options->detectors,
                  "Comma-separated: ring, ring-paper, aruco, apriltag")->capture_default_str();
  cmd->add_option("--resolution", options->resolution, "WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--frames", options->frames, "Frames to render and time")->capture_default_str();
  cmd->add_option("--seed", options->seed, "Seed of the poses and the sample jitter")
      ->capture_default_str();
  cmd->add_option("--size-mm", options->size_mm, "Marker size (family rules)")->capture_default_str();
  cmd->add_option("--distance-min-m", options->distance_min_m, "Nearest marker distance")
      ->capture_default_str();
  cmd->add_option("--distance-max-m", options->distance_max_m, "Farthest marker distance")
      ->capture_default_str();
  cmd->add_option("--spp", options->samples_per_pixel, "Samples per pixel of the renders")
      ->capture_default_str();
  cmd->add_option("--preset", options->preset, "Ring preset: paper | default")->capture_default_str();
  cmd->callback([options] { RunBench(*options); });
}

}  // namespace ringsim::tools
