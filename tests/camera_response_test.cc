// The fitted camera model's response (render/camera_response.h, scene/camera_model.h):
// the photon-transfer noise and tone curve it promises, JPEG qualities read back from the
// tables libjpeg writes (an independent encoder), the model file round trip and its errors,
// and the scene key that names it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "calib/jpeg_quality.h"
#include "core/error.h"
#include "render/camera_response.h"
#include "render/physical_camera.h"
#include "scene/camera_model.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

CameraIntrinsics FlatCamera(int width, int height) {
  CameraIntrinsics camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = 500;
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  return camera;
}

CameraModel RandomModel(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  CameraModel m;
  m.black_level_dn = 5 + 20 * u(rng);
  m.white_level_dn = m.black_level_dn + 150 + 60 * u(rng);
  m.gamma = 0.8 + 1.6 * u(rng);
  m.read_noise_dn = 0.5 + 2.5 * u(rng);
  m.shot_noise_gain_dn = 0.05 * u(rng);
  return m;
}

// On flat fields (no blur, no fall-off, no JPEG): mean = the tone curve, variance = the
// photon transfer line (plus the 1/12 DN^2 of rounding).
TEST(CameraResponse, FlatFieldMeanAndVarianceFollowToneCurveAndPhotonTransfer) {
  std::mt19937_64 rng(13);
  const CameraIntrinsics camera = FlatCamera(200, 200);
  for (int trial = 0; trial < 8; ++trial) {
    const CameraModel model = RandomModel(rng);
    for (double e : {0.05, 0.3, 0.9}) {
      const ImageU8 out = ApplyCameraModel(ImageF(200, 200, static_cast<float>(e)), camera, model,
                                           /*noise_seed=*/trial);
      double sum = 0, sum2 = 0;
      for (uint8_t v : out.pixels()) {
        sum += v;
        sum2 += static_cast<double>(v) * v;
      }
      const double n = static_cast<double>(out.size());
      const double mean = sum / n, variance = sum2 / n - mean * mean;
      const double s = model.black_level_dn +
                       (model.white_level_dn - model.black_level_dn) * std::pow(e, 1 / model.gamma);
      const double expected_variance = model.read_noise_dn * model.read_noise_dn +
                                       model.shot_noise_gain_dn * (s - model.black_level_dn) + 1.0 / 12;
      EXPECT_NEAR(mean, s, /*mean_tol_dn=*/0.05) << "trial " << trial << " e " << e;
      // 40000 pixels: the variance's relative standard error is sqrt(2 / n) = 0.7 %.
      EXPECT_NEAR(variance / expected_variance, 1.0, /*variance_rel_tol=*/0.05)
          << "trial " << trial << " e " << e;
    }
  }
}

TEST(CameraResponse, FallOffScalesLinearLightByRadius) {
  const CameraIntrinsics camera = FlatCamera(101, 101);
  CameraModel model;
  model.white_level_dn = 250;
  model.vignetting_k2 = -0.4;
  const ImageU8 out = ApplyCameraModel(ImageF(101, 101, 0.8f), camera, model, 0);
  for (int x : {50, 70, 90, 100}) {
    const double r = CameraModelRadius(camera, x, 100);
    EXPECT_NEAR(out(x, 100), std::round(250 * 0.8 * (1 - 0.4 * r * r)), 0.5) << x;
  }
}

// Above saturation a pixel is the saturation level, without noise.
TEST(CameraResponse, SaturatedPixelsCarryNoNoise) {
  const CameraIntrinsics camera = FlatCamera(50, 50);
  CameraModel model;
  model.white_level_dn = 300;
  model.read_noise_dn = 2;
  model.saturation_dn = 246;
  const ImageU8 out = ApplyCameraModel(ImageF(50, 50, 0.95f), camera, model, 1);  // S = 285 DN
  for (uint8_t v : out.pixels()) ASSERT_EQ(v, 246);
}

TEST(CameraResponse, SameSeedSameBytes) {
  std::mt19937_64 rng(3);
  const CameraIntrinsics camera = FlatCamera(64, 48);
  CameraModel model = RandomModel(rng);
  model.psf_sigma_px = 1.0;
  model.psf_sigma_edge_px = 1.5;
  model.jpeg_quality = 80;
  ImageF in(64, 48, 0.05f);
  for (int y = 0; y < 48; ++y) for (int x = 32; x < 64; ++x) in(x, y) = 0.9f;
  EXPECT_EQ(ApplyCameraModel(in, camera, model, 5).pixels(), ApplyCameraModel(in, camera, model, 5).pixels());
  EXPECT_NE(ApplyCameraModel(in, camera, model, 5).pixels(), ApplyCameraModel(in, camera, model, 6).pixels());
}

// libjpeg (through OpenCV) writes the IJG tables scaled by quality; reading them back must
// give the quality it was asked for, exactly.
TEST(JpegQuality, TablesWrittenByLibjpegGiveBackTheirQuality) {
  std::mt19937_64 rng(7);
  ImageU8 image(64, 64);
  for (auto& v : image.pixels()) v = static_cast<uint8_t>(rng() % 256);
  for (int quality = 1; quality <= 100; quality += 3) {
    const auto estimate = JpegQualityFromBytes(EncodeJpeg(image, quality));
    ASSERT_TRUE(estimate.has_value()) << quality;
    // Qualities whose scaled tables are identical (all entries clamped) cannot be told apart.
    EXPECT_EQ(IjgLuminanceTable(estimate->quality), IjgLuminanceTable(quality)) << quality;
    EXPECT_EQ(estimate->table_error, 0.0) << quality;
  }
  EXPECT_FALSE(JpegQualityFromBytes({0x89, 'P', 'N', 'G'}).has_value());
}

TEST(JpegQuality, OpenCvSamplePhotographsAreReadable) {
  const std::string path = "/usr/share/doc/opencv-doc/examples/data/left01.jpg";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "opencv-doc not installed";
  const auto estimate = JpegQualityFromFile(path);
  ASSERT_TRUE(estimate.has_value());
  EXPECT_GE(estimate->quality, 1);
  EXPECT_LE(estimate->quality, 100);
}

TEST(CameraModelFile, YamlRoundTripAndErrorsNameTheKey) {
  std::mt19937_64 rng(11);
  CameraModel model = RandomModel(rng);
  model.psf_sigma_px = 0.7;
  model.psf_sigma_edge_px = 1.1;
  model.vignetting_k2 = -0.3;
  model.jpeg_quality = 75;
  model.saturation_dn = 250;
  const CameraModel back =
      ParseCameraModelSection(ConfigNode::FromString(CameraModelToYaml(model), "m.yaml").Child("camera_model"));
  EXPECT_EQ(back.psf_sigma_px, model.psf_sigma_px);
  EXPECT_EQ(back.psf_sigma_edge_px, model.psf_sigma_edge_px);
  EXPECT_EQ(back.black_level_dn, model.black_level_dn);
  EXPECT_EQ(back.white_level_dn, model.white_level_dn);
  EXPECT_EQ(back.gamma, model.gamma);
  EXPECT_EQ(back.vignetting_k2, model.vignetting_k2);
  EXPECT_EQ(back.read_noise_dn, model.read_noise_dn);
  EXPECT_EQ(back.shot_noise_gain_dn, model.shot_noise_gain_dn);
  EXPECT_EQ(back.jpeg_quality, model.jpeg_quality);
  EXPECT_EQ(back.saturation_dn, model.saturation_dn);

  auto error = [](const std::string& yaml) {
    return testing::ErrorOf([&] {
      ParseCameraModelSection(ConfigNode::FromString(yaml, "m.yaml").Child("camera_model"));
    });
  };
  EXPECT_THAT(error("camera_model: {gamma: 9}"), HasSubstr("m.yaml:camera_model.gamma:"));
  EXPECT_THAT(error("camera_model: {jpeg_quality: 101}"), HasSubstr("m.yaml:camera_model.jpeg_quality:"));
  EXPECT_THAT(error("camera_model: {black_level_dn: 50, white_level_dn: 40}"),
              HasSubstr("m.yaml:camera_model.white_level_dn:"));
  EXPECT_THAT(error("camera_model: {vignetting_k2: -1, vignetting_k4: -0.5}"),
              HasSubstr("m.yaml:camera_model.vignetting_k4:"));
  EXPECT_THAT(error("camera_model: {blur: 1}"), HasSubstr("m.yaml:camera_model.blur:"));
}

// A scene names the model by path (relative to the scene); the frame goes through it, and a
// scene may not also carry the physical sections.
TEST(CameraModelFile, SceneNamesItByPathAndRendersThroughIt) {
  const std::string dir = testing::MakeTempDir("camera_model_scene");
  std::ofstream(dir + "/model.yaml") << "camera_model: {black_level_dn: 40, white_level_dn: 200}\n";
  const std::string scene_text =
      "camera: {width: 64, height: 48, fx: 60, fy: 60, cx: 31.5, cy: 23.5}\n"
      "markers: [{family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_rad: [0, 0, 0], "
      "translation_m: [0, 0, 5]}}]\n"
      "background: {reflectance: 0.5}\n";
  std::ofstream(dir + "/scene.yaml") << scene_text << "camera_model: model.yaml\n";
  const Scene scene = LoadSceneFile(dir + "/scene.yaml", "");
  ASSERT_TRUE(scene.camera_model.has_value());
  EXPECT_EQ(scene.camera_model->black_level_dn, 40);
  RenderOptions options = RenderOptionsFromScene(scene);
  const CameraFrame frame = RenderCameraFrame(scene, options);
  // The backdrop (reflectance 0.5) at the image corner: 40 + 160 * 0.5.
  EXPECT_EQ(frame.grey8(0, 0), 120);

  std::ofstream(dir + "/both.yaml") << scene_text << "camera_model: model.yaml\nsensor: {}\n";
  EXPECT_THAT(testing::ErrorOf([&] { LoadSceneFile(dir + "/both.yaml", ""); }),
              HasSubstr(dir + "/both.yaml:camera_model:"));
  std::ofstream(dir + "/missing.yaml") << scene_text << "camera_model: nope.yaml\n";
  EXPECT_THAT(testing::ErrorOf([&] { LoadSceneFile(dir + "/missing.yaml", ""); }),
              HasSubstr("camera_model"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ringsim
