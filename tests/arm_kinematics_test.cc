// The arm's kinematics: FK against an independent product of DH matrices and hand-derived
// facts of the UR5e table, IK round trips, unreachable targets, joint limits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "scene/arm.h"
#include "scene/kinematics.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

// UR5e standard DH, written out here independently of configs/arms/ur5e.yaml.
constexpr double kD1 = 0.1625, kA2 = -0.425, kA3 = -0.3922, kD4 = 0.1333, kD5 = 0.0997,
                 kD6 = 0.0996;
const double kA[6] = {0, kA2, kA3, 0, 0, 0};
const double kD[6] = {kD1, 0, 0, kD4, kD5, kD6};
const double kAlpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};

// The reference: each DH step as four elementary homogeneous matrices, multiplied out.
Eigen::Matrix4d RotZ(double t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d RotX(double t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(t, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d Trans(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, z);
  return m;
}
Eigen::Matrix4d ReferenceFk(const JointVector& q) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    m = m * RotZ(q[i]) * Trans(0, 0, kD[i]) * Trans(kA[i], 0, 0) * RotX(kAlpha[i]);
  }
  return m;
}

ArmModel Ur5e() { return LoadArmFile(testing::SourcePath("configs/arms/ur5e.yaml")); }

JointVector Deg(std::initializer_list<double> values) {
  JointVector q;
  int i = 0;
  for (double v : values) q[i++] = v * kDeg;
  return q;
}

JointVector RandomJoints(Rng& rng, const KinematicChain& chain) {
  JointVector q;
  for (int i = 0; i < kArmJoints; ++i) {
    q[i] = rng.Uniform(std::max(chain.joints[i].min_rad, -M_PI),
                       std::min(chain.joints[i].max_rad, M_PI));
  }
  return q;
}

void ExpectPoseNear(const Rigid3d& a, const Eigen::Matrix4d& b, double tol_m, double tol_rad) {
  EXPECT_LT((a.translation - b.topRightCorner<3, 1>()).norm(), tol_m);
  EXPECT_LT(RotationAngleBetween(a.rotation, Eigen::Quaterniond(Eigen::Matrix3d(
                                                 b.topLeftCorner<3, 3>()))),
            tol_rad);
}

TEST(ArmFk, MatchesIndependentDhProductAtKnownAndRandomJoints) {
  const ArmModel arm = Ur5e();
  const std::vector<JointVector> known = {
      Deg({0, 0, 0, 0, 0, 0}),          Deg({0, -90, 0, -90, 0, 0}),
      Deg({90, -45, 30, 10, -60, 120}), Deg({-170, -120, 150, -30, 80, -200}),
      Deg({0, -75, 105, 150, -90, 0})};
  for (const JointVector& q : known) {
    ExpectPoseNear(BaseFromFlange(arm.chain, q), ReferenceFk(q), /*tol_m=*/1e-12,
                   /*tol_rad=*/1e-12);
  }
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const JointVector q = RandomJoints(rng, arm.chain);
    ExpectPoseNear(BaseFromFlange(arm.chain, q), ReferenceFk(q), 1e-12, 1e-12);
  }
}

TEST(ArmFk, ZeroPoseMatchesTheDhTableByHand) {
  // At q = 0 every RotZ is the identity: the twists add up to RotX(90 deg) and the
  // offsets to x = a2 + a3; y: d4 and d6 run along -y once z has been turned by the first
  // twist (d5 runs along z again after the fourth): y = -(d4 + d6), z = d1 - d5.
  const Rigid3d flange = BaseFromFlange(Ur5e().chain, JointVector::Zero());
  EXPECT_NEAR(flange.translation.x(), kA2 + kA3, 1e-12);
  EXPECT_NEAR(flange.translation.y(), -(kD4 + kD6), 1e-12);
  EXPECT_NEAR(flange.translation.z(), kD1 - kD5, 1e-12);
  Eigen::Matrix3d expected;
  expected << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_LT((flange.RotationMatrix() - expected).norm(), 1e-12);
}

TEST(ArmFk, FirstJointTurnsTheWholeArmAboutBaseZ) {
  const ArmModel arm = Ur5e();
  Rng rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    JointVector q = RandomJoints(rng, arm.chain);
    const double turn = rng.Uniform(-M_PI, M_PI);
    const Rigid3d before = BaseFromFlange(arm.chain, q);
    q[0] += turn;
    const Rigid3d after = BaseFromFlange(arm.chain, q);
    const Rigid3d turn_z(Eigen::Quaterniond(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ())),
                         Eigen::Vector3d::Zero());
    const Rigid3d expected = turn_z * before;
    EXPECT_LT((after.translation - expected.translation).norm(), 1e-12);
    EXPECT_LT(RotationAngleBetween(after.rotation, expected.rotation), 1e-12);
    // And the height and the distance from the base axis do not change.
    EXPECT_NEAR(after.translation.z(), before.translation.z(), 1e-12);
    EXPECT_NEAR(after.translation.head<2>().norm(), before.translation.head<2>().norm(), 1e-12);
  }
}

TEST(ArmFk, LinkFramesEndAtTheFlange) {
  const ArmModel arm = Ur5e();
  const JointVector q = Deg({10, -80, 70, -20, 45, 30});
  const auto links = BaseFromLinks(arm.chain, q);
  const Rigid3d flange = BaseFromFlange(arm.chain, q);
  EXPECT_LT((links[6].translation - flange.translation).norm(), 1e-12);
  EXPECT_LT(links[0].translation.norm(), 1e-15);
  // Link 1's origin is d1 above the base whatever q1.
  EXPECT_NEAR(links[1].translation.z(), kD1, 1e-12);
  EXPECT_NEAR(links[1].translation.head<2>().norm(), 0.0, 1e-12);
}

TEST(ArmIk, RoundTripOverRandomReachablePoses) {
  const ArmModel arm = Ur5e();
  Rng rng(2024);
  IkOptions options;
  int converged = 0;
  constexpr int kTrials = 60;
  for (int trial = 0; trial < kTrials; ++trial) {
    const JointVector q_true = RandomJoints(rng, arm.chain);
    const Rigid3d target = BaseFromFlange(arm.chain, q_true);
    options.seed = 100 + trial;
    // No initial guess near the answer: the solver must find it from its own starts.
    const IkResult ik = SolveIk(arm.chain, target, options);
    ASSERT_TRUE(ik.converged) << "trial " << trial << ": " << ik.message;
    ++converged;
    const Rigid3d reached = BaseFromFlange(arm.chain, ik.joints_rad);
    EXPECT_LT((reached.translation - target.translation).norm(), /*tol_m=*/1e-6);
    EXPECT_LT(RotationAngleBetween(reached.rotation, target.rotation), /*tol_rad=*/1e-6);
    EXPECT_TRUE(arm.chain.WithinLimits(ik.joints_rad, 1e-12));
    EXPECT_LE(ik.position_residual_m, options.position_tolerance_m);
  }
  EXPECT_EQ(converged, kTrials);
}

TEST(ArmIk, RespectsTightJointLimits) {
  ArmModel arm = Ur5e();
  // Narrow every joint to +-(60..100) deg around a reference configuration.
  const JointVector centre = Deg({20, -70, 80, -100, -80, 40});
  Rng rng(5);
  for (int i = 0; i < kArmJoints; ++i) {
    arm.chain.joints[i].min_rad = centre[i] - 50 * kDeg;
    arm.chain.joints[i].max_rad = centre[i] + 50 * kDeg;
  }
  for (int trial = 0; trial < 20; ++trial) {
    JointVector q_true;
    for (int i = 0; i < kArmJoints; ++i) {
      q_true[i] = rng.Uniform(arm.chain.joints[i].min_rad, arm.chain.joints[i].max_rad);
    }
    IkOptions options;
    options.seed = trial;
    const IkResult ik = SolveIk(arm.chain, BaseFromFlange(arm.chain, q_true), options);
    ASSERT_TRUE(ik.converged) << ik.message;
    EXPECT_TRUE(arm.chain.WithinLimits(ik.joints_rad, 1e-12));
  }
  // A pose whose every solution needs q1 near 90 or -90 deg (the two shoulder sides) while
  // joint 1 may only move within [0, 10] deg.
  ArmModel narrow = Ur5e();
  narrow.chain.joints[0].min_rad = 0;
  narrow.chain.joints[0].max_rad = 10 * kDeg;
  const Rigid3d target = BaseFromFlange(narrow.chain, Deg({90, -60, 80, -110, -90, 0}));
  const IkResult ik = SolveIk(narrow.chain, target, IkOptions());
  EXPECT_FALSE(ik.converged);
  EXPECT_THAT(ik.message, HasSubstr("unreachable"));
  EXPECT_TRUE(narrow.chain.WithinLimits(ik.joints_rad, 1e-12));
}

TEST(ArmIk, TargetTwoMetresAwayFailsClearly) {
  const ArmModel arm = Ur5e();
  const Rigid3d target(Eigen::Quaterniond::Identity(), Eigen::Vector3d(2.0, 0.3, 0.5));
  IkOptions options;
  options.num_random_seeds = 8;
  const IkResult ik = SolveIk(arm.chain, target, options);
  EXPECT_FALSE(ik.converged);
  EXPECT_EQ(ik.starts_tried, 8);
  // The UR5e reaches about 0.85 m from its shoulder: the miss is over a metre.
  EXPECT_GT(ik.position_residual_m, 1.0);
  EXPECT_THAT(ik.message, HasSubstr("unreachable"));
  EXPECT_THAT(ik.message, HasSubstr("mm"));
}

TEST(ArmModel, HomePutsTheMarkerThreeMetresInFrontOfTheCamera) {
  // What configs/arms/ur5e.yaml promises in its comments.
  const ArmModel arm = Ur5e();
  const Rigid3d cam_from_marker = arm.CamFromMarker(arm.home_joints_rad);
  EXPECT_NEAR(cam_from_marker.translation.x(), 0.0, 1e-4);
  EXPECT_NEAR(cam_from_marker.translation.y(), 0.0, 1e-4);
  EXPECT_NEAR(cam_from_marker.translation.z(), 3.0, 1e-4);
  const Eigen::Matrix3d r = cam_from_marker.RotationMatrix();
  // Marker z points back at the camera, marker x along camera x, marker y up (-camera y).
  EXPECT_LT((r.col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-9);
  EXPECT_LT((r.col(0) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-9);
  EXPECT_LT((r.col(1) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-9);
}

TEST(ArmMove, CommandedPoseIsTheTargetAndActualDiffersBySeededNoise) {
  const ArmModel arm = Ur5e();
  const Rigid3d target = Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0) +
                                                   Eigen::Vector3d(0.1, -0.2, 0.05),
                                               Eigen::Vector3d(0.1, -0.05, 2.9));
  const ArmMove a = MoveMarkerTo(arm, target, Mount::kArm, IkOptions(), /*noise_seed=*/42);
  ASSERT_TRUE(a.reached) << a.ik.message;
  EXPECT_LT((a.cam_from_marker_commanded.translation - target.translation).norm(), 1e-8);
  EXPECT_LT(RotationAngleBetween(a.cam_from_marker_commanded.rotation, target.rotation), 1e-8);
  const double moved_m =
      (a.cam_from_marker_actual.translation - a.cam_from_marker_commanded.translation).norm();
  EXPECT_GT(moved_m, 0.0);
  EXPECT_LT(moved_m, 0.5e-3);  // 0.03 mm per axis, plus 0.003 deg over the 10 mm mount
  const ArmMove b = MoveMarkerTo(arm, target, Mount::kArm, IkOptions(), 42);
  EXPECT_EQ(a.cam_from_marker_actual.translation, b.cam_from_marker_actual.translation);
  const ArmMove c = MoveMarkerTo(arm, target, Mount::kArm, IkOptions(), 43);
  EXPECT_NE(a.cam_from_marker_actual.translation, c.cam_from_marker_actual.translation);

  const nlohmann::json j = ArmMoveToJson(arm, a, Mount::kArm);
  EXPECT_EQ(j["joints_deg"].size(), 6u);
  EXPECT_TRUE(j["commanded"].contains("cam_from_marker"));
  EXPECT_TRUE(j["actual"].contains("base_from_flange"));
  EXPECT_EQ(j["noise_seed"].get<uint64_t>(), 42u);
  EXPECT_EQ(j["ik"]["seed"].get<uint64_t>(), IkOptions().seed);
}

TEST(ArmMove, RepeatabilityErrorHasTheStatedSpread) {
  RepeatabilityModel model;  // 0.03 mm, 0.003 deg
  Rng rng(9);
  constexpr int kDraws = 20000;
  Eigen::Vector3d sum_t2 = Eigen::Vector3d::Zero(), sum_r2 = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDraws; ++i) {
    const Rigid3d e = DrawRepeatabilityError(model, rng);
    sum_t2 += e.translation.cwiseAbs2();
    sum_r2 += e.Rvec().cwiseAbs2();
  }
  for (int axis = 0; axis < 3; ++axis) {
    // Sample standard deviation of 20000 normals: relative error ~ 1/sqrt(2 n) = 0.5 %.
    EXPECT_NEAR(std::sqrt(sum_t2[axis] / kDraws) * 1e3, 0.03, 0.03 * 0.03);
    EXPECT_NEAR(std::sqrt(sum_r2[axis] / kDraws) / kDeg, 0.003, 0.003 * 0.03);
  }
}

TEST(ArmMove, RailBringsFarTargetsWithinReach) {
  const ArmModel arm = Ur5e();
  ASSERT_TRUE(arm.rail.has_value());
  for (double distance_m : {0.5, 1.3, 5.0, 7.2}) {
    const Rigid3d target =
        Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0, 0, distance_m));
    const ArmMove arm_only = MoveMarkerTo(arm, target, Mount::kArm, IkOptions(), 1);
    EXPECT_FALSE(arm_only.reached);
    const ArmMove railed = MoveMarkerTo(arm, target, Mount::kRail, IkOptions(), 1);
    ASSERT_TRUE(railed.reached) << distance_m << ": " << railed.ik.message;
    EXPECT_NEAR(railed.rail_position_m, distance_m - 3.0, 1e-3);
    EXPECT_LT((railed.cam_from_marker_commanded.translation - target.translation).norm(), 1e-8);
  }
}

}  // namespace
}  // namespace ringsim
