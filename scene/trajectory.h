// Trajectories: named marker targets cam_from_marker, in groups, for experiments to render
// one after another (configs/trajectories/*.yaml).
//
// The paper's moves (Yu et al. 2021, §5.5-5.7) are generators; every pose is a target in
// the camera frame (OpenCV axes: x right, y down, z forward), so "along the camera X axis"
// means the marker centre moves along camera x and "about the camera X axis" means the
// marker turns about an axis parallel to camera x through its own centre:
//   translate:      t = t_start + offset * e_axis                  (offsets in mm)
//   rotate:         R = AngleAxis(angle, e_axis) * R_start, t = t_start
//   distance:       t = (x_start, y_start, z) for z in a range (m); mount arm or rail
//   repeatability:  one group per (distance, tilt): t = (x, y, z), R = AngleAxis(tilt,
//                   e_tilt_axis) * R_start, `frames` images each
//   halton:         count points of the 6-D Halton sequence (bases 2, 3, 5, 7, 11, 13)
//                   mapped onto ranges of x, y, z (m, absolute) and rx, ry, rz (deg, turns
//                   about the camera axes, applied to R_start as Rz * Ry * Rx * R_start)
// Groups: the validator measures relative poses against the first pose of a group (paper
// §5.6: "We capture the first frame as the initial pose of each group").
#pragma once

#include <string>
#include <vector>

#include "core/config.h"
#include "core/rigid3d.h"
#include "scene/arm.h"

namespace ringsim {

struct TrajectoryPose {
  std::string name;      // "<group>/<value>", e.g. "x_2m/-200mm"; unique in the trajectory
  std::string group;     // the group's name
  int group_id = 0;      // 0, 1, ... in file order
  int index_in_group = 0;
  Rigid3d cam_from_marker;    // the target
  Mount mount = Mount::kArm;  // how the arm brings the marker there
  int frames = 1;             // images to take at this pose, >= 1
};

struct Trajectory {
  std::string name;
  std::string source_file;
  std::vector<TrajectoryPose> poses;
  int num_groups = 0;
};

// Loads configs/trajectories/*.yaml. Throws Error("file:key: ...") on unknown keys, bad
// ranges (step <= 0, to < from, a range that the step does not divide), duplicate names.
Trajectory LoadTrajectoryFile(const std::string& path);
Trajectory ParseTrajectory(const ConfigNode& root);

// from, from + step, ..., to; (to - from) / step must be a whole number (to 1e-6 of a
// step). Throws node.MakeError(key, ...) otherwise. `key` names the range in messages.
std::vector<double> SteppedRange(double from, double to, double step, const ConfigNode& node,
                                 const std::string& key);

// The generators, on typed values (units: metres, radians; axis 0, 1, 2 = camera x, y, z).
std::vector<Rigid3d> TranslateAlongCameraAxis(const Rigid3d& cam_from_marker_start, int axis,
                                              const std::vector<double>& offsets_m);
std::vector<Rigid3d> RotateAboutCameraAxis(const Rigid3d& cam_from_marker_start, int axis,
                                           const std::vector<double>& angles_rad);

struct HaltonPoseRanges {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();  // camera-frame translation box
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_rad = Eigen::Vector3d::Zero();  // rx, ry, rz turn ranges
  Eigen::Vector3d max_rad = Eigen::Vector3d::Zero();
};
// Halton points first_index, first_index + 1, ... (first_index >= 1 skips the origin).
std::vector<Rigid3d> HaltonPoses(const Rigid3d& cam_from_marker_start,
                                 const HaltonPoseRanges& ranges, int count, int first_index);

}  // namespace ringsim
