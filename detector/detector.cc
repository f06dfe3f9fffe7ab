#include "detector/detector.h"

#include "core/error.h"
#include "detector/apriltag_detector.h"
#include "detector/aruco_detector.h"
#include "detector/checkerboard_detector.h"
#include "detector/ring_detector.h"

namespace ringsim {

std::vector<std::string> DetectorNames() { return {"ring", "apriltag", "aruco", "checkerboard"}; }

DetectorConfigFile LoadDetectorConfigFile(const std::string& path) {
  DetectorConfigFile out;
  out.path = path;
  const ConfigNode root = ConfigNode::LoadFile(path);
  if (root.yaml().IsNull()) return out;  // empty file: the defaults
  if (!root.IsMap()) throw Error(path, "", "expected a map of detector options");
  YAML::Node options = YAML::Clone(root.yaml());
  if (root.Has("detector")) {
    const std::vector<std::string> names = DetectorNames();
    out.detector = root.Choice("detector", names);
    options.remove("detector");
  }
  if (options.size() > 0) out.options = ConfigNode(options, path, "");
  return out;
}

std::unique_ptr<Detector> CreateDetector(const DetectorRequest& request) {
  if (!(request.size_m > 0)) throw Error("", "size_m", "marker size must be > 0");
  if (request.name == "ring") return CreateRingDetector(request);
  if (request.name == "apriltag") return CreateAprilTagDetector(request);
  if (request.name == "aruco") return CreateArucoDetector(request);
  if (request.name == "checkerboard") return CreateCheckerboardDetector(request);
  throw Error("", "detector", "unknown detector '" + request.name +
                                  "' (expected one of: ring, apriltag, aruco, checkerboard)");
}

}  // namespace ringsim
