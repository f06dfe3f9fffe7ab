// The benchmark floor on centre noise: with Gaussian grey-level noise of known
// sigma, the RMS scatter of each ring centre over seeded trials is within 1.5x the bound
// 2 sigma_edge / sqrt(N), N the edge points the detector used for that ring
// (RingDetectionDebug::edge_points) and sigma_edge = sigma_grey / |gradient| the
// edge-position noise, |gradient| the slope of the rasterised step along its normal.
//
// Why that sigma_edge: the rasteriser box-filters a sharp step, so along the normal only the
// one pixel the edge crosses changes with the edge position (d value / d position = contrast C
// grey levels per px); its Fisher information is C^2 / sigma^2 per pixel of contour length, and
// an edge point per pixel of contour has sigma_edge = sigma / C at best. A centre from N such
// independent points around a circle has per-axis variance 2 sigma_edge^2 / N, 2-D RMS
// 2 sigma_edge / sqrt(N). The detector's points are ~1.15 per pixel of contour and neighbours
// share pixels (3x3 blur, +-1.5 px centroid), so the information-theoretic N is the contour
// length L of both curves; both ratios are printed, the one against L is the honest floor.
//
// What was in the way (measured here): the conic-pencil centre takes the point from the two
// conics' shapes and carried 3.1-4.2x the bound; the per-point estimate and the fits were
// already near it (mean of the two ellipse centres: 1.5-1.75x). The default preset takes the
// weighted mean of the two ellipse centres plus the perspective offset predicted by a first
// pose (pose_corrected_centres).
//
// Per-ring ratios against L at sigma 4 / 8 grey (24 trials each unless said), what was tried:
// - sub-pixel points (parabola + one gradient centroid pass over +-1.5 px of the 3x3-blurred
//   image), direct fits, N-weighted mean: A..E 1.26/1.20 1.39/1.34 1.39/1.43 1.59/1.50
//   1.39/1.35, mean 1.38 (against N 1.29-1.70).
// - (a)+(b) image-domain ML fit of each ellipse to the grey values (FitEllipseToImage) on the
//   blurred image, erf edge profile: 1.24-1.63, mean 1.42 (worse: the blur correlates the
//   noise of neighbouring pixels, which the fit counts as independent).
// - the same fit on the unblurred image, erf profile: 0.98-1.22, mean 1.08; but noise-free
//   centre median on drawn rings 0.0054 px (the erf is not the box-filtered step's profile).
// - the same with the exact box-pixel profile (a trapezoid along the normal, convolved with a
//   Gaussian of free width): 0.89-1.13, mean 1.01, drawn rings 0.0010 px (was 0.0054),
//   real renders (ring_render_test) 0.0021 px (was 0.0041). Taken (subpixel.image_fit), the
//   curves weighted by the fits' centre variances (d: the weighting by contrast is inside the
//   ML fit). Gauss-Newton steps 2 / 3 / 4: mean 1.02 / 1.01 / 1.01.
//   With the fit the sub-pixel points only start it, decode and give the first pose, so the
//   centroid pass was dropped (real renders 0.0021 px with it, 0.0023 px without; it saves
//   ~1 ms of the bench's "centres" step, which the five rings' fits spend again in "pose").
// - elsewhere, before -> after: ring_detector_test sweep median 0.0048 -> 0.0039 px, small
//   noisy rings first pass 0.0190 -> 0.0104 px; distorted 640x480 (4 spp) 0.0051 -> 0.0058 px,
//   but 0.0016 -> 0.0011 px on the same frames at 12 spp (4 x 4 samples alias the step, which
//   the box model does not); ring_sensor_render_test median 0.0106 -> 0.0094 px, max 0.053 ->
//   0.067 px. Here the 4-spp noise-free error vs truth of E stays ~0.013 px with either method
//   (at 16 spp: 0.0001 px with the fit, 0.0024 px without): the aliasing again.
// - the fit on the 2x bicubic windows of the small-marker pass: 0.0137 px against 0.0125 px
//   without (0.0138 px with the box widened to the sensor pixel): off there (UpsampledPassOptions).
// - not tried for lack of time: (c) Ouellet & Hebert's dual-conic fit on gradients.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/marker_geometry.h"
#include "detector/ring_detector.h"
#include "tests/ring_synth.h"

namespace ringsim {
namespace {

using testing::FacingPose;
using testing::PaperCameraCrop;
using testing::RenderSheets;
using testing::RingMarkerSheet;
using testing::SynthOptions;

TEST(RingNoise, CentreScatterWithinEdgeNoiseBound) {
  // 2 m (the benchmark's 2-4 m), 20 deg tilt: outer ring radius ~20 px on the paper camera.
  const Rigid3d pose = FacingPose(2.0, 20 * M_PI / 180, 0.7, 0.4, 0.01, -0.02);
  const auto sheet = RingMarkerSheet(0, 0.09, pose);
  const CameraIntrinsics full = PaperCameraCrop(0, 0, 2048, 2048);
  const auto c = full.Project(pose.translation);
  const int x0 = static_cast<int>(c->x()) - 150, y0 = static_cast<int>(c->y()) - 150;
  const CameraIntrinsics camera = PaperCameraCrop(x0, y0, 300, 300);
  const RingLayout layout = *MakeRingLayout(0, 0.09);
  std::vector<Eigen::Vector2d> truth;
  for (const auto& p : layout.RingCentres()) truth.push_back(*camera.Project(pose * p));

  // Contour length L of both curves of each ring in the image (720-gon of each projection).
  std::vector<double> contour_px(5, 0);
  for (int k = 0; k < 5; ++k) {
    for (double r : {layout.outer_radius_m, layout.inner_radius_m}) {
      Eigen::Vector2d prev;
      for (int i = 0; i <= 720; ++i) {
        const double a = 2 * M_PI * i / 720;
        const Eigen::Vector2d p = *camera.Project(
            pose * (layout.RingCentres()[k] + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0)));
        if (i > 0) contour_px[k] += (p - prev).norm();
        prev = p;
      }
    }
  }
  SynthOptions synth;
  synth.samples_per_side = 4;
  const RingDetectorOptions options = RingDetectorOptions::Default();
  RingDetectorOptions pencil = options;
  pencil.pose_corrected_centres = false;
  // Without step 8's id check the decoder's own tolerance is the only one: the five-id book
  // with its 0.03 (these frames show id 0), wider than the default 17-id book's.
  pencil.decode.code_book_size = 5;
  pencil.decode.max_t_error = 0.03;
  pencil.decode.candidate_t_error = 0;
  // Noise-free reference: the detector's own bias, removed from the noisy trials so that
  // only the noise-induced scatter is compared with the noise bound.
  RingDetectorCounters stats;
  const auto ref = DetectRings(RenderSheets(camera, {sheet}, synth), camera, options, &stats);
  ASSERT_EQ(ref.size(), 1u);

  // The rasteriser's step is box-filtered by the pixel: a 1 px ramp of slope (paper - ink)
  // * 255 grey levels per px along the normal.
  const double gradient = (synth.paper - synth.ink) * 255.0;
  // 64 trials: an RMS of a 2-D error over them is uncertain by ~9% (1 / sqrt(2 * 64)), and the
  // per-ring ratios (0.89-1.13) sit > 30% below the floor 1.5.
  constexpr int kTrials = 64;
  // Per keypoint A..E: RMS scatter about the noise-free detection, and the mean N.
  auto run = [&](const RingDetectorOptions& options, const char* label, double sigma_grey,
                 std::vector<double>* rms, std::vector<double>* n_mean, std::vector<double>* ratio_n,
                 std::vector<double>* ratio_l) {
    std::vector<double> sum_sq(5, 0), sum_sq_truth(5, 0);
    n_mean->assign(5, 0);
    for (int t = 0; t < kTrials; ++t) {
      synth.noise_sigma_dn = sigma_grey;
      synth.seed = 1000 + t;
      const auto found = DetectRingsWithDebug(RenderSheets(camera, {sheet}, synth), camera, options, &stats);
      std::vector<MarkerDetection> d;
      for (const auto& r : found) d.push_back(r.detection);
      if (d.size() != 1 || d[0].id != 0) {
        ADD_FAILURE() << "sigma " << sigma_grey << " trial " << t << ": " << d.size() << " markers";
        return;
      }
      for (int k = 0; k < 5; ++k) {
        sum_sq[k] += (d[0].keypoints[k].image_px - ref[0].keypoints[k].image_px).squaredNorm();
        sum_sq_truth[k] += (d[0].keypoints[k].image_px - truth[k]).squaredNorm();
        (*n_mean)[k] += found[0].debug.edge_points[k] / static_cast<double>(kTrials);
      }
    }
    rms->assign(5, 0);
    ratio_n->assign(5, 0);
    ratio_l->assign(5, 0);
    for (int k = 0; k < 5; ++k) {
      (*rms)[k] = std::sqrt(sum_sq[k] / kTrials);
      const double sigma_edge = sigma_grey / gradient;
      const double bound = 2 * sigma_edge / std::sqrt((*n_mean)[k]);
      const double bound_l = 2 * sigma_edge / std::sqrt(contour_px[k]);
      std::printf("[ring noise] %s sigma %.0f grey, %c: N %.0f, L %.0f px, sigma_edge %.4f px, scatter RMS "
                  "%.4f px, error vs truth RMS %.4f px, bound 2 sigma_edge/sqrt(N) %.4f px, "
                  "ratio %.2f, against L %.2f (floor 1.5)\n",
                  label, sigma_grey, "ABCDE"[k], (*n_mean)[k], contour_px[k], sigma_edge, (*rms)[k],
                  std::sqrt(sum_sq_truth[k] / kTrials), bound, (*rms)[k] / bound, (*rms)[k] / bound_l);
      (*ratio_l)[k] = (*rms)[k] / bound_l;
      (*ratio_n)[k] = (*rms)[k] / bound;
    }
  };
  std::vector<double> rms4, rms8, n4, n8, rn4, rn8, rl4, rl8, prms, pn, prn, prl;
  run(options, "default", 4, &rms4, &n4, &rn4, &rl4);
  run(options, "default", 8, &rms8, &n8, &rn8, &rl8);
  run(pencil, "pencil centres", 8, &prms, &pn, &prn, &prl);
  ASSERT_EQ(rms8.size(), 5u);
  ASSERT_EQ(rms4.size(), 5u);
  ASSERT_EQ(prms.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_GT(n8[k], 100) << "ABCDE"[k];  // both curves of a ~20 px ring
    EXPECT_GT(rms4[k], 0) << "ABCDE"[k];  // the noise reaches the centre (the test can see it)
    // Small-noise regime: the scatter is linear in sigma (doubling sigma doubles it).
    EXPECT_GT(rms8[k] / rms4[k], 1.5) << "ABCDE"[k];
    EXPECT_LT(rms8[k] / rms4[k], 2.7) << "ABCDE"[k];
    // The floor per ring, against L and against the detector's point count N.
    EXPECT_LE(rl4[k], 1.5) << "ABCDE"[k];
    EXPECT_LE(rl8[k], 1.5) << "ABCDE"[k];
    EXPECT_LE(rn4[k], 1.5) << "ABCDE"[k];
    EXPECT_LE(rn8[k], 1.5) << "ABCDE"[k];
    // The conic-pencil centres it replaced are much noisier (3-4x the bound).
    EXPECT_GT(prms[k], 1.6 * rms8[k]) << "ABCDE"[k];
  }
  double mean_l = 0;
  for (int k = 0; k < 5; ++k) mean_l += (rl4[k] + rl8[k]) / 10;
  std::printf("[ring noise] default: mean ratio against 2 sigma_edge / sqrt(L) %.2f (floor 1.5)\n", mean_l);
  EXPECT_LE(mean_l, 1.5);  // the floor, against the information in the image
}

}  // namespace
}  // namespace ringsim
