// The common detector interface and the registry behind `--detector NAME`.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/config.h"
#include "core/image.h"
#include "detector/detection.h"

namespace ringsim {

class Detector {
 public:
  virtual ~Detector() = default;
  virtual std::string name() const = 0;  // "ring", "apriltag", "aruco", "checkerboard"
  // Grey image in, detections out (pose filled when the camera allows it). Thread-compatible:
  // one Detector per thread.
  virtual std::vector<MarkerDetection> Detect(const ImageU8& image,
                                              const CameraIntrinsics& camera) = 0;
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

}  // namespace ringsim
