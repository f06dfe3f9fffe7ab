// Thin-lens sampling against the circle of confusion: a straight edge on a plane at depth z,
// seen through aperture samples, blurs to the uniform-disk edge of diameter c (its line
// spread function has variance c^2 / 16); and the aperture map is uniform on the disk.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/camera.h"
#include "core/rng.h"
#include "render/lens.h"
#include "render/motion.h"

namespace ringsim {
namespace {

CameraIntrinsics PaperCamera(int width, int height) {
  CameraIntrinsics cam;
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = 25.0 / 5.5e-3;  // 4545 px: the paper's 25 mm lens on 5.5 um pixels
  cam.cx = (width - 1) / 2.0;
  cam.cy = (height - 1) / 2.0;
  return cam;
}

TEST(OpticsLens, CircleOfConfusionIsTheThinLensFormula) {
  const CameraIntrinsics cam = PaperCamera(64, 64);
  OpticsSettings optics;  // 25 mm f/4 at 3 m
  EXPECT_EQ(CircleOfConfusionPx(cam, optics, 3.0), 0.0);
  // c = D f / (s - f) |z - s| / z on the sensor, over the pitch; fx stands for v / p.
  const double f = 0.025, d = f / 4, s = 3.0, p = 5.5e-6;
  for (double z : {0.5, 1.5, 2.0, 5.0, 7.2}) {
    const double c_sensor_px = d * f / (s - f) * std::abs(z - s) / z / p;
    const double v_over_f = s / (s - f);
    EXPECT_NEAR(CircleOfConfusionPx(cam, optics, z) * v_over_f, c_sensor_px, 1e-9) << z;
  }
}

TEST(OpticsLens, ConcentricMapIsUniformOnTheDisk) {
  Rng rng(5);
  const int n = 200000;
  int inside_half = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = ConcentricSampleDisk({rng.Uniform(), rng.Uniform()});
    ASSERT_LE(p.norm(), 1.0 + 1e-12);
    inside_half += p.norm() < 0.5;
    mean += p;
  }
  EXPECT_NEAR(inside_half / double(n), 0.25, 0.005);  // area fraction of radius 1/2
  EXPECT_LT((mean / n).norm(), 0.01);
}

// Renders one row across a vertical edge (white for X < 0) on a fronto-parallel plane at
// depth z, with stratified pixel and aperture samples, and measures the blur diameter as
// 4 x the standard deviation of the line spread function, after removing the pixel box.
double MeasuredBlurDiameterPx(const CameraIntrinsics& cam, const OpticsSettings& optics, double z) {
  const int n = 24;  // n x n aperture strata, n pixel strata in x
  std::vector<double> esf(cam.width);
  for (int x = 0; x < cam.width; ++x) {
    double white = 0;
    for (int i = 0; i < n; ++i) {
      const double px = x - 0.5 + (i + 0.5) / n;
      const Eigen::Vector3d pinhole((px - cam.cx) / cam.fx, 0.0, 1.0);
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          const LensRay ray = ThinLensRay(pinhole, optics, {(a + 0.5) / n, (b + 0.5) / n});
          const double t = z / ray.direction.z();
          white += (ray.origin_m.x() + t * ray.direction.x()) < 0 ? 1 : 0;
        }
      }
    }
    esf[x] = white / (n * n * n);
  }
  double s0 = 0, s1 = 0, s2 = 0;
  for (int x = 0; x + 1 < cam.width; ++x) {
    const double lsf = esf[x] - esf[x + 1];
    const double xm = x + 0.5;
    s0 += lsf;
    s1 += lsf * xm;
    s2 += lsf * xm * xm;
  }
  const double var = s2 / s0 - (s1 / s0) * (s1 / s0) - 1.0 / 12;  // pixel box removed
  return 4 * std::sqrt(std::max(0.0, var));
}

TEST(OpticsLens, DefocusedEdgeBlurMatchesCircleOfConfusion) {
  const CameraIntrinsics cam = PaperCamera(80, 1);
  OpticsSettings optics;
  for (double z : {1.2, 1.7, 2.0, 5.0, 7.2}) {
    const double expected = CircleOfConfusionPx(cam, optics, z);
    ASSERT_GT(expected, 2.0);
    ASSERT_LT(expected, 30.0);
    EXPECT_NEAR(MeasuredBlurDiameterPx(cam, optics, z) / expected, 1.0, /*coc_tol=*/0.05) << z;
  }
  // In focus: only the pixel box remains.
  EXPECT_LT(MeasuredBlurDiameterPx(cam, optics, 3.0), 0.3);
}

TEST(OpticsMotion, InstantsAreSymmetricAndRowsDelayed) {
  MotionSettings m;
  m.time_samples = 8;
  m.rolling_shutter_line_us = 10;
  const int height = 101;
  const std::vector<double> mid_row = RowInstants_s(m, 1000, 50, height);
  ASSERT_EQ(mid_row.size(), 8u);
  double sum = 0;
  for (double t : mid_row) sum += t;
  EXPECT_NEAR(sum, 0.0, 1e-15);
  EXPECT_NEAR(mid_row.front(), -0.5e-3 + 0.5e-3 / 8, 1e-15);
  const std::vector<double> top = RowInstants_s(m, 1000, 0, height);
  EXPECT_NEAR(top[0] - mid_row[0], -50 * 10e-6, 1e-15);
  // Every instant is used once in K consecutive samples of a pixel.
  std::vector<int> used(8, 0);
  for (int j = 0; j < 8; ++j) ++used[InstantIndex(m, 12345, j)];
  for (int u : used) EXPECT_EQ(u, 1);
  const ShutterPoses poses = LabelPoses(Rigid3d(), m, 1000, height);
  EXPECT_NEAR(poses.open_s, -50 * 10e-6 - 0.5e-3, 1e-15);
  EXPECT_NEAR(poses.close_s, 50 * 10e-6 + 0.5e-3, 1e-15);
}

TEST(OpticsMotion, PoseAtTimeIsTheConstantTwist) {
  MotionSettings m;
  m.velocity_m_per_s = {0.5, 0, -1};
  m.angular_velocity_deg_per_s = {0, 90, 0};
  const Rigid3d mid = Rigid3d::FromRvecTvec({3.14159265, 0, 0}, {0.1, 0, 2});
  const Rigid3d later = PoseAtTime(mid, m, 0.01);
  EXPECT_NEAR((later.translation - Eigen::Vector3d(0.105, 0, 1.99)).norm(), 0, 1e-12);
  EXPECT_NEAR(RotationAngleBetween(later.rotation, mid.rotation), 0.9 * 3.14159265358979 / 180, 1e-9);
  const Rigid3d back = PoseAtTime(later, m, -0.01);
  EXPECT_NEAR((back.translation - mid.translation).norm(), 0, 1e-12);
  EXPECT_NEAR(RotationAngleBetween(back.rotation, mid.rotation), 0, 1e-9);
}

}  // namespace
}  // namespace ringsim
