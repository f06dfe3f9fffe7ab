// Thin-lens depth of field: aperture sampling and the circle of confusion.
//
// The lens is a thin lens in the plane z = 0 of the camera frame with aperture diameter
// D = f / N (OpticsSettings). It is focused at object distance s = focus_distance_m: every ray
// through a pixel, whatever point of the aperture it leaves, meets the pinhole ray of that
// pixel on the plane z = s (pbrt-v4 §5.2.3; Potmesil and Chakravarty 1981). The pinhole ray
// carries the camera's distortion, so defocus and distortion compose exactly.
//
// A point at depth z then spreads over a disk whose diameter in pixels is
//   c_px = fx * D * |z - s| / (z * s)
// (the thin-lens circle of confusion c = D (f / (s - f)) |z - s| / z on the sensor, divided by
// the pixel pitch, with the calibrated fx standing for the image distance v / p = f s / ((s - f) p)).
#pragma once

#include <Eigen/Core>

#include "core/camera.h"
#include "scene/physics_config.h"

namespace ringsim {

// Diameter of the blur disk, in px along x, of a point at depth z (camera frame, m).
double CircleOfConfusionPx(const CameraIntrinsics& camera, const OpticsSettings& optics,
                           double depth_m);

// Shirley-Chiu concentric map of the unit square onto the unit disk (area preserving, so
// stratified u give stratified aperture points).
Eigen::Vector2d ConcentricSampleDisk(const Eigen::Vector2d& u);

struct LensRay {
  Eigen::Vector3d origin_m;   // on the lens, camera frame (z = 0)
  Eigen::Vector3d direction;  // unit, camera frame
};

// The ray leaving aperture point `u` (in [0, 1)^2) for a pixel whose pinhole ray direction is
// `pinhole_direction` (camera frame, z > 0, any length).
LensRay ThinLensRay(const Eigen::Vector3d& pinhole_direction, const OpticsSettings& optics,
                    const Eigen::Vector2d& u);

}  // namespace ringsim
