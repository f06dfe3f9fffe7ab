#include "render/camera_response.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>

#include "render/correlated_noise.h"
#include "render/image_codec.h"
#include "render/optics.h"

namespace ringsim {
namespace {

ImageF GaussianBlur(const ImageF& image, double sigma_px) {
  if (sigma_px <= 0) return image;
  OpticsSettings optics;
  optics.psf = PsfModel::kGaussian;
  optics.psf_sigma_px = sigma_px;
  // 4 sigma keeps all but 6e-5 of the energy; the kernel is normalised.
  optics.psf_radius_px = std::clamp(static_cast<int>(std::ceil(4 * sigma_px)), 1, 64);
  return ConvolvePsf(image, MakePsfKernel(optics), /*threads=*/1);
}

}  // namespace

double CameraModelRadius(const CameraIntrinsics& camera, double x, double y) {
  const double half_diagonal = 0.5 * std::hypot(camera.width, camera.height);
  return std::hypot(x - camera.cx, y - camera.cy) / half_diagonal;
}

ImageU8 ApplyCameraModel(const ImageF& reflectance, const CameraIntrinsics& camera,
                         const CameraModel& model, uint64_t noise_seed,
                         double relative_exposure) {
  model.Check();
  RINGSIM_CHECK_GT(relative_exposure, 0.0);
  RINGSIM_CHECK_EQ(reflectance.width(), camera.width);
  RINGSIM_CHECK_EQ(reflectance.height(), camera.height);
  const int width = reflectance.width(), height = reflectance.height();
  // Step 1: one blur, or a blend of the centre's and the corner's by r^2 (blur that grows
  // toward the field's edge; a per-pixel kernel would cost a convolution per pixel).
  const ImageF centre = GaussianBlur(reflectance, model.psf_sigma_px);
  const bool varying = model.psf_sigma_edge_px != model.psf_sigma_px;
  const ImageF edge = varying ? GaussianBlur(reflectance, model.psf_sigma_edge_px) : ImageF();

  std::mt19937_64 rng(noise_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  // White noise draws a normal per pixel in raster order; correlated noise draws its field
  // first (render/correlated_noise.h).
  const bool correlated = model.noise_correlation_px > 0;
  const ImageF field = correlated ? CorrelatedNoiseField(width, height, model.noise_correlation_px, rng)
                                  : ImageF();
  const double span_dn = model.white_level_dn - model.black_level_dn;
  ImageU8 out(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double r = CameraModelRadius(camera, x, y);
      const double w = varying ? std::min(1.0, r * r) : 0.0;
      double e = (1 - w) * centre(x, y) + (varying ? w * edge(x, y) : 0.0);
      e = std::max(0.0, relative_exposure * e * CameraModelVignetting(model, r));  // step 2
      const double s = model.black_level_dn + span_dn * std::pow(e, 1.0 / model.gamma);  // step 3
      const double variance = model.read_noise_dn * model.read_noise_dn +
                              model.shot_noise_gain_dn * std::max(0.0, s - model.black_level_dn);
      const double n = correlated ? static_cast<double>(field(x, y)) : normal(rng);
      const double v = std::min(s + std::sqrt(variance) * n, model.saturation_dn);  // 4, 5
      out(x, y) = static_cast<uint8_t>(std::clamp(std::round(v), 0.0, 255.0));
    }
  }
  return model.jpeg_quality > 0 ? JpegRoundTrip(out, model.jpeg_quality) : out;  // step 6
}

nlohmann::json CameraModelToJson(const CameraModel& m) {
  return {{"psf_sigma_px", m.psf_sigma_px},
          {"psf_sigma_edge_px", m.psf_sigma_edge_px},
          {"black_level_dn", m.black_level_dn},
          {"white_level_dn", m.white_level_dn},
          {"gamma", m.gamma},
          {"vignetting_k2", m.vignetting_k2},
          {"vignetting_k4", m.vignetting_k4},
          {"read_noise_dn", m.read_noise_dn},
          {"shot_noise_gain_dn", m.shot_noise_gain_dn},
          {"noise_correlation_px", m.noise_correlation_px},
          {"saturation_dn", m.saturation_dn},
          {"jpeg_quality", m.jpeg_quality}};
}

std::vector<uint8_t> EncodeJpeg(const ImageU8& image, int quality) {
  RINGSIM_CHECK(quality >= 1 && quality <= 100);
  return EncodeGreyJpeg(image, quality);
}

ImageU8 DecodeJpeg(const std::vector<uint8_t>& bytes) {
  return DecodeGreyJpeg(bytes.data(), bytes.size(), "JPEG round trip");
}

ImageU8 JpegRoundTrip(const ImageU8& image, int quality) {
  return DecodeJpeg(EncodeJpeg(image, quality));
}

}  // namespace ringsim
