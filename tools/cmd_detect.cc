// `ringsim detect`: run one detector over images, one JSON object per image on stdout
// (DESIGN §6). Everything is checked before the first line is printed: the detector and its
// options, the camera file, every image's header, size and completeness; and the lines are
// printed only when every image has been detected.
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/camera_io.h"
#include "core/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "core/json_io.h"
#include "detector/detection_json.h"
#include "detector/detector.h"
#include "tools/commands.h"
#include "validate/image_read.h"

namespace ringsim::tools {
namespace {

struct DetectOptions {
  std::string detector;
  std::string camera;
  double size_mm = 90;
  std::string preset = "default";
  std::string detector_config;
  std::vector<std::string> images;
};

void RunDetect(const DetectOptions& options) {
  // Check everything before the first line of output.
  // Finite too: --size-mm inf gave detections with `cam_from_marker: null` and rc 0.
  if (!(options.size_mm > 0) || !(options.size_mm <= 1e5)) {
    throw Error("", "--size-mm", "must be in (0, 100000] mm, got " + std::to_string(options.size_mm));
  }
  if (options.preset != "paper" && options.preset != "default") {
    throw Error("", "--preset", "expected paper or default, got '" + options.preset + "'");
  }
  DetectorRequest request;
  request.name = options.detector;
  request.size_m = options.size_mm * 1e-3;
  request.preset = options.preset;
  if (!options.detector_config.empty()) {
    // A file may name its detector (`detector: NAME`, detector/detector.h), as `ringsim bench`
    // needs; it must then agree with --detector, or stands in for it.
    const DetectorConfigFile file = LoadDetectorConfigFile(options.detector_config);
    if (!file.detector.empty()) {
      if (request.name.empty()) {
        request.name = file.detector;
      } else if (request.name != file.detector) {
        throw Error(options.detector_config, "detector",
                    "the file is for '" + file.detector + "' but --detector is '" +
                        request.name + "'");
      }
    }
    request.options = file.options;
  }
  if (request.name.empty()) {
    throw Error("", "--detector", "required (or a --detector-config file with `detector: NAME`)");
  }
  bool known = false;
  for (const auto& n : DetectorNames()) known = known || n == request.name;
  if (!known) {
    throw Error("", "--detector", "unknown detector '" + request.name +
                                      "' (expected one of: ring, apriltag, aruco, checkerboard)");
  }
  std::unique_ptr<Detector> detector = CreateDetector(request);
  const CameraIntrinsics camera = LoadCameraFile(options.camera);
  camera.Check(options.camera);
  // Every image's header, size and completeness before the first decode.
  for (const auto& path : options.images) {
    CheckImageSize(CheckImageFile(path), camera.width, camera.height, path, options.camera);
  }

  // The lines are printed once every image has been decoded and detected, so a failure on
  // the second image leaves no first line behind (one JSON line per image is small).
  std::string output;
  for (const auto& path : options.images) {
    const ImageU8 image = ReadGreyImageFile(path);
    const auto start = std::chrono::steady_clock::now();
    const std::vector<MarkerDetection> detections = detector->Detect(image, camera);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    nlohmann::json line;
    line["image"] = path;
    line["detector"] = detector->name();
    nlohmann::json list = nlohmann::json::array();
    for (const auto& d : detections) list.push_back(DetectionToJson(d));
    line["detections"] = list;
    line["time_ms"] = ms;
    // Per-step times of detectors that time their steps (the ring detector's steps, retries
    // and small-marker pass), so a slow image shows where its time went.
    const auto steps = detector->LastStepMs();
    if (!steps.empty()) {
      nlohmann::json steps_ms = nlohmann::json::object();
      for (const auto& [name, step_ms] : steps) steps_ms[name] = step_ms;
      line["steps_ms"] = steps_ms;
    }
    output += line.dump() + "\n";
  }
  std::fputs(output.c_str(), stdout);
  std::fflush(stdout);
}

}  // namespace

void AddDetectCommand(CLI::App& app) {
  auto options = std::make_shared<DetectOptions>();
  CLI::App* command = app.add_subcommand(
      "detect", "Detect markers in images; one JSON object per image on stdout");
  command->add_option("--detector", options->detector,
                      "ring | apriltag | aruco | checkerboard (optional when the "
                      "--detector-config file names it with `detector:`)");
  command->add_option("--camera", options->camera,
                      "Camera: ringsim preset YAML, OpenCV calibration YAML, ROS camera_info "
                      "YAML, or a frame label (.json)")
      ->required();
  command->add_option("--size-mm", options->size_mm, "Marker size in mm (family size rule)")
      ->capture_default_str();
  command->add_option("--preset", options->preset, "ring detector preset: paper | default")
      ->capture_default_str();
  command->add_option("--detector-config", options->detector_config,
                      "YAML map of detector options, optionally naming the detector with "
                      "`detector: NAME` (configs/detectors/)");
  command->add_option("images", options->images, "PNG or JPEG images")->required();
  command->callback([options] { RunDetect(*options); });
}

}  // namespace ringsim::tools
