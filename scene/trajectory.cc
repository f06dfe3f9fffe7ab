#include "scene/trajectory.h"

#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "core/error.h"
#include "scene/halton.h"

namespace ringsim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// The facing pose of DESIGN §6: marker z back at the camera, 2 m ahead.
const char* const kCommonKeys[] = {"type", "name", "start", "frames", "mount"};

std::vector<std::string> KeysWith(std::initializer_list<const char*> extra) {
  std::vector<std::string> keys(std::begin(kCommonKeys), std::end(kCommonKeys));
  for (const char* k : extra) keys.emplace_back(k);
  return keys;
}

int AxisIndex(const ConfigNode& node, const std::string& key) {
  const std::string axis = node.Choice(key, {"x", "y", "z"});
  return axis == "x" ? 0 : axis == "y" ? 1 : 2;
}

// "+050mm", "-1.5deg", "2.10m": a short, sortable-looking label of a value.
std::string Label(double value, const char* unit, int decimals, bool sign) {
  std::ostringstream out;
  if (std::abs(value) < 0.5 * std::pow(10.0, -decimals)) value = 0.0;  // no "-0"
  if (sign) out << std::showpos;
  out << std::fixed << std::setprecision(decimals) << value << unit;
  return out.str();
}

Eigen::Matrix3d AxisRotation(int axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

struct GroupContext {
  const ConfigNode& node;
  std::string name;
  Rigid3d start;
  Mount mount;
  int frames;
};

}  // namespace

std::vector<double> SteppedRange(double from, double to, double step, const ConfigNode& node,
                                 const std::string& key) {
  if (!(step > 0)) throw node.MakeError(key, "step must be > 0");
  if (!(to >= from)) throw node.MakeError(key, "the range ends before it starts");
  const double steps = (to - from) / step;
  const double whole = std::round(steps);
  if (std::abs(steps - whole) > 1e-6) {
    std::ostringstream what;
    what << "the step " << step << " does not divide the range " << from << " .. " << to;
    throw node.MakeError(key, what.str());
  }
  if (whole > 100000) throw node.MakeError(key, "more than 100000 steps");
  std::vector<double> values;
  for (int k = 0; k <= static_cast<int>(whole); ++k) values.push_back(from + k * step);
  values.back() = to;  // exact end point, whatever the rounding of k * step
  return values;
}

std::vector<Rigid3d> TranslateAlongCameraAxis(const Rigid3d& cam_from_marker_start, int axis,
                                              const std::vector<double>& offsets_m) {
  std::vector<Rigid3d> poses;
  for (double offset : offsets_m) {
    Rigid3d pose = cam_from_marker_start;
    pose.translation += offset * Eigen::Vector3d::Unit(axis);
    poses.push_back(pose);
  }
  return poses;
}

std::vector<Rigid3d> RotateAboutCameraAxis(const Rigid3d& cam_from_marker_start, int axis,
                                           const std::vector<double>& angles_rad) {
  std::vector<Rigid3d> poses;
  for (double angle : angles_rad) {
    poses.emplace_back(AxisRotation(axis, angle) * cam_from_marker_start.RotationMatrix(),
                       cam_from_marker_start.translation);
  }
  return poses;
}

std::vector<Rigid3d> HaltonPoses(const Rigid3d& cam_from_marker_start,
                                 const HaltonPoseRanges& ranges, int count, int first_index) {
  RINGSIM_CHECK_GE(count, 0);
  RINGSIM_CHECK_GE(first_index, 0);
  std::vector<Rigid3d> poses;
  for (int i = 0; i < count; ++i) {
    const std::vector<double> u = HaltonPoint(static_cast<uint64_t>(first_index + i), 6);
    Eigen::Vector3d t, r;
    for (int k = 0; k < 3; ++k) {
      t[k] = ranges.min_m[k] + u[k] * (ranges.max_m[k] - ranges.min_m[k]);
      r[k] = ranges.min_rad[k] + u[3 + k] * (ranges.max_rad[k] - ranges.min_rad[k]);
    }
    const Eigen::Matrix3d turn = AxisRotation(2, r[2]) * AxisRotation(1, r[1]) * AxisRotation(0, r[0]);
    poses.emplace_back(turn * cam_from_marker_start.RotationMatrix(), t);
  }
  return poses;
}

namespace {

// Collects the groups' poses into the trajectory, numbering the groups and refusing a name
// given twice.
class TrajectoryBuilder {
 public:
  explicit TrajectoryBuilder(Trajectory* trajectory) : trajectory_(trajectory) {}

  // Appends one group of poses; `labels` name each pose within it.
  void AddGroup(const GroupContext& g, const std::vector<Rigid3d>& poses, const std::vector<std::string>& labels,
                const std::string& name) {
    RINGSIM_CHECK_EQ(poses.size(), labels.size());
    if (!group_names_.insert(name).second) {
      throw g.node.MakeError("name", "duplicate group name '" + name + "'");
    }
    for (size_t i = 0; i < poses.size(); ++i) {
      TrajectoryPose pose;
      pose.group = name;
      pose.name = name + "/" + labels[i];
      pose.group_id = trajectory_->num_groups;
      pose.index_in_group = static_cast<int>(i);
      pose.cam_from_marker = poses[i];
      pose.mount = g.mount;
      pose.frames = g.frames;
      trajectory_->poses.push_back(pose);
    }
    ++trajectory_->num_groups;
  }

 private:
  Trajectory* trajectory_;
  std::set<std::string> group_names_;
};

// What every group type has: its name (default type_index), start pose, mount and frames.
GroupContext ReadGroupContext(const ConfigNode& node, const std::string& type, size_t index) {
  const std::string name = node.String("name", type + "_" + std::to_string(index));
  const Rigid3d start =
      node.Has("start") ? ReadPoseConfig(node.Child("start"))
                        : Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0, 0, 2.0));
  const Mount mount =
      node.Choice("mount", {"arm", "rail"}, std::string("arm")) == "rail" ? Mount::kRail : Mount::kArm;
  return GroupContext{node, name, start, mount, node.Integer("frames", 1, 1, 100000)};
}

void AddTranslateGroup(const GroupContext& g, TrajectoryBuilder* out) {
  const ConfigNode& node = g.node;
  node.CheckKeys(KeysWith({"axis", "from_mm", "to_mm", "step_mm"}));
  const int axis = AxisIndex(node, "axis");
  std::vector<double> offsets_m =
      SteppedRange(node.Number("from_mm"), node.Number("to_mm"), node.Number("step_mm"), node, "step_mm");
  std::vector<std::string> labels;
  for (double& v : offsets_m) {
    labels.push_back(Label(v, "mm", 0, true));
    v *= 1e-3;
  }
  out->AddGroup(g, TranslateAlongCameraAxis(g.start, axis, offsets_m), labels, g.name);
}

void AddRotateGroup(const GroupContext& g, TrajectoryBuilder* out) {
  const ConfigNode& node = g.node;
  node.CheckKeys(KeysWith({"axis", "from_deg", "to_deg", "step_deg"}));
  const int axis = AxisIndex(node, "axis");
  std::vector<double> angles = SteppedRange(node.Number("from_deg", std::nullopt, -360, 360),
                                            node.Number("to_deg", std::nullopt, -360, 360),
                                            node.Number("step_deg"), node, "step_deg");
  std::vector<std::string> labels;
  for (double& v : angles) {
    labels.push_back(Label(v, "deg", 0, true));
    v *= kDegToRad;
  }
  out->AddGroup(g, RotateAboutCameraAxis(g.start, axis, angles), labels, g.name);
}

// The distances from_m .. to_m of a distance or repeatability group.
std::vector<double> GroupDistances(const ConfigNode& node) {
  return SteppedRange(node.Number("from_m", std::nullopt, 0, 1e4, true),
                      node.Number("to_m", std::nullopt, 0, 1e4, true), node.Number("step_m"), node, "step_m");
}

void AddDistanceGroup(const GroupContext& g, TrajectoryBuilder* out) {
  const ConfigNode& node = g.node;
  node.CheckKeys(KeysWith({"from_m", "to_m", "step_m", "grouping"}));
  const std::vector<double> z = GroupDistances(node);
  const bool per_pose = node.Choice("grouping", {"sweep", "pose"}, std::string("sweep")) == "pose";
  std::vector<Rigid3d> poses;
  std::vector<std::string> labels;
  for (double v : z) {
    Rigid3d pose = g.start;
    pose.translation.z() = v;
    poses.push_back(pose);
    labels.push_back(Label(v, "m", 2, false));
  }
  if (per_pose) {
    for (size_t i = 0; i < poses.size(); ++i) out->AddGroup(g, {poses[i]}, {"0"}, g.name + "_" + labels[i]);
  } else {
    out->AddGroup(g, poses, labels, g.name);
  }
}

void AddRepeatabilityGroups(const GroupContext& g, TrajectoryBuilder* out) {
  const ConfigNode& node = g.node;
  node.CheckKeys(KeysWith({"from_m", "to_m", "step_m", "tilts_deg", "tilt_axis"}));
  const std::vector<double> z = GroupDistances(node);
  const std::vector<double> tilts_deg = node.Numbers("tilts_deg", -1, std::vector<double>{0});
  if (tilts_deg.empty()) throw node.MakeError("tilts_deg", "empty list");
  const int tilt_axis = node.Has("tilt_axis") ? AxisIndex(node, "tilt_axis") : 1;
  for (double tilt : tilts_deg) {
    if (!(std::abs(tilt) < 90)) throw node.MakeError("tilts_deg", "tilts must be within +-90 deg");
    for (double v : z) {
      Rigid3d pose(AxisRotation(tilt_axis, tilt * kDegToRad) * g.start.RotationMatrix(),
                   Eigen::Vector3d(g.start.translation.x(), g.start.translation.y(), v));
      out->AddGroup(g, {pose}, {"0"}, g.name + "_" + Label(v, "m", 1, false) + "_" + Label(tilt, "deg", 0, false));
    }
  }
}

// The [min, max] ranges of a halton group's position (default: the start's) and turn.
HaltonPoseRanges ReadHaltonRanges(const ConfigNode& node, const Rigid3d& start) {
  HaltonPoseRanges ranges;
  const char* const t_keys[] = {"x_m", "y_m", "z_m"};
  const char* const r_keys[] = {"rx_deg", "ry_deg", "rz_deg"};
  for (int k = 0; k < 3; ++k) {
    const std::vector<double> t =
        node.Numbers(t_keys[k], 2, std::vector<double>{start.translation[k], start.translation[k]});
    const std::vector<double> r = node.Numbers(r_keys[k], 2, std::vector<double>{0, 0});
    if (!(t[0] <= t[1])) throw node.MakeError(t_keys[k], "expected [min, max] with min <= max");
    if (!(r[0] <= r[1])) throw node.MakeError(r_keys[k], "expected [min, max] with min <= max");
    if (!(std::abs(r[0]) <= 180 && std::abs(r[1]) <= 180)) {
      throw node.MakeError(r_keys[k], "turns must be within +-180 deg");
    }
    ranges.min_m[k] = t[0];
    ranges.max_m[k] = t[1];
    ranges.min_rad[k] = r[0] * kDegToRad;
    ranges.max_rad[k] = r[1] * kDegToRad;
  }
  if (ranges.min_m.z() <= 0) throw node.MakeError("z_m", "the marker must be in front of the camera (z > 0)");
  return ranges;
}

void AddHaltonGroup(const GroupContext& g, TrajectoryBuilder* out) {
  const ConfigNode& node = g.node;
  node.CheckKeys(KeysWith({"count", "first_index", "x_m", "y_m", "z_m", "rx_deg", "ry_deg", "rz_deg"}));
  const HaltonPoseRanges ranges = ReadHaltonRanges(node, g.start);
  const int count = node.Integer("count", std::nullopt, 1, 1000000);
  const int first_index = node.Integer("first_index", 1, 0);
  const std::vector<Rigid3d> poses = HaltonPoses(g.start, ranges, count, first_index);
  std::vector<std::string> labels;
  for (int i = 0; i < count; ++i) {
    std::ostringstream label;
    label << std::setw(4) << std::setfill('0') << first_index + i;
    labels.push_back(label.str());
  }
  out->AddGroup(g, poses, labels, g.name);
}

}  // namespace

Trajectory ParseTrajectory(const ConfigNode& root) {
  root.CheckKeys({"name", "groups"});
  Trajectory trajectory;
  trajectory.source_file = root.file();
  trajectory.name = root.String("name");
  TrajectoryBuilder builder(&trajectory);
  const std::vector<ConfigNode> groups = root.Child("groups").Elements();
  if (groups.empty()) throw root.MakeError("groups", "no groups");
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    const ConfigNode& node = groups[gi];
    if (!node.IsMap()) throw node.MakeError("", "expected a map");
    const std::string type = node.Choice("type", {"translate", "rotate", "distance", "repeatability", "halton"});
    const GroupContext g = ReadGroupContext(node, type, gi);
    if (type == "translate") {
      AddTranslateGroup(g, &builder);
    } else if (type == "rotate") {
      AddRotateGroup(g, &builder);
    } else if (type == "distance") {
      AddDistanceGroup(g, &builder);
    } else if (type == "repeatability") {
      AddRepeatabilityGroups(g, &builder);
    } else {
      AddHaltonGroup(g, &builder);
    }
  }
  return trajectory;
}

Trajectory LoadTrajectoryFile(const std::string& path) {
  return ParseTrajectory(ConfigNode::LoadFile(path));
}

}  // namespace ringsim
