// A fronto-parallel marker seen by a crop of the paper's camera (25 mm lens, 5.5 um pixels):
// the render tests' small scenes. A crop is the same intrinsics with the principal point
// moved, exact for the projection.
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/config.h"
#include "core/rigid3d.h"
#include "scene/scene.h"

namespace ringsim::testing {

// Marker `family` (id 0, `size_mm`) at depth z_m, facing the camera (rvec (pi, 0, 0)); a w x h
// camera centred on marker-plane point `look_at_m` (x right, y up). No background, no physics:
// the caller adds what its test needs. `source` names the scene in errors.
inline Scene FacingMarkerCropScene(const std::string& family, double size_mm, double z_m, int w,
                                   int h, const Eigen::Vector2d& look_at_m, const std::string& source) {
  constexpr double kPi = 3.14159265358979323846;
  Scene scene;
  scene.source_file = source;
  scene.camera.width = w;
  scene.camera.height = h;
  scene.camera.fx = scene.camera.fy = 25.0 / 5.5e-3;
  // Marker frame point look_at (x right, y up) -> camera (x, -y, z) with rvec (pi, 0, 0).
  scene.camera.cx = (w - 1) / 2.0 - scene.camera.fx * look_at_m.x() / z_m;
  scene.camera.cy = (h - 1) / 2.0 + scene.camera.fy * look_at_m.y() / z_m;
  const ConfigNode node = ConfigNode::FromString(
      "{family: " + family + ", id: 0, size_mm: " + std::to_string(size_mm) + "}", source);
  MarkerInstance m;
  m.model = CreateMarkerModel(node, {});
  m.cam_from_marker = Rigid3d::FromRvecTvec({kPi, 0, 0}, {0, 0, z_m});
  scene.markers.push_back(m);
  return scene;
}

}  // namespace ringsim::testing
