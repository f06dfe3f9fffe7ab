#include "detector/detection_json.h"

#include <cmath>
#include <set>
#include <string>

#include "core/json_io.h"

namespace ringsim {
namespace {
nlohmann::json Vec2(const Eigen::Vector2d& v) { return nlohmann::json::array({v.x(), v.y()}); }

double FiniteNumber(const JsonNode& node) {
  const double v = node.Number();
  if (!std::isfinite(v)) node.Fail("not a finite number");
  return v;
}

Eigen::Vector2d FiniteVector2(const JsonNode& node) {
  const Eigen::Vector2d v = node.Vector2();
  if (!v.allFinite()) node.Fail("not finite");
  return v;
}

// RigidFromJson refuses what is not a proper rotation (a reflection included) and
// non-finite numbers.
Rigid3d PoseFromJson(const JsonNode& node) { return RigidFromJson(node.json(), node.file(), node.path()); }
}  // namespace

nlohmann::json DetectionToJson(const MarkerDetection& d) {
  nlohmann::json j;
  j["family"] = d.family;
  j["id"] = d.id;
  j["center_px"] = Vec2(d.centre_px);
  nlohmann::json keypoints = nlohmann::json::array();
  for (const auto& k : d.keypoints) keypoints.push_back({{"name", k.name}, {"image_px", Vec2(k.image_px)}});
  j["keypoints"] = keypoints;
  j["cam_from_marker"] = d.cam_from_marker ? RigidToJson(*d.cam_from_marker) : nlohmann::json();
  j["reprojection_error_px"] = d.reprojection_error_px;
  if (d.alternative_cam_from_marker) {
    j["alternative_cam_from_marker"] = RigidToJson(*d.alternative_cam_from_marker);
    j["alternative_reprojection_error_px"] = d.alternative_reprojection_error_px;
  }
  j["time_ms"] = d.time_ms;
  j["score"] = d.score;
  if (!d.checks.empty()) {
    nlohmann::json checks = nlohmann::json::object();
    for (const auto& [name, value] : d.checks) checks[name] = value;
    j["checks"] = checks;
  }
  return j;
}

namespace {

// Throws naming the first key of `node` that is not in `allowed`.
void CheckDetectionKeys(const JsonNode& node) {
  static const std::set<std::string> kKeys = {
      "family", "id", "center_px", "keypoints", "cam_from_marker", "reprojection_error_px",
      "alternative_cam_from_marker", "alternative_reprojection_error_px", "time_ms", "score",
      "checks"};
  if (!node.json().is_object()) node.Fail("expected a detection object");
  for (const std::string& key : node.Keys()) {
    if (!kKeys.count(key)) {
      std::string allowed;
      for (const auto& k : kKeys) allowed += (allowed.empty() ? "" : ", ") + k;
      throw Error(node.file(), node.path().empty() ? key : node.path() + "." + key,
                  "unknown key (allowed: " + allowed + ")");
    }
  }
}

// The keypoints list: {name, image_px} each, names unique.
std::vector<DetectedKeypoint> KeypointsFromJson(const JsonNode& list) {
  std::vector<DetectedKeypoint> out;
  std::set<std::string> names;
  for (size_t i = 0; i < list.ArraySize(); ++i) {
    const JsonNode k = list[i];
    if (!k.json().is_object()) k.Fail("expected {name, image_px}");
    for (const std::string& key : k.Keys()) {
      if (key != "name" && key != "image_px") {
        throw Error(k.file(), k.path() + "." + key, "unknown key (allowed: name, image_px)");
      }
    }
    DetectedKeypoint kp;
    kp.name = k["name"].String();
    if (!names.insert(kp.name).second) k["name"].Fail("keypoint '" + kp.name + "' given twice");
    kp.image_px = FiniteVector2(k["image_px"]);
    out.push_back(kp);
  }
  return out;
}

// center_px as given, else the keypoints' mean; a detection without either is refused.
Eigen::Vector2d CentreFromJson(const JsonNode& node, const std::vector<DetectedKeypoint>& keypoints) {
  if (node.Has("center_px")) return FiniteVector2(node["center_px"]);
  if (keypoints.empty()) {
    node.Fail("a detection without keypoints needs center_px (the marker centre in the image)");
  }
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const auto& k : keypoints) sum += k.image_px;
  return sum / static_cast<double>(keypoints.size());
}

// The optional figures: errors, time, score in [0, 1], the named checks.
void FiguresFromJson(const JsonNode& node, MarkerDetection* d) {
  if (node.Has("reprojection_error_px")) d->reprojection_error_px = FiniteNumber(node["reprojection_error_px"]);
  if (node.Has("alternative_cam_from_marker") && !node["alternative_cam_from_marker"].IsNull()) {
    d->alternative_cam_from_marker = PoseFromJson(node["alternative_cam_from_marker"]);
    if (node.Has("alternative_reprojection_error_px")) {
      d->alternative_reprojection_error_px = FiniteNumber(node["alternative_reprojection_error_px"]);
    }
  }
  if (node.Has("time_ms")) d->time_ms = FiniteNumber(node["time_ms"]);
  if (node.Has("score")) {
    d->score = FiniteNumber(node["score"]);
    if (d->score < 0 || d->score > 1) node["score"].Fail("must be in [0, 1]");
  }
  if (node.Has("checks")) {
    const JsonNode checks = node["checks"];
    for (const std::string& name : checks.Keys()) d->checks.emplace_back(name, FiniteNumber(checks[name]));
  }
}

}  // namespace

MarkerDetection DetectionFromJson(const JsonNode& node) {
  CheckDetectionKeys(node);
  MarkerDetection d;
  d.family = node["family"].String();
  if (d.family.empty()) node["family"].Fail("empty");
  d.id = node["id"].Int();
  if (d.id < 0) node["id"].Fail("must be >= 0, got " + std::to_string(d.id));
  if (node.Has("keypoints")) d.keypoints = KeypointsFromJson(node["keypoints"]);
  if (node.Has("cam_from_marker") && !node["cam_from_marker"].IsNull()) {
    d.cam_from_marker = PoseFromJson(node["cam_from_marker"]);
  }
  if (d.keypoints.empty() && !d.cam_from_marker) {
    node.Fail("a detection needs keypoints or a cam_from_marker pose");
  }
  d.centre_px = CentreFromJson(node, d.keypoints);
  FiguresFromJson(node, &d);
  return d;
}

std::vector<MarkerDetection> DetectionsFromJson(const JsonNode& list) {
  std::vector<MarkerDetection> out;
  for (size_t i = 0; i < list.ArraySize(); ++i) out.push_back(DetectionFromJson(list[i]));
  return out;
}

}  // namespace ringsim
