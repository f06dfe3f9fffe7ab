// The physical camera end to end through RenderFrameToFiles (what `ringsim render` runs):
// the PNG's paper grey level is the radiometry's prediction, the label records exposure,
// settings and the shutter poses, and the EXR holds irradiance and electrons.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/json_io.h"
#include "render/frame_job.h"
#include "render/optics.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

std::string WriteScene(const std::string& dir, const std::string& physics) {
  const std::string path = dir + "/scene.yaml";
  std::ofstream(path)
      << "camera: {width: 96, height: 80, fx: 4545.45, fy: 4545.45, cx: 47.5, cy: 39.5}\n"
         "render: {samples_per_pixel: 4}\n"
         "markers:\n"
         "  - {family: ring, id: 0, size_mm: 90,\n"
         "     cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0.02, 0, 2]}}\n"
         "seed: 5\n"
      << physics;
  return path;
}

TEST(OpticsFrameJob, PaperGreyLevelIsTheRadiometricPrediction) {
  const std::string dir = testing::MakeTempDir("optics_job");
  // No temporal noise but shot noise; 16-bit output of a 12-bit ADC.
  const Scene scene = LoadSceneFile(
      WriteScene(dir,
                 "exposure_us: 1500\n"
                 "light: {illuminance_lux: 1000, ambient_fraction: 0.2}\n"
                 "optics: {f_number: 5.6, psf: none, vignetting: none, defocus: false}\n"
                 "sensor: {read_noise_e: 0, dark_current_e_per_s: 0, dsnu_e: 0, prnu: 0,\n"
                 "         gain_dn_per_e: 0.25, black_level_dn: 20, bit_depth: 12,\n"
                 "         output_bit_depth: 16}\n"
                 "motion: {velocity_m_per_s: [0.2, 0, 0], time_samples: 4}\n"),
      testing::SourcePath("configs/cameras"));
  FrameJobOptions options;
  options.write_exr = true;
  const FrameJobResult result = RenderFrameToFiles(scene, dir, 0, 77, options);
  const cv::Mat png = cv::imread(result.image_path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_16UC1);
  ASSERT_EQ(png.cols, 96);
  // A 9 x 9 patch of paper: the marker sits 20 mm right of the axis, so the image centre
  // sees marker (x, y) = (-20, 0) mm, between rings A, D and E (> 13 mm from any ring).
  double sum = 0;
  int n = 0;
  for (int y = 35; y <= 43; ++y)
    for (int x = 43; x <= 51; ++x, ++n) sum += png.at<uint16_t>(y, x);
  const double mean_out = sum / n;
  // Independent prediction: the camera equation by hand.
  const double pi = 3.14159265358979323846;
  const double radiance = 0.9 * 1000 / pi;  // facing the camera: ambient + direct = all
  const double n_w = 5.6 * 3.0 / (3.0 - 0.025);
  const double e_pixel = pi * 0.9 * radiance / (4 * n_w * n_w);
  const double electrons = 0.6 * 1.08e16 * e_pixel * 5.5e-6 * 5.5e-6 * 1500e-6;
  const double dn = 20 + 0.25 * electrons;
  const double expected_out = dn * 65535.0 / 4095.0;
  // Shot noise of the patch mean: sqrt(e / 81) * K * 16 ~ 1 DN_16 here.
  EXPECT_NEAR(mean_out / expected_out, 1.0, 0.01) << mean_out << " vs " << expected_out;

  const nlohmann::json label = LoadJsonFile(result.label_path);
  EXPECT_EQ(label.at("exposure_us"), 1500);
  ASSERT_TRUE(label.contains("camera_physics"));
  EXPECT_EQ(label["camera_physics"]["sensor"]["bit_depth"], 12);
  EXPECT_EQ(label["camera_physics"]["optics"]["f_number"], 5.6);
  const auto& marker = label.at("markers").at(0);
  ASSERT_TRUE(marker.contains("cam_from_marker_open"));
  ASSERT_TRUE(marker.contains("cam_from_marker_close"));
  const double x_open = marker["cam_from_marker_open"]["translation_m"][0];
  const double x_mid = marker["cam_from_marker"]["translation_m"][0];
  const double x_close = marker["cam_from_marker_close"]["translation_m"][0];
  EXPECT_NEAR(x_mid - x_open, 0.2 * 750e-6, 1e-12);  // half the 1500 us shutter at 0.2 m/s
  EXPECT_NEAR(x_close - x_mid, 0.2 * 750e-6, 1e-12);
  EXPECT_TRUE(std::filesystem::exists(result.exr_path));
}

TEST(OpticsFrameJob, IdealSceneIsUnchanged) {
  const std::string dir = testing::MakeTempDir("optics_job_ideal");
  const Scene scene = LoadSceneFile(WriteScene(dir, ""), testing::SourcePath("configs/cameras"));
  const FrameJobResult result = RenderFrameToFiles(scene, dir, 0, 77, FrameJobOptions());
  const cv::Mat png = cv::imread(result.image_path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_8UC1);
  EXPECT_EQ(png.at<uint8_t>(39, 47), static_cast<uint8_t>(std::lround(0.9 * 255)));  // paper
  const nlohmann::json label = LoadJsonFile(result.label_path);
  EXPECT_FALSE(label.contains("camera_physics"));
  EXPECT_TRUE(label.at("exposure_us").is_null());
}

}  // namespace
}  // namespace ringsim
