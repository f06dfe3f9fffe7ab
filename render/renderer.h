// The ideal renderer: a Scene -> a linear radiance image (+ per-pixel ground truth).
//
// Pipeline, one function per stage; the physical camera (render/physical_camera.h) brings
// its own ray generator and shader through the two hooks and adds the stages after 6:
//
//   1. Sample positions   SamplePosition(): pixel (x, y) covers [x-0.5, x+0.5] x [y-0.5, y+0.5]
//                         (pixel centres at integer coordinates, DESIGN §2); n x n strata per
//                         pixel, each sample jittered inside its stratum by a hash of
//                         (sample_seed, x, y, sample), so the result does not depend on the
//                         thread count or tile order.
//   2. Ray generation     RayGenerator::Generate() (hook). PinholeRayGenerator: one ray per
//                         sample through the exact distortion model (UnprojectRay; pixels
//                         beyond ValidRadius get no ray, radiance 0). ThinLensRayGenerator
//                         (physical camera) samples the aperture from PixelSample::lens.
//   3. Visibility         Embree 3, 16-wide packets (rtcIntersect16) over the marker sheets
//                         and, when the scene has meshes, over the mesh scene; the hit is
//                         recomputed in double and the winner decided by
//                         EmbreeScene::Resolve (render/embree_scene.h).
//   4. Material           MarkerModel::IsInk at the exact hit -> paper / ink reflectance;
//                         a textured marker (family image): its ink coverage box-filtered
//                         over the sample's footprint on the sheet -> a mix of the two;
//                         a mesh (also a randomised scene's photo plane) -> luminance of its
//                         base colour (factor * texture); the background plane -> its reflectance.
//   5. Shading            Shader::Radiance() (hook). ReflectanceShader: radiance = reflectance
//                         (unit light); the physical camera's PhysicalShader: the scene's lights.
//   6. Pixel filter       box filter: the mean over the pixel's samples. Pixels whose first
//                         samples do not all see the same surface and material (an edge runs
//                         through them; a photo plane counts by silhouette, not texture) are
//                         re-rendered with edge_samples_per_pixel samples.
//   --> RenderedFrame::radiance (linear, float)
//   7. Sensor (ideal)     IdealGrey8/16(): grey = radiance * full scale, rounded, no clipping
//                         for radiance in [0, 1] (paper 0.9 -> 0.9 * 255). The physical camera
//                         instead forms irradiance, convolves the PSF and applies the EMVA 1288
//                         sensor (render/optics.h, render/sensor.h).
//
// Motion blur: Embree's scene here is static; the physical camera renders one RenderFrame per
// time instant with the scene posed at that instant and averages them (render/motion.h).
//
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "core/image.h"
#include "core/option_check.h"
#include "scene/scene.h"

namespace ringsim {


// The scene's render options (scene/render_options.h) with sample_seed = the scene's seed and
// the edge pass off when samples_per_pixel already reaches edge_samples_per_pixel.
RenderOptions RenderOptionsFromScene(const Scene& scene);

struct RenderCounters {
  int64_t primary_rays = 0;     // rays traced for radiance (both passes)
  int64_t edge_pixels = 0;      // pixels re-rendered with edge_samples_per_pixel
  int64_t defocus_pixels = 0;   // pixels re-rendered with defocus_samples_per_pixel
  int64_t invalid_samples = 0;  // samples beyond ValidRadius / Unproject failure (radiance 0)
  int64_t flat_pixels = 0;      // pixels valued by their centre ray alone (flat_background)
  double build_ms = 0;          // Embree scene build
  double render_ms = 0;         // tracing and shading (wall clock)
};

struct RenderedFrame {
  ImageF radiance;  // linear radiance per pixel (ideal: the reflectance), box-filtered
  // From one ray through each pixel centre (empty images when options.auxiliary is false):
  ImageF depth_m;         // camera-frame z of the first surface (marker, mesh or background plane), 0: none
  ImageI32 marker_index;  // index into Scene::markers, -1 where no marker is hit (meshes: -1)
  ImageI32 marker_id;     // MarkerModel::id() of that marker, -1 elsewhere
  ImageF u_m, v_m;        // marker-plane coordinates (m) of the hit, NaN off markers
};

// --- Hook: one sample of a pixel. ---------------------------------------------------------
struct PixelSample {
  Eigen::Vector2d position_px;  // on the image plane (distorted pixel coordinates)
  Eigen::Vector2d lens;         // two numbers in [0, 1), for aperture sampling
  double time = 0.5;            // in [0, 1), fraction of the exposure
};

// A primary ray in the camera frame; direction need not be unit length.
struct CameraRay {
  Eigen::Vector3d origin_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_cam = Eigen::Vector3d::UnitZ();
  double time = 0.5;  // passed to Embree (must be in [0, 1])
  // The image-plane square this ray stands for: its side (px), 1 / n for n x n samples per
  // pixel, and its centre minus the sample's position (px; the jitter undone), so that the
  // squares of a pixel's samples tile it. Textured markers filter their print over its
  // footprint on the sheet (FootprintBox in renderer.cc).
  double footprint_px = 1.0;
  Eigen::Vector2d footprint_offset_px = Eigen::Vector2d::Zero();
};

class RayGenerator {
 public:
  virtual ~RayGenerator() = default;
  // False when the sample has no ray (e.g. outside the lens model's valid radius).
  // Called concurrently from the worker threads: must be thread-safe.
  virtual bool Generate(const PixelSample& sample, CameraRay* ray) const = 0;
  // Diameter (px) of the blur disk of a point at camera-frame depth `depth_m` (> 0); 0 for a
  // camera without defocus. Drives the renderer's defocus policy.
  virtual double BlurDiameterPx(double depth_m) const { return 0.0; }
  // Radius (m) of the disk in the plane z = 0 that every ray's origin lies in; 0 for a pinhole.
  virtual double ApertureRadiusM() const { return 0.0; }
};

// Pinhole camera with the exact Brown-Conrady model (DESIGN §2).
class PinholeRayGenerator : public RayGenerator {
 public:
  explicit PinholeRayGenerator(const CameraIntrinsics& camera);
  bool Generate(const PixelSample& sample, CameraRay* ray) const override;

 private:
  CameraIntrinsics camera_;
  double valid_radius_;
};

// --- Hook: what the camera sees at a surface point. ----------------------------------------
struct SurfaceHit {
  int marker_index = -1;                  // -1: a mesh, the background plane or nothing
  int mesh_index = -1;                    // index into EmbreeScene::meshes(), -1: not a mesh
  bool on_background_plane = false;       // background plane hit
  // True when a surface (marker, mesh, background plane) was hit; false: the backdrop.
  bool HasSurface() const { return marker_index >= 0 || mesh_index >= 0 || on_background_plane; }
  double reflectance = 0;                 // of the material at the hit
  Eigen::Vector3d point_cam = Eigen::Vector3d::Zero();   // valid when something was hit
  Eigen::Vector3d normal_cam = Eigen::Vector3d::UnitZ(); // surface normal (toward the front)
  Eigen::Vector2d point_plane_m = Eigen::Vector2d::Zero();  // marker-plane coordinates
};

class Shader {
 public:
  virtual ~Shader() = default;
  // Linear radiance of the hit seen along `ray`. Called concurrently: must be thread-safe.
  virtual float Radiance(const SurfaceHit& hit, const CameraRay& ray) const = 0;
  // True when the backdrop's radiance (a hit with no surface) does not depend on the ray:
  // the renderer then shades it once for a whole flat tile instead of once a pixel.
  virtual bool UniformBackdrop() const { return false; }
};

// Unit, uniform light: radiance = reflectance (the ideal image of DESIGN §6).
class ReflectanceShader : public Shader {
 public:
  float Radiance(const SurfaceHit& hit, const CameraRay& ray) const override {
    return static_cast<float>(hit.reflectance);
  }
  bool UniformBackdrop() const override { return true; }
};

// Stage 1: position of sample `index` of `count` (a perfect square) in pixel (x, y).
// `pass` separates the first pass from the edge pass so their jitters are independent.
// Pass kDefocusPass stratifies the aperture point (PixelSample::lens) over the n x n grid and
// jitters the position over the whole pixel instead (see "Defocus policy" in renderer.cc).
constexpr int kDefocusPass = 2;
PixelSample SamplePosition(int x, int y, int index, int count, int pass, bool jitter,
                           uint64_t sample_seed);

// The whole ideal pipeline, stages 1-6.
RenderedFrame RenderFrame(const Scene& scene, const RenderOptions& options,
                          RenderCounters* stats = nullptr);
// Same, with the hooks supplied (they must outlive the call).
RenderedFrame RenderFrame(const Scene& scene, const RenderOptions& options,
                          const RayGenerator& ray_generator, const Shader& shader,
                          RenderCounters* stats = nullptr);

// Stage 8, ideal sensor: grey = round(radiance * full_scale), clamped to the range only
// for radiance outside [0, 1] (never for an ideal scene).
ImageU8 IdealGrey8(const ImageF& radiance);
ImageU16 IdealGrey16(const ImageF& radiance);

}  // namespace ringsim
