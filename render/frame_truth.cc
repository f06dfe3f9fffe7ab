#include "render/frame_truth.h"

#include <cmath>
#include <cstdio>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "core/json_reader.h"
#include "render/camera_response.h"
#include "scene/arm.h"

namespace ringsim {
namespace {

nlohmann::json Vec2(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }
nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// JSON has no NaN or infinity (nlohmann writes null), so a pose that is not finite would give
// a label no reader accepts, and one past the scenes' +-10^6 m (motion values of 1e300 move
// the shutter poses by 1e297 m) a label whose truth no scene could hold: both are refused
// here, naming the frame's file (the label's, else the scene's) and the marker's key, before
// any file of the frame is written (WriteFrameFiles builds the label first).
nlohmann::json PoseToJson(const TruthPose& pose, const std::string& file, const std::string& key) {
  if (!pose.rotation.allFinite() || !pose.translation_m.allFinite()) {
    throw Error(file, key, "the pose is not finite (a pose, motion or arm value far out of range?)");
  }
  if (!(pose.translation_m.cwiseAbs().maxCoeff() <= kMaxTranslationM)) {
    throw Error(file, key + ".translation_m",
                "beyond the +-10^6 m a scene accepts (a motion or arm value far out of range?)");
  }
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({pose.rotation(i, 0), pose.rotation(i, 1), pose.rotation(i, 2)});
  return {{"rotation", rows}, {"translation_m", Vec3(pose.translation_m)}};
}

// The marker's code book under the scene file's own key, so that a label alone rebuilds the
// marker (CreateMarkerModel of {family, id, size_mm, <key>}); "variant" holds it as text.
void AddCodeBookKeys(const TruthMarker& marker, nlohmann::json* j) {
  (*j)["variant"] = marker.variant;
  if (marker.family == "apriltag") (*j)["tag_family"] = marker.variant;
  if (marker.family == "aruco") (*j)["dictionary"] = marker.variant;
  if (marker.family == "image") (*j)["image"] = marker.variant;
  if (marker.family == "charuco") {
    // The variant is "<squares_x>x<squares_y>_<dictionary>_<marker_ratio>" (scene/marker_model.h).
    int squares_x = 0, squares_y = 0;
    const size_t first = marker.variant.find('_'), last = marker.variant.rfind('_');
    if (std::sscanf(marker.variant.c_str(), "%dx%d", &squares_x, &squares_y) == 2 &&
        first != std::string::npos && last > first) {
      (*j)["squares"] = {squares_x, squares_y};
      (*j)["dictionary"] = marker.variant.substr(first + 1, last - first - 1);
      (*j)["marker_ratio"] = std::stod(marker.variant.substr(last + 1));
    }
  }
  if (marker.family == "checkerboard") {
    int squares_x = 0, squares_y = 0;
    // The variant is "<squares_x>x<squares_y>" (scene/marker_model.h).
    if (std::sscanf(marker.variant.c_str(), "%dx%d", &squares_x, &squares_y) == 2) {
      (*j)["squares"] = {squares_x, squares_y};
    }
  }
}

nlohmann::json CameraPhysicsToJson(const CameraPhysicsRecord& p) {
  const LightSettings& light = p.light;
  const OpticsSettings& optics = p.optics;
  const char* psf_names[] = {"none", "diffraction", "gaussian"};
  nlohmann::json j;
  j["exposure_us"] = p.exposure_us;
  j["light"] = {{"illuminance_lux", light.illuminance_lux},
                {"ambient_fraction", light.ambient_fraction},
                {"photons_per_lm_s", light.photons_per_lm_s},
                {"point_lights", light.point_lights.size()},
                {"from_scene", p.light_from_scene}};
  j["optics"] = {{"focal_length_mm", optics.focal_length_mm},
                 {"f_number", optics.f_number},
                 {"working_f_number", optics.working_f_number()},
                 {"focus_distance_m", optics.focus_distance_m},
                 {"pixel_pitch_um", optics.pixel_pitch_um},
                 {"psf", psf_names[static_cast<int>(optics.psf)]},
                 {"wavelength_nm", optics.wavelength_nm},
                 {"psf_sigma_px", optics.psf_sigma_px},
                 {"psf_radius_px", optics.psf_radius_px},
                 {"vignetting", optics.vignetting == VignettingModel::kCos4 ? "cos4" : "none"},
                 {"transmittance", optics.transmittance},
                 {"defocus", optics.defocus},
                 {"from_scene", p.optics_from_scene}};
  if (p.sensor) {
    const SensorSettings& s = *p.sensor;
    j["sensor"] = {{"quantum_efficiency", s.quantum_efficiency},
                   {"full_well_e", s.full_well_e},
                   {"read_noise_e", s.read_noise_e},
                   {"dark_current_e_per_s", s.dark_current_e_per_s},
                   {"dsnu_e", s.dsnu_e},
                   {"prnu", s.prnu},
                   {"gain_dn_per_e", s.gain_dn_per_e},
                   {"black_level_dn", s.black_level_dn},
                   {"bit_depth", s.bit_depth},
                   {"output_bit_depth", s.output_bit_depth},
                   {"fixed_pattern_seed", s.fixed_pattern_seed},
                   {"saturated_pixels", p.sensor_stats.saturated_pixels},
                   {"adc_clipped_pixels", p.sensor_stats.adc_clipped_pixels}};
  } else {
    j["sensor"] = nullptr;
  }
  const MotionSettings& motion = p.motion;
  j["motion"] = {{"shutter_us", p.shutter_us},
                 {"time_samples", p.time_samples},
                 {"rolling_shutter_line_us", motion.rolling_shutter_line_us},
                 {"velocity_m_per_s", Vec3(motion.velocity_m_per_s)},
                 {"angular_velocity_deg_per_s", Vec3(motion.angular_velocity_deg_per_s)}};
  if (p.open_s) j["motion"]["open_s"] = *p.open_s;  // relative to mid-exposure
  if (p.close_s) j["motion"]["close_s"] = *p.close_s;
  return j;
}

// One marker of the label; `key` is its prefix ("markers[i].") in messages.
nlohmann::json MarkerToJson(const TruthMarker& marker, const std::string& file, const std::string& key) {
  nlohmann::json keypoints = nlohmann::json::array();
  for (const TruthKeypoint& point : marker.keypoints) {
    nlohmann::json k;
    k["name"] = point.name;
    k["marker_m"] = Vec3(point.marker_m);
    k["image_px"] = point.image_px ? Vec2(*point.image_px) : nlohmann::json(nullptr);
    k["in_image"] = point.in_image;
    keypoints.push_back(k);
  }
  nlohmann::json m = {{"family", marker.family},
                      {"id", marker.id},
                      {"size_m", marker.size_m},
                      {"cam_from_marker", PoseToJson(marker.cam_from_marker, file, key + "cam_from_marker")},
                      {"keypoints", keypoints},
                      {"visible_fraction", marker.visible_fraction}};
  if (marker.sheet_half_extent_m) m["sheet_half_extent_m"] = Vec2(*marker.sheet_half_extent_m);
  AddCodeBookKeys(marker, &m);
  const std::pair<const char*, const std::optional<TruthPose>*> optional_poses[] = {
      {"cam_from_marker_open", &marker.cam_from_marker_open},
      {"cam_from_marker_close", &marker.cam_from_marker_close},
      {"arm_cam_from_marker", &marker.arm_cam_from_marker}};
  for (const auto& [name, pose] : optional_poses) {
    if (*pose) m[name] = PoseToJson(**pose, file, key + name);
  }
  return m;
}

// The provenance sections (FrameRecord): written, never read back.
void AddRecordKeys(const FrameRecord& record, nlohmann::json* label) {
  nlohmann::json& out = *label;
  out["background"] = {{"reflectance", record.background.reflectance},
                       {"cam_from_plane", record.background.cam_from_plane
                                              ? RigidToJson(*record.background.cam_from_plane)
                                              : nlohmann::json(nullptr)}};
  out["render"] = {{"samples_per_pixel", record.render.samples_per_pixel},
                   {"edge_samples_per_pixel", record.render.edge_samples_per_pixel},
                   {"jitter", record.render.jitter},
                   {"paper_reflectance", record.render.paper_reflectance},
                   {"ink_reflectance", record.render.ink_reflectance},
                   {"grey_mapping", "ideal: round(radiance * full_scale)"}};
  out["scene_file"] = record.scene_file;
  if (record.arm) {
    const ArmRecord& arm = *record.arm;
    out["arm"] = {{"name", arm.name},
                  {"file", arm.file},
                  {"marker_index", arm.marker_index},
                  {"joints_deg", arm.joints_deg},
                  {"noise_seed", arm.noise_seed},
                  {"commanded", {{"cam_from_marker", RigidToJson(arm.cam_from_marker_commanded)}}},
                  {"actual", {{"cam_from_marker", RigidToJson(arm.cam_from_marker_actual)}}}};
  }
  if (!record.meshes.empty()) {
    nlohmann::json meshes = nlohmann::json::array();
    for (const MeshRecord& mesh : record.meshes) meshes.push_back({{"file", mesh.file}, {"meshes", mesh.meshes}});
    out["meshes"] = meshes;
    out["cam_from_world"] = RigidToJson(record.cam_from_world);
  }
  if (record.camera_model) out["camera_model"] = CameraModelToJson(*record.camera_model);
  if (record.camera_physics) out["camera_physics"] = CameraPhysicsToJson(*record.camera_physics);
}

// ---- reading -------------------------------------------------------------------------------

// The pose's matrix and translation as the file holds them, after RigidFromJson's checks.
TruthPose PoseAt(const JsonNode& node) {
  const nlohmann::json& j = node.json();
  RigidFromJson(j, node.file(), node.path());  // throws Error(file, key, ...) on a malformed pose
  TruthPose pose;
  for (int i = 0; i < 3; ++i) {
    for (int c = 0; c < 3; ++c) pose.rotation(i, c) = j.at("rotation")[i][c].get<double>();
    pose.translation_m[i] = j.at("translation_m")[i].get<double>();
  }
  return pose;
}

std::optional<TruthPose> OptionalPoseAt(const JsonNode& marker, const std::string& key) {
  if (!marker.Has(key)) return std::nullopt;
  return PoseAt(marker[key]);
}

}  // namespace

nlohmann::json FrameTruthToJson(const FrameTruth& truth) {
  nlohmann::json label;
  label["schema"] = "ringsim.frame/1";
  label["image"] = truth.image;
  label["seed"] = truth.seed;
  label["camera"] = CameraToJson(truth.camera);
  label["exposure_us"] = truth.exposure_us ? nlohmann::json(*truth.exposure_us) : nlohmann::json(nullptr);
  const std::string& file = truth.file.empty() ? truth.record.scene_file : truth.file;
  nlohmann::json markers = nlohmann::json::array();
  for (const TruthMarker& marker : truth.markers) {
    markers.push_back(MarkerToJson(marker, file, "markers[" + std::to_string(markers.size()) + "]."));
  }
  label["markers"] = markers;
  AddRecordKeys(truth.record, &label);
  if (!truth.experiment.empty()) {
    // Keys beyond the contract, so the dataset validates the same way later.
    label["experiment"] = truth.experiment;
    label["group"] = truth.group;
    nlohmann::json sweep = nlohmann::json::object();
    for (const auto& [key, value] : truth.sweep) {
      sweep[key] = key == "point" ? nlohmann::json(static_cast<int>(value)) : nlohmann::json(value);
    }
    label["sweep"] = sweep;
    if (!truth.lab_condition.empty()) label["lab_condition"] = truth.lab_condition;
  }
  if (truth.record.lab) label["lab"] = LabToJson(*truth.record.lab);
  if (truth.randomize.is_object()) label["randomize"] = truth.randomize;
  return label;
}

namespace {

// One entry of "markers", after the checks a scene's marker gets (size, pose, fraction).
TruthMarker MarkerFromJson(const JsonNode& m) {
  TruthMarker truth;
  truth.family = m["family"].String();
  truth.id = m["id"].Int();
  truth.size_m = m["size_m"].Number();
  if (!(truth.size_m > 0) || !std::isfinite(truth.size_m)) m["size_m"].Fail("must be a finite size > 0 (m)");
  truth.cam_from_marker = PoseAt(m["cam_from_marker"]);
  truth.cam_from_marker_open = OptionalPoseAt(m, "cam_from_marker_open");
  truth.cam_from_marker_close = OptionalPoseAt(m, "cam_from_marker_close");
  truth.arm_cam_from_marker = OptionalPoseAt(m, "arm_cam_from_marker");
  if (m.Has("visible_fraction")) {
    truth.visible_fraction = m["visible_fraction"].Number();
    if (!(truth.visible_fraction >= 0 && truth.visible_fraction <= 1)) {
      m["visible_fraction"].Fail("must be in [0, 1]");
    }
  }
  if (m.Has("variant")) truth.variant = m["variant"].String();
  if (m.Has("sheet_half_extent_m")) {
    const JsonNode half = m["sheet_half_extent_m"];
    const nlohmann::json& h = half.json();
    if (!h.is_array() || h.size() != 2 || !h[0].is_number() || !h[1].is_number() ||
        !(h[0].get<double>() > 0) || !(h[1].get<double>() > 0)) {
      half.Fail("expected [hx, hy], both > 0 (m)");
    }
    truth.sheet_half_extent_m = Eigen::Vector2d(h[0].get<double>(), h[1].get<double>());
  }
  if (m.Has("keypoints")) {
    const JsonNode keypoints = m["keypoints"];
    for (size_t k = 0; k < keypoints.ArraySize(); ++k) {
      const JsonNode point = keypoints[k];
      TruthKeypoint kp;
      kp.name = point["name"].String();
      kp.marker_m = point["marker_m"].Vector3();
      if (point.Has("image_px") && !point["image_px"].IsNull()) kp.image_px = point["image_px"].Vector2();
      if (point.Has("in_image") && point["in_image"].json().is_boolean()) {
        kp.in_image = point["in_image"].json().get<bool>();
      }
      truth.keypoints.push_back(kp);
    }
  }
  return truth;
}

}  // namespace

FrameTruth FrameTruthFromJson(const nlohmann::json& j, const std::string& file) {
  FrameTruth label;
  label.file = file;
  if (!j.is_object()) throw Error(file, "", "expected a JSON object");
  const JsonNode root(j, file);
  if (root["schema"].json() != "ringsim.frame/1") root["schema"].Fail("expected \"ringsim.frame/1\"");
  const JsonNode image = root["image"];
  if (!image.json().is_string()) image.Fail("expected a file name");
  label.image = image.String();
  if (!IsPathInsideFolder(label.image)) {
    image.Fail("must name a file inside the label's folder (relative, no \"..\"), got '" + label.image + "'");
  }
  // Any integer, as get<uint64_t> always read it (a negative seed wraps).
  if (root.Has("seed")) label.seed = static_cast<uint64_t>(root["seed"].Integer());
  label.camera = CameraFromJson(root["camera"].json(), file);
  if (root.Has("exposure_us") && !root["exposure_us"].IsNull()) {
    label.exposure_us = root["exposure_us"].Number();  // null: the ideal render
  }
  // Provenance keys beyond the contract: read when they hold text (older readers ignored them).
  if (j.contains("experiment") && j.at("experiment").is_string()) label.experiment = j.at("experiment").get<std::string>();
  if (j.contains("lab_condition") && j.at("lab_condition").is_string()) {
    label.lab_condition = j.at("lab_condition").get<std::string>();
  }
  if (j.contains("randomize") && j.at("randomize").is_object()) label.randomize = j.at("randomize");
  if (j.contains("group")) {
    const auto& g = j.at("group");
    label.group = g.is_string() ? g.get<std::string>() : g.dump();
  }
  if (root.Has("sweep")) {
    const JsonNode sweep = root["sweep"];
    if (!sweep.json().is_object()) sweep.Fail("expected an object of numbers");
    for (const std::string& key : sweep.Keys()) label.sweep[key] = sweep[key].Number();
  }
  const JsonNode markers = root["markers"];
  for (size_t i = 0; i < markers.ArraySize(); ++i) label.markers.push_back(MarkerFromJson(markers[i]));
  return label;
}

FrameTruth LoadFrameTruth(const std::string& path) {
  return FrameTruthFromJson(LoadJsonFile(path), path);
}

}  // namespace ringsim
