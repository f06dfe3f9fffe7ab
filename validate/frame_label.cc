#include "validate/frame_label.h"

#include <algorithm>
#include <filesystem>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/json_io.h"

namespace ringsim {
namespace {

const nlohmann::json& At(const nlohmann::json& j, const std::string& key, const std::string& file,
                         const std::string& path) {
  if (!j.is_object() || !j.contains(key)) throw Error(file, path + key, "missing");
  return j.at(key);
}

double NumberAt(const nlohmann::json& j, const std::string& key, const std::string& file,
                const std::string& path) {
  const auto& v = At(j, key, file, path);
  if (!v.is_number()) throw Error(file, path + key, "expected a number");
  return v.get<double>();
}

Eigen::Vector3d Vector3At(const nlohmann::json& j, const std::string& key, const std::string& file,
                          const std::string& path) {
  const auto& v = At(j, key, file, path);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
      !v[2].is_number()) {
    throw Error(file, path + key, "expected [x, y, z]");
  }
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

}  // namespace

FrameLabel FrameLabelFromJson(const nlohmann::json& j, const std::string& file) {
  FrameLabel label;
  label.file = file;
  if (!j.is_object()) throw Error(file, "", "expected a JSON object");
  const auto& schema = At(j, "schema", file, "");
  if (!schema.is_string() || schema.get<std::string>() != "ringsim.frame/1") {
    throw Error(file, "schema", "expected \"ringsim.frame/1\"");
  }
  const auto& image = At(j, "image", file, "");
  if (!image.is_string()) throw Error(file, "image", "expected a file name");
  label.image = image.get<std::string>();
  if (j.contains("seed")) {
    if (!j.at("seed").is_number_integer()) throw Error(file, "seed", "expected an integer");
    label.seed = j.at("seed").get<uint64_t>();
  }
  label.camera = CameraFromJson(At(j, "camera", file, ""), file);
  if (j.contains("exposure_us") && !j.at("exposure_us").is_null()) {
    label.exposure_us = NumberAt(j, "exposure_us", file, "");  // null: the ideal render
  }
  if (j.contains("group")) {
    const auto& g = j.at("group");
    label.group = g.is_string() ? g.get<std::string>() : g.dump();
  }
  if (j.contains("sweep")) {
    const auto& s = j.at("sweep");
    if (!s.is_object()) throw Error(file, "sweep", "expected an object of numbers");
    for (auto it = s.begin(); it != s.end(); ++it) {
      if (!it.value().is_number()) throw Error(file, "sweep." + it.key(), "expected a number");
      label.sweep[it.key()] = it.value().get<double>();
    }
  }
  const auto& markers = At(j, "markers", file, "");
  if (!markers.is_array()) throw Error(file, "markers", "expected an array");
  for (size_t i = 0; i < markers.size(); ++i) {
    const std::string path = "markers[" + std::to_string(i) + "].";
    const auto& m = markers[i];
    TruthMarker truth;
    const auto& family = At(m, "family", file, path);
    if (!family.is_string()) throw Error(file, path + "family", "expected a string");
    truth.family = family.get<std::string>();
    const auto& id = At(m, "id", file, path);
    if (!id.is_number_integer()) throw Error(file, path + "id", "expected an integer");
    truth.id = id.get<int>();
    truth.size_m = NumberAt(m, "size_m", file, path);
    truth.cam_from_marker = RigidFromJson(At(m, "cam_from_marker", file, path), file,
                                          path + "cam_from_marker");
    if (m.contains("arm_cam_from_marker")) {
      truth.arm_cam_from_marker =
          RigidFromJson(m.at("arm_cam_from_marker"), file, path + "arm_cam_from_marker");
    }
    if (m.contains("visible_fraction")) {
      truth.visible_fraction = NumberAt(m, "visible_fraction", file, path);
    }
    if (m.contains("variant")) {
      if (!m.at("variant").is_string()) throw Error(file, path + "variant", "expected a string");
      truth.variant = m.at("variant").get<std::string>();
    }
    if (m.contains("sheet_half_extent_m")) {
      const auto& h = m.at("sheet_half_extent_m");
      if (!h.is_array() || h.size() != 2 || !h[0].is_number() || !h[1].is_number() ||
          !(h[0].get<double>() > 0) || !(h[1].get<double>() > 0)) {
        throw Error(file, path + "sheet_half_extent_m", "expected [hx, hy], both > 0 (m)");
      }
      truth.sheet_half_extent_m = Eigen::Vector2d(h[0].get<double>(), h[1].get<double>());
    }
    if (m.contains("keypoints")) {
      const auto& kps = m.at("keypoints");
      if (!kps.is_array()) throw Error(file, path + "keypoints", "expected an array");
      for (size_t k = 0; k < kps.size(); ++k) {
        const std::string kpath = path + "keypoints[" + std::to_string(k) + "].";
        TruthKeypoint kp;
        const auto& name = At(kps[k], "name", file, kpath);
        if (!name.is_string()) throw Error(file, kpath + "name", "expected a string");
        kp.name = name.get<std::string>();
        kp.marker_m = Vector3At(kps[k], "marker_m", file, kpath);
        if (kps[k].contains("image_px") && !kps[k].at("image_px").is_null()) {
          const auto& px = kps[k].at("image_px");
          if (!px.is_array() || px.size() != 2 || !px[0].is_number() || !px[1].is_number()) {
            throw Error(file, kpath + "image_px", "expected [x, y]");
          }
          kp.image_px = Eigen::Vector2d(px[0].get<double>(), px[1].get<double>());
        }
        truth.keypoints.push_back(kp);
      }
    }
    label.markers.push_back(std::move(truth));
  }
  return label;
}

FrameLabel LoadFrameLabel(const std::string& path) {
  return FrameLabelFromJson(LoadJsonFile(path), path);
}

std::vector<std::string> ListFrameLabels(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir, "", "not a folder");
  std::vector<std::string> labels;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.size() > 5 &&
        name.compare(name.size() - 5, 5, ".json") == 0 &&
        std::all_of(name.begin(), name.end() - 5, [](char c) { return c >= '0' && c <= '9'; })) {
      labels.push_back(entry.path().string());
    }
  }
  if (labels.empty()) throw Error(dir, "", "no frame labels (NNNNNN.json) in this folder");
  std::sort(labels.begin(), labels.end());
  return labels;
}

std::optional<Eigen::Vector2d> TruthCenterPx(const TruthMarker& marker,
                                             const CameraIntrinsics& camera) {
  if (auto c = camera.Project(marker.cam_from_marker.translation)) return c;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& kp : marker.keypoints) {
    if (kp.image_px) {
      sum += *kp.image_px;
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

}  // namespace ringsim
