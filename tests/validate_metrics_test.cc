// Metrics on hand-made detections with known errors.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "validate/metrics.h"

namespace ringsim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

Rigid3d FacingPose(double distance_m) {
  return Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0.1, -0.05, distance_m));
}

Eigen::Quaterniond AboutAxis(const Eigen::Vector3d& axis, double angle_deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle_deg * kDegToRad, axis.normalized()));
}

CameraIntrinsics TestCamera() {
  CameraIntrinsics c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 800;
  c.cx = 319.5;
  c.cy = 239.5;
  return c;
}

TruthMarker MakeTruth(const std::string& family, int id, const Rigid3d& cam_from_marker,
                      const CameraIntrinsics& camera) {
  TruthMarker t;
  t.family = family;
  t.id = id;
  t.size_m = 0.09;
  t.cam_from_marker = cam_from_marker;
  for (const auto& [name, x, y] : std::vector<std::tuple<std::string, double, double>>{
           {"A", -0.03, -0.03}, {"B", 0.03, -0.03}, {"C", 0.03, 0.03}, {"D", -0.03, 0.03}}) {
    TruthKeypoint kp;
    kp.name = name;
    kp.marker_m = Eigen::Vector3d(x, y, 0);
    kp.image_px = camera.Project(cam_from_marker * kp.marker_m);
    t.keypoints.push_back(kp);
  }
  return t;
}

MarkerDetection DetectionAt(const TruthMarker& truth, const CameraIntrinsics& camera, int id,
                            const Eigen::Vector2d& shift_px = Eigen::Vector2d::Zero()) {
  MarkerDetection d;
  d.family = truth.family;
  d.id = id;
  d.centre_px = *camera.Project(truth.cam_from_marker.translation_m) + shift_px;
  for (const auto& kp : truth.keypoints) d.keypoints.push_back({kp.name, *kp.image_px + shift_px});
  d.cam_from_marker = truth.cam_from_marker.ToRigid();
  return d;
}

TEST(PoseError, OneDegreeAboutX) {
  const Rigid3d truth = FacingPose(2.0);
  const Rigid3d estimate(AboutAxis(Eigen::Vector3d::UnitX(), 1.0) * truth.rotation,
                         truth.translation);
  const PoseError e = ComputePoseError(estimate, truth);
  EXPECT_NEAR(e.rotation_geodesic_deg, 1.0, 1e-9);
  EXPECT_NEAR(e.rotation_deg.x(), 1.0, 1e-9);
  EXPECT_NEAR(e.rotation_deg.y(), 0.0, 1e-9);
  EXPECT_NEAR(e.rotation_deg.z(), 0.0, 1e-9);
  EXPECT_NEAR(e.translation_norm_mm, 0.0, 1e-9);
}

TEST(PoseError, SignedPerAxisRotationAndTranslation) {
  const Rigid3d truth = FacingPose(3.0);
  const Rigid3d estimate(AboutAxis(Eigen::Vector3d::UnitZ(), -2.5) * truth.rotation,
                         truth.translation + Eigen::Vector3d(0.001, -0.002, 0.004));
  const PoseError e = ComputePoseError(estimate, truth);
  EXPECT_NEAR(e.rotation_deg.z(), -2.5, 1e-9);
  EXPECT_NEAR(e.rotation_geodesic_deg, 2.5, 1e-9);
  EXPECT_NEAR(e.translation_mm.x(), 1.0, 1e-9);
  EXPECT_NEAR(e.translation_mm.y(), -2.0, 1e-9);
  EXPECT_NEAR(e.translation_mm.z(), 4.0, 1e-9);
  EXPECT_NEAR(e.translation_norm_mm, std::sqrt(21.0), 1e-9);
}

TEST(PoseError, RandomAxisAngleRoundTrip) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d axis(rng.Normal(), rng.Normal(), rng.Normal());
    const double angle_deg = rng.Uniform(0.01, 179.0);
    const Rigid3d truth(Eigen::Quaterniond::UnitRandom(), Eigen::Vector3d(0, 0, 2));
    const Rigid3d estimate(AboutAxis(axis, angle_deg) * truth.rotation, truth.translation);
    const PoseError e = ComputePoseError(estimate, truth);
    EXPECT_NEAR(e.rotation_geodesic_deg, angle_deg, 1e-7);
    EXPECT_NEAR((e.rotation_deg - axis.normalized() * angle_deg).norm(), 0, 1e-6);
  }
}

TEST(PoseError, FlipAppearsAsLargeGeodesicError) {
  // The mirror planar solution: marker tilted +30 deg instead of -30 deg about y.
  const Rigid3d truth(AboutAxis(Eigen::Vector3d::UnitY(), 30) * FacingPose(2).rotation,
                      Eigen::Vector3d(0, 0, 2));
  const Rigid3d mirror(AboutAxis(Eigen::Vector3d::UnitY(), -30) * FacingPose(2).rotation,
                       Eigen::Vector3d(0, 0, 2));
  EXPECT_NEAR(ComputePoseError(mirror, truth).rotation_geodesic_deg, 60.0, 1e-9);
}

TEST(KeypointError, MeanShift) {
  const auto camera = TestCamera();
  const TruthMarker truth = MakeTruth("ring", 0, FacingPose(2), camera);
  const MarkerDetection d = DetectionAt(truth, camera, 0, Eigen::Vector2d(3, 4));
  ASSERT_TRUE(KeypointErrorPx(d, truth).has_value());
  EXPECT_NEAR(*KeypointErrorPx(d, truth), 5.0, 1e-9);
  MarkerDetection renamed = d;
  for (auto& kp : renamed.keypoints) kp.name += "_other";
  EXPECT_FALSE(KeypointErrorPx(renamed, truth).has_value());
}

TEST(Match, HitMissWrongIdFalsePositive) {
  const auto camera = TestCamera();
  const Rigid3d left = Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(-0.3, 0, 2));
  const Rigid3d right = Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0.3, 0, 2));
  const std::vector<TruthMarker> truths = {MakeTruth("aruco", 3, left, camera),
                                           MakeTruth("aruco", 5, right, camera)};
  // Detection 0: id 3 on the left marker (hit). Detection 1: id 7 on the right (wrong id).
  // Detection 2: id 3 again, far from any marker (false positive).
  std::vector<MarkerDetection> dets = {DetectionAt(truths[0], camera, 3),
                                       DetectionAt(truths[1], camera, 7),
                                       DetectionAt(truths[0], camera, 3, Eigen::Vector2d(0, 200))};
  const FrameMatch m = MatchDetections(truths, dets, camera);
  ASSERT_EQ(m.truths.size(), 2u);
  EXPECT_EQ(m.truths[0].detection_index, 0);
  EXPECT_EQ(m.truths[1].detection_index, -1);
  EXPECT_TRUE(m.truths[1].wrong_id);
  EXPECT_EQ(m.wrong_ids, 1);
  ASSERT_EQ(m.false_positive_indices.size(), 1u);
  EXPECT_EQ(m.false_positive_indices[0], 2);
}

TEST(Match, RightIdOutsideGateIsNotAHit) {
  const auto camera = TestCamera();
  const std::vector<TruthMarker> truths = {MakeTruth("ring", 0, FacingPose(2), camera)};
  const std::vector<MarkerDetection> dets = {
      DetectionAt(truths[0], camera, 0, Eigen::Vector2d(150, 0))};
  const FrameMatch m = MatchDetections(truths, dets, camera);
  EXPECT_EQ(m.truths[0].detection_index, -1);
  EXPECT_FALSE(m.truths[0].wrong_id);
  EXPECT_EQ(m.false_positive_indices.size(), 1u);
}

TEST(Match, TwoSameIdPicksNearest) {
  const auto camera = TestCamera();
  const std::vector<TruthMarker> truths = {MakeTruth("ring", 0, FacingPose(2), camera)};
  const std::vector<MarkerDetection> dets = {
      DetectionAt(truths[0], camera, 0, Eigen::Vector2d(6, 0)),
      DetectionAt(truths[0], camera, 0, Eigen::Vector2d(1, 0))};
  const FrameMatch m = MatchDetections(truths, dets, camera);
  EXPECT_EQ(m.truths[0].detection_index, 1);
  EXPECT_EQ(m.false_positive_indices, std::vector<int>{0});
}

TEST(Stats, KnownSample) {
  const Stats s = ComputeStats({1, 2, 3, 4, 10});
  EXPECT_EQ(s.n, 5);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(130.0 / 5));
  EXPECT_DOUBLE_EQ(s.p95, 4 + 0.8 * 6);  // position 0.95 * 4 = 3.8
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(50.0 / 4));  // squared deviations 9+4+1+0+36
  EXPECT_DOUBLE_EQ(s.max, 10);
  EXPECT_TRUE(std::isnan(ComputeStats({}).mean));
}

TEST(Stats, BiasAndSpreadKeptApart) {
  // A constant offset of (1, -2, 0) plus symmetric +-0.5 noise on x: bias (1, -2, 0), std only on x.
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 100; ++i) v.emplace_back(1 + (i % 2 ? 0.5 : -0.5), -2, 0);
  const BiasSpread b = ComputeBiasSpread(v);
  EXPECT_NEAR(b.bias.x(), 1, 1e-12);
  EXPECT_NEAR(b.bias.y(), -2, 1e-12);
  EXPECT_NEAR(b.std.x(), 0.5 * std::sqrt(100.0 / 99), 1e-12);
  EXPECT_NEAR(b.std.y(), 0, 1e-12);
  EXPECT_NEAR(b.mean_abs.y(), 2, 1e-12);
}

TEST(Relative, StaticMarkerDeviationIsMotionOfEstimate) {
  const Rigid3d truth = FacingPose(2);
  const Rigid3d est_ref(truth.rotation, truth.translation + Eigen::Vector3d(0.005, 0, 0));
  const Rigid3d est(AboutAxis(Eigen::Vector3d::UnitY(), 0.5) * truth.rotation,
                    truth.translation + Eigen::Vector3d(0.006, 0.002, 0));
  const PoseError e = RelativePoseDeviation(est, est_ref, truth, truth);
  EXPECT_NEAR(e.translation_mm.x(), 1.0, 1e-9);
  EXPECT_NEAR(e.translation_mm.y(), 2.0, 1e-9);
  EXPECT_NEAR(e.rotation_deg.y(), 0.5, 1e-9);
  EXPECT_NEAR(e.rotation_geodesic_deg, 0.5, 1e-9);
}

TEST(Relative, ExactMoveHasNoDeviationEvenWithConstantBias) {
  // A detector with a constant 3 mm bias measures moves exactly: the protocol cancels bias.
  Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Rigid3d truth_ref = FacingPose(rng.Uniform(1, 4));
    const Rigid3d truth(AboutAxis(Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()),
                                  rng.Uniform(0, 40)) * truth_ref.rotation,
                        truth_ref.translation + Eigen::Vector3d(rng.Uniform(-0.2, 0.2), 0, 0));
    const Eigen::Vector3d bias(0.003, 0, 0);
    const PoseError e = RelativePoseDeviation(Rigid3d(truth.rotation, truth.translation + bias),
                                              Rigid3d(truth_ref.rotation, truth_ref.translation + bias),
                                              truth, truth_ref);
    EXPECT_NEAR(e.translation_norm_mm, 0, 1e-9);
    EXPECT_NEAR(e.rotation_geodesic_deg, 0, 1e-6);
  }
  EXPECT_NEAR(Eq17Euclidean(Eigen::Vector3d(3, 4, 12)), 13, 1e-12);
}

}  // namespace
}  // namespace ringsim
