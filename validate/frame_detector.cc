#include "validate/frame_detector.h"

#include <utility>

#include "core/error.h"
#include "detector/pose.h"

namespace ringsim {

BuiltInFrameDetector::BuiltInFrameDetector(std::string name, std::string preset,
                                           std::optional<ConfigNode> options)
    : name_(std::move(name)), preset_(std::move(preset)), options_(std::move(options)) {}

std::vector<MarkerDetection> BuiltInFrameDetector::Detect(const FrameInput& input) {
  RINGSIM_CHECK(input.image != nullptr && input.camera != nullptr);
  // The size is part of the request (the ring and the tags pose with it), so each size told
  // has its own detector.
  auto it = by_size_.find(input.size_m);
  if (it == by_size_.end()) {
    DetectorRequest request;
    request.name = name_;
    request.preset = preset_;
    request.size_m = input.size_m;
    request.options = options_;
    it = by_size_.emplace(input.size_m, CreateDetector(request)).first;
  }
  last_ = it->second.get();
  return last_->Detect(*input.image, *input.camera);
}

int PoseFromKeypoints(const FrameTruth& label, const CameraIntrinsics& camera,
                      std::vector<MarkerDetection>* detections) {
  int posed = 0;
  for (MarkerDetection& d : *detections) {
    if (d.cam_from_marker || d.keypoints.size() < 4) continue;
    const TruthMarker* marker = nullptr;
    for (const TruthMarker& m : label.markers) {
      if (m.family == d.family && m.id == d.id) {
        marker = &m;
        break;
      }
    }
    if (marker == nullptr) continue;  // a false positive or a wrong id: no printed geometry
    std::vector<Eigen::Vector2d> image_px;
    std::vector<Eigen::Vector3d> marker_m;
    for (const DetectedKeypoint& k : d.keypoints) {
      for (const TruthKeypoint& t : marker->keypoints) {
        if (t.name == k.name) {
          image_px.push_back(k.image_px);
          marker_m.push_back(t.marker_m);
          break;
        }
      }
    }
    if (image_px.size() < 4) continue;
    if (SetDetectionPose(image_px, marker_m, camera, PoseOptions(), &d)) ++posed;
  }
  return posed;
}

}  // namespace ringsim
