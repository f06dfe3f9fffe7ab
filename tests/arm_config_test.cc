// Arm YAML errors name file and key; `ringsim arm fk|ik` print poses as JSON.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "core/error.h"
#include "core/json_io.h"
#include "scene/arm.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

std::string Ur5eYaml() {
  std::ifstream in(testing::SourcePath("configs/arms/ur5e.yaml"));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The UR5e file with the first match of `pattern` replaced.
std::string Edited(const std::string& pattern, const std::string& replacement) {
  const std::string yaml = Ur5eYaml();
  const std::string out =
      std::regex_replace(yaml, std::regex(pattern), replacement, std::regex_constants::format_first_only);
  EXPECT_NE(out, yaml) << pattern;
  return out;
}

std::string ParseError(const std::string& yaml) {
  return ErrorOf([&] { ParseArm(ConfigNode::FromString(yaml, "arm.yaml")); });
}

TEST(ArmConfig, DefaultFileLoads) {
  const ArmModel arm = LoadArmFile(testing::SourcePath("configs/arms/ur5e.yaml"));
  EXPECT_EQ(arm.name, "UR5e");
  EXPECT_NEAR(arm.chain.joints[0].d_m, 0.1625, 1e-12);
  EXPECT_NEAR(arm.chain.joints[2].a_m, -0.3922, 1e-12);
  EXPECT_NEAR(arm.chain.joints[4].alpha_rad, -M_PI / 2, 1e-12);
  EXPECT_NEAR(arm.repeatability.translation_sigma_mm, 0.03, 1e-12);
  EXPECT_NEAR(arm.repeatability.rotation_sigma_deg, 0.003, 1e-12);
  EXPECT_TRUE(arm.rail.has_value());
}

TEST(ArmConfig, BadInputNamesFileAndKey) {
  EXPECT_THAT(ParseError(Edited("alpha_deg: 0,", "alpha_deg: 0, twist: 3,")),
              HasSubstr("arm.yaml:joints[1].twist: unknown key"));
  EXPECT_THAT(ParseError(Edited("\nname: UR5e", "\nname: UR5e\nspeed: 3")),
              HasSubstr("arm.yaml:speed: unknown key"));
  EXPECT_THAT(ParseError(Edited("standard_dh", "modified_dh")), HasSubstr("arm.yaml:convention"));
  EXPECT_THAT(ParseError(Edited("d_m: 0.1625", "d_m: tall")),
              HasSubstr("arm.yaml:joints[0].d_m: expected a number"));
  EXPECT_THAT(ParseError(Edited("min_deg: -360, max_deg: 360", "min_deg: 30, max_deg: 20")),
              HasSubstr("arm.yaml:joints[0].max_deg: must be > min_deg"));
  EXPECT_THAT(ParseError(Edited("home_joints_deg: \\[0,", "home_joints_deg: [400,")),
              HasSubstr("arm.yaml:home_joints_deg[0]: outside the joint limits"));
  EXPECT_THAT(ParseError(Edited("  - \\{a_m: 0.0,     d_m: 0.0996.*\n", "")),
              HasSubstr("arm.yaml:joints: expected 6 joints, got 5"));
  EXPECT_THAT(ParseError(Edited("translation_m: \\[0, 0, 0.010\\]", "translation_m: [0, 0]")),
              HasSubstr("arm.yaml:flange_from_marker.translation_m"));
  EXPECT_THAT(ParseError(Edited("rvec_deg: \\[0, 0, 180\\]", "rvec_deg: [0, 0, 180], rvec_rad: [0, 0, 0]")),
              HasSubstr("arm.yaml:flange_from_marker.rvec_rad: give rvec_deg or rvec_rad"));
  EXPECT_THAT(ParseError(Edited("translation_sigma_mm: 0.03", "translation_sigma_mm: -1")),
              HasSubstr("arm.yaml:repeatability.translation_sigma_mm: must be >= 0"));
  EXPECT_THAT(ParseError(Edited("axis_world: \\[1, 0, 0\\]", "axis_world: [0, 0, 0]")),
              HasSubstr("arm.yaml:rail.axis_world: must be a non-zero vector"));
  EXPECT_THAT(ErrorOf([] { LoadArmFile("/nonexistent/arm.yaml"); }),
              HasSubstr("/nonexistent/arm.yaml"));
}

TEST(ArmCli, FkPrintsPosesThatMatchTheLibrary) {
  const std::string file = testing::SourcePath("configs/arms/ur5e.yaml");
  const auto r = testing::RunRingsim("arm fk --arm " + file + " --joints-deg=10,-80,70,-20,45,30");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const ArmModel arm = LoadArmFile(file);
  JointVector q;
  q << 10, -80, 70, -20, 45, 30;
  q *= M_PI / 180;
  const Rigid3d expected = BaseFromFlange(arm.chain, q);
  const Rigid3d printed = RigidFromJson(j["base_from_flange"], "stdout", "base_from_flange");
  EXPECT_LT((printed.translation - expected.translation).norm(), 1e-9);
  EXPECT_LT(RotationAngleBetween(printed.rotation, expected.rotation), 1e-9);
  EXPECT_TRUE(j.contains("cam_from_marker"));
  EXPECT_EQ(j["joints_deg"].size(), 6u);
}

TEST(ArmCli, IkRoundTripsFkAndFailsClearlyWhenUnreachable) {
  const std::string file = testing::SourcePath("configs/arms/ur5e.yaml");
  const auto fk = testing::RunRingsim("arm fk --arm " + file + " --joints-deg=5,-70,95,140,-80,10");
  ASSERT_EQ(fk.exit_code, 0) << fk.err;
  const nlohmann::json pose = nlohmann::json::parse(fk.out)["base_from_marker"];
  std::ostringstream target;
  target.precision(17);
  for (int i = 0; i < 3; ++i) target << pose["translation_mm"][i].get<double>() << ",";
  for (int i = 0; i < 3; ++i) target << pose["rvec_deg"][i].get<double>() << (i < 2 ? "," : "");
  const auto ik = testing::RunRingsim("arm ik --arm " + file + " --frame marker --target=" +
                                      target.str());
  ASSERT_EQ(ik.exit_code, 0) << ik.err;
  const nlohmann::json j = nlohmann::json::parse(ik.out);
  EXPECT_TRUE(j["converged"].get<bool>());
  const Rigid3d want = RigidFromJson(pose, "fk", "base_from_marker");
  const Rigid3d got = RigidFromJson(j["base_from_marker"], "ik", "base_from_marker");
  EXPECT_LT((want.translation - got.translation).norm(), 1e-6);

  const auto far = testing::RunRingsim("arm ik --arm " + file + " --target=2000,0,500,0,0,0");
  EXPECT_NE(far.exit_code, 0);
  EXPECT_THAT(far.err, HasSubstr("--target: unreachable"));
  EXPECT_TRUE(far.out.empty());

  const auto bad = testing::RunRingsim("arm fk --arm " + file + " --joints-deg=1,2,3");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("--joints-deg: expected 6"));
}

TEST(ArmCli, PlanMovesThroughATrajectoryAndReportsUnreachablePoses) {
  const std::string arm_file = testing::SourcePath("configs/arms/ur5e.yaml");
  const auto r = testing::RunRingsim("arm plan --arm " + arm_file + " --trajectory " +
                                     testing::SourcePath("configs/trajectories/paper_z.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["total"].get<int>(), 21);
  EXPECT_EQ(j["reached"].get<int>(), 21);
  for (const auto& pose : j["poses"]) {
    const Rigid3d target = RigidFromJson(pose["target_cam_from_marker"], "plan", "target");
    const Rigid3d commanded = RigidFromJson(pose["arm"]["commanded"]["cam_from_marker"], "plan", "c");
    const Rigid3d actual = RigidFromJson(pose["arm"]["actual"]["cam_from_marker"], "plan", "a");
    EXPECT_LT((commanded.translation - target.translation).norm(), 1e-8);
    // 0.03 mm per axis at the flange plus 0.003 deg over the 10 mm mount: well under 0.5 mm.
    EXPECT_LT((actual.translation - commanded.translation).norm(), 0.5e-3);
    EXPECT_GT((actual.translation - commanded.translation).norm(), 0.0);
  }

  // Without the rail the arm alone cannot reach 2-4 m from a base 3.56 m away.
  const std::string dir = testing::MakeTempDir("arm");
  const std::string traj = dir + "/near.yaml";
  std::ofstream(traj) << "name: near\ngroups:\n  - {type: distance, name: z, from_m: 1.0, "
                         "to_m: 3.0, step_m: 1.0}\n";
  const auto far = testing::RunRingsim("arm plan --arm " + arm_file + " --trajectory " + traj);
  EXPECT_NE(far.exit_code, 0);
  EXPECT_THAT(far.err, HasSubstr(traj + ": 2 of 3 poses unreachable, first z/1.00m"));
}

}  // namespace
}  // namespace ringsim
