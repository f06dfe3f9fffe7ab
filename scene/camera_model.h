// A camera model fitted to real photographs (`ringsim camera fit`, calib/camera_fit.h): the
// image-space response that turns the ideal render (reflectance, linear) into images whose
// blur, levels, tone curve, light fall-off, noise and compression match a real camera's.
// render/camera_response.h applies it; a scene names it by path (`camera_model: FILE`).
//
// Unlike the EMVA 1288 chain (scene/physics_config.h), which needs the sensor's datasheet in
// electrons, every value here is in output DN of an 8-bit image, because that is all a user's
// JPEG photographs can tell: the chain is, per pixel, with E the ideal render's reflectance
// and r the distance from the principal point over the half diagonal,
//   1. blur:   E' = G(sigma(r)) * E,  sigma(r) = psf_sigma_px + (psf_sigma_edge_px -
//              psf_sigma_px) r^2   (a blend of two Gaussian blurs, weight r^2)
//   2. light:  E'' = E' (1 + vignetting_k2 r^2 + vignetting_k4 r^4)
//   3. tone:   S = black_level_dn + (white_level_dn - black_level_dn) E''^(1 / gamma)
//   4. noise:  y = S + N(0, read_noise_dn^2 + shot_noise_gain_dn max(0, S - black_level_dn))
//              (photon transfer in output DN: variance linear in the signal above black);
//              with noise_correlation_px > 0 the unit normals are a white field blurred by a
//              Gaussian of that sigma and scaled back to variance 1 (render/correlated_noise.h:
//              demosaicing and sharpening correlate a colour camera's noise over ~2 px)
//   5. clip:   y = min(y, saturation_dn)  (a saturated pixel: the full well, after the
//              camera's levels; no noise is left there)
//   6. output: clamp(round(y), 0, 255), then a JPEG round trip at jpeg_quality (0: none).
//
// File (YAML; `ringsim camera fit` writes it, with a `fit:` section the loader ignores):
//   camera_model: {psf_sigma_px: 0.9, psf_sigma_edge_px: 1.1, black_level_dn: 12,
//                  white_level_dn: 230, gamma: 1.6, vignetting_k2: -0.2, vignetting_k4: 0,
//                  read_noise_dn: 1.2, shot_noise_gain_dn: 0.01, saturation_dn: 250,
//                  jpeg_quality: 75}
//   board_shape: {...}   # optional: the photographed board's shape (scene/board_shape.h),
//                        # fitted from the photos' corners; `ringsim twin` renders the board
//                        # with it. Scenes that name the file take camera_model: only.
#pragma once

#include <string>

#include "core/config.h"

namespace ringsim {

struct CameraModel {
  double psf_sigma_px = 0;       // Gaussian blur sigma at the principal point, px, [0, 10]; 0: none
  double psf_sigma_edge_px = 0;  // the same at the image corner (r = 1), px, [0, 10]
  double black_level_dn = 0;     // output of no light, DN, [0, 255)
  double white_level_dn = 255;   // output of reflectance 1 on the axis (may exceed 255:
                                 // clipped), DN, (black_level_dn, 4096]
  double gamma = 1;              // tone curve exponent (S ~ E^(1/gamma)), [0.2, 5]; 1: linear
  double vignetting_k2 = 0;      // relative illumination 1 + k2 r^2 + k4 r^4, [-1, 1]
  double vignetting_k4 = 0;      // [-1, 1]; 1 + k2 + k4 must stay > 0 (light at the corner)
  double read_noise_dn = 0;      // temporal noise at black, DN rms, [0, 64]
  double shot_noise_gain_dn = 0; // variance added per DN of signal above black, DN, [0, 16]
  double noise_correlation_px = 0;  // Gaussian sigma of the noise's correlation, px, [0, 5]; 0: white
  double saturation_dn = 255;    // output of a saturated pixel, DN, (black_level_dn, 255]
  int jpeg_quality = 0;          // JPEG round trip at this IJG quality, [1, 100]; 0: none

  // Throws Error(file, "camera_model.<key>", ...) on a value out of range.
  void Check(const std::string& file = "") const;
};

// Relative illumination at normalised radius r (step 2).
double CameraModelVignetting(const CameraModel& model, double r);

// `node` is the camera_model map. Keys absent keep `base`'s value; unknown keys throw.
CameraModel ParseCameraModelSection(const ConfigNode& node, const CameraModel& base = {});
// A camera model file (top-level `camera_model:`, optional `fit:`); throws naming file and key.
CameraModel LoadCameraModelFile(const std::string& path);
// The `camera_model:` section as YAML text (two-space indent), values at full precision.
std::string CameraModelToYaml(const CameraModel& model);

}  // namespace ringsim
