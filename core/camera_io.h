// Reading and writing cameras.
//
// Accepted camera files (LoadCameraFile):
//  - a ringsim camera preset (configs/cameras/*.yaml) with a `camera:` section;
//  - the YAML that OpenCV's calibration writes (cv::FileStorage: image_width, image_height,
//    camera_matrix, distortion_coefficients, as !!opencv-matrix);
//  - a ROS 1 camera_info YAML (camera_calibration_parsers: image_width, image_height,
//    camera_matrix.data, distortion_model, distortion_coefficients.data, ...);
//  - a ROS 2 sensor_msgs/msg/CameraInfo as YAML (`ros2 topic echo --once`: width, height,
//    distortion_model, d, k, r, p, binning_x/y, roi); k and d describe the raw image, p the
//    rectified one and is only checked (12 numbers); binning above 1 or a partial roi is
//    refused rather than rescaled;
//  - a ringsim frame label (.json, schema ringsim.frame/1), whose "camera" object is used.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/camera.h"
#include "core/config.h"

namespace ringsim {

// A scene's `camera:` section: explicit intrinsics, or {preset: NAME | PATH} (see
// ResolveCameraPreset). Throws Error on bad values or unknown keys.
CameraIntrinsics ParseCameraSection(const ConfigNode& node, const std::string& presets_dir);

// The file of a camera preset named in `referring_file` (a scene, an experiment; "" or a
// name in <...> for the command line or Python, whose paths are relative to the working
// folder). A bare name (no '/', no .yaml/.yml ending) is `presets_dir`/NAME.yaml; anything
// else is a path, relative to the folder of `referring_file`. Does not check that it exists.
std::string ResolveCameraPreset(const std::string& name_or_path, const std::string& presets_dir,
                                const std::string& referring_file);

// The data folder of an installed ringsim (PREFIX/share/ringsim, which holds configs/ with
// cameras/, detectors/, experiments/, scenes/, ... and assets/): $RINGSIM_DATA_DIR when set,
// else the folder SetInstalledDataDir gave (the Python package gives its own), else
// share/ringsim beside the running executable's bin/ when it exists; "" when there is none.
// A preset name not found in a scene's own presets folder is looked up in its configs/cameras.
std::string InstalledDataDir();
void SetInstalledDataDir(const std::string& dir);

// Any of the formats above, by content.
CameraIntrinsics LoadCameraFile(const std::string& path);

nlohmann::json CameraToJson(const CameraIntrinsics& camera);
// Throws Error(file, "camera.<key>", ...) on missing or bad keys.
CameraIntrinsics CameraFromJson(const nlohmann::json& j, const std::string& file);

}  // namespace ringsim
