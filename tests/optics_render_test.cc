// The physical camera through the real renderer: defocus of a rendered edge against the
// thin-lens circle of confusion, the centroid of a moving ring against its mid-shutter
// projection (global and rolling shutter), and the inner/outer ring radius ratio h under
// growing exposure (the paper's Figure 6 effect). Small cropped cameras keep it fast: a crop
// is the same intrinsics with the principal point moved, exact for the projection.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/camera_io.h"
#include "core/marker_geometry.h"
#include "render/lens.h"
#include "render/optics.h"
#include "render/physical_camera.h"
#include "scene/physics_config.h"
#include "tests/crop_scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A fronto-parallel ring marker (id 0) at depth z before a grey background plane at the same
// depth, seen by a w x h crop of the paper's camera centred on marker point `look_at_marker_m`.
Scene RingScene(double z_m, double size_mm, int w, int h, const Eigen::Vector2d& look_at_marker_m) {
  Scene scene =
      testing::FacingMarkerCropScene("ring", size_mm, z_m, w, h, look_at_marker_m, "optics_render_test");
  scene.background.reflectance = 0.5;
  scene.background.cam_from_plane = Rigid3d::FromRvecTvec({kPi, 0, 0}, {0, 0, z_m});
  scene.seed = 3;
  return scene;
}

RenderOptions Options(const Scene& scene, int spp = 16) {
  RenderOptions o;
  o.samples_per_pixel = spp;
  o.edge_samples_per_pixel = 256;
  o.sample_seed = scene.seed;
  o.auxiliary = false;
  return o;
}

// --------------------------------------------------------------------------------------
// Defocus: the left edge of the marker sheet (paper 0.9 against background 0.5, both at
// depth z) blurs to a uniform disk of the thin-lens diameter c: its line spread function
// has variance c^2 / 16, plus 1/12 px^2 for the pixel box.
TEST(OpticsRender, DefocusedEdgeMatchesCircleOfConfusion) {
  for (double z : {1.5, 6.0}) {
    // The sheet's left edge at marker y = 7.5 mm, halfway between rings E (y <= -6 mm) and D
    // (y >= 21 mm), so no ink comes within the blur of the rows looked at.
    const double half_sheet_m = 0.045;  // ring sheet: size 90 mm, no quiet zone beyond it
    Scene scene = RingScene(z, 90, 64, 6, {-half_sheet_m, 0.0075});
    ASSERT_NEAR(scene.markers[0].model->HalfExtent_m().x(), half_sheet_m, 1e-12);
    OpticsSettings optics;
    optics.psf = PsfModel::kNone;
    optics.vignetting = VignettingModel::kNone;
    scene.physics.optics = optics;
    const double c_px = CircleOfConfusionPx(scene.camera, optics, z);
    ASSERT_GT(c_px, 3.0);
    const CameraFrame f = RenderCameraFrame(scene, Options(scene));
    std::vector<double> esf(scene.camera.width, 0.0);
    for (int y = 0; y < scene.camera.height; ++y)
      for (int x = 0; x < scene.camera.width; ++x) esf[x] += f.irradiance_lux(x, y);
    double s0 = 0, s1 = 0, s2 = 0;
    for (int x = 0; x + 1 < scene.camera.width; ++x) {
      const double lsf = esf[x + 1] - esf[x];  // dark background left, paper right
      s0 += lsf;
      s1 += lsf * (x + 0.5);
      s2 += lsf * (x + 0.5) * (x + 0.5);
    }
    const double var = s2 / s0 - (s1 / s0) * (s1 / s0) - 1.0 / 12;
    const double measured = 4 * std::sqrt(var);
    std::printf("defocus z = %.2f m: thin-lens c = %.3f px, measured %.3f px\n", z, c_px, measured);
    EXPECT_NEAR(measured / c_px, 1.0, /*coc_tol=*/0.05) << "z " << z;
    EXPECT_NEAR(s1 / s0, (scene.camera.width - 1) / 2.0, 0.1);  // the edge stays put
  }
}

// --------------------------------------------------------------------------------------
// Darkness-weighted centroid of a window (paper level minus value).
Eigen::Vector2d DarkCentroid(const ImageF& img, const Eigen::Vector2d& c, double radius) {
  double paper = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) paper = std::max<double>(paper, img(x, y));
  double s = 0;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      if ((Eigen::Vector2d(x, y) - c).norm() > radius) continue;
      const double w = paper - img(x, y);
      s += w;
      m += w * Eigen::Vector2d(x, y);
    }
  }
  return m / s;
}

TEST(OpticsRender, MovingRingCentroidIsMidShutterProjection) {
  // Ring A of a 90 mm marker at 2 m, moving 1 m/s right and 0.5 m/s down during 1 ms (2.3 px
  // and 1.1 px of smear). A's annulus is symmetric, so its centroid is its centre. The
  // window (24 px) holds A's smeared outer edge (20.5 + 1.3 px) and none of ring E (> 26 px).
  const Eigen::Vector2d a_marker(-0.03, -0.03);
  Scene scene = RingScene(2.0, 90, 72, 72, a_marker);
  scene.background.cam_from_plane.reset();
  MotionSettings motion;
  motion.time_samples = 16;
  motion.velocity_m_per_s = {1.0, 0.5, 0.0};
  scene.physics.motion = motion;
  scene.physics.exposure_us = 1000;
  const Eigen::Vector3d a_cam = scene.markers[0].cam_from_marker * Eigen::Vector3d(a_marker.x(), a_marker.y(), 0);
  const Eigen::Vector2d mid_px = *scene.camera.Project(a_cam);
  const CameraFrame f = RenderCameraFrame(scene, Options(scene, 256));
  const Eigen::Vector2d centroid = DarkCentroid(f.rendered.radiance, mid_px, 24);
  std::printf("moving ring: centroid (%.4f, %.4f), mid-shutter projection (%.4f, %.4f)\n",
              centroid.x(), centroid.y(), mid_px.x(), mid_px.y());
  EXPECT_NEAR((centroid - mid_px).norm(), 0.0, /*centroid_tol_px=*/0.02);
  // The label's open and close poses straddle it by half the travel.
  ASSERT_EQ(f.marker_poses.size(), 1u);
  const Eigen::Vector2d open_px = *scene.camera.Project(f.marker_poses[0].open * Eigen::Vector3d(a_marker.x(), a_marker.y(), 0));
  const Eigen::Vector2d close_px = *scene.camera.Project(f.marker_poses[0].close * Eigen::Vector3d(a_marker.x(), a_marker.y(), 0));
  EXPECT_NEAR((0.5 * (open_px + close_px) - mid_px).norm(), 0.0, 1e-9);
  EXPECT_NEAR((close_px - open_px).x(), 1.0 * 1e-3 * scene.camera.fx / 2.0, 1e-6);
}

TEST(OpticsRender, RollingShutterDelaysEachRow) {
  // With a rolling shutter the ring's rows are seen at their own times: its centroid is the
  // projection at the time of the ring's centre row, not at mid-frame.
  const Eigen::Vector2d a_marker(-0.03, -0.03);
  Scene scene = RingScene(2.0, 90, 72, 96, a_marker);
  scene.camera.cy -= 12;  // ring centre 12 rows above the middle row
  scene.background.cam_from_plane.reset();
  MotionSettings motion;
  motion.time_samples = 8;
  motion.velocity_m_per_s = {1.0, 0.0, 0.0};
  motion.rolling_shutter_line_us = 80;  // 12 rows -> 960 us -> 2.2 px at 1 m/s
  scene.physics.motion = motion;
  scene.physics.exposure_us = 500;
  const Eigen::Vector3d a_cam = scene.markers[0].cam_from_marker * Eigen::Vector3d(a_marker.x(), a_marker.y(), 0);
  const Eigen::Vector2d mid_px = *scene.camera.Project(a_cam);
  const double t_row = (mid_px.y() - 0.5 * (scene.camera.height - 1)) * 80e-6;
  const Eigen::Vector2d expected = *scene.camera.Project(
      PoseAtTime(scene.markers[0].cam_from_marker, motion, t_row) * Eigen::Vector3d(a_marker.x(), a_marker.y(), 0));
  ASSERT_GT((expected - mid_px).norm(), 2.0);
  const CameraFrame f = RenderCameraFrame(scene, Options(scene, 64));
  const Eigen::Vector2d centroid = DarkCentroid(f.rendered.radiance, expected, 24);
  std::printf("rolling shutter: centroid (%.4f, %.4f), row-time projection (%.4f, %.4f)\n",
              centroid.x(), centroid.y(), expected.x(), expected.y());
  // Each row is shifted by v fx / z * (its time): a shear about the ring's centre row, which
  // keeps the centroid on that row's projection.
  EXPECT_NEAR((centroid - expected).norm(), 0.0, /*centroid_tol_px=*/0.02);
}

// --------------------------------------------------------------------------------------
// h = r_outer / r_inner of ring A, from areas below the half level between paper and ink.
double RingRatio(const ImageU16& img, const Eigen::Vector2d& c, double window) {
  double paper = 0, ink = 1e9;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      paper = std::max<double>(paper, img(x, y));
      ink = std::min<double>(ink, img(x, y));
    }
  const double threshold = 0.5 * (paper + ink);
  double dark = 0, hole = 0;
  // The hole: bright pixels closer to the centre than the dark annulus' mean radius.
  double dark_r = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const double r = (Eigen::Vector2d(x, y) - c).norm();
      if (r <= window && img(x, y) < threshold) {
        dark += 1;
        dark_r += r;
      }
    }
  dark_r /= dark;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const double r = (Eigen::Vector2d(x, y) - c).norm();
      if (r < dark_r && img(x, y) >= threshold) hole += 1;
    }
  const double r_inner = std::sqrt(hole / kPi);
  const double r_outer = std::sqrt(r_inner * r_inner + dark / kPi);
  return r_outer / r_inner;
}

TEST(OpticsRender, OverExposureShrinksRingRatio) {
  // The paper's camera (preset optics and sensor: f/4, CMV4000 sensor), a 90 mm ring marker
  // at 3 m (in focus), exposure swept over the paper's 700-6400 us. The light (3000 lx)
  // saturates paper white near 1.8 ms. Two PSFs: the preset's diffraction-limited Airy
  // pattern, and a Gaussian of 1 px for a lens with aberrations (the paper's lens is not
  // characterised).
  const std::string preset = testing::SourcePath("configs/cameras/ts4mcl_180m_25mm.yaml");
  const PhysicsSettings camera = LoadCameraPresetPhysics(preset);
  ASSERT_TRUE(camera.optics && camera.sensor);
  const Eigen::Vector2d a_marker(-0.03, -0.03);
  for (const PsfModel psf : {PsfModel::kDiffraction, PsfModel::kGaussian}) {
    std::vector<double> h_values;
    std::printf("psf %s: exposure_us  h   (paper Fig. 6: h from ~2 toward 1.55)\n",
                psf == PsfModel::kDiffraction ? "Airy f/4" : "Gaussian 1 px");
    for (double exposure_us = 700; exposure_us <= 6400; exposure_us += 950) {
      Scene scene = RingScene(3.0, 90, 48, 48, a_marker);
      scene.background.cam_from_plane.reset();
      scene.physics.optics = camera.optics;
      scene.physics.optics->psf = psf;
      scene.physics.optics->psf_sigma_px = 1.0;
      scene.physics.sensor = camera.sensor;
      scene.physics.sensor->output_bit_depth = 16;
      scene.physics.light = LightSettings();
      scene.physics.light->illuminance_lux = 3000;
      scene.physics.exposure_us = exposure_us;
      const CameraFrame f = RenderCameraFrame(scene, Options(scene));
      const Eigen::Vector3d a_cam =
          scene.markers[0].cam_from_marker * Eigen::Vector3d(a_marker.x(), a_marker.y(), 0);
      const double h = RingRatio(f.grey16, *scene.camera.Project(a_cam), 20);
      double white_e = 0;  // brightest pixel: paper white
      for (float e : f.electrons.pixels()) white_e = std::max<double>(white_e, e);
      std::printf("%20.0f  %.3f  (paper white %.2f x full well)\n", exposure_us, h,
                  white_e / scene.physics.sensor->full_well_e);
      h_values.push_back(h);
    }
    EXPECT_NEAR(h_values.front(), 2.0, 0.1);  // below saturation: the printed 1:2
    for (size_t i = 1; i < h_values.size(); ++i) {
      EXPECT_LE(h_values[i], h_values[i - 1] + 0.01) << "h must not grow with exposure";
    }
    EXPECT_LT(h_values.back(), h_values.front() - 0.1);
  }
}

}  // namespace
}  // namespace ringsim
