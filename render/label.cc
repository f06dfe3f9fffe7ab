#include "render/label.h"

#include <cmath>
#include <cstdio>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/json_io.h"
#include "render/embree_scene.h"

namespace ringsim {

std::vector<double> VisibleFractions(const Scene& scene, int grid) {
  RINGSIM_CHECK_GT(grid, 0);
  std::vector<double> fractions(scene.markers.size(), 0.0);
  if (scene.markers.empty()) return fractions;
  const int64_t per_marker = kVisibleFractionRays / static_cast<int64_t>(scene.markers.size());
  while (grid > 8 && static_cast<int64_t>(grid) * grid > per_marker) --grid;
  const EmbreeScene embree(scene);
  const CameraIntrinsics& camera = scene.camera;
  const double valid_radius = camera.ValidRadius();
  for (size_t m = 0; m < scene.markers.size(); ++m) {
    const MarkerInstance& marker = scene.markers[m];
    const MarkerPlane& plane = embree.planes()[m];
    const Eigen::Vector2d h = plane.half_extent_m;
    int visible = 0;
    for (int j = 0; j < grid; ++j) {
      for (int i = 0; i < grid; ++i) {
        const Eigen::Vector3d p_marker(-h.x() + (i + 0.5) * 2 * h.x() / grid,
                                       -h.y() + (j + 0.5) * 2 * h.y() / grid, 0.0);
        const Eigen::Vector3d p_cam = marker.cam_from_marker * p_marker;
        if (!(plane.normal_cam.dot(p_cam) < 0)) continue;  // seen from behind
        const auto pixel = camera.Project(p_cam, valid_radius);
        if (!pixel || pixel->x() < -0.5 || pixel->y() < -0.5 || pixel->x() >= camera.width - 0.5 ||
            pixel->y() >= camera.height - 0.5) {
          continue;
        }
        const auto hit = embree.FirstMarkerHit(Eigen::Vector3d::Zero(), p_cam.normalized());
        if (!hit || hit->marker_index != static_cast<int>(m)) continue;
        ++visible;
      }
    }
    fractions[m] = static_cast<double>(visible) / (static_cast<double>(grid) * grid);
  }
  return fractions;
}

namespace {

// The marker's code book under the scene file's own key, so that a label alone rebuilds the
// marker (CreateMarkerModel of {family, id, size_mm, <key>}); "variant" holds it as text.
void AddCodeBookKeys(const MarkerModel& model, nlohmann::json* marker) {
  const std::string variant = model.variant();
  (*marker)["variant"] = variant;
  if (model.family() == "apriltag") (*marker)["tag_family"] = variant;
  if (model.family() == "aruco") (*marker)["dictionary"] = variant;
  if (model.family() == "checkerboard") {
    int squares_x = 0, squares_y = 0;
    // variant() is "<squares_x>x<squares_y>" (scene/marker_model.h).
    if (std::sscanf(variant.c_str(), "%dx%d", &squares_x, &squares_y) == 2) {
      (*marker)["squares"] = {squares_x, squares_y};
    }
  }
}

}  // namespace

nlohmann::json MakeFrameLabel(const Scene& scene, const FrameLabelInfo& info) {
  RINGSIM_CHECK_EQ(info.visible_fraction.size(), scene.markers.size());
  const CameraIntrinsics& camera = scene.camera;
  const double valid_radius = camera.ValidRadius();
  nlohmann::json label;
  label["schema"] = "ringsim.frame/1";
  label["image"] = info.image;
  label["seed"] = info.seed;
  label["camera"] = CameraToJson(camera);
  label["exposure_us"] = info.exposure_us ? nlohmann::json(*info.exposure_us) : nlohmann::json(nullptr);
  nlohmann::json markers = nlohmann::json::array();
  for (size_t m = 0; m < scene.markers.size(); ++m) {
    const MarkerInstance& marker = scene.markers[m];
    nlohmann::json keypoints = nlohmann::json::array();
    for (const NamedPoint3d& point : marker.model->Keypoints()) {
      const Eigen::Vector3d p_cam = marker.cam_from_marker * point.marker_m;
      const auto pixel = camera.Project(p_cam, valid_radius);
      nlohmann::json k;
      k["name"] = point.name;
      k["marker_m"] = {point.marker_m.x(), point.marker_m.y(), point.marker_m.z()};
      if (pixel) {
        k["image_px"] = {pixel->x(), pixel->y()};
        k["in_image"] = pixel->x() >= -0.5 && pixel->y() >= -0.5 &&
                        pixel->x() < camera.width - 0.5 && pixel->y() < camera.height - 0.5;
      } else {
        k["image_px"] = nullptr;
        k["in_image"] = false;
      }
      keypoints.push_back(k);
    }
    const Eigen::Vector2d h = marker.model->HalfExtent_m();
    markers.push_back({{"family", marker.model->family()},
                       {"id", marker.model->id()},
                       {"size_m", marker.model->size_m()},
                       {"cam_from_marker", RigidToJson(marker.cam_from_marker)},
                       {"keypoints", keypoints},
                       {"visible_fraction", info.visible_fraction[m]},
                       {"sheet_half_extent_m", {h.x(), h.y()}}});
    AddCodeBookKeys(*marker.model, &markers.back());
  }
  label["markers"] = markers;
  nlohmann::json background = {{"reflectance", scene.background.reflectance}};
  background["cam_from_plane"] = scene.background.cam_from_plane
                                     ? RigidToJson(*scene.background.cam_from_plane)
                                     : nlohmann::json(nullptr);
  label["background"] = background;
  label["render"] = {{"samples_per_pixel", info.render.samples_per_pixel},
                     {"edge_samples_per_pixel", info.render.edge_samples_per_pixel},
                     {"jitter", info.render.jitter},
                     {"paper_reflectance", info.render.paper_reflectance},
                     {"ink_reflectance", info.render.ink_reflectance},
                     {"grey_mapping", "ideal: round(radiance * full_scale)"}};
  label["scene_file"] = scene.source_file;
  if (scene.arm) {
    const ArmState& arm = *scene.arm;
    std::vector<double> joints_deg;
    for (const double q : arm.joints_rad) joints_deg.push_back(q * 180.0 / M_PI);
    label["arm"] = {{"name", arm.arm_name},
                    {"file", arm.arm_file},
                    {"marker_index", arm.marker_index},
                    {"joints_deg", joints_deg},
                    {"noise_seed", arm.noise_seed},
                    {"commanded", {{"cam_from_marker", RigidToJson(arm.cam_from_marker_commanded)}}},
                    {"actual", {{"cam_from_marker", RigidToJson(arm.cam_from_marker_actual)}}}};
    // The pose the arm reports, where the validator looks for it (validate/frame_label.h).
    if (arm.marker_index >= 0 && static_cast<size_t>(arm.marker_index) < label["markers"].size()) {
      label["markers"][static_cast<size_t>(arm.marker_index)]["arm_cam_from_marker"] =
          RigidToJson(arm.cam_from_marker_commanded);
    }
  }
  if (!scene.meshes.empty()) {
    nlohmann::json meshes = nlohmann::json::array();
    for (const auto& gltf : scene.meshes) {
      meshes.push_back({{"file", gltf->source_file}, {"meshes", gltf->meshes.size()}});
    }
    label["meshes"] = meshes;
    label["cam_from_world"] = RigidToJson(scene.cam_from_world);
  }
  return label;
}

}  // namespace ringsim
