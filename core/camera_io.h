// Reading and writing cameras.
//
// Accepted camera files (LoadCameraFile):
//  - a ringsim camera preset (configs/cameras/*.yaml) with a `camera:` section;
//  - the YAML that OpenCV's calibration writes (cv::FileStorage: image_width, image_height,
//    camera_matrix, distortion_coefficients, as !!opencv-matrix);
//  - a ROS camera_info YAML (image_width, image_height, camera_matrix.data, ...);
//  - a ringsim frame label (.json, schema ringsim.frame/1), whose "camera" object is used.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/camera.h"
#include "core/config.h"

namespace ringsim {

// A scene's `camera:` section: explicit intrinsics, or {preset: NAME} resolved in
// `presets_dir` (NAME.yaml). Throws Error on bad values or unknown keys.
CameraIntrinsics ParseCameraSection(const ConfigNode& node, const std::string& presets_dir);

// Any of the formats above, by content.
CameraIntrinsics LoadCameraFile(const std::string& path);

nlohmann::json CameraToJson(const CameraIntrinsics& camera);
// Throws Error(file, "camera.<key>", ...) on missing or bad keys.
CameraIntrinsics CameraFromJson(const nlohmann::json& j, const std::string& file);

}  // namespace ringsim
