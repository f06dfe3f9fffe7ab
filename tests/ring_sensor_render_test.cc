// The ring detector on the real renderer with the physical camera of a preset (the paper's
// ts4mcl_180m_25mm: diffraction PSF at f/4, cos^4 vignetting, the CMV4000 sensor model with
// shot, read, dark, DSNU and PRNU noise, 10-bit ADC, 8-bit output), scored against the frame
// label. Distance 0.5-6 m, tilt 0-60 deg, random tilt axis and roll. Fast: each frame is a
// crop of the 2048 x 2048 sensor around the marker (same intrinsics, shifted principal point),
// 4 spp. Defocus is off: with the preset's focus at 3 m and f/4 the blur circle at 0.5 m is
// ~48 px, wider than the ring, which no detector setting can undo.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "core/rng.h"
#include "detector/ring_detector.h"
#include "render/frame_job.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using testing::Median;

Rigid3d Pose(double distance_m, double tilt_deg, double axis_deg, double roll_deg, double x_m,
             double y_m) {
  const double d2r = M_PI / 180;
  const Eigen::Vector3d axis(std::cos(axis_deg * d2r), std::sin(axis_deg * d2r), 0);
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(tilt_deg * d2r, axis) *
                             Eigen::AngleAxisd(roll_deg * d2r, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  return Rigid3d(r, Eigen::Vector3d(x_m, y_m, distance_m));
}

TEST(RingSensorRender, FindsMarkerOverDistanceAndTiltWithSensorModel) {
  const std::string dir = testing::MakeTempDir("ring_sensor_render");
  const std::string path = dir + "/scene.yaml";
  std::ofstream(path)
      << "camera: {preset: ts4mcl_180m_25mm}\n"
         "render: {samples_per_pixel: 4}\n"
         "markers:\n"
         "  - {family: ring, id: 0, size_mm: 90,\n"
         "     cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 2]}}\n"
         "background: {reflectance: 0.4, distance_m: 8}\n"
         "exposure_us: 2000\n"
         "light: {illuminance_lux: 3000}\n"
         "optics: {defocus: false}\n"
         "sensor: {}\n"
         "seed: 3\n";
  const Scene base = LoadSceneFile(path, testing::SourcePath("configs/cameras"));
  ASSERT_TRUE(base.physics.sensor.has_value());
  ASSERT_EQ(base.camera.width, 2048);
  Rng rng(60606);
  std::vector<double> errors;
  int found = 0, frames = 0, wrong = 0, paper_found = 0;
  for (double distance : {0.5, 1.0, 2.0, 3.0, 4.5, 6.0}) {
    for (int rep = 0; rep < 2; ++rep) {
      // One tilt in [0, 30) and one in [45, 60] per distance.
      const double tilt = rep == 0 ? rng.Uniform(0, 30) : rng.Uniform(45, 60);
      const double lateral = 0.1 * distance;
      const Rigid3d pose = Pose(distance, tilt, rng.Uniform(0, 360), rng.Uniform(0, 360),
                                rng.Uniform(-lateral, lateral), rng.Uniform(-lateral, lateral));
      Scene scene = base;
      scene.markers[0].cam_from_marker = pose;
      // Crop of the full sensor around the projected sheet (+ quiet margin).
      double xmin = 1e9, ymin = 1e9, xmax = -1e9, ymax = -1e9;
      for (double sx : {-0.05, 0.05}) {
        for (double sy : {-0.05, 0.05}) {
          const auto p = base.camera.Project(pose * Eigen::Vector3d(sx, sy, 0));
          ASSERT_TRUE(p.has_value());
          xmin = std::min(xmin, p->x()); xmax = std::max(xmax, p->x());
          ymin = std::min(ymin, p->y()); ymax = std::max(ymax, p->y());
        }
      }
      const int x0 = std::max(0, static_cast<int>(xmin) - 16);
      const int y0 = std::max(0, static_cast<int>(ymin) - 16);
      const int x1 = std::min(2048, static_cast<int>(xmax) + 17);
      const int y1 = std::min(2048, static_cast<int>(ymax) + 17);
      scene.camera.width = x1 - x0;
      scene.camera.height = y1 - y0;
      scene.camera.cx = base.camera.cx - x0;
      scene.camera.cy = base.camera.cy - y0;
      FrameJobOptions job;
      job.threads = 1;
      const FrameInMemory frame = RenderFrameToMemory(scene, frames, 9000 + frames, job);
      ++frames;
      const ImageU8 image = GreyU8(frame);
      std::map<std::string, Eigen::Vector2d> label;
      for (const TruthKeypoint& k : frame.truth.markers.at(0).keypoints) {
        if (k.image_px) label[k.name] = *k.image_px;
      }
      RingDetectorCounters stats;
      const auto dets = DetectRings(image, scene.camera, RingDetectorOptions::Default(), &stats);
      const auto paper = DetectRings(image, scene.camera, RingDetectorOptions::Paper());
      paper_found += paper.size() == 1 && paper[0].id == 0;
      const bool ok = dets.size() == 1 && dets[0].id == 0;
      wrong += dets.size() == 1 && dets[0].id != 0;
      EXPECT_TRUE(ok) << distance << " m, tilt " << tilt << " deg: " << dets.size()
                      << " detections, " << image.width() << "x" << image.height();
      if (!ok) continue;
      ++found;
      double worst = 0;
      for (const auto& k : dets[0].keypoints) {
        if (k.name.size() != 1 || k.name[0] < 'A' || k.name[0] > 'E') continue;
        ASSERT_TRUE(label.count(k.name));
        const double e = (k.image_px - label.at(k.name)).norm();
        errors.push_back(e);
        worst = std::max(worst, e);
      }
      EXPECT_LT(worst, 0.3) << distance << " m, tilt " << tilt;
      std::printf("[ring sensor render] %.1f m tilt %4.1f deg %4dx%-4d: worst centre %.4f px%s\n",
                  distance, tilt, image.width(), image.height(), worst,
                  stats.small_markers ? " (small-marker pass)" : "");
    }
  }
  std::printf("[ring sensor render, ts4mcl sensor model, 0.5-6 m, tilt 0-60] default found %d/%d, "
              "wrong id %d, A..E centre error median %.4f px max %.4f px; paper found %d/%d\n",
              found, frames, wrong, Median(errors),
              errors.empty() ? 0.0 : *std::max_element(errors.begin(), errors.end()), paper_found,
              frames);
  EXPECT_EQ(found, frames);
  EXPECT_EQ(wrong, 0);
  EXPECT_LE(Median(errors), 0.05);
}

}  // namespace
}  // namespace ringsim
