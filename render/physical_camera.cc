#include "render/physical_camera.h"

#include <algorithm>
#include <cmath>

#include "core/json_io.h"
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

void Accumulate(const RenderStats& s, RenderStats* total) {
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
  // (the rays agree with ThinLensRay's to a few ulps; a fifth less work per ray, issue 14).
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

CameraFrame RenderCameraFrame(const Scene& scene, const RenderOptions& options,
                              RenderStats* stats) {
  CameraFrame out;
  if (!HasPhysics(scene)) {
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

  const PhysicsSettings& physics = scene.physics;
  const LightSettings light = EffectiveLight(scene);
  const OpticsSettings optics = EffectiveOptics(scene);
  const double exposure_us = physics.exposure_or_default_us();
  out.shutter_us = physics.shutter_us();
  const PhysicalShader shader(light);
  const PinholeRayGenerator pinhole(scene.camera);
  const ThinLensRayGenerator thin_lens(scene.camera, optics);
  const RayGenerator& rays =
      optics.defocus ? static_cast<const RayGenerator&>(thin_lens) : pinhole;
  RenderStats total;

  const MotionSettings motion = physics.motion.value_or(MotionSettings());
  const int width = scene.camera.width, height = scene.camera.height;
  for (const MarkerInstance& m : scene.markers) {
    out.marker_poses.push_back(LabelPoses(m.cam_from_marker, motion, out.shutter_us, height));
  }

  // Stage A: scene radiance, averaged over the shutter.
  if (!physics.motion || motion.IsStatic()) {
    out.rendered = RenderFrame(scene, options, rays, shader, &total);
  } else {
    const int k = motion.time_samples;
    RenderOptions per_instant = options;
    per_instant.auxiliary = false;
    // At least 4 samples per instant, so that the renderer still finds the pixels an edge
    // runs through (their first samples disagree) and refines them.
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
    ImageF radiance(width, height, 0.0f);
    const double stratum_us = out.shutter_us / k;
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
      const double t_band = (0.5 * (y0 + y1 - 1) - 0.5 * (height - 1)) *
                            motion.rolling_shutter_line_us * 1e-6;
      const ThinLensRayGenerator band_lens(band_scene.camera, optics);
      const PinholeRayGenerator band_pinhole(band_scene.camera);
      const RayGenerator& band_rays =
          optics.defocus ? static_cast<const RayGenerator&>(band_lens) : band_pinhole;
      for (int i = 0; i < k; ++i) {
        const double t = t_band - 0.5e-6 * out.shutter_us + 1e-6 * out.shutter_us * (i + 0.5) / k;
        const Scene posed = PosedAt(band_scene, motion, t);
        RenderOptions o = per_instant;
        o.sample_seed = DeriveSeed(options.sample_seed, static_cast<uint64_t>(band) * 4096 + i);
        RenderStats s;
        const RenderedFrame f = RenderFrame(posed, o, band_rays, shader, &s);
        Accumulate(s, &total);
        AddInto(f.radiance, y0, 1.0f / k, &radiance);
      }
    }
    // Auxiliary buffers (depth, marker index, u, v) at the mid-exposure pose.
    if (options.auxiliary) {
      RenderOptions aux = options;
      aux.samples_per_pixel = 1;
      aux.edge_samples_per_pixel = 0;
      aux.defocus_samples_per_pixel = 0;
      aux.auxiliary = true;
      RenderStats s;
      out.rendered = RenderFrame(scene, aux, pinhole, shader, &s);
      Accumulate(s, &total);
    }
    out.rendered.radiance = std::move(radiance);
  }
  if (stats) *stats = total;
  // The lab's uneven light and extra vignetting (scene/lab.h), on the scene radiance.
  ApplyLabLight(scene.lab_illumination, scene.lab_vignetting, scene.camera, &out.rendered.radiance);

  // Stage B: the lens on the image plane, then the PSF on the linear irradiance.
  out.irradiance_lux = RadianceToIrradiance(out.rendered.radiance, scene.camera, optics, options.threads);
  if (optics.psf != PsfModel::kNone) {
    // Where the radiance is one value over the whole kernel (the backdrop), the irradiance
    // varies by the smooth relative illumination only and is kept as it is.
    out.irradiance_lux = ConvolvePsfWhereVarying(out.irradiance_lux, out.rendered.radiance,
                                                 MakePsfKernel(optics), options.threads);
  }

  // Stage C: the sensor, or the ideal mapping of reflectance.
  if (physics.sensor) {
    out.electrons = IrradianceToElectrons(out.irradiance_lux, light, optics, *physics.sensor, exposure_us);
    out.sensor = ApplySensor(out.electrons, *physics.sensor, exposure_us,
                             DeriveSeed(options.sample_seed, 1), options.threads, &out.sensor_stats);
    if (physics.sensor->output_bit_depth == 16) {
      out.grey16 = out.sensor->out16;
    } else {
      out.grey8 = out.sensor->out8;
    }
  } else {
    const double reference =
        AxialPixelIlluminanceLux(LambertianRadiance(1.0, light.illuminance_lux), optics);
    ImageF value(width, height);
    for (size_t i = 0; i < value.size(); ++i) {
      value.data()[i] = reference > 0 ? static_cast<float>(out.irradiance_lux.data()[i] / reference) : 0.0f;
    }
    if (scene.render.bit_depth == 16) {
      out.grey16 = IdealGrey16(value);
    } else {
      out.grey8 = IdealGrey8(value);
    }
  }
  return out;
}

void AddCameraPhysicsToLabel(const Scene& scene, const CameraFrame& frame, nlohmann::json* label) {
  if (scene.camera_model) {
    (*label)["camera_model"] = CameraModelToJson(*scene.camera_model);
  }
  if (!HasPhysics(scene)) return;
  nlohmann::json& markers = (*label)["markers"];
  for (size_t i = 0; i < frame.marker_poses.size() && i < markers.size(); ++i) {
    markers[i]["cam_from_marker_open"] = RigidToJson(frame.marker_poses[i].open);
    markers[i]["cam_from_marker_close"] = RigidToJson(frame.marker_poses[i].close);
  }
  const PhysicsSettings& p = scene.physics;
  const LightSettings light = EffectiveLight(scene);
  const OpticsSettings optics = EffectiveOptics(scene);
  const char* psf_names[] = {"none", "diffraction", "gaussian"};
  nlohmann::json j;
  j["exposure_us"] = p.exposure_or_default_us();
  j["light"] = {{"illuminance_lux", light.illuminance_lux},
                {"ambient_fraction", light.ambient_fraction},
                {"photons_per_lm_s", light.photons_per_lm_s},
                {"point_lights", light.point_lights.size()},
                {"from_scene", p.light.has_value()}};
  j["optics"] = {{"focal_length_mm", optics.focal_length_mm},
                 {"f_number", optics.f_number},
                 {"working_f_number", optics.working_f_number()},
                 {"focus_distance_m", optics.focus_distance_m},
                 {"pixel_pitch_um", optics.pixel_pitch_um},
                 {"psf", psf_names[static_cast<int>(optics.psf)]},
                 {"wavelength_nm", optics.wavelength_nm},
                 {"psf_sigma_px", optics.psf_sigma_px},
                 {"psf_radius_px", optics.psf_radius_px},
                 {"vignetting", optics.vignetting == VignettingModel::kCos4 ? "cos4" : "none"},
                 {"transmittance", optics.transmittance},
                 {"defocus", optics.defocus},
                 {"from_scene", p.optics.has_value()}};
  if (p.sensor) {
    const SensorSettings& s = *p.sensor;
    j["sensor"] = {{"quantum_efficiency", s.quantum_efficiency},
                   {"full_well_e", s.full_well_e},
                   {"read_noise_e", s.read_noise_e},
                   {"dark_current_e_per_s", s.dark_current_e_per_s},
                   {"dsnu_e", s.dsnu_e},
                   {"prnu", s.prnu},
                   {"gain_dn_per_e", s.gain_dn_per_e},
                   {"black_level_dn", s.black_level_dn},
                   {"bit_depth", s.bit_depth},
                   {"output_bit_depth", s.output_bit_depth},
                   {"fixed_pattern_seed", s.fixed_pattern_seed},
                   {"saturated_pixels", frame.sensor_stats.saturated_pixels},
                   {"adc_clipped_pixels", frame.sensor_stats.adc_clipped_pixels}};
  } else {
    j["sensor"] = nullptr;
  }
  const MotionSettings motion = p.motion.value_or(MotionSettings());
  j["motion"] = {{"shutter_us", frame.shutter_us},
                 {"time_samples", p.motion ? motion.time_samples : 1},
                 {"rolling_shutter_line_us", motion.rolling_shutter_line_us},
                 {"velocity_m_per_s", {motion.velocity_m_per_s.x(), motion.velocity_m_per_s.y(),
                                       motion.velocity_m_per_s.z()}},
                 {"angular_velocity_deg_per_s",
                  {motion.angular_velocity_deg_per_s.x(), motion.angular_velocity_deg_per_s.y(),
                   motion.angular_velocity_deg_per_s.z()}}};
  if (!frame.marker_poses.empty()) {
    j["motion"]["open_s"] = frame.marker_poses[0].open_s;   // relative to mid-exposure
    j["motion"]["close_s"] = frame.marker_poses[0].close_s;
  }
  (*label)["camera_physics"] = j;
}

}  // namespace ringsim
