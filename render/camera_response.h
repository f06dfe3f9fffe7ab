// The fitted camera model (scene/camera_model.h) applied to an ideal render, and JPEG
// encoding at an IJG quality (libjpeg through OpenCV's imencode: the standard IJG tables
// scaled by quality, what most cameras and tools write).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "scene/camera_model.h"

namespace ringsim {

// Steps 1-6 of scene/camera_model.h on `reflectance` (the ideal render's linear radiance,
// paper 0.9 by default). `camera` gives the principal point and the image size (r = 1 at the
// half diagonal). The noise is drawn from `noise_seed` in raster order, so the bytes depend on
// the seed only. `relative_exposure` (> 0) scales the light before step 2: the scene's
// illuminance times exposure time relative to the model's reference (1: the fit's median photo).
ImageU8 ApplyCameraModel(const ImageF& reflectance, const CameraIntrinsics& camera,
                         const CameraModel& model, uint64_t noise_seed,
                         double relative_exposure = 1.0);

// Normalised radius of pixel (x, y): distance from (cx, cy) over the image's half diagonal.
double CameraModelRadius(const CameraIntrinsics& camera, double x, double y);

// The model's values by their file keys (frame labels record them).
nlohmann::json CameraModelToJson(const CameraModel& model);

// Baseline JPEG of a grey image at `quality` in [1, 100], and back.
std::vector<uint8_t> EncodeJpeg(const ImageU8& image, int quality);
ImageU8 DecodeJpeg(const std::vector<uint8_t>& bytes);
// EncodeJpeg then DecodeJpeg: what a camera that writes JPEG at `quality` hands over.
ImageU8 JpegRoundTrip(const ImageU8& image, int quality);

}  // namespace ringsim
