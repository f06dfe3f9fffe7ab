// Experiment configs: malformed files fail with file:key before any frame is rendered; frame
// planning is deterministic and independent of sharding; frame scenes are posed as configured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "core/error.h"
#include "core/file_io.h"
#include "core/rng.h"
#include "render/frame_job.h"
#include "tests/test_util.h"
#include "validate/experiment.h"

namespace ringsim {
namespace {

std::string Base() {
  return "name: t\nscene: " + testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml") +
         "\nmarkers: [{family: ring, id: 0, size_mm: 90}, {family: aruco, id: 1, size_mm: 90}]\n"
         "detectors: [ring, aruco]\n";
}

std::string Write(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/exp.yaml";
  std::ofstream(path) << text;
  return path;
}

// Loading `text` throws an Error naming the file and `key`.
void ExpectConfigError(const std::string& text, const std::string& key) {
  const std::string dir = testing::MakeTempDir("exp_err");
  const std::string path = Write(dir, text);
  try {
    LoadExperiment(path);
    ADD_FAILURE() << "no error for key " << key;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
  }
}

TEST(Experiment, MalformedConfigsNameFileAndKey) {
  const std::string sweep = "sweep: {distance_m: [1, 2]}\n";
  ExpectConfigError(Base() + sweep + "frames_per_pont: 3\n", "frames_per_pont");
  ExpectConfigError(Base() + "sweep: {distance_m: [1, 2], yaw: [0]}\n", "yaw");
  ExpectConfigError(Base() + "sweep: {distance_m: [1, -2]}\n", "distance_m");
  ExpectConfigError(Base() + "sweep: {distance_m: {from: 1, to: 2, step: 0}}\n", "step");
  ExpectConfigError(Base() + "sweep: {exposure_us: [100]}\n", "sweep");
  ExpectConfigError(Base() + sweep + "frames_per_point: 0\n", "frames_per_point");
  ExpectConfigError(Base() + "sweep: {distance_m: [1], camera: [no_such_camera]}\n", "camera");
  ExpectConfigError(Base() + sweep + "groups: [size_mm]\n", "groups");
  ExpectConfigError(Base() + sweep + "layout: mixed\n", "layout");
  // Table numbers are checked before they become ints (the fuzzer's 6.7e13 overflowed).
  ExpectConfigError(Base() + sweep + "paper: {section: '5.2', tables: [66666666666662]}\n", "tables");
  ExpectConfigError(Base() + sweep + "paper: {section: '5.2', tables: [2.5]}\n", "tables");
  ExpectConfigError("name: t\nscene: " + testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml") +
                        "\nmarkers: [{family: ring, id: 0, size_mm: 90}]\ndetectors: [ring, sonar]\n" + sweep,
                    "detectors");
  ExpectConfigError("name: t\nscene: " + testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml") +
                        "\nmarkers: [{family: hexagon, id: 0, size_mm: 90}]\ndetectors: [ring]\n" + sweep,
                    "family");
  ExpectConfigError("name: T!\nscene: x.yaml\n", "name");
}

// Detector entries take a --detector-config file (configs/detectors/) as well as inline
// options; the file's options reach the detector, and its detector: key names it.
TEST(Experiment, DetectorConfigFilesInEntries) {
  const std::string dir = testing::MakeTempDir("exp_detcfg");
  std::ofstream(dir + "/tag25.yaml") << "detector: apriltag\ntag_family: tag25h9\nquad_decimate: 1.0\n";
  std::ofstream(dir + "/aruco.yaml") << "detector: aruco\ndictionary: DICT_6X6_250\n";
  const std::string head = "name: t\nscene: " + testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml") +
                           "\nmarkers: [{family: aruco, id: 1, size_mm: 90}]\nsweep: {distance_m: [1]}\n";
  const Experiment e = LoadExperiment(
      Write(dir, head + "detectors: [{config: tag25.yaml}, {name: aruco, config: " +
                     testing::SourcePath("configs/detectors/aruco.yaml") + ", label: aruco_shipped}]\n"));
  ASSERT_EQ(e.detectors.size(), 2u);
  EXPECT_EQ(e.detectors[0].name, "apriltag");
  EXPECT_EQ(e.detectors[0].label, "apriltag");
  ASSERT_TRUE(e.detectors[0].options.has_value());
  EXPECT_EQ(e.detectors[0].options->String("tag_family"), "tag25h9");
  EXPECT_FALSE(e.detectors[0].options->Has("detector"));
  EXPECT_EQ(e.detectors[1].name, "aruco");
  EXPECT_EQ(e.detectors[1].label, "aruco_shipped");

  ExpectConfigError(head + "detectors: [{config: no_such_file.yaml}]\n", "config");
  ExpectConfigError(head + "detectors: [{name: ring, config: " + dir + "/tag25.yaml}]\n", "config");
  ExpectConfigError(head + "detectors: [{name: aruco, config: " + dir + "/aruco.yaml, options: {}}]\n", "config");
  std::ofstream(dir + "/bad.yaml") << "detector: apriltag\ntag_family: tag99h99\n";
  ExpectConfigError(head + "detectors: [{config: " + dir + "/bad.yaml}]\n", "detectors");
}

// A marker that no detector looks for (layout: separate) gives frames without rows, which the
// sweep cannot record: the file is refused when it is loaded, naming the file and the key
// (it used to pass here and stop the sweep on a CHECK).
TEST(Experiment, MarkerWithoutADetectorIsRefusedAtLoad) {
  const std::string head = "name: t\nscene: " + testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml") +
                           "\nsweep: {distance_m: [1]}\n";
  ExpectConfigError(head + "markers: [{family: ring, id: 0, size_mm: 90}, {family: aruco, id: 1, size_mm: 90}]\n"
                           "detectors: [aruco]\n",
                    "detectors");
  ExpectConfigError(head + "layout: together\nmarkers: [{family: ring, id: 0, size_mm: 90}]\ndetectors: [aruco]\n",
                    "detectors");
  EXPECT_NO_THROW(LoadExperiment(Write(testing::MakeTempDir("exp_ok"),
                                       head + "layout: together\nmarkers: [{family: ring, id: 0, size_mm: 90}, "
                                              "{family: aruco, id: 1, size_mm: 90, offset_mm: [80, 0]}]\n"
                                              "detectors: [aruco]\n")));
}

// The fingerprint left out detector `config:` files and camera presets, so
// shards judged by different options merged with rc 0. Every file read while loading counts;
// where the tree sits does not (shards run on other machines).
TEST(Experiment, FingerprintCoversEveryFileReadAndNotWhereTheyAre) {
  namespace fs = std::filesystem;
  const auto make_tree = [](const std::string& root) {
    fs::create_directories(root + "/experiments");
    fs::copy(testing::SourcePath("configs/cameras"), root + "/cameras");
    fs::copy(testing::SourcePath("configs/experiments/scenes"), root + "/scenes");
    std::ofstream(root + "/experiments/ring.yaml") << "detector: aruco\ndictionary: DICT_6X6_250\n";
    std::ofstream(root + "/experiments/exp.yaml")
        << "name: t\nscene: ../scenes/jhsm_640.yaml\nmarkers: [{family: aruco, id: 1, size_mm: 90}]\n"
           "detectors: [{config: ring.yaml}]\nsweep: {distance_m: [1, 2], camera: [jhsm130bs_1280x1024]}\n";
    return root + "/experiments/exp.yaml";
  };
  const std::string a = make_tree(testing::MakeTempDir("fp_a") + "/tree");
  const std::string b = make_tree(testing::MakeTempDir("fp_b") + "/elsewhere");
  const std::string fingerprint = LoadExperiment(a).fingerprint;
  EXPECT_EQ(LoadExperiment(b).fingerprint, fingerprint);
  const std::string root = fs::path(a).parent_path().parent_path().string();
  const std::vector<std::pair<std::string, std::string>> edits = {
      {"/experiments/ring.yaml", "detector: aruco\ndictionary: DICT_4X4_50\n"},
      {"/cameras/jhsm130bs_640x480.yaml", "\n# edited\n"},          // the scene's preset
      {"/cameras/jhsm130bs_1280x1024.yaml", "\n# edited\n"},        // the sweep axis's preset
      {"/scenes/jhsm_640.yaml", "\n# edited\n"}};
  for (const auto& [file, text] : edits) {
    const std::string before = [&] {
      std::ifstream in(root + file);
      return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    }();
    std::ofstream(root + file, file.find("ring.yaml") != std::string::npos ? std::ios::trunc : std::ios::app) << text;
    EXPECT_NE(LoadExperiment(a).fingerprint, fingerprint) << file;
    std::ofstream(root + file, std::ios::trunc) << before;
    EXPECT_EQ(LoadExperiment(a).fingerprint, fingerprint) << file;
  }
}

TEST(Experiment, CliRejectsBadConfigBeforeRendering) {
  const std::string dir = testing::MakeTempDir("exp_cli");
  const std::string path = Write(dir, Base() + "sweep: {distance_m: [1, 2], yaw_deg: [95]}\n");
  const std::string out = dir + "/out";
  const auto r = testing::RunRingsim("sweep --config " + path + " --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("yaw_deg"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(FileExists(out)) << "output written for a bad config";
}

TEST(Experiment, FramePlanIsIndependentOfShardingAndDecodesAxes) {
  const std::string dir = testing::MakeTempDir("exp_plan");
  const Experiment e = LoadExperiment(Write(
      dir, Base() + "sweep: {distance_m: [1, 2, 3], yaw_deg: [0, 30]}\nframes_per_point: 2\nseed: 9\n"));
  ASSERT_EQ(e.NumPoints(), 6);
  ASSERT_EQ(e.NumFrames(), 6 * 2 * 2);
  for (int64_t i = 0; i < e.NumFrames(); ++i) {
    const FramePlan p = PlanFrame(e, i);
    EXPECT_EQ(p.seed, DeriveSeed(9, static_cast<uint64_t>(i)));
    // Last axis fastest: point = distance index * 2 + yaw index.
    EXPECT_DOUBLE_EQ(p.values.distance_m, 1.0 + p.point / 2);
    EXPECT_DOUBLE_EQ(p.values.yaw_deg, (p.point % 2) * 30.0);
    EXPECT_EQ(p.marker, static_cast<int>((i / 2) % 2));
    EXPECT_EQ(p.values.width_px, 640);
  }
}

TEST(Experiment, FrameScenePosesTheMarker) {
  const std::string dir = testing::MakeTempDir("exp_scene");
  const Experiment e = LoadExperiment(Write(
      dir, Base() + "sweep: {distance_m: [2.5], yaw_deg: [30], offset_x_mm: [100]}\n"
                    "arm_repeatability: {translation_sigma_mm: 0.5, rotation_sigma_deg: 0.1}\n"));
  const FramePlan p = PlanFrame(e, 1);  // the aruco marker
  std::vector<Rigid3d> commanded;
  const Scene s = BuildFrameScene(e, p, &commanded);
  ASSERT_EQ(s.markers.size(), 1u);
  EXPECT_EQ(s.markers[0].model->family(), "aruco");
  ASSERT_EQ(commanded.size(), 1u);
  const Rigid3d& c = commanded[0];
  EXPECT_NEAR((c.translation - Eigen::Vector3d(0.1, 0, 2.5)).norm(), 0, 1e-12);
  // Marker z (out of the face) points back at the camera, turned 30 deg about camera y.
  const Eigen::Vector3d normal = c.rotation * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::acos(-normal.z()) * 180 / M_PI, 30.0, 1e-9);
  EXPECT_NEAR(normal.y(), 0, 1e-12);
  // The true pose scatters around the commanded one by the arm's repeatability.
  const double dt_mm = (s.markers[0].cam_from_marker.translation - c.translation).norm() * 1e3;
  EXPECT_GT(dt_mm, 0);
  EXPECT_LT(dt_mm, 0.5 * 6);
  EXPECT_EQ(s.seed, p.seed);
}

std::string ArmBase(const std::string& trajectory, const std::string& arm_extra = "") {
  return Base() + "trajectory: " + testing::SourcePath("configs/trajectories/" + trajectory) +
         "\narm: {file: " + testing::SourcePath("configs/arms/ur5e.yaml") + arm_extra + "}\n";
}

// offset_mm [x, y, z]: z moves a marker along the board normal, toward the camera when the
// board faces it (section 5.7.4's vertical pairs); a board turned by yaw carries the offset.
TEST(Experiment, DepthOffsetsMoveMarkersAlongTheBoardNormal) {
  const std::string dir = testing::MakeTempDir("exp_depth");
  const std::string head = "name: t\nscene: " + testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml") +
                           "\nlayout: together\ndetectors: [ring]\n";
  const Experiment e = LoadExperiment(Write(
      dir, head + "markers: [{family: ring, id: 0, size_mm: 90, offset_mm: [0, 0, 250]},\n"
                  "          {family: ring, id: 0, size_mm: 90, offset_mm: [100, 0, -250]}]\n"
                  "sweep: {distance_m: [5], yaw_deg: [0, 40]}\n"));
  for (int frame : {0, 1}) {
    const FramePlan p = PlanFrame(e, frame);
    const Scene s = BuildFrameScene(e, p, nullptr);
    ASSERT_EQ(s.markers.size(), 2u);
    const Rigid3d& near = s.markers[0].cam_from_marker;
    const Rigid3d& far = s.markers[1].cam_from_marker;
    // Both keep the board's orientation; their offset, seen in the near marker's frame, is
    // exactly the configured difference.
    EXPECT_NEAR(Eigen::AngleAxisd(near.rotation.inverse() * far.rotation).angle(), 0, 1e-12);
    const Eigen::Vector3d diff = near.rotation.inverse() * (far.translation - near.translation);
    EXPECT_NEAR((diff - Eigen::Vector3d(0.1, 0, -0.5)).norm(), 0, 1e-12) << frame;
    EXPECT_LT(near.translation.norm(), far.translation.norm()) << frame;  // z toward the camera
  }
  EXPECT_NEAR(BuildFrameScene(e, PlanFrame(e, 0), nullptr).markers[0].cam_from_marker.translation.z(), 4.75, 1e-12);
  ExpectConfigError(head + "markers: [{family: ring, id: 0, size_mm: 90, offset_mm: [1, 2, 3, 4]}]\nsweep: {distance_m: [5]}\n",
                    "offset_mm");
}

TEST(Experiment, TrajectoryPosesReachedByTheArm) {
  const std::string dir = testing::MakeTempDir("exp_traj");
  const Experiment e = LoadExperiment(Write(dir, ArmBase("paper_xy.yaml") + "frames_per_point: 2\nseed: 4\n"));
  ASSERT_TRUE(e.trajectory && e.arm);
  const auto& poses = e.trajectory->poses;
  ASSERT_EQ(e.NumPoints(), static_cast<int64_t>(poses.size()));
  ASSERT_EQ(e.NumFrames(), e.NumPoints() * 2 * 2);
  double max_arm_error_mm = 0, max_ik_error_mm = 0;
  for (int64_t i = 0; i < e.NumFrames(); i += 3) {
    const FramePlan p = PlanFrame(e, i);
    ASSERT_GE(p.pose, 0);
    const TrajectoryPose& pose = poses[p.pose];
    EXPECT_EQ(p.group, pose.group + "/m" + std::to_string(p.marker));
    // The pose in the axes' terms: distance = camera z, offset = camera x / y (mm), no tilt.
    EXPECT_NEAR(p.values.distance_m, pose.cam_from_marker.translation.z(), 1e-6);
    EXPECT_NEAR(p.values.offset_x_mm, pose.cam_from_marker.translation.x() * 1e3, 1e-6);
    EXPECT_NEAR(p.values.offset_y_mm, pose.cam_from_marker.translation.y() * 1e3, 1e-6);
    EXPECT_NEAR(std::abs(p.values.yaw_deg) + std::abs(p.values.pitch_deg) + std::abs(p.values.roll_deg), 0, 1e-6);
    std::vector<Rigid3d> commanded;
    const Scene s = BuildFrameScene(e, p, &commanded);
    ASSERT_TRUE(s.arm.has_value());
    ASSERT_EQ(commanded.size(), 1u);
    EXPECT_EQ(s.arm->arm_name, "UR5e");
    EXPECT_EQ(s.arm->joints_rad.size(), 6u);
    EXPECT_EQ(s.arm->arm_file, testing::SourcePath("configs/arms/ur5e.yaml"));
    EXPECT_EQ(s.arm->noise_seed, DeriveSeed(p.seed, 0x61726dull));
    // The controller reports the target (IK converged); the marker is drawn where the arm
    // really is: off by the repeatability (0.03 mm per flange axis), not more.
    const double ik_mm = (commanded[0].translation - pose.cam_from_marker.translation).norm() * 1e3;
    const double arm_mm = (s.markers[0].cam_from_marker.translation - commanded[0].translation).norm() * 1e3;
    EXPECT_LT(ik_mm, 1e-4);
    EXPECT_LT(arm_mm, 0.5);
    EXPECT_NEAR((s.arm->cam_from_marker_commanded.translation - commanded[0].translation).norm(), 0, 1e-12);
    EXPECT_NEAR((s.arm->cam_from_marker_actual.translation - s.markers[0].cam_from_marker.translation).norm(), 0, 1e-12);
    max_ik_error_mm = std::max(max_ik_error_mm, ik_mm);
    max_arm_error_mm = std::max(max_arm_error_mm, arm_mm);
    // Same frame, same draw: the scene does not depend on which shard builds it.
    const Scene again = BuildFrameScene(e, p, nullptr);
    EXPECT_EQ(again.markers[0].cam_from_marker.translation, s.markers[0].cam_from_marker.translation);
  }
  EXPECT_GT(max_arm_error_mm, 1e-3) << "the arm's repeatability was not applied";
}

TEST(Experiment, TrajectoryRotationsReadBackAsSweepAngles) {
  const std::string dir = testing::MakeTempDir("exp_rot");
  const Experiment e = LoadExperiment(Write(dir, Base() + "trajectory: " +
                                                     testing::SourcePath("configs/trajectories/paper_rotation.yaml") +
                                                     "\nframes_per_point: 1\n"));
  EXPECT_FALSE(e.arm.has_value());
  int checked = 0;
  for (int64_t i = 0; i < e.NumFrames(); ++i) {
    const FramePlan p = PlanFrame(e, i);
    const TrajectoryPose& pose = e.trajectory->poses[p.pose];
    const double angle = 5.0 * pose.index_in_group;  // 0..45 every 5 deg
    const char axis = pose.group[1];                 // rx_2m, ry_2m, rz_2m
    EXPECT_NEAR(p.values.pitch_deg, axis == 'x' ? angle : 0, 1e-6) << pose.name;
    EXPECT_NEAR(p.values.yaw_deg, axis == 'y' ? angle : 0, 1e-6) << pose.name;
    EXPECT_NEAR(p.values.roll_deg, axis == 'z' ? angle : 0, 1e-6) << pose.name;
    // Without an arm the commanded pose is the trajectory's, exactly.
    std::vector<Rigid3d> commanded;
    const Scene s = BuildFrameScene(e, p, &commanded);
    EXPECT_FALSE(s.arm.has_value());
    EXPECT_NEAR((s.markers[0].cam_from_marker.translation - pose.cam_from_marker.translation).norm(), 0, 1e-15);
    ++checked;
  }
  EXPECT_EQ(checked, 6 * 10 * 2);
}

TEST(Experiment, TrajectoryAndArmErrorsBeforeAnyFrame) {
  // Geometric axes fight the trajectory's poses.
  ExpectConfigError(ArmBase("paper_xy.yaml") + "sweep: {distance_m: [2]}\n", "sweep.distance_m");
  ExpectConfigError(Base() + "sweep: {distance_m: [2]}\ntrajectory: no_such.yaml\n", "trajectory");
  ExpectConfigError(ArmBase("paper_xy.yaml", ", mount: hover"), "mount");
  ExpectConfigError(ArmBase("paper_xy.yaml", ", reach: 2"), "reach");
  // Without the rail the arm (0.85 m reach, base 3.56 m from the camera) cannot bring the
  // marker to 2 m: named before rendering.
  ExpectConfigError(ArmBase("paper_xy.yaml", ", mount: arm"), "trajectory");
  ExpectConfigError(Base() + "sweep: {distance_m: [2]}\ngroups: trajectory\n", "groups");
}

// One spelling of the paper preset. An experiment names detectors as `--detector`
// and frames.csv do (ring_paper); the map form and the old spellings still load, the old ones
// with a warning naming the new spelling.
TEST(Experiment, DetectorsAreSpeltAsTheirLabels) {
  const std::string dir = testing::MakeTempDir("exp_names");
  const std::string markers = "name: t\nscene: " +
                              testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml") +
                              "\nmarkers: [{family: ring, id: 0, size_mm: 90}]\n"
                              "sweep: {distance_m: [2]}\n";
  auto load = [&](const std::string& detectors) {
    return LoadExperiment(Write(dir, markers + "detectors: " + detectors + "\n"));
  };
  auto labels = [](const Experiment& e) {
    std::vector<std::string> out;
    for (const auto& d : e.detectors) out.push_back(d.label + "=" + d.name + ":" + d.preset);
    return out;
  };
  const std::vector<std::string> expected = {"ring=ring:default", "ring_paper=ring:paper"};
  const Experiment now = load("[ring, ring_paper]");
  EXPECT_EQ(labels(now), expected);
  EXPECT_TRUE(now.warnings.empty());
  const Experiment map = load("[ring, {name: ring, preset: paper}]");
  EXPECT_EQ(labels(map), expected);
  EXPECT_TRUE(map.warnings.empty());
  for (const std::string old : {"ring-paper", "'ring:paper'"}) {
    const Experiment e = load("[ring, " + old + "]");
    EXPECT_EQ(labels(e), expected) << old;
    ASSERT_EQ(e.warnings.size(), 1u) << old;
    EXPECT_NE(e.warnings[0].find(dir + "/exp.yaml:detectors[1]: '"), std::string::npos) << e.warnings[0];
    EXPECT_NE(e.warnings[0].find("old spelling of 'ring_paper'"), std::string::npos) << e.warnings[0];
  }
  ExpectConfigError(markers + "detectors: [ring, ring_paper, ring-paper]\n", "detectors[2]");
  ExpectConfigError(markers + "detectors: [{name: ring_paper, preset: default}]\n", "detectors[0].preset");
  ExpectConfigError(markers + "detectors: [ring_papr]\n", "detectors[0]");
}

// A sweep axis that changes nothing is a warning when the experiment is loaded. On
// an ideal camera (no sensor) the exposure reaches no pixel, which the renders confirm: two
// exposures give the same bytes there and different bytes on the same camera with its sensor.
TEST(Experiment, AnExposureAxisThatChangesNoImageIsAWarning) {
  const std::string dir = testing::MakeTempDir("exp_exposure");
  const std::string preset = testing::SourcePath("configs/cameras/jhsm130bs_640x480.yaml");
  auto scene = [&](const std::string& name, const std::string& extra) {
    const std::string path = dir + "/" + name + ".yaml";
    std::ofstream(path) << "camera: {preset: " << preset << "}\nrender: {samples_per_pixel: 1}\n"
                        << "markers: []\n" << extra;
    return path;
  };
  auto experiment = [&](const std::string& scene_path) {
    return LoadExperiment(Write(dir, "name: t\nscene: " + scene_path +
                                         "\nmarkers: [{family: ring, id: 0, size_mm: 90}]\n"
                                         "detectors: [ring]\n"
                                         "sweep: {distance_m: [2], exposure_us: [500, 4000]}\n"));
  };
  // Frames 0 and 1 are the two exposures of one pose; the same seed for both, so that only
  // the exposure can differ.
  auto same_image = [](const Experiment& e) {
    const FramePlan a = PlanFrame(e, 0);
    FramePlan b = PlanFrame(e, 1);
    EXPECT_NE(a.values.exposure_us, b.values.exposure_us);
    b.seed = a.seed;
    const FrameInMemory fa = RenderFrameToMemory(BuildFrameScene(e, a, nullptr), 0, a.seed, FrameJobOptions{});
    const FrameInMemory fb = RenderFrameToMemory(BuildFrameScene(e, b, nullptr), 0, b.seed, FrameJobOptions{});
    const ImageU8 ia = GreyU8(fa), ib = GreyU8(fb);
    return std::equal(ia.data(), ia.data() + ia.size(), ib.data());
  };
  const Experiment ideal = experiment(scene("ideal", ""));
  ASSERT_EQ(ideal.warnings.size(), 1u);
  EXPECT_NE(ideal.warnings[0].find(dir + "/exp.yaml:sweep.exposure_us: changes nothing"), std::string::npos)
      << ideal.warnings[0];
  EXPECT_NE(ideal.warnings[0].find("no sensor section"), std::string::npos) << ideal.warnings[0];
  EXPECT_TRUE(same_image(ideal));
  const Experiment sensor = experiment(scene("sensor", "sensor: {}\n"));
  EXPECT_TRUE(sensor.warnings.empty()) << sensor.warnings[0];
  EXPECT_FALSE(same_image(sensor));
  // With motion blur and no fixed shutter, the exposure is the shutter time: no warning; a
  // fixed shutter_us takes that away again.
  EXPECT_TRUE(experiment(scene("moving", "motion: {velocity_m_per_s: [0.5, 0, 0]}\n")).warnings.empty());
  EXPECT_EQ(experiment(scene("shutter", "motion: {velocity_m_per_s: [0.5, 0, 0], shutter_us: 5000}\n"))
                .warnings.size(), 1u);

  // `ringsim sweep` prints it as one warning line and runs.
  EXPECT_EQ(experiment(scene("ideal", "")).warnings.size(), 1u);  // exp.yaml on the ideal scene again
  const auto r = testing::RunRingsim("sweep --threads 1 --progress none --config " + dir + "/exp.yaml --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("ringsim sweep: warning: " + dir + "/exp.yaml:sweep.exposure_us: changes nothing"),
            std::string::npos) << r.err;
  size_t warnings = 0;
  for (size_t at = r.err.find("warning:"); at != std::string::npos; at = r.err.find("warning:", at + 1)) ++warnings;
  EXPECT_EQ(warnings, 1u) << r.err;
}

// Every shipped experiment loads without a warning (no old spelling, no idle axis).
TEST(Experiment, ShippedExperimentsLoadWithoutWarnings) {
  int loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::SourcePath("configs/experiments"))) {
    const std::string path = entry.path().string();
    if (entry.path().extension() != ".yaml" || entry.path().filename() == "paper_tables.yaml") continue;
    const Experiment e = LoadExperiment(path);
    EXPECT_TRUE(e.warnings.empty()) << path << ": " << e.warnings[0];
    ++loaded;
  }
  EXPECT_GE(loaded, 15);
}

// The camera axis takes presets by path (relative to the experiment) as well as by
// name.
TEST(Experiment, CameraAxisTakesPresetNamesAndPaths) {
  const std::string dir = testing::MakeTempDir("exp_cams");
  std::filesystem::create_directories(dir + "/cams");
  std::ofstream(dir + "/cams/small.yaml") << "camera: {width: 320, height: 240, fx: 1200, fy: 1200}\n";
  const Experiment e = LoadExperiment(Write(
      dir, Base() + "sweep: {distance_m: [2], camera: [jhsm130bs_640x480, cams/small.yaml]}\n"));
  ASSERT_EQ(e.camera_values.size(), 2u);
  EXPECT_EQ(e.camera_values[0].width, 640);
  EXPECT_EQ(e.camera_values[1].width, 320);
  EXPECT_EQ(e.camera_presets[1], "cams/small.yaml");
  ExpectConfigError(Base() + "sweep: {distance_m: [2], camera: [cams/none.yaml]}\n", "sweep.camera[0]");
}


// Two presets of one resolution with different lenses are two cameras. The
// frame plan carries the camera's index; finding the camera again by its size picked the
// last preset of that size for every frame.
TEST(Experiment, CameraAxisKeepsPresetsOfOneSizeApart) {
  const std::string dir = testing::MakeTempDir("exp_same_size");
  std::filesystem::create_directories(dir + "/cams");
  std::ofstream(dir + "/cams/wide.yaml") << "camera: {width: 640, height: 480, fx: 800, fy: 800}\n";
  std::ofstream(dir + "/cams/tele.yaml") << "camera: {width: 640, height: 480, fx: 3200, fy: 3200}\n";
  const Experiment e = LoadExperiment(Write(
      dir, Base() + "sweep: {camera: [cams/wide.yaml, cams/tele.yaml], distance_m: [2]}\n"));
  ASSERT_EQ(e.camera_values.size(), 2u);
  std::set<double> seen_fx;
  for (int64_t i = 0; i < e.NumFrames(); ++i) {
    const FramePlan p = PlanFrame(e, i);
    ASSERT_GE(p.camera, 0);
    const double expected_fx = p.point == 0 ? 800 : 3200;  // the camera axis is the slowest here
    EXPECT_EQ(e.camera_values[static_cast<size_t>(p.camera)].fx, expected_fx) << "frame " << i;
    const Scene s = BuildFrameScene(e, p, nullptr);
    EXPECT_EQ(s.camera.fx, expected_fx) << "frame " << i;
    EXPECT_EQ(s.camera.width, 640);
    seen_fx.insert(s.camera.fx);
  }
  EXPECT_EQ(seen_fx, (std::set<double>{800, 3200}));
  // Without a camera axis the frame keeps the base scene's camera.
  const Experiment plain = LoadExperiment(Write(dir, Base() + "sweep: {distance_m: [2]}\n"));
  const FramePlan p = PlanFrame(plain, 0);
  EXPECT_EQ(p.camera, -1);
  EXPECT_EQ(BuildFrameScene(plain, p, nullptr).camera.fx, plain.base_scene.camera.fx);
}

}  // namespace
}  // namespace ringsim
