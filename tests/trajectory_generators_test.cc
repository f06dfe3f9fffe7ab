// Trajectory generators: counts, ranges and steps of the paper's moves, the Halton sequence
// against its definition, errors naming file and key, and that the UR5e (with its rail)
// can reach every pose of the paper's trajectories.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "core/error.h"
#include "scene/arm.h"
#include "scene/halton.h"
#include "scene/trajectory.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

Trajectory Load(const std::string& name) {
  return LoadTrajectoryFile(testing::SourcePath("configs/trajectories/" + name));
}

std::vector<TrajectoryPose> Group(const Trajectory& t, const std::string& group) {
  std::vector<TrajectoryPose> out;
  for (const TrajectoryPose& p : t.poses) {
    if (p.group == group) out.push_back(p);
  }
  return out;
}

using testing::ErrorOf;

std::string ParseError(const std::string& yaml) {
  return ErrorOf([&] { ParseTrajectory(ConfigNode::FromString(yaml, "traj.yaml")); });
}

// The face-on orientation every paper trajectory starts from.
const Eigen::Matrix3d kFaceOn = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();

TEST(Trajectory, PaperXyMovesInTheStatedSteps) {
  const Trajectory t = Load("paper_xy.yaml");
  EXPECT_EQ(t.num_groups, 4);
  struct Case {
    const char* group;
    int axis;
    double z_m, half_range_m, step_m;
  };
  for (const Case& c : {Case{"x_2m", 0, 2.0, 0.2, 0.05}, Case{"y_2m", 1, 2.0, 0.2, 0.05},
                        Case{"x_4m", 0, 4.0, 0.4, 0.1}, Case{"y_4m", 1, 4.0, 0.4, 0.1}}) {
    const auto poses = Group(t, c.group);
    ASSERT_EQ(poses.size(), static_cast<size_t>(std::lround(2 * c.half_range_m / c.step_m)) + 1)
        << c.group;
    ASSERT_EQ(poses.size(), 9u);
    for (size_t i = 0; i < poses.size(); ++i) {
      const Eigen::Vector3d p = poses[i].cam_from_marker.translation;
      Eigen::Vector3d expected(0, 0, c.z_m);
      expected[c.axis] = -c.half_range_m + i * c.step_m;
      EXPECT_LT((p - expected).norm(), 1e-12) << poses[i].name;
      EXPECT_LT((poses[i].cam_from_marker.RotationMatrix() - kFaceOn).norm(), 1e-12);
      EXPECT_EQ(poses[i].frames, 10);
      EXPECT_EQ(poses[i].index_in_group, static_cast<int>(i));
    }
  }
  EXPECT_EQ(Group(t, "x_2m").front().name, "x_2m/-200mm");
  EXPECT_EQ(Group(t, "x_2m")[4].name, "x_2m/+0mm");
}

TEST(Trajectory, PaperRotationsTurnAboutCameraAxesInFiveDegreeSteps) {
  const Trajectory t = Load("paper_rotation.yaml");
  EXPECT_EQ(t.num_groups, 6);
  EXPECT_EQ(t.poses.size(), 60u);
  const std::map<std::string, int> axis_of = {{"rx", 0}, {"ry", 1}, {"rz", 2}};
  for (const auto& [prefix, axis] : axis_of) {
    for (const char* dist : {"_2m", "_4m"}) {
      const auto poses = Group(t, prefix + dist);
      ASSERT_EQ(poses.size(), 10u);
      const Rigid3d& first = poses.front().cam_from_marker;
      EXPECT_LT((first.RotationMatrix() - kFaceOn).norm(), 1e-12);
      for (size_t i = 0; i < poses.size(); ++i) {
        const Rigid3d& p = poses[i].cam_from_marker;
        EXPECT_LT((p.translation - first.translation).norm(), 1e-12);
        // R_i R_0^T is a turn of 5 i degrees about the camera axis.
        const Eigen::AngleAxisd turn(p.RotationMatrix() * first.RotationMatrix().transpose());
        EXPECT_NEAR(turn.angle(), 5.0 * i * kDeg, 1e-9) << poses[i].name;
        if (i > 0) {
          EXPECT_NEAR(std::abs(turn.axis()[axis]), 1.0, 1e-9);
        }
      }
      EXPECT_NEAR(poses.back().cam_from_marker.translation.z(), dist[1] == '2' ? 2.0 : 4.0, 1e-12);
    }
  }
}

TEST(Trajectory, PaperZHasTwentyOneGroupsOfTenFrames) {
  const Trajectory t = Load("paper_z.yaml");
  EXPECT_EQ(t.num_groups, 21);
  ASSERT_EQ(t.poses.size(), 21u);
  for (size_t i = 0; i < t.poses.size(); ++i) {
    EXPECT_NEAR(t.poses[i].cam_from_marker.translation.z(), 2.0 + 0.1 * i, 1e-12);
    EXPECT_EQ(t.poses[i].group_id, static_cast<int>(i));
    EXPECT_EQ(t.poses[i].frames, 10);
    EXPECT_EQ(t.poses[i].mount, Mount::kRail);
  }
}

TEST(Trajectory, PaperRepeatabilityHasTwentyTwoGroupsAtZeroAndFortyFive) {
  const Trajectory t = Load("paper_repeatability.yaml");
  EXPECT_EQ(t.num_groups, 22);
  ASSERT_EQ(t.poses.size(), 22u);
  std::map<int, std::set<long>> distances_mm_by_tilt;
  for (const TrajectoryPose& p : t.poses) {
    EXPECT_EQ(p.frames, 100);
    // The tilt: angle between the marker normal (its -z faces the camera) and the optical axis.
    const Eigen::Vector3d normal = -p.cam_from_marker.RotationMatrix().col(2);
    const double tilt_deg = std::acos(std::clamp(normal.z(), -1.0, 1.0)) / kDeg;
    const int tilt = static_cast<int>(std::lround(tilt_deg));
    EXPECT_NEAR(tilt_deg, tilt, 1e-9);
    distances_mm_by_tilt[tilt].insert(std::lround(p.cam_from_marker.translation.z() * 1e3));
  }
  ASSERT_EQ(distances_mm_by_tilt.size(), 2u);
  for (int tilt : {0, 45}) {
    const std::set<long>& d = distances_mm_by_tilt[tilt];
    ASSERT_EQ(d.size(), 11u) << tilt;
    long expected = 2000;
    for (long v : d) {
      EXPECT_EQ(v, expected);
      expected += 200;
    }
  }
}

TEST(Trajectory, RailCoversHalfToSevenPointTwoMetres) {
  const Trajectory t = Load("paper_rail.yaml");
  ASSERT_EQ(t.poses.size(), 68u);
  EXPECT_NEAR(t.poses.front().cam_from_marker.translation.z(), 0.5, 1e-12);
  EXPECT_NEAR(t.poses.back().cam_from_marker.translation.z(), 7.2, 1e-12);
  for (size_t i = 1; i < t.poses.size(); ++i) {
    EXPECT_NEAR(t.poses[i].cam_from_marker.translation.z() -
                    t.poses[i - 1].cam_from_marker.translation.z(),
                0.1, 1e-9);
    EXPECT_EQ(t.poses[i].mount, Mount::kRail);
  }
}

TEST(Halton, FirstPointsAreTheRadicalInverses) {
  // Base 2 (van der Corput) and base 3, written out from the definition.
  const double base2[] = {0, 1. / 2, 1. / 4, 3. / 4, 1. / 8, 5. / 8, 3. / 8, 7. / 8, 1. / 16};
  const double base3[] = {0, 1. / 3, 2. / 3, 1. / 9, 4. / 9, 7. / 9, 2. / 9, 5. / 9, 8. / 9, 1. / 27};
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(RadicalInverse(i, 2), base2[i]) << i;
  for (int i = 0; i < 10; ++i) EXPECT_DOUBLE_EQ(RadicalInverse(i, 3), base3[i]) << i;
  EXPECT_DOUBLE_EQ(RadicalInverse(7, 5), 2. / 5 + 1. / 25);  // 7 = 12_5
  EXPECT_EQ(FirstPrimes(6), (std::vector<int>{2, 3, 5, 7, 11, 13}));
  const std::vector<double> p = HaltonPoint(5, 6);
  EXPECT_DOUBLE_EQ(p[0], 5. / 8);
  EXPECT_DOUBLE_EQ(p[1], 7. / 9);
  EXPECT_DOUBLE_EQ(p[2], 1. / 25);  // 5 = 10_5
  EXPECT_DOUBLE_EQ(p[3], 5. / 7);
}

TEST(Halton, ConsecutiveBlocksFillEveryStratumOnce) {
  // Any 2^3 * 3^2 = 72 consecutive indices put exactly one 2-D point in each cell of the
  // 8 x 9 grid (Chinese remainder theorem on the low digits).
  for (uint64_t start : {1u, 17u, 1000u}) {
    std::set<std::pair<int, int>> cells;
    for (uint64_t i = start; i < start + 72; ++i) {
      const std::vector<double> p = HaltonPoint(i, 2);
      // (+1e-9: k/9 summed from base-3 digits may land just below k/9.)
      cells.insert({static_cast<int>(p[0] * 8 + 1e-9), static_cast<int>(p[1] * 9 + 1e-9)});
    }
    EXPECT_EQ(cells.size(), 72u) << start;
  }
  // And 125 consecutive points fill the 125 strata of base 5 in dimension 3.
  std::set<int> strata;
  for (uint64_t i = 40; i < 165; ++i) strata.insert(static_cast<int>(HaltonPoint(i, 3)[2] * 125 + 1e-9));
  EXPECT_EQ(strata.size(), 125u);
}

TEST(Halton, PosesStayInTheirRangesAndFollowTheSequence) {
  const Trajectory t = Load("halton_6dof.yaml");
  ASSERT_EQ(t.poses.size(), 256u);
  EXPECT_EQ(t.num_groups, 1);
  for (size_t i = 0; i < t.poses.size(); ++i) {
    const std::vector<double> u = HaltonPoint(i + 1, 6);
    const Rigid3d& p = t.poses[i].cam_from_marker;
    EXPECT_NEAR(p.translation.x(), -0.3 + 0.6 * u[0], 1e-12);
    EXPECT_NEAR(p.translation.y(), -0.3 + 0.6 * u[1], 1e-12);
    EXPECT_NEAR(p.translation.z(), 1.5 + 3.0 * u[2], 1e-12);
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd((-180 + 360 * u[5]) * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        Eigen::AngleAxisd((-40 + 80 * u[4]) * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix() *
        Eigen::AngleAxisd((-40 + 80 * u[3]) * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
    EXPECT_LT((p.RotationMatrix() - turn * kFaceOn).norm(), 1e-9);
  }
  // Evenness: each half of every translation range holds half the points. Base 2 (x):
  // exactly, 256 consecutive indices fill the 2^8 strata. Bases 3 and 5 (y, z): within the
  // van der Corput bound of about log_b(N) + 1 points (random sampling: sigma = 8 points).
  const double tolerance[3] = {0, std::ceil(std::log(256) / std::log(3)) + 1,
                               std::ceil(std::log(256) / std::log(5)) + 1};
  for (int k = 0; k < 3; ++k) {
    int lower = 0;
    const double mid = k == 2 ? 3.0 : 0.0;
    for (const auto& p : t.poses) lower += p.cam_from_marker.translation[k] < mid;
    EXPECT_NEAR(lower, 128, tolerance[k]) << k;
  }
}

TEST(Trajectory, SteppedRangeEndsExactlyAndRejectsUnevenSteps) {
  const ConfigNode node = ConfigNode::FromString("{}", "r.yaml");
  const std::vector<double> v = SteppedRange(2.0, 4.0, 0.1, node, "step_m");
  ASSERT_EQ(v.size(), 21u);
  EXPECT_EQ(v.back(), 4.0);
  EXPECT_THAT(ErrorOf([&] { SteppedRange(0, 45, 7, node, "step_deg"); }),
              HasSubstr("r.yaml:step_deg: the step 7 does not divide"));
  EXPECT_THAT(ErrorOf([&] { SteppedRange(0, 45, 0, node, "step_deg"); }), HasSubstr("must be > 0"));
  EXPECT_THAT(ErrorOf([&] { SteppedRange(5, 1, 1, node, "step_deg"); }), HasSubstr("ends before"));
}

TEST(Trajectory, BadInputNamesFileAndKey) {
  EXPECT_THAT(ParseError("name: t\ngroups:\n  - {type: translate, axis: x, from_mm: 0, to_mm: 10, "
                         "step_mm: 3}\n"),
              HasSubstr("traj.yaml:groups[0].step_mm: the step 3 does not divide"));
  EXPECT_THAT(ParseError("name: t\ngroups:\n  - {type: rotate, axis: w, from_deg: 0, to_deg: 10, "
                         "step_deg: 5}\n"),
              HasSubstr("traj.yaml:groups[0].axis"));
  EXPECT_THAT(ParseError("name: t\ngroups:\n  - {type: spiral}\n"),
              HasSubstr("traj.yaml:groups[0].type"));
  EXPECT_THAT(ParseError("name: t\ngroups:\n  - {type: distance, from_m: 1, to_m: 2, step_m: 0.5, "
                         "speed: 3}\n"),
              HasSubstr("traj.yaml:groups[0].speed: unknown key"));
  EXPECT_THAT(ParseError("name: t\ngroups:\n  - {type: distance, name: a, from_m: 1, to_m: 2, step_m: 1}\n"
                         "  - {type: distance, name: a, from_m: 1, to_m: 2, step_m: 1}\n"),
              HasSubstr("traj.yaml:groups[1].name: duplicate group name 'a'"));
  EXPECT_THAT(ParseError("name: t\ngroups:\n  - {type: halton, count: 4, z_m: [2, 1]}\n"),
              HasSubstr("traj.yaml:groups[0].z_m: expected [min, max]"));
  EXPECT_THAT(ParseError("name: t\ngroups:\n  - {type: distance, from_m: 1, to_m: 2, step_m: 1, "
                         "mount: crane}\n"),
              HasSubstr("traj.yaml:groups[0].mount"));
  EXPECT_THAT(ParseError("name: t\ngroups:\n  - {type: distance, from_m: 1, to_m: 2, step_m: 1, "
                         "frames: 0}\n"),
              HasSubstr("traj.yaml:groups[0].frames: must be >= 1"));
  EXPECT_THAT(ErrorOf([] { LoadTrajectoryFile("/nonexistent/t.yaml"); }),
              HasSubstr("/nonexistent/t.yaml"));
}

TEST(Trajectory, Ur5eOnItsRailReachesEveryPaperPose) {
  const ArmModel arm = LoadArmFile(testing::SourcePath("configs/arms/ur5e.yaml"));
  IkOptions options;
  options.num_random_seeds = 8;
  int reached = 0, total = 0;
  for (const char* file : {"paper_xy.yaml", "paper_rotation.yaml", "paper_z.yaml",
                           "paper_repeatability.yaml", "paper_rail.yaml"}) {
    const Trajectory t = Load(file);
    std::optional<JointVector> previous;
    for (const TrajectoryPose& pose : t.poses) {
      const ArmMove move = MoveMarkerTo(arm, pose.cam_from_marker, pose.mount, options,
                                        /*noise_seed=*/total, previous);
      ++total;
      EXPECT_TRUE(move.reached) << file << " " << pose.name << ": " << move.ik.message;
      if (!move.reached) continue;
      ++reached;
      previous = move.joints_rad;
      EXPECT_LT((move.cam_from_marker_commanded.translation - pose.cam_from_marker.translation).norm(),
                1e-8);
    }
  }
  EXPECT_EQ(reached, total);
}

}  // namespace
}  // namespace ringsim
