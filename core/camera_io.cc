#include "core/camera_io.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"

namespace ringsim {
namespace {

CameraIntrinsics ParseExplicit(const ConfigNode& node) {
  node.CheckKeys({"width", "height", "fx", "fy", "cx", "cy", "distortion"});
  CameraIntrinsics camera;
  camera.width = node.Integer("width", std::nullopt, 1, 1 << 16);
  camera.height = node.Integer("height", std::nullopt, 1, 1 << 16);
  camera.fx = node.Number("fx", std::nullopt, 0, 1e7, /*min_exclusive=*/true);
  camera.fy = node.Number("fy", std::nullopt, 0, 1e7, /*min_exclusive=*/true);
  camera.cx = node.Number("cx", (camera.width - 1) / 2.0);
  camera.cy = node.Number("cy", (camera.height - 1) / 2.0);
  const auto d = node.Numbers("distortion", -1, std::vector<double>{0, 0, 0, 0, 0});
  if (d.size() != 4 && d.size() != 5) {
    throw node.MakeError("distortion", "expected [k1, k2, p1, p2] or [k1, k2, p1, p2, k3]");
  }
  for (size_t i = 0; i < d.size(); ++i) camera.distortion[i] = d[i];
  return camera;
}

// OpenCV FileStorage YAML starts with "%YAML:1.0", which is not YAML 1.2: drop that line.
std::string StripOpenCvDirective(const std::string& text) {
  if (text.rfind("%YAML:", 0) == 0) {
    const auto newline = text.find('\n');
    return newline == std::string::npos ? "" : text.substr(newline + 1);
  }
  return text;
}

std::vector<double> MatrixData(const ConfigNode& root, const std::string& key, size_t min_size) {
  const ConfigNode m = root.Child(key);
  const std::vector<double> data = m.Numbers("data");
  if (data.size() < min_size) {
    throw root.MakeError(key + ".data", "expected at least " + std::to_string(min_size) +
                                            " numbers, got " + std::to_string(data.size()));
  }
  return data;
}

// OpenCV calibration output or ROS camera_info: both name the same matrices.
CameraIntrinsics ParseCalibrationYaml(const ConfigNode& root) {
  CameraIntrinsics camera;
  camera.width = root.Integer("image_width", std::nullopt, 1, 1 << 16);
  camera.height = root.Integer("image_height", std::nullopt, 1, 1 << 16);
  const auto k = MatrixData(root, "camera_matrix", 9);
  camera.fx = k[0];
  camera.cx = k[2];
  camera.fy = k[4];
  camera.cy = k[5];
  if (root.Has("distortion_coefficients")) {
    const auto d = MatrixData(root, "distortion_coefficients", 0);
    if (d.size() > 5 && std::any_of(d.begin() + 5, d.end(), [](double v) { return v != 0; })) {
      throw root.MakeError("distortion_coefficients",
                           "only the 5-term model [k1, k2, p1, p2, k3] is supported");
    }
    for (size_t i = 0; i < std::min<size_t>(5, d.size()); ++i) camera.distortion[i] = d[i];
  }
  if (root.Has("distortion_model")) {
    const std::string model = root.String("distortion_model");
    if (model != "plumb_bob" && model != "rational_polynomial") {
      throw root.MakeError("distortion_model", "unsupported '" + model + "' (expected plumb_bob)");
    }
  }
  camera.Check(root.file());
  return camera;
}

}  // namespace

CameraIntrinsics ParseCameraSection(const ConfigNode& node, const std::string& presets_dir) {
  if (!node.IsMap()) throw node.MakeError("", "expected a map");
  if (node.Has("preset")) {
    node.CheckKeys({"preset"});
    const std::string name = node.String("preset");
    const std::string path = presets_dir + "/" + name + ".yaml";
    std::ifstream probe(path);
    if (!probe) throw node.MakeError("preset", "unknown camera preset '" + name + "' (no " + path + ")");
    const ConfigNode preset = ConfigNode::LoadFile(path);
    CameraIntrinsics camera = ParseExplicit(preset.Child("camera"));
    camera.Check(path);
    return camera;
  }
  CameraIntrinsics camera = ParseExplicit(node);
  camera.Check(node.file());
  return camera;
}

CameraIntrinsics LoadCameraFile(const std::string& path) {
  const bool is_json = path.size() >= 5 && path.substr(path.size() - 5) == ".json";
  if (is_json) {
    const nlohmann::json label = LoadJsonFile(path);
    if (!label.is_object() || !label.contains("camera")) {
      throw Error(path, "camera", "missing required key (expected a ringsim frame label)");
    }
    return CameraFromJson(label.at("camera"), path);
  }
  const ConfigNode root = ConfigNode::FromString(StripOpenCvDirective(ReadFileBytes(path)), path);
  if (!root.IsMap()) throw Error(path, "", "expected a camera file (YAML map)");
  if (root.Has("camera_matrix")) return ParseCalibrationYaml(root);
  if (root.Has("camera")) {
    CameraIntrinsics camera = ParseExplicit(root.Child("camera"));
    camera.Check(path);
    return camera;
  }
  throw Error(path, "camera_matrix",
              "missing: expected an OpenCV or ROS calibration YAML, a ringsim camera preset, "
              "or a frame label");
}

nlohmann::json CameraToJson(const CameraIntrinsics& c) {
  return {{"model", "opencv"},
          {"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"distortion", c.distortion},
          {"pixel_center", "integer"}};
}

CameraIntrinsics CameraFromJson(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) throw Error(file, "camera", "expected an object");
  CameraIntrinsics c;
  auto number = [&](const char* key) {
    if (!j.contains(key) || !j.at(key).is_number()) {
      throw Error(file, std::string("camera.") + key, "missing or not a number");
    }
    return j.at(key).get<double>();
  };
  // A pixel count is a whole number in range: 1280.9 used to become 1280, and 1e12 became
  // "got -2147483648" (issue 16).
  auto side = [&](const char* key) {
    const double v = number(key);
    if (!(v >= 1 && v <= CameraIntrinsics::kMaxSidePx) || v != std::floor(v)) {
      std::ostringstream got;
      got << v;
      throw Error(file, std::string("camera.") + key,
                  "must be a whole number of pixels in 1.." + std::to_string(CameraIntrinsics::kMaxSidePx) +
                      ", got " + got.str());
    }
    return static_cast<int>(v);
  };
  c.width = side("width");
  c.height = side("height");
  c.fx = number("fx");
  c.fy = number("fy");
  c.cx = number("cx");
  c.cy = number("cy");
  if (j.contains("distortion")) {
    const auto& d = j.at("distortion");
    if (!d.is_array() || (d.size() != 4 && d.size() != 5)) {
      throw Error(file, "camera.distortion", "expected 4 or 5 numbers");
    }
    for (size_t i = 0; i < d.size(); ++i) {
      if (!d[i].is_number()) {
        throw Error(file, "camera.distortion[" + std::to_string(i) + "]", "expected a number");
      }
      c.distortion[i] = d[i].get<double>();
    }
  }
  if (j.contains("pixel_center") && j.at("pixel_center") != "integer") {
    throw Error(file, "camera.pixel_center", "only \"integer\" (OpenCV) is supported");
  }
  c.Check(file);
  return c;
}

}  // namespace ringsim
