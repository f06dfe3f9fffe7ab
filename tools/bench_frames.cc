#include "tools/bench_frames.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/rng.h"
#include "detector/apriltag_detector.h"
#include "detector/aruco_detector.h"
#include "detector/checkerboard_detector.h"
#include "render/physical_camera.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace ringsim::bench {

NoiseSpec ParseNoise(const std::string& text) {
  NoiseSpec noise;
  noise.name = text;
  if (text == "clean") return noise;
  noise.sensor = true;
  if (text == "sensor") return noise;
  const std::string prefix = "sensor:";
  if (text.rfind(prefix, 0) == 0) {
    char* end = nullptr;
    const std::string number = text.substr(prefix.size());
    noise.gain_factor = std::strtod(number.c_str(), &end);
    if (!number.empty() && end && *end == '\0' && noise.gain_factor >= 1 &&
        noise.gain_factor <= 1024) {
      return noise;
    }
  }
  throw Error("", "--noise", "expected clean, sensor or sensor:G with a gain factor G in "
                             "[1, 1024], got '" + text + "'");
}

void ParseResolution(const std::string& text, int* width, int* height) {
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", width, height, &tail) != 2 || *width < 64 ||
      *height < 64 || *width > 16384 || *height > 16384) {
    throw Error("", "--resolution", "expected WIDTHxHEIGHT with sides in [64, 16384], got '" +
                                        text + "'");
  }
}

namespace {

MarkerSpec DefaultMarker(const std::string& family, double size_m) {
  MarkerSpec spec;
  spec.family = family;
  spec.id = 0;
  spec.size_m = size_m;
  return spec;
}

// The marker a configured detector looks for, read with the detector's own option parser.
MarkerSpec MarkerFor(const BenchDetector& d, double size_m) {
  const std::string family = d.request.name;
  MarkerSpec spec = DefaultMarker(family, size_m);
  if (!d.request.options) return spec;
  const ConfigNode& node = *d.request.options;
  if (family == "apriltag") {
    AprilTagDetectorOptions defaults;
    defaults.size_m = size_m;
    const auto o = ParseAprilTagOptions(node, defaults);
    if (o.nthreads != 1) {
      throw node.MakeError("nthreads", "ringsim bench times one thread; use nthreads: 1");
    }
    spec.tag_family = o.tag_family;
  } else if (family == "aruco") {
    ArucoDetectorOptions defaults;
    defaults.size_m = size_m;
    spec.dictionary = ParseArucoOptions(node, defaults).dictionary;
  } else if (family == "checkerboard") {
    CheckerboardDetectorOptions defaults;
    defaults.layout.square_m = size_m / defaults.layout.squares_x;
    const auto o = ParseCheckerboardOptions(node, defaults);
    spec.squares_x = o.layout.squares_x;
    spec.squares_y = o.layout.squares_y;
    spec.size_m = o.layout.square_m * o.layout.squares_x;  // DESIGN §3: the board's width
  }
  return spec;
}

Rigid3d TiltedPose(Rng& rng, const Eigen::Vector3d& centre_m) {
  const double axis_angle = rng.Uniform(0, 2 * M_PI);
  const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(rng.Uniform(0, 30 * M_PI / 180), axis).toRotationMatrix() *
      Eigen::AngleAxisd(rng.Uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Rigid3d(r, centre_m);
}

}  // namespace

std::vector<BenchDetector> MakeBenchDetectors(const std::vector<DetectorSpec>& specs,
                                              const std::vector<std::string>& config_files,
                                              double size_m) {
  if (specs.empty()) throw Error("", "--detector", "no detector given");
  std::vector<BenchDetector> out;
  for (const auto& spec : specs) {
    for (const auto& d : out) {
      if (d.label == spec.label) throw Error("", "--detector", "'" + spec.label + "' given twice");
    }
    BenchDetector d;
    d.label = spec.label;
    d.request.name = spec.name;
    d.request.size_m = size_m;
    d.request.preset = spec.preset;
    out.push_back(std::move(d));
  }
  std::map<std::string, std::string> file_of_detector;
  for (const auto& path : config_files) {
    const DetectorConfigFile file = LoadDetectorConfigFile(path);
    if (file.detector.empty()) {
      throw Error(path, "detector", "ringsim bench needs the `detector:` key (ring, apriltag, "
                                    "aruco or checkerboard) to know which detector the file "
                                    "configures");
    }
    if (file_of_detector.count(file.detector)) {
      throw Error(path, "detector", "a second config for '" + file.detector + "' (the first is " +
                                        file_of_detector[file.detector] + ")");
    }
    file_of_detector[file.detector] = path;
    bool used = false;
    for (auto& d : out) {
      if (d.request.name != file.detector) continue;
      d.request.options = file.options;
      d.config_file = path;
      used = true;
    }
    if (!used) {
      throw Error(path, "detector", "configures '" + file.detector +
                                        "', which is not in --detector");
    }
  }
  for (auto& d : out) {
    d.marker = MarkerFor(d, size_m);
    CreateDetector(d.request);  // bad options fail here, before any frame is rendered
  }
  return out;
}

std::vector<MarkerSpec> BenchMarkers(const std::vector<BenchDetector>& detectors, double size_m) {
  std::vector<MarkerSpec> markers;
  for (const char* family : {"ring", "apriltag", "aruco", "checkerboard"}) {
    MarkerSpec spec = DefaultMarker(family, size_m);
    for (const auto& d : detectors) {
      if (d.request.name == family) spec = d.marker;
    }
    markers.push_back(spec);
  }
  return markers;
}

std::vector<std::string> ParseFrameFamilies(const std::vector<std::string>& names) {
  if (names.empty()) throw Error("", "--frame-markers", "needs at least one family");
  std::vector<std::string> out;
  for (const auto& n : names) {
    if (n != "ring" && n != "apriltag" && n != "aruco" && n != "checkerboard") {
      throw Error("", "--frame-markers", "unknown family '" + n + "' (ring, apriltag, aruco, checkerboard)");
    }
    if (std::find(out.begin(), out.end(), n) != out.end()) {
      throw Error("", "--frame-markers", "'" + n + "' given twice");
    }
    out.push_back(n);
  }
  return out;
}

FrameSet RenderFrameSet(const FrameSetOptions& o, const std::vector<MarkerSpec>& markers) {
  if (o.frames < 1) throw Error("", "--frames", "must be >= 1");
  if (!(o.distance_min_m > 0) || o.distance_max_m < o.distance_min_m) {
    throw Error("", "--distance-min-m", "need 0 < min <= max");
  }
  RINGSIM_CHECK(o.preset_camera.width > 0 && o.preset_camera.fx > 0);
  FrameSet set;
  CameraIntrinsics& camera = set.camera;
  camera.width = o.width;
  camera.height = o.height;
  const double scale = static_cast<double>(o.width) / o.preset_camera.width;
  camera.fx = o.preset_camera.fx * scale;
  camera.fy = o.preset_camera.fy * scale;
  camera.cx = 0.5 * (o.width - 1);
  camera.cy = 0.5 * (o.height - 1);

  std::vector<std::shared_ptr<const MarkerModel>> models;
  double cell_m = 0;
  for (const auto& spec : markers) {
    models.push_back(CreateMarkerModel(spec, "bench"));
    cell_m = std::max(cell_m, 2 * models.back()->HalfExtent_m().norm());
  }
  PhysicsSettings physics;
  if (o.noise.sensor) {
    if (!o.preset_physics.sensor) {
      throw Error("", "--camera-preset", "the camera preset has no sensor: section, which "
                                         "--noise sensor needs");
    }
    OpticsSettings optics = o.preset_physics.optics.value_or(OpticsSettings());
    optics.psf = PsfModel::kNone;
    optics.defocus = false;
    optics.vignetting = VignettingModel::kNone;
    SensorSettings sensor = *o.preset_physics.sensor;
    sensor.gain_dn_per_e *= o.noise.gain_factor;
    sensor.output_bit_depth = 8;
    physics.optics = optics;
    physics.sensor = sensor;
    physics.exposure_us = o.exposure_us / o.noise.gain_factor;
  }

  Rng rng(o.seed);
  double grey_sum = 0;
  for (int f = 0; f < o.frames; ++f) {
    Scene scene;
    scene.source_file = "ringsim bench";
    scene.camera = camera;
    scene.render.samples_per_pixel = o.samples_per_pixel;
    scene.render.threads = o.render_threads;
    scene.physics = physics;
    const double z = rng.Uniform(o.distance_min_m, o.distance_max_m);
    for (size_t k = 0; k < models.size(); ++k) {
      // 2 x 2 grid, image x right, y down: ring top-left, apriltag top-right, ...
      const double x = (k % 2 == 0 ? -0.5 : 0.5) * cell_m;
      const double y = (k / 2 == 0 ? -0.5 : 0.5) * cell_m;
      const Rigid3d pose = TiltedPose(rng, Eigen::Vector3d(x, y, z));
      const bool shown = o.families.empty() || std::find(o.families.begin(), o.families.end(),
                                                         markers[k].family) != o.families.end();
      if (shown) scene.markers.push_back({models[k], pose});
    }
    RenderOptions render_options = RenderOptionsFromScene(scene);
    render_options.auxiliary = false;
    render_options.sample_seed = DeriveSeed(o.seed, f);
    ImageU8 grey = o.noise.sensor ? RenderCameraFrame(scene, render_options).grey8
                                  : IdealGrey8(RenderFrame(scene, render_options).radiance);
    for (uint8_t v : grey.pixels()) grey_sum += v;
    set.frames.push_back(std::move(grey));
  }
  set.mean_grey = grey_sum / (static_cast<double>(o.frames) * o.width * o.height);
  return set;
}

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

TimingRow TimeDetector(const BenchDetector& d, const FrameSet& set) {
  cv::setNumThreads(1);
  TimingRow row;
  row.detector = d.label;
  const std::unique_ptr<Detector> detector = CreateDetector(d.request);
  for (const ImageU8& frame : set.frames) {
    const double start = ThreadCpuMs();
    const std::vector<MarkerDetection> detections = detector->Detect(frame, set.camera);
    row.ms.push_back(ThreadCpuMs() - start);
    bool found = false;
    for (const auto& m : detections) {
      if (m.family == d.marker.family && m.id == d.marker.id && !found) {
        found = true;
      } else {
        ++row.other;
      }
    }
    row.found += found ? 1 : 0;
    row.over_budget += detector->LastOverBudget() ? 1 : 0;
    ++row.frames;
    const auto steps = detector->LastStepMs();
    if (!steps.empty()) row.step_ms.push_back(steps);
  }
  return row;
}

}  // namespace ringsim::bench
