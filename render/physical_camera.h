// The physical camera around the ideal renderer: light and radiometry, thin-lens defocus,
// motion during the shutter (global or rolling), PSF and the EMVA 1288 sensor.
//
//   scene radiance L [cd/m^2]   RenderFrame with PhysicalShader (light) and ThinLensRayGenerator
//                               (defocus), averaged over the shutter's time instants
//   -> irradiance E_p [lx]      RadianceToIrradiance (transmittance, working f-number, cos^4)
//   -> PSF                      ConvolvePsf on E_p (linear, before clipping)
//   -> mean electrons           IrradianceToElectrons (QE, pixel area, exposure)
//   -> digital numbers          ApplySensor (shot, dark, DSNU, PRNU, read noise, clip, ADC)
//
// A scene with a fitted `camera_model` (scene/camera_model.h) renders ideally and then goes
// through ApplyCameraModel (render/camera_response.h).
//
// Which stages run follows the scene (every section optional, DESIGN §6):
//  - no light/optics/sensor/motion/exposure section: the ideal renderer alone;
//  - light absent: the default LightSettings (800 lx) when a later stage needs physical units;
//  - optics absent: a pinhole (no defocus, PSF, vignetting) with the default f-number and
//    pitch for radiometry only;
//  - sensor absent: no noise; grey = E_p / E_ref (E_ref: reflectance 1 facing the light on
//    the axis), i.e. the ideal mapping of reflectance, now with vignetting and blur;
//  - motion absent or static: one instant (the scene's pose).
//
// Motion: the markers move with MotionSettings' twist (render/motion.h). A global shutter
// renders one frame per instant (K = time_samples) with the scene posed at that instant and
// averages them; each instant gets samples_per_pixel / K samples (at least 4, so edge pixels
// are still found and refined with edge_samples_per_pixel / K), so the cost stays near one
// static frame when samples_per_pixel >= 4 K, and is up to 4 K / samples_per_pixel times it
// otherwise. A rolling shutter renders bands of rows through a cropped
// camera (the same intrinsics with cy shifted, exact for the distortion model) at each
// band's own instants; bands are as tall as the line time allows within one instant's
// stratum (T / K), so the time error of a row is below half a stratum.
#pragma once

#include <optional>

#include "render/frame_truth.h"
#include "render/motion.h"
#include "render/renderer.h"
#include "render/sensor.h"
#include "scene/scene.h"

namespace ringsim {

// True when the scene has any physical section (else RenderCameraFrame is RenderFrame).
bool HasPhysics(const Scene& scene);

// The light, optics and sensor actually used (defaults filled in as described above).
LightSettings EffectiveLight(const Scene& scene);
OpticsSettings EffectiveOptics(const Scene& scene);

// Radiance of a hit under the scene's light (Lambertian), cd/m^2.
class PhysicalShader : public Shader {
 public:
  explicit PhysicalShader(const LightSettings& light) : light_(light) {}
  float Radiance(const SurfaceHit& hit, const CameraRay& ray) const override;
  bool UniformBackdrop() const override { return true; }  // lit as a surface facing the camera

 private:
  LightSettings light_;
};

// Thin-lens rays (render/lens.h) around the camera's exact pinhole (distortion) ray.
class ThinLensRayGenerator : public RayGenerator {
 public:
  ThinLensRayGenerator(const CameraIntrinsics& camera, const OpticsSettings& optics);
  bool Generate(const PixelSample& sample, CameraRay* ray) const override;
  // CircleOfConfusionPx (render/lens.h).
  double BlurDiameterPx(double depth_m) const override;
  double ApertureRadiusM() const override;

 private:
  CameraIntrinsics camera_;
  OpticsSettings optics_;
  double valid_radius_;
  double lens_radius_m_;  // 0.5 * optics_.aperture_diameter_m()
};

struct CameraFrame {
  RenderedFrame rendered;        // radiance: ideal reflectance, or cd/m^2 when physical;
                                 // auxiliary buffers from the mid-exposure pose
  ImageF irradiance_lux;         // E_p after vignetting and PSF (empty when ideal)
  ImageF electrons;              // mean electrons before noise (empty without sensor)
  std::optional<SensorOutput> sensor;  // digital numbers (nullopt without sensor)
  ImageU8 grey8;                 // the image to write, at output depth (one of the two)
  ImageU16 grey16;
  std::vector<ShutterPoses> marker_poses;  // per marker (open / mid / close)
  double shutter_us = 0;
  SensorCounters sensor_stats;
};

// The whole camera. `options` as for RenderFrame (sample_seed is the frame seed); the
// sensor noise uses DeriveSeed(options.sample_seed, 1). The output depth is
// sensor.output_bit_depth with a sensor, else scene.render.bit_depth (ideal mapping).
CameraFrame RenderCameraFrame(const Scene& scene, const RenderOptions& options,
                              RenderCounters* stats = nullptr);

// Adds what the physical camera did to a frame's truth (DESIGN §5, extra keys only): per
// marker cam_from_marker_open / _close (poses when the first row's shutter opens and the last
// row's closes; cam_from_marker is the mid-exposure pose), and record.camera_physics with the
// light, optics, sensor and motion settings used, the shutter times and the sensor's clipping
// counts; record.camera_model for a scene with a fitted camera model. No-op for an ideal scene.
void AddCameraPhysicsToTruth(const Scene& scene, const CameraFrame& frame, FrameTruth* truth);

}  // namespace ringsim
