// The common detector interface and the registry behind `--detector NAME`.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/config.h"
#include "core/image.h"
#include "detector/detection.h"

namespace ringsim {

class Detector {
 public:
  virtual ~Detector() = default;
  // "ring", "apriltag", "aruco", "checkerboard", "charuco"
  virtual std::string name() const = 0;
  // Grey image in, detections out (pose filled when the camera allows it). Thread-compatible:
  // one Detector per thread.
  virtual std::vector<MarkerDetection> Detect(const ImageU8& image,
                                              const CameraIntrinsics& camera) = 0;
  // Per-step times of the last Detect call, ms, in step order (`ringsim bench` prints their
  // medians); empty for a detector that does not time its steps.
  virtual std::vector<std::pair<std::string, double>> LastStepMs() const { return {}; }
  // True when the last Detect call used up the detector's time budget (an option of the
  // detectors that have one: checkerboard `time_budget_ms`), so it stopped searching early.
  virtual bool LastOverBudget() const { return false; }
};

struct DetectorRequest {
  std::string name;                     // family name as above
  double size_m = 0.09;                 // marker size by the family's rule (DESIGN §3)
  std::string preset = "default";       // ring: "paper" | "default"
  std::optional<ConfigNode> options;    // --detector-config contents, if given
};

// Throws Error on an unknown name or bad options.
std::unique_ptr<Detector> CreateDetector(const DetectorRequest& request);
std::vector<std::string> DetectorNames();

// One entry of a detector list: `--detector` of detect, validate and bench, an experiment's
// `detectors:` (DESIGN §6). An entry is spelt as its frames.csv label: a registry name, or
// the name and a non-default ring preset joined by `_`:
//   ring, ring_paper, apriltag, aruco, checkerboard, charuco
// Older spellings are still read, each adding one line to `warnings` that names the new one:
// `ring-paper` (ringsim bench's older name) and `NAME:PRESET` (ringsim validate).
struct DetectorSpec {
  std::string label;             // the entry's one spelling, e.g. "ring_paper"
  std::string name;              // registry name, e.g. "ring"
  std::string preset = "default";  // ring preset: "paper" | "default"
};
// Throws Error(file, key, ...) naming the entry and the known spellings when it is none of them.
DetectorSpec ParseDetectorSpec(const std::string& text, const std::string& file,
                               const std::string& key, std::vector<std::string>* warnings);
// A comma-separated list (spaces around entries ignored); throws Error(file, key, ...) on an
// empty list or entry, an unknown entry, or one named twice (after old spellings are read).
std::vector<DetectorSpec> ParseDetectorList(const std::string& text, const std::string& file,
                                            const std::string& key,
                                            std::vector<std::string>* warnings);
// The spellings ParseDetectorSpec accepts without a warning, in the order above.
std::vector<std::string> DetectorLabels();

// A --detector-config file (`ringsim detect`, `ringsim bench`; configs/detectors/): a YAML
// map of one detector's options, as its factory reads them, plus an optional key
//   detector: NAME        # ring | apriltag | aruco | checkerboard | charuco
// naming the detector the file is for. `ringsim detect` checks it against --detector (or
// takes it when --detector is not given); `ringsim bench` needs it to know which row the
// file configures (a `ring` file configures both ring and ring_paper). The key is removed
// from `options`, so the detectors never see it. An empty file means the defaults.
struct DetectorConfigFile {
  std::string path;
  std::string detector;               // "" when the file has no `detector:` key
  std::optional<ConfigNode> options;  // nullopt for an empty file or a file with only the key
};
// Throws Error(path, ...) when the file is missing, not a map, or names an unknown detector.
DetectorConfigFile LoadDetectorConfigFile(const std::string& path);

}  // namespace ringsim
