#include "render/physical_camera.h"

#include <algorithm>
#include <cmath>

#include "core/rng.h"
#include "render/camera_response.h"
#include "render/lens.h"
#include "render/optics.h"

namespace ringsim {
namespace {

// Largest perfect square <= n (n >= 1).
int FloorSquare(int n) {
  int r = static_cast<int>(std::floor(std::sqrt(static_cast<double>(std::max(1, n)))));
  while ((r + 1) * (r + 1) <= n) ++r;
  while (r * r > n) --r;
  return std::max(1, r * r);
}

Scene PosedAt(const Scene& scene, const MotionSettings& motion, double t_s) {
  Scene posed = scene;
  for (size_t i = 0; i < posed.markers.size(); ++i) {
    posed.markers[i].cam_from_marker = PoseAtTime(scene.markers[i].cam_from_marker, motion, t_s);
  }
  return posed;
}

void AddInto(const ImageF& src, int row_offset, float weight, ImageF* dst) {
  for (int y = 0; y < src.height(); ++y) {
    const float* s = src.row(y);
    float* d = dst->row(y + row_offset);
    for (int x = 0; x < src.width(); ++x) d[x] += weight * s[x];
  }
}

void Accumulate(const RenderCounters& s, RenderCounters* total) {
  total->primary_rays += s.primary_rays;
  total->edge_pixels += s.edge_pixels;
  total->defocus_pixels += s.defocus_pixels;
  total->invalid_samples += s.invalid_samples;
  total->flat_pixels += s.flat_pixels;
  total->build_ms += s.build_ms;
  total->render_ms += s.render_ms;
}

}  // namespace

bool HasPhysics(const Scene& scene) {
  const PhysicsSettings& p = scene.physics;
  return p.light || p.optics || p.sensor || p.motion || p.exposure_us;
}

LightSettings EffectiveLight(const Scene& scene) {
  return scene.physics.light.value_or(LightSettings());
}

OpticsSettings EffectiveOptics(const Scene& scene) {
  if (scene.physics.optics) return *scene.physics.optics;
  OpticsSettings pinhole;  // radiometry only
  pinhole.psf = PsfModel::kNone;
  pinhole.vignetting = VignettingModel::kNone;
  pinhole.defocus = false;
  return pinhole;
}

float PhysicalShader::Radiance(const SurfaceHit& hit, const CameraRay& ray) const {
  if (!hit.HasSurface()) {
    // The backdrop has no position: lit as a surface facing the camera.
    return static_cast<float>(LambertianRadiance(hit.reflectance, light_.illuminance_lux));
  }
  return static_cast<float>(LambertianRadiance(
      hit.reflectance, SurfaceIlluminanceLux(light_, hit.point_cam, hit.normal_cam)));
}

ThinLensRayGenerator::ThinLensRayGenerator(const CameraIntrinsics& camera,
                                           const OpticsSettings& optics)
    : camera_(camera), optics_(optics), valid_radius_(camera.ValidRadius()),
      lens_radius_m_(0.5 * optics.aperture_diameter_m()) {}

bool ThinLensRayGenerator::Generate(const PixelSample& sample, CameraRay* ray) const {
  // ThinLensRay (render/lens.h) of the pinhole ray through the normalised point n, written
  // out: the focus point of direction (n, 1) is (n, 1) s, no need to normalise it first
  // (the rays agree with ThinLensRay's to a few ulps, for less work per ray).
  const auto n = camera_.Unproject(sample.position_px, valid_radius_);
  if (!n) return false;
  const double s = optics_.focus_distance_m;
  const Eigen::Vector3d focus_point(n->x() * s, n->y() * s, s);
  const Eigen::Vector2d lens = lens_radius_m_ * ConcentricSampleDisk(sample.lens);
  ray->origin_cam = Eigen::Vector3d(lens.x(), lens.y(), 0.0);
  ray->direction_cam = (focus_point - ray->origin_cam).normalized();
  ray->time = sample.time;
  return true;
}

double ThinLensRayGenerator::BlurDiameterPx(double depth_m) const {
  return CircleOfConfusionPx(camera_, optics_, depth_m);
}

double ThinLensRayGenerator::ApertureRadiusM() const { return 0.5 * optics_.aperture_diameter_m(); }

namespace {

// A scene without physics: the ideal render, the lab's light, then the fitted 8-bit camera
// or the ideal grey mapping; the label's poses are the scene's.
CameraFrame RenderIdealCameraFrame(const Scene& scene, const RenderOptions& options, RenderCounters* stats) {
  CameraFrame out;
  out.rendered = RenderFrame(scene, options, stats);
  ApplyLabLight(scene.lab_illumination, scene.lab_vignetting, scene.camera, &out.rendered.radiance);
  if (scene.camera_model) {
    // An 8-bit camera fitted to photographs (scene/camera_model.h).
    out.grey8 = ApplyCameraModel(out.rendered.radiance, scene.camera, *scene.camera_model,
                                 DeriveSeed(options.sample_seed, 1));
  } else if (scene.render.bit_depth == 16) {
    out.grey16 = IdealGrey16(out.rendered.radiance);
  } else {
    out.grey8 = IdealGrey8(out.rendered.radiance);
  }
  for (const MarkerInstance& m : scene.markers) {
    out.marker_poses.push_back({0, 0, m.cam_from_marker, m.cam_from_marker, m.cam_from_marker});
  }
  return out;
}

// The options of one of a moving scene's k instants: no auxiliary buffers, the samples split
// over the instants, and at least 4 samples per instant, so that the renderer still finds the
// pixels an edge runs through (their first samples disagree) and refines them.
RenderOptions PerInstantOptions(const RenderOptions& options, int k) {
  RenderOptions per_instant = options;
  per_instant.auxiliary = false;
  per_instant.samples_per_pixel =
      std::min(options.samples_per_pixel, std::max(4, FloorSquare(options.samples_per_pixel / k)));
  per_instant.edge_samples_per_pixel =
      options.edge_samples_per_pixel > 0
          ? std::max(per_instant.samples_per_pixel, FloorSquare(options.edge_samples_per_pixel / k))
          : 0;
  per_instant.defocus_samples_per_pixel =
      options.defocus_samples_per_pixel > 0
          ? std::max(per_instant.samples_per_pixel, FloorSquare(options.defocus_samples_per_pixel / k))
          : 0;
  return per_instant;
}

// Stage A of a moving scene: the radiance averaged over the shutter's k instants, band by
// band of rows when the shutter rolls (each band at its own exposure's middle), and the
// auxiliary buffers at the mid-exposure pose.
RenderedFrame RenderShutterAverage(const Scene& scene, const RenderOptions& options, const MotionSettings& motion,
                                   const OpticsSettings& optics, const PhysicalShader& shader, double shutter_us,
                                   RenderCounters* total) {
  const int k = motion.time_samples;
  const int width = scene.camera.width, height = scene.camera.height;
  const RenderOptions per_instant = PerInstantOptions(options, k);
  ImageF radiance(width, height, 0.0f);
  const double stratum_us = shutter_us / k;
  const int band_rows =
      motion.rolling_shutter_line_us > 0
          ? std::clamp(static_cast<int>(std::floor(stratum_us / motion.rolling_shutter_line_us)), 1, height)
          : height;
  for (int y0 = 0, band = 0; y0 < height; y0 += band_rows, ++band) {
    const int y1 = std::min(height, y0 + band_rows);
    Scene band_scene = scene;
    band_scene.camera.height = y1 - y0;
    band_scene.camera.cy = scene.camera.cy - y0;
    // Middle of the band's exposure (a fractional row is fine: time is linear in rows).
    const double t_band = (0.5 * (y0 + y1 - 1) - 0.5 * (height - 1)) * motion.rolling_shutter_line_us * 1e-6;
    const ThinLensRayGenerator band_lens(band_scene.camera, optics);
    const PinholeRayGenerator band_pinhole(band_scene.camera);
    const RayGenerator& band_rays = optics.defocus ? static_cast<const RayGenerator&>(band_lens) : band_pinhole;
    for (int i = 0; i < k; ++i) {
      const double t = t_band - 0.5e-6 * shutter_us + 1e-6 * shutter_us * (i + 0.5) / k;
      const Scene posed = PosedAt(band_scene, motion, t);
      RenderOptions o = per_instant;
      o.sample_seed = DeriveSeed(options.sample_seed, static_cast<uint64_t>(band) * 4096 + i);
      RenderCounters s;
      const RenderedFrame f = RenderFrame(posed, o, band_rays, shader, &s);
      Accumulate(s, total);
      AddInto(f.radiance, y0, 1.0f / k, &radiance);
    }
  }
  RenderedFrame rendered;
  if (options.auxiliary) {
    RenderOptions aux = options;
    aux.samples_per_pixel = 1;
    aux.edge_samples_per_pixel = 0;
    aux.defocus_samples_per_pixel = 0;
    aux.auxiliary = true;
    RenderCounters s;
    rendered = RenderFrame(scene, aux, PinholeRayGenerator(scene.camera), shader, &s);
    Accumulate(s, total);
  }
  rendered.radiance = std::move(radiance);
  return rendered;
}

// Stage B: the lens on the image plane, then the PSF on the linear irradiance.
void ApplyLensAndPsf(const Scene& scene, const OpticsSettings& optics, int threads, CameraFrame* out) {
  out->irradiance_lux = RadianceToIrradiance(out->rendered.radiance, scene.camera, optics, threads);
  if (optics.psf != PsfModel::kNone) {
    // Where the radiance is one value over the whole kernel (the backdrop), the irradiance
    // varies by the smooth relative illumination only and is kept as it is.
    out->irradiance_lux =
        ConvolvePsfWhereVarying(out->irradiance_lux, out->rendered.radiance, MakePsfKernel(optics), threads);
  }
}

// Stage C: the sensor, or the ideal mapping of reflectance (irradiance over a white
// surface's on the axis).
void ApplySensorOrIdeal(const Scene& scene, const LightSettings& light, const OpticsSettings& optics,
                        const RenderOptions& options, CameraFrame* out) {
  const PhysicsSettings& physics = scene.physics;
  if (physics.sensor) {
    const double exposure_us = physics.exposure_or_default_us();
    out->electrons = IrradianceToElectrons(out->irradiance_lux, light, optics, *physics.sensor, exposure_us);
    out->sensor = ApplySensor(out->electrons, *physics.sensor, exposure_us, DeriveSeed(options.sample_seed, 1),
                              options.threads, &out->sensor_stats);
    if (physics.sensor->output_bit_depth == 16) {
      out->grey16 = out->sensor->out16;
    } else {
      out->grey8 = out->sensor->out8;
    }
    return;
  }
  const double reference = AxialPixelIlluminanceLux(LambertianRadiance(1.0, light.illuminance_lux), optics);
  ImageF value(scene.camera.width, scene.camera.height);
  for (size_t i = 0; i < value.size(); ++i) {
    value.data()[i] = reference > 0 ? static_cast<float>(out->irradiance_lux.data()[i] / reference) : 0.0f;
  }
  if (scene.render.bit_depth == 16) {
    out->grey16 = IdealGrey16(value);
  } else {
    out->grey8 = IdealGrey8(value);
  }
}

}  // namespace

CameraFrame RenderCameraFrame(const Scene& scene, const RenderOptions& options,
                              RenderCounters* stats) {
  if (!HasPhysics(scene)) return RenderIdealCameraFrame(scene, options, stats);
  CameraFrame out;
  const PhysicsSettings& physics = scene.physics;
  const LightSettings light = EffectiveLight(scene);
  const OpticsSettings optics = EffectiveOptics(scene);
  out.shutter_us = physics.shutter_us();
  const PhysicalShader shader(light);
  const MotionSettings motion = physics.motion.value_or(MotionSettings());
  for (const MarkerInstance& m : scene.markers) {
    out.marker_poses.push_back(LabelPoses(m.cam_from_marker, motion, out.shutter_us, scene.camera.height));
  }

  // Stage A: scene radiance, averaged over the shutter.
  RenderCounters total;
  if (!physics.motion || motion.IsStatic()) {
    const PinholeRayGenerator pinhole(scene.camera);
    const ThinLensRayGenerator thin_lens(scene.camera, optics);
    const RayGenerator& rays = optics.defocus ? static_cast<const RayGenerator&>(thin_lens) : pinhole;
    out.rendered = RenderFrame(scene, options, rays, shader, &total);
  } else {
    out.rendered = RenderShutterAverage(scene, options, motion, optics, shader, out.shutter_us, &total);
  }
  if (stats) *stats = total;
  // The lab's uneven light and extra vignetting (scene/lab.h), on the scene radiance.
  ApplyLabLight(scene.lab_illumination, scene.lab_vignetting, scene.camera, &out.rendered.radiance);
  ApplyLensAndPsf(scene, optics, options.threads, &out);
  ApplySensorOrIdeal(scene, light, optics, options, &out);
  return out;
}

void AddCameraPhysicsToTruth(const Scene& scene, const CameraFrame& frame, FrameTruth* truth) {
  if (scene.camera_model) truth->record.camera_model = scene.camera_model;
  if (!HasPhysics(scene)) return;
  for (size_t i = 0; i < frame.marker_poses.size() && i < truth->markers.size(); ++i) {
    truth->markers[i].cam_from_marker_open = frame.marker_poses[i].open;
    truth->markers[i].cam_from_marker_close = frame.marker_poses[i].close;
  }
  const PhysicsSettings& p = scene.physics;
  CameraPhysicsRecord record;
  record.exposure_us = p.exposure_or_default_us();
  record.light = EffectiveLight(scene);
  record.light_from_scene = p.light.has_value();
  record.optics = EffectiveOptics(scene);
  record.optics_from_scene = p.optics.has_value();
  record.sensor = p.sensor;
  record.sensor_stats = frame.sensor_stats;
  record.motion = p.motion.value_or(MotionSettings());
  record.time_samples = p.motion ? record.motion.time_samples : 1;
  record.shutter_us = frame.shutter_us;
  if (!frame.marker_poses.empty()) {
    record.open_s = frame.marker_poses[0].open_s;  // relative to mid-exposure
    record.close_s = frame.marker_poses[0].close_s;
  }
  truth->record.camera_physics = record;
}

}  // namespace ringsim
