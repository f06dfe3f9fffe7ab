#include "render/label.h"

#include <cmath>

#include "core/error.h"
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

FrameTruth MakeFrameTruth(const Scene& scene, const FrameLabelInfo& info) {
  RINGSIM_CHECK_EQ(info.visible_fraction.size(), scene.markers.size());
  const CameraIntrinsics& camera = scene.camera;
  const double valid_radius = camera.ValidRadius();
  FrameTruth truth;
  truth.image = info.image;
  truth.seed = info.seed;
  truth.camera = camera;
  truth.exposure_us = info.exposure_us;
  for (size_t m = 0; m < scene.markers.size(); ++m) {
    const MarkerInstance& marker = scene.markers[m];
    TruthMarker t;
    t.family = marker.model->family();
    t.id = marker.model->id();
    t.size_m = marker.model->size_m();
    t.cam_from_marker = marker.cam_from_marker;
    for (const NamedPoint3d& point : marker.model->Keypoints()) {
      TruthKeypoint k;
      k.name = point.name;
      k.marker_m = point.marker_m;
      k.image_px = camera.Project(marker.cam_from_marker * point.marker_m, valid_radius);
      k.in_image = k.image_px && k.image_px->x() >= -0.5 && k.image_px->y() >= -0.5 &&
                   k.image_px->x() < camera.width - 0.5 && k.image_px->y() < camera.height - 0.5;
      t.keypoints.push_back(k);
    }
    t.visible_fraction = info.visible_fraction[m];
    t.variant = marker.model->variant();
    t.sheet_half_extent_m = marker.model->HalfExtent_m();
    truth.markers.push_back(std::move(t));
  }
  FrameRecord& record = truth.record;
  record.render = info.render;
  record.background = scene.background;
  record.scene_file = scene.source_file;
  if (scene.arm) {
    const ArmState& arm = *scene.arm;
    ArmRecord a;
    a.name = arm.arm_name;
    a.file = arm.arm_file;
    a.marker_index = arm.marker_index;
    for (const double q : arm.joints_rad) a.joints_deg.push_back(q * 180.0 / M_PI);
    a.noise_seed = arm.noise_seed;
    a.cam_from_marker_commanded = arm.cam_from_marker_commanded;
    a.cam_from_marker_actual = arm.cam_from_marker_actual;
    record.arm = a;
    // The pose the arm reports, where the validator looks for it.
    if (arm.marker_index >= 0 && static_cast<size_t>(arm.marker_index) < truth.markers.size()) {
      truth.markers[static_cast<size_t>(arm.marker_index)].arm_cam_from_marker = arm.cam_from_marker_commanded;
    }
  }
  for (const auto& gltf : scene.meshes) record.meshes.push_back({gltf->source_file, gltf->meshes.size()});
  record.cam_from_world = scene.cam_from_world;
  return truth;
}

nlohmann::json MakeFrameLabel(const Scene& scene, const FrameLabelInfo& info) {
  return FrameTruthToJson(MakeFrameTruth(scene, info));
}

}  // namespace ringsim
