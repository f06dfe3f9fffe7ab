// `ringsim detect`: run detectors over images, one JSON object per image and detector on
// stdout (DESIGN §6). Everything is checked before the first line is printed: the detectors
// and their options, the camera file (and, for a frame label, its markers' sizes), every
// image's header, size and completeness; and the lines are printed only when every image has
// been detected.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/camera_io.h"
#include "core/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "core/json_io.h"
#include "core/timing.h"
#include "detector/detection_json.h"
#include "detector/detector.h"
#include "tools/cli_args.h"
#include "tools/commands.h"
#include "validate/frame_label.h"
#include "validate/image_read.h"

namespace ringsim::tools {
namespace {

struct DetectOptions {
  std::string detector;  // comma list (ParseDetectorList)
  std::string camera;
  double size_mm = 90;
  bool size_given = false;  // --size-mm on the command line (else a label's size, else 90)
  std::string preset;       // old --preset; "" when not given
  std::string detector_config;
  std::vector<std::string> images;
};

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string Mm(double size_m) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", size_m * 1e3);
  return text;
}

// The marker size, m, for a detector of `family`: --size-mm when given (with a warning when a
// label given as --camera shows that family at another size), else the label's one size of
// that family, else 90 mm. A label showing the family at several sizes needs --size-mm.
double MarkerSizeM(const DetectOptions& options, const std::optional<FrameTruth>& label,
                   const std::string& family, std::vector<std::string>* warnings) {
  std::vector<std::pair<double, size_t>> sizes;  // (size_m, first marker index)
  if (label) {
    for (size_t i = 0; i < label->markers.size(); ++i) {
      const TruthMarker& m = label->markers[i];
      if (m.family != family) continue;
      bool seen = false;
      for (const auto& s : sizes) seen = seen || std::abs(s.first - m.size_m) <= 1e-9 * s.first;
      if (!seen) sizes.push_back({m.size_m, i});
    }
  }
  auto key = [](size_t i) { return "markers[" + std::to_string(i) + "].size_m"; };
  if (options.size_given) {
    const double size_m = options.size_mm * 1e-3;
    bool agrees = sizes.empty();
    for (const auto& s : sizes) agrees = agrees || std::abs(s.first - size_m) <= 1e-6 * s.first;
    if (!agrees) {
      warnings->push_back(Error::Format(
          options.camera, key(sizes[0].second),
          "the label's " + family + " marker is " + Mm(sizes[0].first) + " mm but --size-mm is " +
              Mm(size_m) + " mm; using --size-mm"));
    }
    return size_m;
  }
  if (sizes.size() > 1) {
    throw Error(options.camera, key(sizes[1].second),
                "the label's " + family + " markers are " + Mm(sizes[0].first) + " and " +
                    Mm(sizes[1].first) + " mm; give --size-mm");
  }
  return sizes.empty() ? options.size_mm * 1e-3 : sizes[0].first;
}

// Which option to look at when a detector's configuration is why it found nothing (or less
// than it could): the same detector is run again with other values of the option a wrong
// value of silently defeats, and the first value that finds more markers is named. "" when
// none does (the image then probably shows no such marker). Only the checkerboard's board
// size and the ArUco dictionary are tried; a probe is the detector itself, so what it finds
// is what the user would get with that value.
std::string ConfigurationHint(const DetectorSpec& spec, const DetectorRequest& request, size_t found,
                              const ImageU8& image, const CameraIntrinsics& camera) {
  auto probe = [&](const std::string& yaml) {
    DetectorRequest other = request;
    other.options = ConfigNode::FromString(yaml, "<hint>");
    return CreateDetector(other)->Detect(image, camera).size();
  };
  const std::string from_file = request.options ? " (--detector-config)" : " (the default)";
  if (spec.name == "checkerboard" && found == 0) {
    // Common boards by inner corners; each probe is a bounded search (a shrunk copy, one board).
    const int configured_x = request.options && request.options->Has("inner_corners")
                                 ? static_cast<int>(request.options->Numbers("inner_corners", 2)[0])
                                 : -1;
    for (const auto& [x, y] : std::vector<std::pair<int, int>>{{9, 6}, {8, 6}, {6, 5}, {9, 7}, {8, 5}, {10, 7}, {7, 5}}) {
      if (x == configured_x || (configured_x < 0 && x == 6 && y == 5)) continue;  // 6 x 5 inner: the default 7 x 6 squares
      const std::string inner = "[" + std::to_string(x) + ", " + std::to_string(y) + "]";
      if (probe("inner_corners: " + inner + "\nmax_boards: 1\ntime_budget_ms: 2000\nsearch_max_side_px: 1000\n") > 0) {
        return "no board of the configured size" + from_file + "; a board of " + std::to_string(x) + " x " +
               std::to_string(y) + " inner corners is in the image: set inner_corners: " + inner + " (squares: [" +
               std::to_string(x + 1) + ", " + std::to_string(y + 1) + "]) in --detector-config";
      }
    }
  }
  if (spec.name == "aruco") {
    const std::string configured =
        request.options && request.options->Has("dictionary") ? request.options->String("dictionary") : "DICT_4X4_50";
    for (const char* dictionary : {"DICT_4X4_1000", "DICT_5X5_1000", "DICT_6X6_1000", "DICT_7X7_1000",
                                   "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_36h11"}) {
      const std::string d = dictionary;
      // The same bit size as the configured dictionary finds no other markers, only other ids.
      if (configured.compare(0, 8, d, 0, 8) == 0) continue;
      // Exact codes with a clean border only: a 1000-id dictionary's error correction turns
      // texture into the odd marker on photographs that show none, and a hint must not.
      const size_t n = probe("dictionary: " + d + "\nerror_correction_rate: 0\nmax_erroneous_bits_in_border_rate: 0\n");
      if (n > found) {
        return std::to_string(found) + " marker(s) with dictionary " + configured + from_file + " but " +
               std::to_string(n) + " with " + d + ": set dictionary: to the printed markers' dictionary (" +
               d.substr(0, d.rfind('_')) + "_*) in --detector-config";
      }
    }
  }
  return "";
}

// Finite too: --size-mm inf gave detections with `cam_from_marker: null` and rc 0.
void CheckSizeOption(double size_mm) {
  if (!(size_mm > 0) || !(size_mm <= 1e5)) {
    char value[32];
    std::snprintf(value, sizeof(value), "%g", size_mm);  // 1e300, not its 301 digits
    throw Error("", "--size-mm", std::string("must be in (0, 100000] mm, got ") + value);
  }
}

// The detectors to run: --detector's list, else the one a --detector-config file names.
std::vector<DetectorSpec> DetectorSpecs(const DetectOptions& options, const std::optional<DetectorConfigFile>& file,
                                        std::vector<std::string>* warnings) {
  if (!options.detector.empty()) return ParseDetectorOption(options.detector, options.preset, warnings);
  // A file may name its detector (`detector: NAME`, detector/detector.h) and stand in for it.
  if (file && !file->detector.empty()) return ParseDetectorOption(file->detector, options.preset, warnings);
  throw Error("", "--detector", "required (or a --detector-config file with `detector: NAME`)");
}

// The file configures the detectors it names (a `ring` file: ring and ring_paper); a file
// without `detector:` is for a list of one detector.
void CheckConfigFileFits(const DetectOptions& options, const DetectorConfigFile& file,
                         const std::vector<DetectorSpec>& specs) {
  bool used = false;
  for (const auto& spec : specs) used = used || spec.name == file.detector;
  if (file.detector.empty()) {
    for (const auto& spec : specs) {
      if (spec.name != specs[0].name) {
        throw Error(options.detector_config, "detector",
                    "missing: --detector lists several detectors, so the file must say which "
                    "one it configures");
      }
    }
  } else if (!used) {
    throw Error(options.detector_config, "detector",
                "the file is for '" + file.detector + "' but --detector is '" + options.detector + "'");
  }
}

// A frame label as --camera also says how big its markers are (DESIGN §5, size_m).
std::optional<FrameTruth> CameraFileLabel(const std::string& camera_path) {
  if (!EndsWith(camera_path, ".json")) return std::nullopt;
  const nlohmann::json j = LoadJsonFile(camera_path);
  if (!j.contains("markers")) return std::nullopt;
  return FrameTruthFromJson(j, camera_path);
}

// One output line: the detections, the time, the per-step times of detectors that time
// their steps (the ring detector's steps, retries and small-marker pass, so a slow image
// shows where its time went), and the configuration hint, which also goes to `hints`.
nlohmann::json DetectLine(const std::string& path, const DetectorSpec& spec, const DetectorRequest& request,
                          Detector* detector, const ImageU8& image, const CameraIntrinsics& camera,
                          std::vector<std::string>* hints) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<MarkerDetection> detections = detector->Detect(image, camera);
  const double ms = MsSince(start);
  nlohmann::json line;
  line["image"] = path;
  line["detector"] = spec.label;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& d : detections) list.push_back(DetectionToJson(d));
  line["detections"] = list;
  line["time_ms"] = ms;
  // The detector stopped early on its time budget (checkerboard time_budget_ms).
  if (detector->LastOverBudget()) line["over_budget"] = true;
  const auto steps = detector->LastStepMs();
  if (!steps.empty()) {
    nlohmann::json steps_ms = nlohmann::json::object();
    for (const auto& [name, step_ms] : steps) steps_ms[name] = step_ms;
    line["steps_ms"] = steps_ms;
  }
  const std::string hint = ConfigurationHint(spec, request, detections.size(), image, camera);
  if (!hint.empty()) {
    line["hint"] = hint;
    hints->push_back(path + ": " + spec.label + ": " + hint);
  }
  return line;
}

void RunDetect(const DetectOptions& options) {
  // Check everything before the first line of output; warnings are printed once every check
  // has passed, so bad input still gives exactly one line.
  CheckSizeOption(options.size_mm);
  std::vector<std::string> warnings;
  std::optional<DetectorConfigFile> file;
  if (!options.detector_config.empty()) file = LoadDetectorConfigFile(options.detector_config);
  const std::vector<DetectorSpec> specs = DetectorSpecs(options, file, &warnings);
  if (file) CheckConfigFileFits(options, *file, specs);
  const CameraIntrinsics camera = LoadCameraFile(options.camera);
  camera.Check(options.camera);
  const std::optional<FrameTruth> label = CameraFileLabel(options.camera);

  std::vector<std::unique_ptr<Detector>> detectors;
  std::vector<DetectorRequest> requests;  // kept for the configuration hints
  for (const auto& spec : specs) {
    DetectorRequest request;
    request.name = spec.name;
    request.preset = spec.preset;
    request.size_m = MarkerSizeM(options, label, spec.name, &warnings);
    if (file && (file->detector.empty() || file->detector == spec.name)) request.options = file->options;
    detectors.push_back(CreateDetector(request));
    requests.push_back(request);
  }
  // Every image's header, size and completeness before the first decode.
  for (const auto& path : options.images) {
    CheckImageSize(CheckImageFile(path), camera.width, camera.height, path, options.camera);
  }
  PrintWarnings("detect", warnings);

  // One OpenCV thread, as `ringsim bench` times the detectors: time_ms and steps_ms are then
  // the single-threaded figures the bench reports, and OpenCV's results do not depend on its
  // thread count (bench/compare_detections.sh gives identical lines either way).
  cv::setNumThreads(1);

  // The lines are printed once every image has been decoded and detected, so a failure on
  // the second image leaves no first line behind (one JSON line per image is small). One line
  // per image and detector, images in the order given, detectors in --detector's order.
  std::string output;
  std::vector<std::string> hints;  // printed after the lines, on stderr
  for (const auto& path : options.images) {
    const ImageU8 image = ReadGreyImageFile(path);
    for (size_t k = 0; k < detectors.size(); ++k) {
      output += DetectLine(path, specs[k], requests[k], detectors[k].get(), image, camera, &hints).dump() + "\n";
    }
  }
  std::fputs(output.c_str(), stdout);
  std::fflush(stdout);
  for (const std::string& hint : hints) std::fprintf(stderr, "ringsim detect: hint: %s\n", hint.c_str());
}

}  // namespace

void AddDetectCommand(CLI::App& app) {
  auto options = std::make_shared<DetectOptions>();
  CLI::App* command = app.add_subcommand(
      "detect", "Detect markers in images; one JSON object per image and detector on stdout");
  command->add_option("--detector", options->detector,
                      "Comma list: ring, ring_paper, apriltag, aruco, checkerboard (optional "
                      "when the --detector-config file names it with `detector:`)");
  command->add_option("--camera", options->camera,
                      "Camera: ringsim preset YAML, OpenCV calibration YAML, ROS camera_info "
                      "YAML (ROS 1 file or ROS 2 message), or a frame label (.json), which also "
                      "gives the marker size")
      ->required();
  command->add_option("--size-mm", options->size_mm,
                      "Marker size in mm (family size rule); default: the size of the label "
                      "given as --camera, else 90");
  command->add_option("--preset", options->preset,
                      "Old spelling: --preset paper is --detector ring_paper");
  command->add_option("--detector-config", options->detector_config,
                      "YAML map of detector options, optionally naming the detector with "
                      "`detector: NAME` (configs/detectors/)");
  command->add_option("images", options->images, "PNG or JPEG images")->required();
  command->callback([options, command] {
    options->size_given = command->count("--size-mm") > 0;
    RunDetect(*options);
  });
}

}  // namespace ringsim::tools
