#include "core/camera_io.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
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

// An OpenCV FileStorage matrix {rows, cols, dt, data}: rows x cols must be the number of
// data entries (`rows: 2, cols: 2` with 9 numbers was read as a 3 x 3 matrix).
std::vector<double> MatrixData(const ConfigNode& root, const std::string& key, size_t min_size) {
  const ConfigNode m = root.Child(key);
  if (!m.IsMap()) throw root.MakeError(key, "expected a matrix {rows, cols, dt, data}");
  m.CheckKeys({"rows", "cols", "dt", "data"});
  const std::vector<double> data = m.Numbers("data");
  if (data.size() < min_size) {
    throw root.MakeError(key + ".data", "expected at least " + std::to_string(min_size) +
                                            " numbers, got " + std::to_string(data.size()));
  }
  if (m.Has("rows") || m.Has("cols")) {
    const int rows = m.Integer("rows", std::nullopt, 1, 1 << 16), cols = m.Integer("cols", std::nullopt, 1, 1 << 16);
    if (static_cast<size_t>(rows) * static_cast<size_t>(cols) != data.size()) {
      throw root.MakeError(key, "rows x cols = " + std::to_string(rows) + " x " + std::to_string(cols) +
                                    " but data holds " + std::to_string(data.size()) + " numbers");
    }
  }
  return data;
}

// A camera matrix [fx, s, cx; 0, fy, cy; 0, 0, 1]: ringsim's model has no skew, and a bottom
// row other than [0, 0, 1] is no pinhole matrix at all.
void CheckCameraMatrix(const ConfigNode& root, const std::string& key, const std::vector<double>& k) {
  if (k.size() != 9) throw root.MakeError(key, "expected 9 numbers (3 x 3), got " + std::to_string(k.size()));
  if (k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1) {
    throw root.MakeError(key, "expected [fx, 0, cx, 0, fy, cy, 0, 0, 1] (no skew)");
  }
}

// OpenCV calibration output or ROS camera_info: both name the same matrices. Their keys are
// checked, so a misspelt `distortion_coeficients` is an error, not a silently zero distortion.
CameraIntrinsics ParseCalibrationYaml(const ConfigNode& root) {
  root.CheckKeys({"image_width", "image_height", "camera_name", "camera_matrix", "distortion_model",
                  "distortion_coefficients", "rectification_matrix", "projection_matrix",
                  // OpenCV's calibration sample writes these beside the matrices.
                  "calibration_time", "nr_of_frames", "nframes", "board_width", "board_height",
                  "square_size", "aspect_ratio", "aspectRatio", "flags", "fix_aspect_ratio",
                  "avg_reprojection_error", "per_view_reprojection_errors", "extrinsic_parameters",
                  "image_points", "grid_points", "fisheye_model"});
  CameraIntrinsics camera;
  camera.width = root.Integer("image_width", std::nullopt, 1, 1 << 16);
  camera.height = root.Integer("image_height", std::nullopt, 1, 1 << 16);
  const auto k = MatrixData(root, "camera_matrix", 9);
  CheckCameraMatrix(root, "camera_matrix", k);
  camera.fx = k[0];
  camera.cx = k[2];
  camera.fy = k[4];
  camera.cy = k[5];
  if (root.Has("fisheye_model") && root.Integer("fisheye_model", 0) != 0) {
    throw root.MakeError("fisheye_model", "the fisheye model is not supported (OpenCV's 5-term model only)");
  }
  const std::string model = root.String("distortion_model", std::string(""));
  if (!model.empty() && model != "plumb_bob" && model != "rational_polynomial") {
    throw root.MakeError("distortion_model", "unsupported '" + model + "' (expected plumb_bob)");
  }
  if (root.Has("distortion_coefficients")) {
    const auto d = MatrixData(root, "distortion_coefficients", 0);
    // The counts ROS 1's camera_calibration writes (and ROS 2 checks): plumb_bob 5,
    // rational_polynomial 8; OpenCV's own files have 4, 5, 8, 12 or 14.
    if (model == "plumb_bob" && d.size() != 5) {
      throw root.MakeError("distortion_coefficients", "plumb_bob has 5 coefficients [k1, k2, t1, t2, k3], got " +
                                                          std::to_string(d.size()));
    }
    if (model == "rational_polynomial" && d.size() != 8) {
      throw root.MakeError("distortion_coefficients", "rational_polynomial has 8 coefficients, got " +
                                                          std::to_string(d.size()));
    }
    if (model.empty() && d.size() != 4 && d.size() != 5 && d.size() != 8 && d.size() != 12 && d.size() != 14) {
      throw root.MakeError("distortion_coefficients", "expected 4, 5, 8, 12 or 14 coefficients, got " +
                                                          std::to_string(d.size()));
    }
    if (d.size() > 5 && std::any_of(d.begin() + 5, d.end(), [](double v) { return v != 0; })) {
      throw root.MakeError("distortion_coefficients",
                           "only the 5-term model [k1, k2, p1, p2, k3] is supported");
    }
    for (size_t i = 0; i < std::min<size_t>(5, d.size()); ++i) camera.distortion[i] = d[i];
  }
  if (root.Has("rectification_matrix") && MatrixData(root, "rectification_matrix", 9).size() != 9) {
    throw root.MakeError("rectification_matrix.data", "expected 9 numbers (3 x 3)");
  }
  if (root.Has("projection_matrix") && MatrixData(root, "projection_matrix", 12).size() != 12) {
    throw root.MakeError("projection_matrix.data", "expected 12 numbers (3 x 4)");
  }
  camera.Check(root.file());
  return camera;
}


// A CameraInfo message's distortion: plumb_bob's 5 coefficients, or rational_polynomial's
// 8 with k4..k6 zero; no model only when there are no (non-zero) coefficients.
std::vector<double> CameraInfoDistortion(const ConfigNode& root, const std::string& d_key) {
  const std::vector<double> d = root.Numbers(d_key, -1, std::vector<double>{});
  const bool any_d = std::any_of(d.begin(), d.end(), [](double v) { return v != 0; });
  const std::string model = root.String("distortion_model", std::string(""));
  // ROS 1 and ROS 2 alike: D, R and P checked by the same rules.
  if (model == "plumb_bob") {
    if (d.size() != 5 && !d.empty()) {
      throw root.MakeError(d_key, "plumb_bob has 5 coefficients [k1, k2, t1, t2, k3], got " +
                                      std::to_string(d.size()));
    }
  } else if (model == "rational_polynomial") {
    if (d.size() != 8 && !d.empty()) {
      throw root.MakeError(d_key, "rational_polynomial has 8 coefficients, got " +
                                      std::to_string(d.size()));
    }
    if (std::any_of(d.begin() + std::min<size_t>(5, d.size()), d.end(), [](double v) { return v != 0; })) {
      throw root.MakeError(d_key, "only the 5-term model [k1, k2, t1, t2, k3] is supported "
                                  "(k4, k5, k6 must be 0)");
    }
  } else if (!(model.empty() && !any_d)) {
    throw root.MakeError("distortion_model", "unsupported '" + model +
                                                 "' (expected plumb_bob or rational_polynomial)");
  }
  return d;
}

// Binning and a region of interest change what k means; only the full, unbinned image is
// taken.
void RefuseBinningAndRoi(const ConfigNode& root, const CameraIntrinsics& camera) {
  for (const char* key : {"binning_x", "binning_y"}) {
    const int b = root.Integer(key, 0, 0);
    if (b > 1) {
      throw root.MakeError(key, std::to_string(b) + ": binned images are not supported (k and the "
                                "size are those of the full sensor; give the unbinned image)");
    }
  }
  if (const auto roi = root.FindChild("roi")) {
    roi->CheckKeys({"x_offset", "y_offset", "height", "width", "do_rectify"});
    const int x = roi->Integer("x_offset", 0, 0), y = roi->Integer("y_offset", 0, 0);
    const int w = roi->Integer("width", 0, 0), h = roi->Integer("height", 0, 0);
    const bool full = x == 0 && y == 0 && ((w == 0 && h == 0) || (w == camera.width && h == camera.height));
    if (!full) throw root.MakeError("roi", "a region of interest is not supported (give the full image)");
  }
}

// A sensor_msgs/msg/CameraInfo message as YAML (`ros2 topic echo --once /camera_info`); ROS 1's
// `rostopic echo` spells the same fields K, D, R, P. k and d are the raw (distorted) image's
// intrinsics, which is what the detectors are given.
CameraIntrinsics ParseCameraInfoMessage(const ConfigNode& root) {
  const bool upper = root.Has("K");
  const std::string k_key = upper ? "K" : "k", d_key = upper ? "D" : "d",
                    r_key = upper ? "R" : "r", p_key = upper ? "P" : "p";
  root.CheckKeys({"header", "height", "width", "distortion_model", d_key, k_key, r_key, p_key,
                  "binning_x", "binning_y", "roi"});
  CameraIntrinsics camera;
  camera.width = root.Integer("width", std::nullopt, 1, CameraIntrinsics::kMaxSidePx);
  camera.height = root.Integer("height", std::nullopt, 1, CameraIntrinsics::kMaxSidePx);
  const std::vector<double> k = root.Numbers(k_key, 9);
  if (std::all_of(k.begin(), k.end(), [](double v) { return v == 0; })) {
    throw root.MakeError(k_key, "all zero: the camera is not calibrated");
  }
  CheckCameraMatrix(root, k_key, k);
  camera.fx = k[0];
  camera.cx = k[2];
  camera.fy = k[4];
  camera.cy = k[5];
  if (!(camera.fx > 0) || !(camera.fy > 0)) {
    throw root.MakeError(k_key, "fx (k[0]) and fy (k[4]) must be > 0");
  }
  const std::vector<double> d = CameraInfoDistortion(root, d_key);
  for (size_t i = 0; i < std::min<size_t>(5, d.size()); ++i) camera.distortion[i] = d[i];
  if (root.Has(r_key)) root.Numbers(r_key, 9);
  if (root.Has(p_key)) root.Numbers(p_key, 12);
  RefuseBinningAndRoi(root, camera);
  camera.Check(root.file());
  return camera;
}

}  // namespace

CameraIntrinsics ParseCameraSection(const ConfigNode& node, const std::string& presets_dir) {
  if (!node.IsMap()) throw node.MakeError("", "expected a map");
  if (node.Has("preset")) {
    node.CheckKeys({"preset"});
    const std::string name = node.String("preset");
    const std::string path = ResolveCameraPreset(name, presets_dir, node.file());
    std::ifstream probe(path);
    if (!probe) {
      const std::string data = InstalledDataDir();
      throw node.MakeError("preset", "unknown camera preset '" + name + "' (no " + path +
                                         (data.empty() || name.find('/') != std::string::npos
                                              ? std::string()
                                              : ", nor " + data + "/configs/cameras/" + name + ".yaml") +
                                         ")");
    }
    const ConfigNode preset = ConfigNode::LoadFile(path);
    CameraIntrinsics camera = ParseExplicit(preset.Child("camera"));
    camera.Check(path);
    return camera;
  }
  CameraIntrinsics camera = ParseExplicit(node);
  camera.Check(node.file());
  return camera;
}

std::string ResolveCameraPreset(const std::string& name_or_path, const std::string& presets_dir,
                                const std::string& referring_file) {
  auto ends_with = [&](const std::string& tail) {
    return name_or_path.size() >= tail.size() &&
           name_or_path.compare(name_or_path.size() - tail.size(), tail.size(), tail) == 0;
  };
  const bool is_path = name_or_path.find('/') != std::string::npos || ends_with(".yaml") ||
                       ends_with(".yml");
  if (!is_path) {
    const std::string beside = presets_dir + "/" + name_or_path + ".yaml";
    if (FileExists(beside)) return beside;
    // An installed ringsim's presets, for a scene written outside the source tree.
    const std::string data = InstalledDataDir();
    const std::string installed = data.empty() ? "" : data + "/configs/cameras/" + name_or_path + ".yaml";
    return !installed.empty() && FileExists(installed) ? installed : beside;
  }
  // "<scene>", "<camera>": a document without a folder; its paths are the working folder's.
  const bool has_folder = !referring_file.empty() && referring_file[0] != '<';
  return has_folder ? ResolvePath(referring_file, name_or_path) : name_or_path;
}

namespace {
std::mutex data_dir_mutex;
std::string& DataDirGiven() {
  static std::string dir;
  return dir;
}
}  // namespace

void SetInstalledDataDir(const std::string& dir) {
  const std::lock_guard<std::mutex> lock(data_dir_mutex);
  DataDirGiven() = dir;
}

std::string InstalledDataDir() {
  if (const char* env = std::getenv("RINGSIM_DATA_DIR"); env && *env) return env;
  {
    const std::lock_guard<std::mutex> lock(data_dir_mutex);
    if (!DataDirGiven().empty()) return DataDirGiven();
  }
  // PREFIX/bin/ringsim -> PREFIX/share/ringsim, wherever the prefix was moved.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const std::filesystem::path data = exe.parent_path().parent_path() / "share" / "ringsim";
  return std::filesystem::is_directory(data / "configs", ec) ? data.string() : "";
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
  if (root.Has("k") || root.Has("K")) return ParseCameraInfoMessage(root);
  if (root.Has("camera")) {
    CameraIntrinsics camera = ParseExplicit(root.Child("camera"));
    camera.Check(path);
    return camera;
  }
  throw Error(path, "camera_matrix",
              "missing: expected an OpenCV or ROS calibration YAML, a ROS 2 camera_info "
              "message (k, d), a ringsim camera preset, or a frame label");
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
  // A pixel count is a whole number in range, so 1280.9 is not read as 1280 and 1e12 does
  // not wrap to a negative int.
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
  // The label's camera model: ringsim writes "opencv"; anything else (a "fisheye") would be
  // read with the wrong projection.
  if (j.contains("model") && j.at("model") != "opencv") {
    throw Error(file, "camera.model", "only \"opencv\" is supported, got " + j.at("model").dump());
  }
  if (j.contains("pixel_center") && j.at("pixel_center") != "integer") {
    throw Error(file, "camera.pixel_center", "only \"integer\" (OpenCV) is supported");
  }
  c.Check(file);
  return c;
}

}  // namespace ringsim
