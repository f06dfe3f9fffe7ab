// Reading labelled datasets (DESIGN §5, schema ringsim.frame/1). The truth itself is the
// typed FrameTruth of render/frame_truth.h (read with LoadFrameTruth, the file edge).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "render/frame_truth.h"

namespace ringsim {

// The label files of a dataset folder (NNNNNN.json, schema ringsim.frame/1), sorted by name.
// Throws Error(dir, "", ...) when the folder is missing or holds no label.
std::vector<std::string> ListFrameLabels(const std::string& dir);

// The projection of a truth marker's origin, or of the mean of its keypoints' image_px when
// the origin does not project; nullopt when neither exists.
std::optional<Eigen::Vector2d> TruthCentrePx(const TruthMarker& marker,
                                             const CameraIntrinsics& camera);

}  // namespace ringsim
