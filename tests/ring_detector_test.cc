// The ring detector end to end on rendered ground truth (tests/ring_synth.h rasteriser):
// detection over distance / tilt / roll, centre accuracy, several markers, distortion,
// no false positives on marker-free images, and configuration errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/marker_geometry.h"
#include "core/rng.h"
#include "detector/ring_detector.h"
#include "scene/marker_model.h"
#include "tests/ring_synth.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using testing::FacingPose;
using testing::Median;
using testing::PaperCameraCrop;
using testing::RenderSheets;
using testing::RingMarkerSheet;
using testing::SmallCamera;
using testing::SynthOptions;
using testing::SynthSheet;

// Crop of the paper's camera around the projected sheet, `margin_px` on each side.
CameraIntrinsics CropAround(const SynthSheet& sheet, int margin_px) {
  const CameraIntrinsics full = PaperCameraCrop(0, 0, 2048, 2048);
  double xmin = 1e9, ymin = 1e9, xmax = -1e9, ymax = -1e9;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const auto p = full.Project(sheet.cam_from_marker *
                                  Eigen::Vector3d(sx * sheet.half_extent_m.x(), sy * sheet.half_extent_m.y(), 0));
      xmin = std::min(xmin, p->x()); xmax = std::max(xmax, p->x());
      ymin = std::min(ymin, p->y()); ymax = std::max(ymax, p->y());
    }
  }
  const int x0 = static_cast<int>(std::floor(xmin)) - margin_px;
  const int y0 = static_cast<int>(std::floor(ymin)) - margin_px;
  return PaperCameraCrop(x0, y0, static_cast<int>(std::ceil(xmax)) + margin_px - x0,
                         static_cast<int>(std::ceil(ymax)) + margin_px - y0);
}

struct KeypointErrors {
  std::vector<double> centre_px;  // A..E, per keypoint
  int found = 0, frames = 0, wrong_id = 0;
};

// Matches the detection of id `id` and appends A..E errors; false when not found.
bool Score(const std::vector<MarkerDetection>& dets, int id, const SynthSheet& sheet,
           const CameraIntrinsics& camera, KeypointErrors* errors) {
  ++errors->frames;
  if (dets.size() != 1) return false;
  if (dets[0].id != id) {
    ++errors->wrong_id;
    return false;
  }
  ++errors->found;
  const RingLayout layout = *MakeRingLayout(id, 0.09);
  const auto centres = layout.RingCentres();
  for (int k = 0; k < 5; ++k) {
    const auto truth = camera.Project(sheet.cam_from_marker * centres[k]);
    EXPECT_EQ(dets[0].keypoints[k].name, std::string(1, "ABCDE"[k]));
    errors->centre_px.push_back((dets[0].keypoints[k].image_px - *truth).norm());
  }
  return true;
}

// Distance 0.5-6 m, tilt 0-60 deg, any roll and tilt axis, off-axis positions, ideal
// 16-spp renders. default: always found, median centre error <= 0.02 px; paper: reported.
TEST(RingDetector, GroundTruthSweepNoiseFree) {
  Rng rng(4242);
  KeypointErrors def, pap;
  SynthOptions synth;
  synth.samples_per_side = 4;  // 16 spp
  for (double distance : {0.5, 1.0, 2.0, 3.0, 4.5, 6.0}) {
    for (double tilt_deg : {0.0, 20.0, 40.0, 60.0}) {
      const double lateral = 0.15 * distance;
      const Rigid3d pose = FacingPose(distance, tilt_deg * M_PI / 180, rng.Uniform(0, 2 * M_PI),
                                      rng.Uniform(0, 2 * M_PI), rng.Uniform(-lateral, lateral),
                                      rng.Uniform(-lateral, lateral));
      const SynthSheet sheet = RingMarkerSheet(0, 0.09, pose);
      const CameraIntrinsics camera = CropAround(sheet, 24);
      const ImageU8 image = RenderSheets(camera, {sheet}, synth);
      RingDetectorCounters stats;
      const auto d = DetectRings(image, camera, RingDetectorOptions::Default(), &stats);
      const bool ok = Score(d, 0, sheet, camera, &def);
      // 6 m at 60 deg (r_o 6.8 px, gap A-E 1.2 px) needs the small-marker pass.
      EXPECT_TRUE(ok) << "default missed: distance " << distance << " m, tilt " << tilt_deg
                      << " deg, image " << camera.width << "x" << camera.height << ": segments "
                      << stats.segmentation.accepted << " (discontinuous "
                      << stats.segmentation.rejected_discontinuous << "), ellipses " << stats.fit.accepted
                      << ", pairs rejected ratio/polarity/centre/phi " << stats.pairing.rejected_ratio << "/"
                      << stats.pairing.rejected_polarity << "/" << stats.pairing.rejected_centre << "/"
                      << stats.pairing.rejected_phi << ", rings " << stats.pairing.rings
                      << ", decode line/intersection/geometry/cross-ratio/order "
                      << stats.decode.rejected_line << "/" << stats.decode.rejected_intersection << "/"
                      << stats.decode.rejected_geometry << "/" << stats.decode.rejected_cross_ratio << "/"
                      << stats.decode.rejected_order;
      if (ok && d[0].cam_from_marker) {
        EXPECT_LT((d[0].cam_from_marker->translation - pose.translation).norm(),
                  /*translation_tol_m=*/0.002 * distance * distance);
      }
      Score(DetectRings(image, camera, RingDetectorOptions::Paper()), 0, sheet, camera, &pap);
    }
  }
  std::printf("[ring sweep, noise-free 16 spp] default: found %d/%d, wrong id %d, centre error "
              "median %.4f px, max %.4f px\n",
              def.found, def.frames, def.wrong_id, Median(def.centre_px),
              def.centre_px.empty() ? 0 : *std::max_element(def.centre_px.begin(), def.centre_px.end()));
  std::printf("[ring sweep, noise-free 16 spp] paper:   found %d/%d, wrong id %d, centre error "
              "median %.4f px, max %.4f px\n",
              pap.found, pap.frames, pap.wrong_id, Median(pap.centre_px),
              pap.centre_px.empty() ? 0 : *std::max_element(pap.centre_px.begin(), pap.centre_px.end()));
  EXPECT_EQ(def.found, def.frames);
  EXPECT_LE(Median(def.centre_px), /*centre_tol_px=*/0.02);
  // The perspective-correct centres must beat the paper's mean of ellipse centres.
  if (!pap.centre_px.empty()) {
    EXPECT_LT(Median(def.centre_px), Median(pap.centre_px));
  }
}

// The smallest markers the default preset must find: outer ring radius 5-6 px (marker size
// chosen so that r_o = fx * 0.1 S / z), tilts 0-60 deg, any roll.
TEST(RingDetector, FindsRingsDownToFivePixels) {
  Rng rng(77);
  SynthOptions synth;
  synth.samples_per_side = 4;
  int found_default = 0, found_paper = 0, frames = 0;
  for (double r_o_px : {5.0, 5.5, 6.5}) {
    for (double tilt_deg : {0.0, 30.0, 45.0, 60.0}) {
      for (int rep = 0; rep < 2; ++rep) {
        const double distance = 3.0;
        const double size_m = 10.0 * r_o_px * distance / 4545.45;
        const Rigid3d pose = FacingPose(distance, tilt_deg * M_PI / 180, rng.Uniform(0, 2 * M_PI),
                                        rng.Uniform(0, 2 * M_PI));
        const SynthSheet sheet = RingMarkerSheet(0, size_m, pose);
        const CameraIntrinsics camera = CropAround(sheet, 20);
        const ImageU8 image = RenderSheets(camera, {sheet}, synth);
        ++frames;
        RingDetectorCounters stats;
        const auto d = DetectRings(image, camera, RingDetectorOptions::Default(), &stats);
        const bool ok = d.size() == 1 && d[0].id == 0;
        found_default += ok;
        // The first pass misses 5 px rings at 30-60 deg (the 0.9-1.8 px white gap between the
        // rings of A and E closes under blur + Canny and the outer curves merge); the
        // small-marker pass (2x upsampled windows) finds them.
        EXPECT_TRUE(ok) << "r_o " << r_o_px << " px, tilt " << tilt_deg;
        if (!ok) {
          std::printf("[ring small] missed r_o %.1f px tilt %.0f deg: segments %d (too few %d, discontinuous %d), "
                      "ellipses %d (too small %d), pairs rejected ratio/polarity/centre/phi %d/%d/%d/%d, rings %d, decode "
                      "line/intersection/geometry/cross-ratio/order %d/%d/%d/%d/%d\n",
                      r_o_px, tilt_deg, stats.segmentation.accepted, stats.segmentation.rejected_too_few,
                      stats.segmentation.rejected_discontinuous, stats.fit.accepted, stats.fit.rejected_too_small, stats.pairing.rejected_ratio, stats.pairing.rejected_polarity,
                      stats.pairing.rejected_centre, stats.pairing.rejected_phi, stats.pairing.rings,
                      stats.decode.rejected_line, stats.decode.rejected_intersection,
                      stats.decode.rejected_geometry, stats.decode.rejected_cross_ratio, stats.decode.rejected_order);
        }
        const auto p = DetectRings(image, camera, RingDetectorOptions::Paper());
        found_paper += p.size() == 1 && p[0].id == 0;
      }
    }
  }
  std::printf("[ring small, r_o 5-6.5 px, tilt 0-60] default found %d/%d, paper found %d/%d\n",
              found_default, frames, found_paper, frames);
}

// One frame of the noisy small-marker sample below.
struct SmallNoisyFrame {
  double noise_dn, r_o_px, tilt_deg, size_m;
  Rigid3d pose;
  CameraIntrinsics camera;
  ImageU8 image;
};

// The sample of FindsSmallMarkersUnderNoise: 2 and 4 DN, r_o 5-8 px, tilts 0-60 deg, `reps`
// random tilt axes and rolls per cell, poses from Rng(rng_seed), noise seed noise_seed_base +
// frame index. Calls `use` for the frames in `only` (all when empty); the others are not rendered.
template <typename Use>
void ForSmallNoisyFrames(uint64_t rng_seed, uint64_t noise_seed_base, int reps, const std::vector<int>& only,
                         Use use) {
  Rng rng(rng_seed);
  int index = 0;
  for (double noise : {2.0, 4.0}) {
    for (double r_o_px : {5.0, 5.5, 6.5, 8.0}) {
      for (double tilt_deg : {0.0, 15.0, 30.0, 45.0, 52.0, 60.0}) {
        for (int rep = 0; rep < reps; ++rep, ++index) {
          SmallNoisyFrame f{noise, r_o_px, tilt_deg, 10.0 * r_o_px * 3.0 / 4545.45, Rigid3d(), CameraIntrinsics(), ImageU8()};
          f.pose = FacingPose(3.0, tilt_deg * M_PI / 180, rng.Uniform(0, 2 * M_PI), rng.Uniform(0, 2 * M_PI));
          if (!only.empty() && std::find(only.begin(), only.end(), index) == only.end()) continue;
          const SynthSheet sheet = RingMarkerSheet(0, f.size_m, f.pose);
          f.camera = CropAround(sheet, 20);
          SynthOptions synth;
          synth.samples_per_side = 4;
          synth.noise_sigma_dn = noise;
          synth.seed = noise_seed_base + index;
          f.image = RenderSheets(f.camera, {sheet}, synth);
          use(index, f);
        }
      }
    }
  }
}

// The same floor under sensor-like noise (2 and 4 DN Gaussian on a 0.05 / 0.9 ink / paper
// contrast), r_o 5-8 px, tilt 0-60 deg, random tilt axis and roll, 288 frames: every one found,
// no wrong id (misses are printed with the per-step counts); and on the frames the first pass
// finds, the 2x upsampled detection (what the small-marker pass runs) is as accurate.
// Without SmallMarkerOptions::seed_lone_outer 4 of 1440 frames (this sample over Rng seeds 99 and
// 1-4) were missed, all at 60 deg, r_o 5-5.5 px: every inner curve was lost, so the pass had no
// seed; without the id check on the final keypoints 2 of 1728 (Rng seeds 5-10) had a wrong id.
TEST(RingDetector, FindsSmallMarkersUnderNoise) {
  std::vector<double> first_err, small_err;
  int found = 0, frames = 0, wrong = 0, by_small = 0;
  ForSmallNoisyFrames(99, 1000, 6, {}, [&](int index, const SmallNoisyFrame& f) {
    ++frames;
    const ImageU8& image = f.image;
    const CameraIntrinsics& camera = f.camera;
    RingDetectorCounters stats;
    const auto d = DetectRings(image, camera, RingDetectorOptions::Default(), &stats);
    wrong += d.size() == 1 && d[0].id != 0;
    if (d.size() != 1 || d[0].id != 0) {
      std::printf("[ring small noisy] missed: noise %.0f DN, r_o %.1f px, tilt %.0f deg, frame %d (%zu detections): "
                  "segments %d, ellipses %d, rings %d, decode line/intersection/geometry/cross-ratio/order/duplicate "
                  "%d/%d/%d/%d/%d/%d, small windows %d (retries %d, skipped %d), ids changed/dropped %d/%d\n",
                  f.noise_dn, f.r_o_px, f.tilt_deg, index, d.size(), stats.segmentation.accepted, stats.fit.accepted,
                  stats.pairing.rings, stats.decode.rejected_line, stats.decode.rejected_intersection,
                  stats.decode.rejected_geometry, stats.decode.rejected_cross_ratio, stats.decode.rejected_order,
                  stats.decode.rejected_duplicate, stats.small_windows, stats.small_retries, stats.small_skipped,
                  stats.ids_changed, stats.ids_dropped);
      return;
    }
    ++found;
    by_small += stats.small_markers;
    if (stats.small_markers) return;
    // The same frame through a 2x bicubic upsampling (pixel-centre convention).
    ImageU8 up(2 * image.width(), 2 * image.height());
    cv::resize(cv::Mat(image.height(), image.width(), CV_8UC1, const_cast<uint8_t*>(image.data())),
               cv::Mat(up.height(), up.width(), CV_8UC1, up.data()), cv::Size(up.width(), up.height()),
               0, 0, cv::INTER_CUBIC);
    CameraIntrinsics up_camera = camera;
    up_camera.width *= 2;
    up_camera.height *= 2;
    up_camera.fx *= 2;
    up_camera.fy *= 2;
    up_camera.cx = 2 * camera.cx + 0.5;
    up_camera.cy = 2 * camera.cy + 0.5;
    const auto d2 = DetectRings(up, up_camera, UpsampledPassOptions(RingDetectorOptions::Default(), false));
    if (d2.size() != 1) return;
    const auto centres = MakeRingLayout(0, f.size_m)->RingCentres();
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector2d truth = *camera.Project(f.pose * centres[k]);
      first_err.push_back((d[0].keypoints[k].image_px - truth).norm());
      const Eigen::Vector2d p2 = (d2[0].keypoints[k].image_px - Eigen::Vector2d(0.5, 0.5)) / 2;
      small_err.push_back((p2 - truth).norm());
    }
  });
  std::printf("[ring small noisy, r_o 5-8 px, tilt 0-60, 2-4 DN] found %d/%d (%d by the 2x pass), "
              "wrong id %d; on the first pass's frames, centre error median %.4f px, 2x upsampled %.4f px\n",
              found, frames, by_small, wrong, Median(first_err), Median(small_err));
  EXPECT_EQ(frames, 288);
  EXPECT_EQ(found, frames);
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(by_small, 0);
  EXPECT_GE(small_err.size(), 600u);
  // 1.25, was 1.2: the ratio sat at 0.0125 / 0.0104 = 1.198 before the id check; its tighter id
  // check (max_t_error 0.006 instead of 0.03) sends one more of these frames from the first
  // pass to the 2x pass (51 instead of 50), which leaves the comparison and moves the ratio
  // to 1.002 x 1.2 on the remaining frames.
  EXPECT_LE(Median(small_err), 1.25 * Median(first_err));
}

// Two frames of the same sample (other seeds) where the decoder, on the conic-pencil centres,
// read E's t one code word off (ids 1 and 3 instead of 0; the reported, pose-corrected centres
// read t = 0.5035 and 0.5007). DetectRings checks the id on its final keypoints: a detection is
// relabelled (pose solved again) or, when those keypoints read no id, dropped. Never a wrong id;
// when found, the pose is that of the true layout.
TEST(RingDetector, SmallNoisyFramesNeverGetAWrongId) {
  int frames = 0, found = 0;
  auto check = [&](int index, const SmallNoisyFrame& f) {
    ++frames;
    RingDetectorOptions options = RingDetectorOptions::Default();
    options.size_m = f.size_m;
    RingDetectorCounters stats;
    const auto d = DetectRings(f.image, f.camera, options, &stats);
    ASSERT_LE(d.size(), 1u) << "frame " << index;
    std::printf("[ring small noisy id] frame %d: %s, ids changed / dropped by the keypoint check %d / %d\n", index,
                d.empty() ? "missed" : ("id " + std::to_string(d[0].id)).c_str(), stats.ids_changed, stats.ids_dropped);
    if (d.empty()) return;
    EXPECT_EQ(d[0].id, 0) << "frame " << index;
    ASSERT_TRUE(d[0].cam_from_marker.has_value());
    EXPECT_LT((d[0].cam_from_marker->translation - f.pose.translation).norm(), /*translation_tol_m=*/0.02)
        << "frame " << index;
    ++found;
  };
  ForSmallNoisyFrames(6, 1000 + 7919 * 6, 6, {247}, check);
  ForSmallNoisyFrames(7, 1000 + 7919 * 7, 6, {98}, check);
  EXPECT_EQ(frames, 2);
  EXPECT_GE(found, 1);
}

// Several markers (six ids spread over the decoded code book, neighbours in t among them) in
// one image: each found once, right ids.
TEST(RingDetector, SeveralMarkersNoDuplicates) {
  const RingDetectorOptions options = RingDetectorOptions::Default();
  const int last = options.decode.code_book_size - 1;
  ASSERT_GE(last, 5);
  const std::vector<int> chosen = {0, 1, 4, 5, last / 2, last};  // 0 and 5 are 0.02 apart in t
  std::vector<SynthSheet> sheets;
  Rng rng(5);
  for (int k = 0; k < 6; ++k) {
    const double x = -0.2 + 0.2 * (k % 3), y = k < 3 ? -0.08 : 0.08;
    sheets.push_back(RingMarkerSheet(
        chosen[k], 0.09, FacingPose(1.5, rng.Uniform(0, 0.6), rng.Uniform(0, 6.28), rng.Uniform(0, 6.28), x, y)));
  }
  const CameraIntrinsics camera = PaperCameraCrop(250, 600, 1550, 850);
  const ImageU8 image = RenderSheets(camera, sheets, SynthOptions());
  const auto dets = DetectRings(image, camera, options);
  ASSERT_EQ(dets.size(), chosen.size());
  std::vector<int> ids;
  for (const auto& d : dets) ids.push_back(d.id);
  std::sort(ids.begin(), ids.end());
  std::vector<int> expected = chosen;
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(ids, expected);
}

// Lens distortion: the default preset undistorts the edge points before the conic fits.
TEST(RingDetector, DistortedCamera) {
  CameraIntrinsics camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 600;
  camera.cx = 319.5;
  camera.cy = 239.5;
  camera.distortion = {-0.28, 0.09, 0.001, -0.0005, 0};
  Rng rng(8);
  std::vector<double> errors;
  for (int trial = 0; trial < 6; ++trial) {
    const Rigid3d pose = FacingPose(0.35, rng.Uniform(0, 0.7), rng.Uniform(0, 6.28), rng.Uniform(0, 6.28),
                                    rng.Uniform(-0.1, 0.1), rng.Uniform(-0.07, 0.07));
    const SynthSheet sheet = RingMarkerSheet(0, 0.09, pose);
    const ImageU8 image = RenderSheets(camera, {sheet}, SynthOptions());
    const auto dets = DetectRings(image, camera, RingDetectorOptions::Default());
    ASSERT_EQ(dets.size(), 1u) << "trial " << trial;
    const auto centres = MakeRingLayout(0, 0.09)->RingCentres();
    for (int k = 0; k < 5; ++k) {
      errors.push_back((dets[0].keypoints[k].image_px - *camera.Project(pose * centres[k])).norm());
    }
  }
  std::printf("[ring distorted 640x480] centre error median %.4f px\n", Median(errors));
  EXPECT_LT(Median(errors), /*centre_tol_px=*/0.05);
}

// ---------------------------------------------------------------------------- no false positives
void ExpectNoDetection(const ImageU8& image, const CameraIntrinsics& camera, const std::string& what) {
  for (const auto& [name, options] :
       {std::pair{"default", RingDetectorOptions::Default()}, std::pair{"paper", RingDetectorOptions::Paper()}}) {
    const auto dets = DetectRings(image, camera, options);
    EXPECT_TRUE(dets.empty()) << what << ": " << dets.size() << " false detections (" << name << ")";
  }
}

TEST(RingDetector, NoFalsePositivesOnNoiseAndTextures) {
  const CameraIntrinsics camera = SmallCamera();
  Rng rng(31);
  for (int trial = 0; trial < 4; ++trial) {
    ImageU8 noise(640, 480);
    for (auto& v : noise.pixels()) v = static_cast<uint8_t>(std::clamp(rng.Normal(128, 50), 0.0, 255.0));
    ExpectNoDetection(noise, camera, "gaussian noise");
    // Random discs, rectangles and concentric pairs of random radii (not 1:2 ring markers).
    ImageU8 texture(640, 480, 128);
    for (int k = 0; k < 150; ++k) {
      const int kind = rng.UniformInt(0, 2);
      const double cx = rng.Uniform(0, 640), cy = rng.Uniform(0, 480), r = rng.Uniform(3, 40);
      const double r2 = r * rng.Uniform(0.2, 0.9);
      const uint8_t g = static_cast<uint8_t>(rng.UniformInt(0, 255));
      const uint8_t g2 = static_cast<uint8_t>(rng.UniformInt(0, 255));
      for (int y = std::max(0, static_cast<int>(cy - r)); y < std::min(480, static_cast<int>(cy + r)); ++y) {
        for (int x = std::max(0, static_cast<int>(cx - r)); x < std::min(640, static_cast<int>(cx + r)); ++x) {
          const double d = std::hypot(x - cx, y - cy);
          if (kind == 0 && d <= r) texture(x, y) = g;
          if (kind == 1) texture(x, y) = g;
          if (kind == 2 && d <= r) texture(x, y) = d <= r2 ? g2 : g;
        }
      }
    }
    ExpectNoDetection(texture, camera, "texture");
  }
}

TEST(RingDetector, NoFalsePositivesOnRingDistractors) {
  const CameraIntrinsics camera = SmallCamera();
  const RingLayout layout = *MakeRingLayout(0, 0.09);
  const double s = layout.half_spacing_m();
  const Rigid3d pose = FacingPose(0.6, 0.3, 0.5, 0.7);
  auto render = [&](const std::vector<Eigen::Vector2d>& centres) {
    return RenderSheets(camera, {testing::RingsSheet(centres, layout.inner_radius_m, layout.outer_radius_m,
                                                      0.045, pose)}, SynthOptions());
  };
  ExpectNoDetection(render({{0, 0}}), camera, "one lone ring");
  ExpectNoDetection(render({{-s, -s}, {s, -s}, {s, s}, {-s, s}}), camera, "four rings without E");
  // E off the diagonal, and E on it at a t outside the code book.
  ExpectNoDetection(render({{-s, -s}, {s, -s}, {s, s}, {-s, s}, {-0.4 * s, -0.6 * s}}), camera,
                    "E off the diagonal");
  ExpectNoDetection(render({{-s, -s}, {s, -s}, {s, s}, {-s, s}, {-0.07 * s, -0.07 * s}}), camera,
                    "E at t = 0.93 (no such id)");
  // The mirror image of a marker (B and D swapped) is not a marker.
  const auto c = layout.RingCentres();
  ExpectNoDetection(render({{c[0].y(), c[0].x()}, {c[1].y(), c[1].x()}, {c[2].y(), c[2].x()},
                            {c[3].y(), c[3].x()}, {c[4].y() + 0.01, c[4].x() - 0.01}}),
                    camera, "five rings with E off the AC diagonal");
}

TEST(RingDetector, NoFalsePositivesOnOtherFamilies) {
  const CameraIntrinsics camera = SmallCamera();
  for (const char* family : {"aruco", "apriltag", "checkerboard"}) {
    MarkerSpec spec;
    spec.family = family;
    spec.size_m = 0.09;
    const auto model = CreateMarkerModel(spec, "test");
    const ImageU8 image = RenderSheets(
        camera, {testing::SheetFromModel(model, FacingPose(0.5, 0.4, 1.0, 0.3))}, SynthOptions());
    ExpectNoDetection(image, camera, family);
  }
}

// The small-marker pass's lone outer-sized seeds (SmallMarkerOptions::seed_lone_outer) fire on
// other families' squares; once the first pass has found a marker they are dropped, so a bench
// frame (a ring marker beside a checkerboard, 3-4 m on the paper camera) runs no 2x window.
TEST(RingDetector, LoneOuterSeedsOnlyWhenNothingFound) {
  const CameraIntrinsics camera = PaperCameraCrop(1024 - 300, 1024 - 150, 600, 300);
  MarkerSpec spec;
  spec.family = "checkerboard";
  spec.size_m = 0.09;
  const auto board = CreateMarkerModel(spec, "test");
  const testing::SynthSheet board_sheet =
      testing::SheetFromModel(board, FacingPose(4.0, 0.3, 0.5, 0.2, 0.08, 0));  // squares ~13 px
  const testing::SynthSheet ring_sheet = RingMarkerSheet(0, 0.09, FacingPose(3.0, 0.3, 1.0, 0.4, -0.06, 0));
  SynthOptions synth;
  synth.noise_sigma_dn = 2;
  RingDetectorCounters stats;
  const RingDetectorOptions options = RingDetectorOptions::Default();
  ASSERT_TRUE(options.small.seed_lone_outer);
  const auto alone = DetectRings(RenderSheets(camera, {board_sheet}, synth), camera, options, &stats);
  EXPECT_TRUE(alone.empty());
  // Seeded windows either run or, too many or too large together, skip the pass.
  const int board_windows = stats.small_windows + stats.small_skipped;
  const auto both = DetectRings(RenderSheets(camera, {board_sheet, ring_sheet}, synth), camera, options, &stats);
  ASSERT_EQ(both.size(), 1u);
  std::printf("[ring detector] checkerboard alone: %d small windows (or skipped passes); beside a found ring "
              "marker: %d\n",
              board_windows, stats.small_windows + stats.small_skipped);
  EXPECT_GT(board_windows, 0);  // the board's squares do seed the pass (the test can fail)
  EXPECT_EQ(stats.small_windows + stats.small_skipped, 0);
}

// ---------------------------------------------------------------------------- configuration
// configs/detectors/ring.yaml names the ring detector and sets no option (it documents them),
// so both presets come out of it unchanged and still find a marker.
TEST(RingDetector, ShippedConfigLoads) {
  const DetectorConfigFile file =
      LoadDetectorConfigFile(std::string(RINGSIM_SOURCE_DIR) + "/configs/detectors/ring.yaml");
  EXPECT_EQ(file.detector, "ring");
  EXPECT_FALSE(file.options.has_value());
  const SynthSheet sheet = RingMarkerSheet(0, 0.09, FacingPose(1.5, 0.3, 0.5, 0.2));
  const CameraIntrinsics camera = CropAround(sheet, 20);
  const ImageU8 image = RenderSheets(camera, {sheet}, SynthOptions());
  for (const char* preset : {"paper", "default"}) {
    DetectorRequest request;
    request.name = "ring";
    request.preset = preset;
    request.size_m = 0.09;
    request.options = file.options;
    const auto d = CreateRingDetector(request)->Detect(image, camera);
    ASSERT_EQ(d.size(), 1u) << preset;
    EXPECT_EQ(d[0].id, 0) << preset;
  }
}

TEST(RingDetector, FactoryRejectsBadConfiguration) {
  DetectorRequest request;
  request.name = "ring";
  request.preset = "fast";
  EXPECT_THROW(CreateRingDetector(request), Error);
  request.preset = "paper";
  request.options = ConfigNode::FromString("canny_lo: 3\n", "ring.yaml");
  try {
    CreateRingDetector(request);
    ADD_FAILURE() << "unknown key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ring.yaml"), std::string::npos) << e.what();
  }
  request.options = ConfigNode::FromString("blur_kernel_px: 4\n", "ring.yaml");
  EXPECT_THROW(CreateRingDetector(request), Error);
  request.options = ConfigNode::FromString("h_min: 1.4\nk: 0.08\n", "ring.yaml");
  const auto detector = CreateRingDetector(request);
  EXPECT_EQ(detector->name(), "ring");
  request.size_m = -1;
  request.options.reset();
  EXPECT_THROW(CreateRingDetector(request), Error);
}

}  // namespace
}  // namespace ringsim
