// The renderer's flat-background policy (render/renderer.cc, "Flat background"): tiles that
// can see no marker take each pixel's radiance from its centre ray.
//  - On seeded scenes (1-3 markers of every family at 1-5 m, tilted, a background plane or
//    the backdrop, thin-lens defocus), the ideal shader and the lit backdrop give images and
//    auxiliary buffers bit-identical to the full computation (flat_background off).
//  - Under a light, the background plane's radiance varies over a pixel's ray bundle; there
//    the policy's value stays within 1e-3 (relative) of the full first pass, and is no
//    farther from a 64-sample reference than the full 4-sample value is.
//  - The policy stays off where it cannot be sure: a plane whose horizon is in view, lens
//    distortion, meshes (render_bench --mesh) — every pixel is then rendered as before.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "core/config.h"
#include "render/physical_camera.h"
#include "render/renderer.h"
#include "scene/physics_config.h"

namespace ringsim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// 1-3 markers of random families at 1-5 m, tilted up to 25 deg, spread over a 480 x 360 crop
// of the paper's camera (fx = 4545 px), a background plane behind them (tilted up to 15 deg)
// or none, thin-lens defocus (f/4, focus 3 m) under 3000 lx and a point light.
Scene RandomScene(std::mt19937_64& rng, bool plane) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene scene;
  scene.source_file = "render_flat_background_test";
  scene.camera.width = 480;
  scene.camera.height = 360;
  scene.camera.fx = scene.camera.fy = 25.0 / 5.5e-3;
  scene.camera.cx = 239.5;
  scene.camera.cy = 179.5;
  const char* families[] = {"ring", "apriltag", "aruco", "checkerboard"};
  const int num_markers = 1 + static_cast<int>(u(rng) * 3);
  double far_m = 0;
  for (int i = 0; i < num_markers; ++i) {
    const std::string family = families[static_cast<int>(u(rng) * 4) % 4];
    const ConfigNode node = ConfigNode::FromString(
        "{family: " + family + ", id: 0, size_mm: 40}", scene.source_file);
    MarkerInstance m;
    m.model = CreateMarkerModel(node, {});
    const double z = 1.0 + 4.0 * u(rng);
    far_m = std::max(far_m, z);
    const double x = (u(rng) - 0.5) * 400 * z / scene.camera.fx;
    const double y = (u(rng) - 0.5) * 280 * z / scene.camera.fy;
    const Eigen::Vector3d tilt((u(rng) - 0.5) * 0.9, (u(rng) - 0.5) * 0.9, 0);
    m.cam_from_marker = Rigid3d::FromRvecTvec({kPi + tilt.x(), tilt.y(), 0}, {x, y, z});
    scene.markers.push_back(m);
  }
  if (plane) {
    scene.background.cam_from_plane = Rigid3d::FromRvecTvec(
        {kPi + (u(rng) - 0.5) * 0.5, (u(rng) - 0.5) * 0.5, 0}, {0, 0, far_m + 0.2 + u(rng)});
  }
  scene.background.reflectance = 0.3 + 0.4 * u(rng);
  OpticsSettings optics;  // f = 25 mm, f/4, focus 3 m
  optics.psf = PsfModel::kNone;
  optics.vignetting = VignettingModel::kNone;
  scene.physics.optics = optics;
  LightSettings light;
  light.illuminance_lux = 3000;
  light.point_lights.push_back({Eigen::Vector3d(0.5, -0.5, 0), 200.0});
  scene.physics.light = light;
  return scene;
}

RenderOptions Options(bool flat, int threads = 2) {
  RenderOptions o;
  o.samples_per_pixel = 4;  // the experiments' scenes
  o.sample_seed = 5;
  o.threads = threads;
  o.flat_background = flat;
  return o;
}

bool SameBits(const ImageF& a, const ImageF& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}
bool SameBits(const ImageI32& a, const ImageI32& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(int32_t)) == 0;
}

void ExpectSameFrame(const RenderedFrame& a, const RenderedFrame& b, const std::string& what) {
  EXPECT_TRUE(SameBits(a.radiance, b.radiance)) << what;
  EXPECT_TRUE(SameBits(a.depth_m, b.depth_m)) << what;
  EXPECT_TRUE(SameBits(a.marker_index, b.marker_index)) << what;
  EXPECT_TRUE(SameBits(a.marker_id, b.marker_id)) << what;
  EXPECT_TRUE(SameBits(a.u_m, b.u_m)) << what;
  EXPECT_TRUE(SameBits(a.v_m, b.v_m)) << what;
}

TEST(FlatBackground, IdealShaderAndBackdropAreBitIdentical) {
  std::mt19937_64 rng(1401);
  int64_t flat_pixels = 0, pixels = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const bool plane = trial % 2 == 0;
    const Scene scene = RandomScene(rng, plane);
    const ThinLensRayGenerator lens(scene.camera, *scene.physics.optics);
    const ReflectanceShader ideal;
    const PhysicalShader lit(*scene.physics.light);
    RenderCounters stats;
    // The ideal shader: constant radiance on the plane and the backdrop.
    const RenderedFrame ideal_on = RenderFrame(scene, Options(true), lens, ideal, &stats);
    ExpectSameFrame(ideal_on, RenderFrame(scene, Options(false), lens, ideal),
                    "ideal, trial " + std::to_string(trial));
    EXPECT_GT(stats.flat_pixels, 0) << trial;
    flat_pixels += stats.flat_pixels;
    pixels += static_cast<int64_t>(scene.camera.width) * scene.camera.height;
    // One thread and two give the same bytes.
    ExpectSameFrame(ideal_on, RenderFrame(scene, Options(true, 1), lens, ideal),
                    "1 thread, trial " + std::to_string(trial));
    if (!plane) {  // the lit backdrop is constant too
      ExpectSameFrame(RenderFrame(scene, Options(true), lens, lit),
                      RenderFrame(scene, Options(false), lens, lit), "lit backdrop, trial " + std::to_string(trial));
    }
  }
  // The policy covers most of these frames (markers of 40 mm at 1-5 m in 480 x 360).
  EXPECT_GT(flat_pixels, pixels / 3);
}

TEST(FlatBackground, LitPlaneWithinBoundOfFullSampling) {
  std::mt19937_64 rng(1402);
  for (int trial = 0; trial < 3; ++trial) {
    const Scene scene = RandomScene(rng, /*plane=*/true);
    const ThinLensRayGenerator lens(scene.camera, *scene.physics.optics);
    const PhysicalShader lit(*scene.physics.light);
    RenderCounters stats;
    const RenderedFrame on = RenderFrame(scene, Options(true), lens, lit, &stats);
    const RenderedFrame off = RenderFrame(scene, Options(false), lens, lit);
    RenderOptions dense = Options(false);
    dense.samples_per_pixel = 64;
    dense.edge_samples_per_pixel = 256;
    const RenderedFrame reference = RenderFrame(scene, dense, lens, lit);
    ASSERT_GT(stats.flat_pixels, 0) << trial;
    double max_relative = 0, on_error = 0, off_error = 0;
    int64_t changed = 0;
    for (size_t i = 0; i < on.radiance.size(); ++i) {
      const double a = on.radiance.data()[i], b = off.radiance.data()[i];
      if (a == b) continue;
      ++changed;
      max_relative = std::max(max_relative, std::abs(a - b) / b);
      on_error += std::abs(a - reference.radiance.data()[i]);
      off_error += std::abs(b - reference.radiance.data()[i]);
    }
    // The light's angle changes the plane's radiance by < 1e-3 over a pixel's ray bundle
    // (a 6.25 mm aperture and a 1 px footprint, >= 1 m away).
    EXPECT_LT(max_relative, /*relative_tol=*/1e-3) << trial;
    EXPECT_GT(changed, 0) << trial;  // else this trial tests nothing
    // The midpoint value is at least as close to the dense reference as 4 samples are.
    EXPECT_LE(on_error, off_error) << trial;
  }
}

TEST(FlatBackground, OffWhereItCannotBeSure) {
  std::mt19937_64 rng(1403);
  const Scene base = RandomScene(rng, /*plane=*/true);
  RenderCounters stats;
  // A floor seen at a grazing angle: its horizon crosses the image.
  Scene horizon = base;
  horizon.background.cam_from_plane =
      Rigid3d::FromRvecTvec({kPi / 2 + 0.02, 0, 0}, {0, 0.3, 6.0});
  const ThinLensRayGenerator lens(horizon.camera, *horizon.physics.optics);
  const ReflectanceShader ideal;
  RenderFrame(horizon, Options(true), lens, ideal, &stats);
  EXPECT_EQ(stats.flat_pixels, 0);
  // Lens distortion: a sheet's image is not the hull of its corners' images.
  Scene distorted = base;
  distorted.camera.distortion = {-0.1, 0.02, 0, 0, 0};
  const ThinLensRayGenerator distorted_lens(distorted.camera, *distorted.physics.optics);
  RenderFrame(distorted, Options(true), distorted_lens, ideal, &stats);
  EXPECT_EQ(stats.flat_pixels, 0);
  // The same scene without distortion does use it (else the two checks above prove nothing).
  RenderFrame(base, Options(true), lens, ideal, &stats);
  EXPECT_GT(stats.flat_pixels, 0);
}

}  // namespace
}  // namespace ringsim
