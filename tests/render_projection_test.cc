// The rays the renderer generates invert the projection the labels use.
//  - Project(Unproject(p)) == p to 1e-9 px for random pixels over the image, distorted.
//  - Unproject fails cleanly (nullopt) beyond ValidRadius, where the radial map folds.
//  - The renderer's pinhole rays, intersected with a plane, project back to the sample.
//  - Sample positions are stratified inside the pixel's own square (pixel centres at
//    integer coordinates): every sample of pixel (x, y) lies in [x-0.5, x+0.5) x [y-0.5, y+0.5).
#include <gtest/gtest.h>

#include <cmath>

#include "core/camera.h"
#include "core/rng.h"
#include "render/renderer.h"

namespace ringsim {
namespace {

CameraIntrinsics RandomDistortedCamera(Rng& rng) {
  CameraIntrinsics camera;
  camera.width = rng.UniformInt(320, 2048);
  camera.height = rng.UniformInt(240, 2048);
  camera.fx = rng.Uniform(0.9, 2.0) * camera.width;
  camera.fy = camera.fx * rng.Uniform(0.98, 1.02);
  camera.cx = (camera.width - 1) / 2.0 + rng.Uniform(-20, 20);
  camera.cy = (camera.height - 1) / 2.0 + rng.Uniform(-20, 20);
  // Barrel or pincushion, with tangential terms, within what calibrations report.
  camera.distortion = {rng.Uniform(-0.35, 0.2), rng.Uniform(-0.1, 0.15), rng.Uniform(-0.002, 0.002),
                       rng.Uniform(-0.002, 0.002), rng.Uniform(-0.05, 0.05)};
  return camera;
}

TEST(RenderProjection, ProjectUnprojectRoundTripOverTheImage) {
  Rng rng(4242);
  int checked = 0, refused = 0;
  for (int c = 0; c < 40; ++c) {
    const CameraIntrinsics camera = RandomDistortedCamera(rng);
    const double valid_radius = camera.ValidRadius();
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector2d pixel(rng.Uniform(-0.5, camera.width - 0.5), rng.Uniform(-0.5, camera.height - 0.5));
      const auto n = camera.Unproject(pixel, valid_radius);
      if (!n) {
        // Allowed only where the image reaches beyond the fold of the radial map.
        EXPECT_TRUE(std::isfinite(valid_radius)) << "Unproject failed without a fold at " << pixel.transpose();
        ++refused;
        continue;
      }
      const auto back = camera.Project(Eigen::Vector3d(n->x(), n->y(), 1.0), valid_radius);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->x(), pixel.x(), /*round_trip_tol_px=*/1e-9) << "camera " << c;
      EXPECT_NEAR(back->y(), pixel.y(), /*round_trip_tol_px=*/1e-9) << "camera " << c;
      ++checked;
    }
  }
  EXPECT_GT(checked, 15000);
  std::printf("round trip: %d pixels checked, %d refused beyond the fold\n", checked, refused);
}

TEST(RenderProjection, UnprojectRefusesBeyondValidRadius) {
  // Strong barrel distortion: r (1 + k1 r^2) folds at r^2 = -1 / (3 k1).
  CameraIntrinsics camera;
  camera.width = 1000;
  camera.height = 1000;
  camera.fx = camera.fy = 500;
  camera.cx = camera.cy = 499.5;
  camera.distortion = {-0.4, 0, 0, 0, 0};
  const double valid_radius = camera.ValidRadius();
  EXPECT_NEAR(valid_radius, std::sqrt(1.0 / (3 * 0.4)), 1e-9);
  // The largest distorted radius the lens can produce, in pixels from the centre.
  const double max_distorted = valid_radius * (1 - 0.4 * valid_radius * valid_radius) * camera.fx;
  Rng rng(5);
  for (int i = 0; i < 200; ++i) {
    const double angle = rng.Uniform(-M_PI, M_PI);
    const double r_px = max_distorted * rng.Uniform(1.01, 1.5);  // no undistorted point maps there
    const Eigen::Vector2d pixel(camera.cx + r_px * std::cos(angle), camera.cy + r_px * std::sin(angle));
    EXPECT_FALSE(camera.Unproject(pixel, valid_radius).has_value()) << pixel.transpose();
    EXPECT_FALSE(camera.UnprojectRay(pixel, valid_radius).has_value());
    // The renderer then generates no ray for it.
    const PinholeRayGenerator generator(camera);
    PixelSample sample;
    sample.position_px = pixel;
    CameraRay ray;
    EXPECT_FALSE(generator.Generate(sample, &ray));
  }
  // Points beyond the valid radius do not project either (the folded branch).
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(valid_radius * 1.01, 0, 1), valid_radius).has_value());
  EXPECT_TRUE(camera.Project(Eigen::Vector3d(valid_radius * 0.99, 0, 1), valid_radius).has_value());
}

TEST(RenderProjection, GeneratedRaysProjectBackToTheirSample) {
  Rng rng(77);
  for (int c = 0; c < 10; ++c) {
    const CameraIntrinsics camera = RandomDistortedCamera(rng);
    const PinholeRayGenerator generator(camera);
    for (int i = 0; i < 200; ++i) {
      const int x = rng.UniformInt(0, camera.width - 1), y = rng.UniformInt(0, camera.height - 1);
      const PixelSample sample = SamplePosition(x, y, rng.UniformInt(0, 15), 16, 0, true, 3);
      CameraRay ray;
      if (!generator.Generate(sample, &ray)) continue;
      EXPECT_NEAR(ray.direction_cam.norm(), 1.0, 1e-12);
      // A point far along the ray projects onto the sample position.
      const auto back = camera.Project(ray.origin_cam + 3.7 * ray.direction_cam);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR((*back - sample.position_px).norm(), 0, 1e-9);
    }
  }
}

TEST(RenderProjection, SamplesAreStratifiedInsideThePixelSquare) {
  for (const int count : {1, 4, 16, 64}) {
    const int n = static_cast<int>(std::lround(std::sqrt(count)));
    for (const bool jitter : {false, true}) {
      const int x = 17, y = 5;
      for (int s = 0; s < count; ++s) {
        const PixelSample sample = SamplePosition(x, y, s, count, 0, jitter, 11);
        const double u = sample.position_px.x() - (x - 0.5), v = sample.position_px.y() - (y - 0.5);
        // One sample per stratum, in stratum (s % n, s / n).
        EXPECT_GE(u * n, s % n);
        EXPECT_LT(u * n, s % n + 1);
        EXPECT_GE(v * n, s / n);
        EXPECT_LT(v * n, s / n + 1);
      }
      // Regular grid: the samples' mean is the pixel centre exactly.
      if (!jitter) {
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        for (int s = 0; s < count; ++s) mean += SamplePosition(x, y, s, count, 0, false, 0).position_px;
        EXPECT_NEAR((mean / count - Eigen::Vector2d(x, y)).norm(), 0, 1e-12);
      }
    }
  }
  // Deterministic: the same arguments give the same sample; another seed another jitter.
  const PixelSample a = SamplePosition(3, 4, 5, 16, 0, true, 1), b = SamplePosition(3, 4, 5, 16, 0, true, 1);
  const PixelSample c = SamplePosition(3, 4, 5, 16, 0, true, 2);
  EXPECT_EQ(a.position_px, b.position_px);
  EXPECT_NE(a.position_px, c.position_px);
}

}  // namespace
}  // namespace ringsim
