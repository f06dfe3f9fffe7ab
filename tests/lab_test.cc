// The lab's error sources (scene/lab.h) and the error budget (validate/error_budget.h): every
// source is off without `lab:` (the rows of a sweep are the same bytes), and each one, on,
// has the effect it promises: calibrated intrinsics off the truth by what the calibration's
// residuals allow, a print scale error scaling the recovered distance, a bowed sheet moving
// it toward the camera, the light field's factors, the hand-eye error moving the arm's
// reported pose by exactly its size, JPEG at the configured quality. Seeded, no timings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "calib/jpeg_quality.h"
#include "calib/lab_calibration.h"
#include "core/error.h"
#include "core/file_io.h"
#include "render/camera_response.h"
#include "render/frame_job.h"
#include "render/physical_camera.h"
#include "scene/lab.h"
#include "tests/test_util.h"
#include "validate/error_budget.h"
#include "validate/experiment.h"
#include "validate/frame_rows.h"
#include "validate/image_read.h"
#include "validate/pipeline.h"
#include "validate/report.h"
#include "validate/summary.h"

namespace ringsim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// An ideal 640 x 480 experiment: one ring (90 mm) facing the camera at 1.5 m, `extra` appended.
std::string WriteExperiment(const std::string& dir, const std::string& extra, int frames = 1,
                            const std::string& name = "exp") {
  const std::string path = dir + "/" + name + ".yaml";
  std::ofstream(path) << "name: t\nscene: " << testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml")
                      << "\nmarkers: [{family: ring, id: 0, size_mm: 90}]\ndetectors: [ring]\n"
                      << "sweep: {distance_m: [1.5]}\nframes_per_point: " << frames << "\nseed: 3\n"
                      << extra;
  return path;
}

// frames.csv of a sweep of `experiment_path`, rows with their timing zeroed.
std::vector<FrameRow> Sweep(const std::string& experiment_path, const std::string& out) {
  const Experiment e = LoadExperiment(experiment_path);
  PipelineOptions options;
  options.threads = 1;
  options.progress = ProgressMode::kNone;
  options.write_report = false;
  RunExperiment(e, out, options);
  std::vector<FrameRow> rows = ReadFramesCsv(FramesCsvPath(out));
  for (FrameRow& r : rows) r.time_ms = 0;
  return rows;
}

std::string Lines(const std::vector<FrameRow>& rows) {
  std::string text;
  for (const FrameRow& r : rows) text += FormatRowLine(r);
  return text;
}

TEST(Lab, EverySourceIsOffWithoutLabAndWithAnEmptyLab) {
  const std::string dir = testing::MakeTempDir("lab_off");
  const Experiment plain = LoadExperiment(WriteExperiment(dir, ""));
  EXPECT_FALSE(plain.lab.Any());
  EXPECT_FALSE(plain.HasArm());
  EXPECT_EQ(plain.NumConditions(), 1);
  const Scene scene = BuildFrameScene(plain, PlanFrame(plain, 0), nullptr);
  EXPECT_FALSE(scene.lab_illumination || scene.lab_vignetting);
  const std::string none = Lines(Sweep(WriteExperiment(dir, ""), dir + "/none"));
  const std::string empty = Lines(Sweep(WriteExperiment(dir, "lab: {}\n", 1, "empty"), dir + "/empty"));
  ASSERT_FALSE(none.empty());
  EXPECT_EQ(none, empty);
  EXPECT_FALSE(FileExists(dir + "/none/lab.json"));
}

TEST(Lab, MalformedSourcesNameFileAndKey) {
  const std::string dir = testing::MakeTempDir("lab_bad");
  auto expect = [&dir](const std::string& extra, const std::string& key) {
    const std::string path = WriteExperiment(dir, extra);
    const std::string what = testing::ErrorOf([&] { LoadExperiment(path); });
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
  };
  expect("lab: {jpeg: {quality: 0}}\n", "lab.jpeg.quality");
  expect("lab: {print_scale: {error: 0.7}}\n", "lab.print_scale.error");
  expect("lab: {vignetting: {k2: -0.8, k4: -0.5}}\n", "lab.vignetting.k4");
  expect("lab: {calibration: {squares: [7, 7]}}\n", "lab.calibration.squares");
  expect("lab: {sheeet: {bow_mm: 1}}\n", "sheeet");
  expect("error_budget: true\n", "error_budget");
  // A preset file's own keys are named in its messages.
  std::ofstream(dir + "/bad_lab.yaml") << "lab:\n  hand_eye: {rotation_deg: 20}\n";
  const std::string what = testing::ErrorOf([&] { LoadExperiment(WriteExperiment(dir, "lab: bad_lab.yaml\n")); });
  EXPECT_NE(what.find("bad_lab.yaml"), std::string::npos) << what;
  EXPECT_NE(what.find("lab.hand_eye.rotation_deg"), std::string::npos) << what;
}

TEST(Lab, ThePaperPresetTurnsEverySourceOn) {
  const LabOptions lab = ParseLabSection(ConfigNode::FromString(
      "lab: " + testing::SourcePath("configs/lab/paper_lab.yaml"), "<test>").Child("lab"));
  // Every source but the arm's repeatability, which the experiments carry themselves
  // (arm_repeatability); the error budget's lab has that one too.
  std::vector<std::string> all_but_repeatability = LabSourceNames();
  all_but_repeatability.erase(
      std::find(all_but_repeatability.begin(), all_but_repeatability.end(), "repeatability"));
  EXPECT_EQ(lab.On(), all_but_repeatability);
  const Experiment e = LoadExperiment(testing::SourcePath("configs/experiments/error_budget.yaml"));
  EXPECT_FALSE(e.arm_translation_sigma_mm.has_value());
  const size_t sources = LabSourceNames().size();
  // Without the marginals: ideal, lab and only_<s> for each source.
  EXPECT_FALSE(e.error_budget_marginals);
  ASSERT_EQ(e.conditions.size(), 2 + sources);
  EXPECT_EQ(e.conditions[0].name, "ideal");
  EXPECT_FALSE(e.conditions[0].lab.Any());
  EXPECT_EQ(e.conditions[1].lab.On(), LabSourceNames());
  for (size_t s = 0; s < sources; ++s) {
    EXPECT_EQ(e.conditions[2 + s].name, "only_" + LabSourceNames()[s]);
    EXPECT_EQ(e.conditions[2 + s].lab.On(), std::vector<std::string>{LabSourceNames()[s]});
  }
  // With them, without_<s> for each source too.
  ASSERT_EQ(ErrorBudgetConditions(e.lab).size(), 2 + 2 * sources);
  EXPECT_EQ(ErrorBudgetConditions(e.lab)[2].name, "without_" + LabSourceNames()[0]);
  // `ringsim sweep --lab`: the preset replaces an experiment's lab, and changes its fingerprint.
  const std::string sizes = testing::SourcePath("configs/experiments/sec5_7_2_sizes.yaml");
  const Experiment ideal = LoadExperiment(sizes);
  const Experiment lab_run = LoadExperiment(sizes, testing::SourcePath("configs/lab/paper_lab.yaml"));
  EXPECT_FALSE(ideal.lab.Any());
  EXPECT_EQ(lab_run.lab.On(), all_but_repeatability);
  EXPECT_EQ(lab_run.NumFrames(), ideal.NumFrames());
  EXPECT_NE(lab_run.fingerprint, ideal.fingerprint);
  // The condition is the slowest part of the point and heads the group.
  const int64_t per_condition = e.NumFrames() / static_cast<int64_t>(e.conditions.size());
  const FramePlan plan = PlanFrame(e, 3 * per_condition + 1);
  EXPECT_EQ(plan.condition, 3);
  EXPECT_EQ(BudgetCondition(plan.group), e.conditions[3].name);
  // Frame k of every condition has the same seed, so the conditions' frames pair.
  EXPECT_EQ(plan.seed, PlanFrame(e, 1).seed);
  EXPECT_EQ(plan.seed, PlanFrame(e, 5 * per_condition + 1).seed);
  EXPECT_NE(plan.seed, PlanFrame(e, 3 * per_condition + 2).seed);
}

TEST(Lab, PrintScaleErrorScalesTheRecoveredTranslation) {
  const std::string dir = testing::MakeTempDir("lab_scale");
  constexpr double kError = 0.02;
  const auto rows = Sweep(WriteExperiment(dir, "lab: {print_scale: {error: 0.02}}\n", 3), dir + "/out");
  ASSERT_EQ(rows.size(), 3u);
  for (const FrameRow& r : rows) {
    ASSERT_TRUE(r.has_pose);
    // The marker is (1 + e) times the size the detector is told: it looks (1 + e) times nearer.
    const double ratio = r.estimate.translation.norm() / r.truth.translation.norm();
    EXPECT_NEAR(ratio, 1 / (1 + kError), /*ratio_tol=*/0.002) << r.frame;
  }
}

TEST(Lab, ABowedSheetMovesTheRecoveredDistanceTowardTheCamera) {
  const std::string dir = testing::MakeTempDir("lab_sheet");
  const auto flat = Sweep(WriteExperiment(dir, "", 2), dir + "/flat");
  const auto bowed = Sweep(WriteExperiment(dir, "lab: {sheet: {bow_mm: 3}}\n", 2), dir + "/bowed");
  ASSERT_EQ(flat.size(), bowed.size());
  for (size_t i = 0; i < flat.size(); ++i) {
    ASSERT_TRUE(flat[i].has_pose && bowed[i].has_pose);
    // Rings A-D sit at |x| = S/3 of the sheet's half width S/2: raised 3 (1 - (2/3)^2) = 1.7
    // mm, E between them and F; the fitted plane moves by about that toward the camera.
    const double dz_mm = (flat[i].estimate.translation.z() - bowed[i].estimate.translation.z()) * 1e3;
    EXPECT_GT(dz_mm, 0.8) << i;
    EXPECT_LT(dz_mm, 3.5) << i;
  }
  // The label's keypoints are the printed (raised) points.
  const std::shared_ptr<const MarkerModel> ring = CreateMarkerModel(MarkerSpec(), "<test>");
  LabSheet sheet;
  sheet.bow_mm = 3;
  const auto printed = MakePrintedMarker(ring, std::nullopt, sheet, Eigen::Vector3d(0, 0, 1.5));
  for (const NamedPoint3d& p : printed->Keypoints()) {
    EXPECT_NEAR(p.marker_m.z(), SheetHeight(sheet, ring->HalfExtent_m(), p.marker_m.head<2>()), 1e-12);
  }
}

TEST(Lab, IlluminationAndVignettingScaleTheRenderedLight) {
  CameraIntrinsics camera;
  camera.width = 200;
  camera.height = 100;
  camera.fx = camera.fy = 300;
  camera.cx = 99.5;
  camera.cy = 49.5;
  LabIllumination light;
  light.gradient = 0.2;
  LabVignetting vignetting;
  vignetting.k2 = -0.3;
  vignetting.k4 = 0.1;
  EXPECT_NEAR(LabLightFactor(light, std::nullopt, camera, camera.cx, camera.cy), 1.0, 1e-12);
  EXPECT_NEAR(LabLightFactor(light, std::nullopt, camera, camera.cx + 100, camera.cy), 1.2, 1e-12);
  EXPECT_NEAR(LabLightFactor(light, std::nullopt, camera, camera.cx - 100, camera.cy), 0.8, 1e-12);
  EXPECT_NEAR(LabLightFactor(std::nullopt, vignetting, camera, camera.cx + 100, camera.cy + 50), 0.8, 1e-12);
  // Through the renderer: a uniform backdrop gets brighter to the right by the factor.
  Scene scene;
  scene.camera = camera;
  scene.background.reflectance = 0.5;
  scene.render.samples_per_pixel = 1;
  scene.lab_illumination = light;
  const CameraFrame frame = RenderCameraFrame(scene, RenderOptionsFromScene(scene));
  const double left = frame.grey8.row(50)[0], centre = frame.grey8.row(50)[100], right = frame.grey8.row(50)[199];
  EXPECT_NEAR(right / centre, LabLightFactor(light, std::nullopt, camera, 199, 50), /*rounding=*/0.01);
  EXPECT_NEAR(left / centre, LabLightFactor(light, std::nullopt, camera, 0, 50), /*rounding=*/0.01);
}

TEST(Lab, HandEyeErrorMovesTheArmReportedPoseByItsSize) {
  LabHandEye hand_eye;
  hand_eye.translation_mm = 0.7;
  hand_eye.rotation_deg = 0.08;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    hand_eye.seed = seed;
    const Rigid3d error = HandEyeError(hand_eye);
    EXPECT_NEAR(error.translation.norm() * 1e3, 0.7, 1e-9);
    EXPECT_NEAR(Eigen::AngleAxisd(error.rotation).angle() / kDegToRad, 0.08, 1e-9);
  }
  const std::string dir = testing::MakeTempDir("lab_hand_eye");
  const Experiment e = LoadExperiment(
      WriteExperiment(dir, "lab: {hand_eye: {translation_mm: 0.7, rotation_deg: 0.08, seed: 4}}\n"));
  EXPECT_TRUE(e.HasArm());
  std::vector<Rigid3d> reported;
  const Scene scene = BuildFrameScene(e, PlanFrame(e, 0), &reported);
  ASSERT_EQ(reported.size(), 1u);
  hand_eye.seed = 4;
  const Rigid3d expected = HandEyeError(hand_eye) * scene.markers[0].cam_from_marker;
  EXPECT_NEAR((reported[0].translation - expected.translation).norm(), 0, 1e-12);
  EXPECT_NEAR(reported[0].rotation.angularDistance(expected.rotation), 0, 1e-12);
  const double moved_deg = reported[0].rotation.angularDistance(scene.markers[0].cam_from_marker.rotation) / kDegToRad;
  EXPECT_NEAR(moved_deg, 0.08, 1e-9);
}

TEST(Lab, JpegCompressesAtTheConfiguredQuality) {
  const std::string dir = testing::MakeTempDir("lab_jpeg");
  const std::string plain = WriteExperiment(dir, "save_images: true\n");
  const std::string jpeg = WriteExperiment(dir, "save_images: true\nlab: {jpeg: {quality: 40}}\n", 1, "jpeg");
  Sweep(plain, dir + "/plain");
  Sweep(jpeg, dir + "/jpeg");
  const ImageU8 ideal = ReadGreyImageFile(dir + "/plain/images/000000.png");
  const ImageU8 compressed = ReadGreyImageFile(dir + "/jpeg/images/000000.png");
  EXPECT_NE(ideal.pixels(), compressed.pixels());
  EXPECT_EQ(JpegRoundTrip(ideal, 40).pixels(), compressed.pixels());
  const auto estimate = JpegQualityFromBytes(EncodeJpeg(ideal, 40));
  ASSERT_TRUE(estimate.has_value());
  EXPECT_EQ(estimate->quality, 40);
}

TEST(Lab, CalibratedIntrinsicsDifferFromTheTruthWithinTheResiduals) {
  // The 640 x 480 camera with its preset optics and sensor (noise, blur).
  const std::string dir = testing::MakeTempDir("lab_calib");
  std::ofstream(dir + "/scene.yaml") << "camera: {preset: " << testing::SourcePath("configs/cameras/jhsm130bs_640x480.yaml")
                                     << "}\nrender: {samples_per_pixel: 4}\nexposure_us: 2000\n"
                                        "light: {illuminance_lux: 3000}\noptics: {defocus: false}\nsensor: {}\n"
                                        "markers: [{family: ring, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265, 0, 0], "
                                        "translation_m: [0, 0, 2]}}]\n";
  const Scene scene = LoadSceneFile(dir + "/scene.yaml", "");
  LabCalibration options;
  options.views = 12;
  options.distance_m = 1.5;
  const LabCalibrationResult result = CalibrateLabCamera(scene, options, "<test>");
  EXPECT_GE(result.views_used, 10);
  EXPECT_GT(result.rms_px, 0.01);
  EXPECT_LT(result.rms_px, 0.5);
  const CameraIntrinsics& truth = scene.camera;
  const CameraIntrinsics& fit = result.calibrated;
  EXPECT_NE(fit.fx, truth.fx);
  // The errors are what the corners' residuals allow: within 4 of OpenCV's standard
  // deviations (which scale with rms_px), and not zero.
  const double errors[4] = {fit.fx - truth.fx, fit.fy - truth.fy, fit.cx - truth.cx, fit.cy - truth.cy};
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(result.std_px[static_cast<size_t>(i)], 0) << i;
    EXPECT_LT(std::abs(errors[i]), 4 * result.std_px[static_cast<size_t>(i)]) << i << ": " << errors[i];
  }
  // Deterministic: the same seed gives the same camera.
  const LabCalibrationResult again = CalibrateLabCamera(scene, options, "<test>");
  EXPECT_EQ(again.calibrated.fx, fit.fx);
}

FrameRow BudgetRow(int64_t frame, const std::string& condition, double t_mm, double r_deg) {
  FrameRow r;
  r.frame = frame;
  r.detector = "ring";
  r.family = "ring";
  r.marker = 0;
  r.group = "budget=" + condition + "/p0";
  r.detected = true;
  r.has_pose = true;
  r.error.translation_norm_mm = t_mm;
  r.error.rotation_geodesic_deg = r_deg;
  return r;
}

TEST(ErrorBudget, SourcesAddTheirVarianceShares) {
  // Two independent sources: ideal 1 mm, a alone rms sqrt(1 + 3), b alone sqrt(1 + 1), lab
  // sqrt(1 + 3 + 1): shares 0.75 and 0.25, no interaction.
  std::vector<FrameRow> rows;
  const std::vector<std::pair<std::string, double>> conditions = {
      {"ideal", 1}, {"lab", std::sqrt(5.0)}, {"without_a", std::sqrt(2.0)}, {"without_b", 2},
      {"only_a", 2}, {"only_b", std::sqrt(2.0)}};
  int64_t frame = 0;
  for (const auto& c : conditions) {
    for (int k = 0; k < 3; ++k) rows.push_back(BudgetRow(frame++, c.first, c.second, 0.1 * c.second));
  }
  const std::optional<ErrorBudget> budget = ComputeErrorBudget(rows);
  ASSERT_TRUE(budget.has_value());
  EXPECT_EQ(budget->reference, "truth");
  EXPECT_EQ(budget->sources, (std::vector<std::string>{"a", "b"}));
  const ErrorBudgetDetector& ring = budget->detectors.at("ring");
  ASSERT_EQ(ring.sources.size(), 2u);
  EXPECT_NEAR(ring.sources[0].translation_mm.share, 0.75, 1e-12);
  EXPECT_NEAR(ring.sources[1].translation_mm.share, 0.25, 1e-12);
  EXPECT_NEAR(ring.sources[0].translation_mm.alone, 1.0, 1e-12);
  EXPECT_NEAR(ring.sources[0].translation_mm.marginal, std::sqrt(5.0) - std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(ring.sources[1].rotation_deg.share, 0.25, 1e-12);
  EXPECT_NEAR(ring.total_translation_mm.interaction, 0, 1e-12);
  // Only the conditions the rows hold.
  EXPECT_EQ(ring.conditions.size(), conditions.size());
  // Rows without conditions have no budget.
  for (FrameRow& r : rows) r.group = "p0";
  EXPECT_FALSE(ComputeErrorBudget(rows).has_value());
}

TEST(ErrorBudget, TheReportHasATableAndAPlot) {
  std::vector<FrameRow> rows;
  int64_t frame = 0;
  for (const char* condition : {"ideal", "lab", "only_jpeg"}) {
    for (int k = 0; k < 2; ++k, ++frame) rows.push_back(BudgetRow(frame, condition, 2.0 + frame, 0.1));
  }
  const std::string dir = testing::MakeTempDir("budget_report");
  const Summary summary = ComputeSummary(rows, SummaryInfo{"t", "", 1, frame, {}});
  ASSERT_TRUE(summary.error_budget.has_value());
  WriteReport(dir, summary, "");
  const std::string md = ReadFileBytes(dir + "/report.md");
  EXPECT_NE(md.find("## Error budget"), std::string::npos);
  EXPECT_NE(md.find("| jpeg |"), std::string::npos);
  EXPECT_NE(md.find("plots/error_budget_ring.svg"), std::string::npos);
  // Two frames a side give an interval; the words say whether it holds 0.
  EXPECT_NE(md.find("resolved |"), std::string::npos);
  const std::string svg = ReadFileBytes(dir + "/plots/error_budget_ring.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("jpeg"), std::string::npos);
  EXPECT_NE(svg.find("<rect"), std::string::npos);
}

}  // namespace
}  // namespace ringsim
