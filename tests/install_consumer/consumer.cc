// Renders a ring marker, detects it and checks the pose against the truth, through the
// installed headers and libraries only. Exits 0 when every keypoint lies within
// kKeypointTolPx of its exact projection; prints what it measured either way.
#include <cmath>
#include <cstdio>

#include "core/camera.h"
#include "core/rigid3d.h"
#include "detector/detector.h"
#include "render/frame_job.h"
#include "scene/marker_model.h"
#include "scene/scene.h"
#include "validate/metrics.h"

int main() {
  // Loose on purpose: this checks that the libraries link and run, not the detector's
  // accuracy (tests/ring_render_test.cc does that).
  constexpr double kKeypointTolPx = 0.1;
  constexpr double kPi = 3.14159265358979323846;
  ringsim::Scene scene;
  scene.source_file = "consumer";
  scene.camera.width = 640;
  scene.camera.height = 480;
  scene.camera.fx = scene.camera.fy = 2000;
  scene.camera.cx = 319.5;
  scene.camera.cy = 239.5;
  ringsim::MarkerInstance marker;
  marker.model = ringsim::CreateMarkerModel(ringsim::MarkerSpec{}, "consumer");
  marker.cam_from_marker = ringsim::Rigid3d::FromRvecTvec({kPi, 0, 0}, {0.01, -0.02, 1.0});
  scene.markers.push_back(marker);
  const ringsim::FrameInMemory frame =
      ringsim::RenderFrameToMemory(scene, 0, /*frame_seed=*/1, ringsim::FrameJobOptions{});
  auto detector = ringsim::CreateDetector({"ring", marker.model->size_m(), "default", {}});
  const auto detections = detector->Detect(ringsim::GreyU8(frame), scene.camera);
  if (detections.size() != 1 || !detections[0].cam_from_marker) {
    std::printf("consumer: expected one posed ring, got %zu detections\n", detections.size());
    return 1;
  }
  double worst_px = 0;
  for (const auto& truth : marker.model->Keypoints()) {
    const auto truth_px = scene.camera.Project(marker.cam_from_marker * truth.marker_m);
    for (const auto& k : detections[0].keypoints) {
      if (k.name == truth.name && truth_px) worst_px = std::max(worst_px, (k.image_px - *truth_px).norm());
    }
  }
  const ringsim::PoseError error =
      ringsim::ComputePoseError(*detections[0].cam_from_marker, marker.cam_from_marker);
  std::printf("consumer: worst keypoint error %.4f px, translation error %.3f mm\n", worst_px,
              error.translation_norm_mm);
  return worst_px <= kKeypointTolPx ? 0 : 1;
}
