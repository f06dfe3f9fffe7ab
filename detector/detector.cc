#include "detector/detector.h"

#include <algorithm>

#include "core/error.h"
#include "detector/apriltag_detector.h"
#include "detector/aruco_detector.h"
#include "detector/charuco_detector.h"
#include "detector/checkerboard_detector.h"
#include "detector/ring_detector.h"

namespace ringsim {

std::vector<std::string> DetectorNames() {
  return {"ring", "apriltag", "aruco", "checkerboard", "charuco"};
}

std::vector<std::string> DetectorLabels() {
  return {"ring", "ring_paper", "apriltag", "aruco", "checkerboard", "charuco"};
}

namespace {

std::string JoinLabels() {
  std::string out;
  for (const auto& l : DetectorLabels()) out += (out.empty() ? "" : ", ") + l;
  return out;
}

// The spec of a label of DetectorLabels(), or nullopt.
std::optional<DetectorSpec> FromLabel(const std::string& label) {
  const auto labels = DetectorLabels();
  if (std::find(labels.begin(), labels.end(), label) == labels.end()) return std::nullopt;
  DetectorSpec spec;
  spec.label = label;
  const size_t underscore = label.find('_');
  spec.name = label.substr(0, underscore);
  if (underscore != std::string::npos) spec.preset = label.substr(underscore + 1);
  return spec;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

}  // namespace

DetectorSpec ParseDetectorSpec(const std::string& text, const std::string& file,
                               const std::string& key, std::vector<std::string>* warnings) {
  if (auto spec = FromLabel(text)) return *spec;
  // Old spellings: ring-paper (bench), NAME:PRESET (validate; NAME:default is NAME).
  std::string canonical;
  if (text == "ring-paper") canonical = "ring_paper";
  const size_t colon = text.find(':');
  if (colon != std::string::npos && text.find(':', colon + 1) == std::string::npos) {
    const std::string name = text.substr(0, colon), preset = text.substr(colon + 1);
    canonical = preset == "default" ? name : name + "_" + preset;
  }
  if (!canonical.empty()) {
    if (auto spec = FromLabel(canonical)) {
      if (warnings) {
        warnings->push_back(Error::Format(file, key, "'" + text + "' is the old spelling of '" +
                                                         canonical + "'; it still works"));
      }
      return *spec;
    }
  }
  throw Error(file, key, "unknown detector '" + text + "' (expected " + JoinLabels() + ")");
}

std::vector<DetectorSpec> ParseDetectorList(const std::string& text, const std::string& file,
                                            const std::string& key,
                                            std::vector<std::string>* warnings) {
  std::vector<DetectorSpec> out;
  size_t start = 0;
  while (true) {
    const size_t end = text.find(',', start);
    const std::string entry =
        Trim(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (entry.empty()) {
      throw Error(file, key, Trim(text).empty() ? "no detector given (expected a comma list of " +
                                                      JoinLabels() + ")"
                                                : "empty entry in '" + text + "'");
    }
    DetectorSpec spec = ParseDetectorSpec(entry, file, key, warnings);
    for (const auto& other : out) {
      if (other.label == spec.label) throw Error(file, key, "'" + spec.label + "' given twice");
    }
    out.push_back(std::move(spec));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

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
  if (request.name == "charuco") return CreateCharucoDetector(request);
  std::string names;
  for (const auto& n : DetectorNames()) names += (names.empty() ? "" : ", ") + n;
  throw Error("", "detector", "unknown detector '" + request.name + "' (expected one of: " + names + ")");
}

}  // namespace ringsim
