// The ring detector at steep tilts on the physical camera: the scene of the section 5.1 tilt
// sweep (configs/experiments/sec5_1_tilt.yaml: scenes/paper_2048_physical.yaml, the
// ts4mcl_180m_25mm optics with defocus (focus 3 m, f/4) and the CMV4000 sensor model at 3000 lx
// and 2000 us, 16-bit output read as 8 bits like the sweep), the 90 mm marker at 2 m turned
// 72-80 deg about the camera Y axis. There r_o is ~20 px along the major axis but the black band
// is < 2.5 px wide along the minor axis. Fast: each frame is a 192 x 320 crop of the sensor
// around the marker (same intrinsics, shifted principal point).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "detector/ring_detector.h"
#include "render/frame_job.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

struct SteepFrame {
  ImageU8 image;
  CameraIntrinsics camera;
  std::map<std::string, Eigen::Vector2d> truth;  // A..E
};

SteepFrame RenderSteep(const Scene& base, double yaw_deg, int index, uint64_t seed) {
  Scene scene = base;
  const Eigen::Quaterniond facing(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  scene.markers[0].cam_from_marker =
      Rigid3d(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()) * facing, Eigen::Vector3d(0, 0, 2));
  constexpr int kW = 192, kH = 320;
  const int x0 = static_cast<int>(std::lround(base.camera.cx)) - kW / 2;
  const int y0 = static_cast<int>(std::lround(base.camera.cy)) - kH / 2;
  scene.camera.width = kW;
  scene.camera.height = kH;
  scene.camera.cx = base.camera.cx - x0;
  scene.camera.cy = base.camera.cy - y0;
  FrameJobOptions job;
  job.threads = 1;
  const FrameInMemory frame = RenderFrameToMemory(scene, index, seed, job);
  SteepFrame f{GreyU8(frame), scene.camera, {}};
  for (const TruthKeypoint& k : frame.truth.markers.at(0).keypoints) {
    if (k.image_px) f.truth[k.name] = *k.image_px;
  }
  return f;
}

// 72 deg (8 noise seeds) must always be found (6 of 8 were without RingDetectorOptions::
// median_retry); 74 deg (8 seeds) and 76-80 deg (3 seeds each) are printed: there the first pass
// finds 0-4 of the five rings (the sensor's dark outliers on the ~2 px band break the inner
// curves or join them to the outer ones; at 78-80 deg not even the outer curves pair), and
// neither the 2x small-marker pass (blur 0.6-2 px, Canny 10-40, 2-4x, tried) nor the medians
// recover most of 76-80 deg. Never a wrong id or a second detection; found markers have
// centres within 0.3 px of the label at 72 deg, 0.5 px beyond.
TEST(RingSteepTilt, PhysicalCameraAt72To80Degrees) {
  const Scene base = LoadSceneFile(testing::SourcePath("configs/experiments/scenes/paper_2048_physical.yaml"),
                                   testing::SourcePath("configs/cameras"));
  ASSERT_TRUE(base.physics.sensor.has_value());
  ASSERT_EQ(base.camera.width, 2048);
  std::map<double, int> found, frames;
  int index = 0, wrong = 0, median_found = 0;
  for (double yaw : {72.0, 74.0, 76.0, 78.0, 80.0}) {
    for (int rep = 0; rep < (yaw <= 74.0 ? 8 : 3); ++rep, ++index) {
      const SteepFrame f = RenderSteep(base, yaw, index, 5110 + 97 * index);
      ++frames[yaw];
      RingDetectorCounters stats;
      const auto dets = DetectRings(f.image, f.camera, RingDetectorOptions::Default(), &stats);
      ASSERT_LE(dets.size(), 1u) << yaw << " deg rep " << rep;
      const bool ok = dets.size() == 1 && dets[0].id == 0;
      wrong += dets.size() == 1 && dets[0].id != 0;
      double worst = 0;
      if (ok) {
        ++found[yaw];
        median_found += stats.median_retries > 0;
        for (const auto& k : dets[0].keypoints) {
          if (k.name == "F") continue;
          ASSERT_TRUE(f.truth.count(k.name)) << k.name;
          worst = std::max(worst, (k.image_px - f.truth.at(k.name)).norm());
        }
        // The 5 x 5 median of median_retry moves centres by up to ~0.3 px at 74 deg.
        EXPECT_LT(worst, yaw <= 72.0 ? 0.3 : 0.5) << yaw << " deg rep " << rep;
      }
      std::printf("[ring steep tilt] %.0f deg rep %d: %s, worst centre %.3f px; rings %d, ellipses %d; "
                  "small windows %d (retries %d), small markers %d, gap / median retries %d / %d, %.1f ms\n",
                  yaw, rep, ok ? "found" : "missed", worst, stats.pairing.rings, stats.fit.accepted,
                  stats.small_windows, stats.small_retries, stats.small_markers, stats.gap_retries,
                  stats.median_retries, stats.total_ms);
    }
  }
  std::printf("[ring steep tilt, physical camera] found 72 deg %d/%d, 74 deg %d/%d, 76 deg %d/%d, 78 deg %d/%d, "
              "80 deg %d/%d (%d by the median retry), wrong id %d\n",
              found[72], frames[72], found[74], frames[74], found[76], frames[76], found[78], frames[78], found[80],
              frames[80], median_found, wrong);
  EXPECT_EQ(found[72], frames[72]);
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace ringsim
