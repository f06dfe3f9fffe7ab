// The lab's per-frame sources (scene/lab.h): the arm's repeatability and the mount's vibration
// scatter the drawn pose by their configured sigmas and leave the reported pose alone; focus
// drift moves the image distance by its sigma; temporal noise adds its sigma to the image.
// Seeded draws; the tolerances are the sampling error of the draws' standard deviation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

#include "core/config.h"
#include "scene/lab.h"
#include "tests/test_util.h"
#include "validate/experiment.h"

namespace ringsim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr int kDraws = 2000;
// The relative sampling sd of a standard deviation from n draws is 1 / sqrt(2n) (1.6 % at
// 2000); 6 % is four of them.
constexpr double kSdTol = 0.06;

double Sd(const std::vector<double>& v) {
  double mean = 0, sq = 0;
  for (double x : v) mean += x / v.size();
  for (double x : v) sq += (x - mean) * (x - mean) / (v.size() - 1);
  return std::sqrt(sq);
}

// An experiment of `frames` frames (640 x 480 ideal camera, or the 2048 x 2048 physical one)
// with `lab` as its lab section.
Experiment LabExperiment(const std::string& lab, int frames, bool physical = false) {
  const std::string dir = testing::MakeTempDir("lab_frame");
  const std::string path = dir + "/exp.yaml";
  const std::string scene = physical ? "configs/experiments/scenes/paper_2048_physical.yaml"
                                     : "configs/experiments/scenes/jhsm_640.yaml";
  std::ofstream(path) << "name: t\nscene: " << testing::SourcePath(scene)
                      << "\nmarkers: [{family: ring, id: 0, size_mm: 90}]\ndetectors: [ring]\n"
                      << "sweep: {distance_m: [1.5]}\nframes_per_point: " << frames << "\nseed: 3\nlab: " << lab
                      << "\n";
  return LoadExperiment(path);
}

// Per component, the sd over frames of M = drawn * reported^-1 (translation mm, rotation
// vector deg).
std::pair<std::vector<double>, std::vector<double>> MotionSd(const Experiment& e) {
  std::vector<std::vector<double>> t(3), r(3);
  for (int64_t frame = 0; frame < e.NumFrames(); ++frame) {
    std::vector<Rigid3d> reported;
    const Scene scene = BuildFrameScene(e, PlanFrame(e, frame), &reported);
    const Rigid3d motion = scene.markers.at(0).cam_from_marker * reported.at(0).Inverse();
    for (int i = 0; i < 3; ++i) {
      t[i].push_back(motion.translation[i] * 1e3);
      r[i].push_back(motion.Rvec()[i] / kDegToRad);
    }
  }
  return {{Sd(t[0]), Sd(t[1]), Sd(t[2])}, {Sd(r[0]), Sd(r[1]), Sd(r[2])}};
}

TEST(LabFrameSources, VibrationMovesTheCameraByItsConfiguredSpread) {
  const Experiment e = LabExperiment("{vibration: {translation_sigma_mm: 0.05, rotation_sigma_deg: 0.01}}", kDraws);
  const auto [t, r] = MotionSd(e);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(t[i], 0.05, 0.05 * kSdTol) << "axis " << i;
    EXPECT_NEAR(r[i], 0.01, 0.01 * kSdTol) << "axis " << i;
  }
}

TEST(LabFrameSources, RepeatabilityMovesTheBoardByItsConfiguredSpread) {
  const Experiment e = LabExperiment("{repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}}", kDraws);
  // The board turns about its own origin: in the camera frame M's translation is dt plus
  // the turn's lever arm, so measure the board's own offsets instead.
  std::vector<std::vector<double>> t(3), r(3);
  for (int64_t frame = 0; frame < e.NumFrames(); ++frame) {
    std::vector<Rigid3d> reported;
    const Scene scene = BuildFrameScene(e, PlanFrame(e, frame), &reported);
    const Rigid3d& drawn = scene.markers.at(0).cam_from_marker;
    const Eigen::Vector3d dt = drawn.translation - reported.at(0).translation;
    const Eigen::Vector3d dr = Rigid3d(reported.at(0).rotation.inverse() * drawn.rotation, Eigen::Vector3d::Zero()).Rvec();
    for (int i = 0; i < 3; ++i) {
      t[i].push_back(dt[i] * 1e3);
      r[i].push_back(dr[i] / kDegToRad);
    }
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(Sd(t[i]), 0.03, 0.03 * kSdTol) << "axis " << i;
    EXPECT_NEAR(Sd(r[i]), 0.003, 0.003 * kSdTol) << "axis " << i;
  }
}

TEST(LabFrameSources, WithoutFrameSourcesTheDrawnPoseIsTheReportedOne) {
  const Experiment e = LabExperiment("{jpeg: {quality: 90}}", 3);
  const auto [t, r] = MotionSd(e);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(t[i], 0);
}

TEST(LabFrameSources, FocusDriftMovesTheImageDistanceByItsSigma) {
  const Experiment e = LabExperiment("{focus_drift: {image_shift_sigma_um: 5}}", kDraws, /*physical=*/true);
  ASSERT_TRUE(e.base_scene.physics.optics.has_value());
  const double f = e.base_scene.physics.optics->focal_length_mm * 1e-3;
  const double s = e.base_scene.physics.optics->focus_distance_m;
  const double v0 = f * s / (s - f);
  std::vector<double> shift_um;
  for (int64_t frame = 0; frame < e.NumFrames(); ++frame) {
    const Scene scene = BuildFrameScene(e, PlanFrame(e, frame), nullptr);
    const double s_drawn = scene.physics.optics->focus_distance_m;
    shift_um.push_back((f * s_drawn / (s_drawn - f) - v0) * 1e6);
  }
  EXPECT_NEAR(Sd(shift_um), 5, 5 * kSdTol);
  double mean = 0;
  for (double x : shift_um) mean += x / shift_um.size();
  EXPECT_NEAR(mean, 0, 4 * 5 / std::sqrt(static_cast<double>(kDraws)));
}

TEST(LabFrameSources, TemporalNoiseAddsItsSigmaPerPixel) {
  const ImageU8 flat(200, 200, 128);
  const ImageU8 noisy = AddTemporalNoise(flat, LabTemporalNoise{2.5}, 9);
  std::vector<double> diff;
  for (size_t i = 0; i < flat.size(); ++i) diff.push_back(noisy.data()[i] - 128.0);
  // Rounding adds 1/12 DN^2 of variance: sqrt(2.5^2 + 1/12) = 2.517.
  EXPECT_NEAR(Sd(diff), std::sqrt(2.5 * 2.5 + 1.0 / 12), 0.03);
  // Fresh per frame, the same for the same seed.
  const ImageU8 again = AddTemporalNoise(flat, LabTemporalNoise{2.5}, 9);
  EXPECT_TRUE(std::equal(noisy.data(), noisy.data() + noisy.size(), again.data()));
  const ImageU8 other = AddTemporalNoise(flat, LabTemporalNoise{2.5}, 10);
  EXPECT_FALSE(std::equal(noisy.data(), noisy.data() + noisy.size(), other.data()));
  // Clipped at black: a black image stays in range and brightens on average.
  const ImageU8 black = AddTemporalNoise(ImageU8(100, 100, 0), LabTemporalNoise{2.5}, 9);
  double mean = 0;
  for (size_t i = 0; i < black.size(); ++i) mean += black.data()[i] / static_cast<double>(black.size());
  EXPECT_GT(mean, 0.5);
}

TEST(LabFrameSources, MalformedFrameSourcesNameTheirKey) {
  for (const char* bad : {"{vibration: {translation_sigma_mm: -1}}", "{focus_drift: {}}",
                                 "{temporal_noise: {sigma_dn: 99}}", "{repeatability: {sigma: 1}}"}) {
    EXPECT_THROW(ParseLabSection(ConfigNode::FromString(std::string("lab: ") + bad, "<test>").Child("lab")), Error) << bad;
  }
}

}  // namespace
}  // namespace ringsim
