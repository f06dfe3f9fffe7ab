// Reading frame labels (DESIGN §5, schema ringsim.frame/1) and labelled datasets.
//
// The validator's view of ground truth: plain data, parsed once at the edge. Keys beyond the
// contract are optional and read when present:
//  - marker "arm_cam_from_marker": the pose the arm reports (commanded pose plus the arm's own
//    error model), so a detector can be scored the way a user with a real arm scores it;
//  - frame "group": a string naming the repeatability / relative-move group of the frame;
//  - frame "sweep": an object of sweep-axis values (distance_m, angle_deg, ...), numbers;
//  - marker "variant" (a string) and "sheet_half_extent_m" ([hx, hy], m).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/camera.h"
#include "core/rigid3d.h"

namespace ringsim {

struct TruthKeypoint {
  std::string name;
  Eigen::Vector3d marker_m = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector2d> image_px;  // nullopt when the point does not project
};

struct TruthMarker {
  std::string family;
  int id = 0;
  double size_m = 0;
  Rigid3d cam_from_marker;  // at mid-exposure
  std::vector<TruthKeypoint> keypoints;
  double visible_fraction = 1.0;
  std::optional<Rigid3d> arm_cam_from_marker;  // arm-reported pose, when the label has one
  // The code book ("variant": AprilTag family, ArUco dictionary, checkerboard "7x6"; "" for the
  // ring or when the label predates the key) and the printed sheet's half extents, m.
  std::string variant;
  std::optional<Eigen::Vector2d> sheet_half_extent_m;
};

struct FrameLabel {
  std::string file;   // the label's path (for messages)
  std::string image;  // image file name, relative to the label's folder
  uint64_t seed = 0;
  CameraIntrinsics camera;
  double exposure_us = 0;
  std::vector<TruthMarker> markers;
  std::string group;                      // "" when absent
  std::map<std::string, double> sweep;  // sweep-axis values, when present
};

// Throws Error(file, key, ...) on a missing or malformed key of the contract.
FrameLabel FrameLabelFromJson(const nlohmann::json& j, const std::string& file);
FrameLabel LoadFrameLabel(const std::string& path);

// The label files of a dataset folder (NNNNNN.json, schema ringsim.frame/1), sorted by name.
// Throws Error(dir, "", ...) when the folder is missing or holds no label.
std::vector<std::string> ListFrameLabels(const std::string& dir);

// The projection of a truth marker's origin, or of the mean of its keypoints' image_px when
// the origin does not project; nullopt when neither exists.
std::optional<Eigen::Vector2d> TruthCenterPx(const TruthMarker& marker,
                                             const CameraIntrinsics& camera);

}  // namespace ringsim
