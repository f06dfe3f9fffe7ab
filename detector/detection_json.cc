#include "detector/detection_json.h"

#include "core/json_io.h"

namespace ringsim {
namespace {
nlohmann::json Vec2(const Eigen::Vector2d& v) { return nlohmann::json::array({v.x(), v.y()}); }
}  // namespace

nlohmann::json DetectionToJson(const MarkerDetection& d) {
  nlohmann::json j;
  j["family"] = d.family;
  j["id"] = d.id;
  j["center_px"] = Vec2(d.center_px);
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

}  // namespace ringsim
