#include "render/renderer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/timing.h"
#include "render/embree_scene.h"
#include "scene/randomize.h"

namespace ringsim {
namespace {

constexpr int kPacketSize = 16;

// Surface keys: which surface and material a sample saw. A pixel whose samples do not
// share one key has an edge through it.
constexpr int kKeyInvalid = -3;   // no ray (beyond the valid radius)
constexpr int kKeyBackdrop = -2;  // nothing hit
constexpr int kKeyBackground = -1;
// Markers: one key per marker and ink level, 0 (paper) to kInkLevels (ink); binary prints
// use the two ends, textured ones their coverage rounded to 1/kInkLevels, so that a pixel
// across a texture's edge is refined and one inside a uniform grey is not.
constexpr int kInkLevels = 16;
int MarkerKey(int marker_index, bool ink) { return (kInkLevels + 1) * marker_index + (ink ? kInkLevels : 0); }
int TexturedMarkerKey(int marker_index, double coverage) {
  return (kInkLevels + 1) * marker_index + static_cast<int>(std::lround(coverage * kInkLevels));
}

// The box, in the marker plane, that a sample's image-plane square covers: the square of
// side ray.footprint_px centred ray.footprint_offset_px from the sample, carried onto the
// sheet by pinhole ray differentials (Igehy 1999, "Tracing ray differentials"): with the
// direction scaled to d = (x_n, y_n, 1), dd/du = (1 / fx, 0, 0) and dd/dv = (0, 1 / fy, 0),
// and a change dd moves the hit on the plane of normal n by t (dd - (dd . n) / (d . n) d).
// The box is centred on the square's image and bounds the parallelogram of the two
// differentials. Lens distortion (a scale near 1 over a pixel) is left out: it changes the
// filter's width, not its mean.
struct FootprintBox {
  Eigen::Vector2d centre_m;
  Eigen::Vector2d half_m;
};
FootprintBox SampleFootprint(const MarkerPlane& plane, const CameraRay& ray, double t,
                             const Eigen::Vector2d& hit_m, const CameraIntrinsics& camera) {
  const Eigen::Vector3d d = ray.direction_cam / ray.direction_cam.z();
  const double t_d = t * ray.direction_cam.z();
  const Eigen::Vector3d& n = plane.normal_cam;
  const double dn = d.dot(n);
  auto moved = [&](const Eigen::Vector3d& dd) -> Eigen::Vector2d {
    const Eigen::Vector3d dp = t_d * (dd - (dd.dot(n) / dn) * d);
    return (plane.marker_from_cam_rotation * dp).head<2>();
  };
  const Eigen::Vector2d du = moved(Eigen::Vector3d(1.0 / camera.fx, 0, 0));
  const Eigen::Vector2d dv = moved(Eigen::Vector3d(0, 1.0 / camera.fy, 0));
  FootprintBox box;
  box.centre_m = hit_m + ray.footprint_offset_px.x() * du + ray.footprint_offset_px.y() * dv;
  box.half_m = 0.5 * ray.footprint_px * (du.cwiseAbs() + dv.cwiseAbs());
  return box;
}

// SplitMix64 finaliser: a well-mixed 64-bit hash step.
uint64_t Mix(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
// Meshes: one key per mesh, reflectance level (1/64 steps) and face orientation (normal
// rounded to 1/4 per component), so that silhouettes, texture edges (a checker's squares) and
// the edges between a box's faces (shaded differently under a light) are refined, and the
// diagonal of a flat quad is not. Hashed into the negative ints below the other keys.
int MeshKey(int mesh_index, double reflectance, const Eigen::Vector3d& normal) {
  constexpr int kReflectanceLevels = 64;
  uint64_t h = Mix(static_cast<uint64_t>(mesh_index));
  h = Mix(h ^ static_cast<uint64_t>(std::lround(reflectance * (kReflectanceLevels - 1))));
  for (int k = 0; k < 3; ++k) h = Mix(h ^ static_cast<uint64_t>(std::lround(4.0 * normal[k]) + 8));
  return -4 - static_cast<int>(h & 0x3fffffffu);
}

bool IsPhotoPlane(const MeshGeometry& mesh) {
  return mesh.source && mesh.source->source_file == kRandomPhotoPlanesSource;
}

// Van der Corput radical inverse in base 2 of k, in [0, 1).
double RadicalInverse2(uint32_t k) {
  k = (k << 16) | (k >> 16);
  k = ((k & 0x00ff00ffu) << 8) | ((k & 0xff00ff00u) >> 8);
  k = ((k & 0x0f0f0f0fu) << 4) | ((k & 0xf0f0f0f0u) >> 4);
  k = ((k & 0x33333333u) << 2) | ((k & 0xccccccccu) >> 2);
  k = ((k & 0x55555555u) << 1) | ((k & 0xaaaaaaaau) >> 1);
  return static_cast<double>(k) * 0x1.0p-32;
}

double ToUnit(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

// Per-pixel accumulator of one tile.
struct PixelAccumulator {
  double sum = 0;
  int first_key = std::numeric_limits<int>::min();
  bool mixed = false;
  void Reset() { *this = PixelAccumulator(); }
  void Add(float radiance, int key) {
    sum += radiance;
    if (first_key == std::numeric_limits<int>::min()) {
      first_key = key;
    } else if (key != first_key) {
      mixed = true;
    }
  }
};

// What a centre ray saw, for the auxiliary buffers.
struct AuxSample {
  float depth_m = 0;
  int marker_index = -1;
  float u_m = std::numeric_limits<float>::quiet_NaN();
  float v_m = std::numeric_limits<float>::quiet_NaN();
};

// What the first pass left for each pixel of the frame (row-major).
struct FirstPassBuffers {
  int width = 0, height = 0;
  bool track_blur = false;      // the ray generator has defocus: blur_px is filled
  // Per tile (row-major within the tile): the sum of the first samples' radiance. Tile-sized
  // blocks, not one frame-sized one: a 2048 x 2048 frame's 32 MB block is mapped and zeroed
  // afresh every frame, these are reused from the heap.
  std::vector<std::vector<double>> tile_sum;
  std::vector<int> key;         // the first sample's surface key
  std::vector<uint8_t> mixed;   // the samples disagree on surface or ink
  std::vector<float> blur_px;   // smallest blur diameter over the samples that hit, -1: none
};

// Which pass gives a pixel its final value.
constexpr uint8_t kPixelFirst = 0;    // the first pass alone
constexpr uint8_t kPixelEdge = 1;     // the edge pass (edge_samples_per_pixel)
constexpr uint8_t kPixelDefocus = 2;  // the aperture-stratified pass (defocus_samples_per_pixel)

class FrameRenderer {
 public:
  FrameRenderer(const Scene& scene, const EmbreeScene& embree, const RenderOptions& options,
                const RayGenerator& ray_generator, const Shader& shader)
      : scene_(scene), embree_(embree), options_(options), ray_generator_(ray_generator),
        shader_(shader) {}

  struct WorkerStats {
    int64_t primary_rays = 0;
    int64_t edge_pixels = 0;
    int64_t defocus_pixels = 0;
    int64_t invalid_samples = 0;
    int64_t flat_pixels = 0;
  };

  // The first pass (samples_per_pixel samples) of a tile, into the frame-wide buffers.
  void FirstPass(int x0, int y0, int x1, int y1, std::vector<double>* tile_sum, FirstPassBuffers* out,
                 WorkerStats* stats) const;
  // The flat-background policy for a tile that can see no marker (see "Flat background" below):
  // traces the centre rays of the tile and of the one-pixel ring around it (none without a
  // background plane: only the backdrop can be seen); when they all see the same surface,
  // writes the tile's first-pass buffers, radiance and auxiliary buffers from its centre rays
  // and returns true. Returns false (and writes nothing) otherwise.
  bool FlatPass(int x0, int y0, int x1, int y1, std::vector<double>* tile_sum, FirstPassBuffers* out,
                RenderedFrame* frame, WorkerStats* stats) const;
  // The refinement passes chosen per pixel, the final radiance and the auxiliary buffers.
  // A `flat` tile (FlatPass returned true) only renders its pixels that a refinement pass
  // chose; the rest are final already.
  void FinishTile(int x0, int y0, int x1, int y1, const std::vector<double>& tile_sum,
                  const FirstPassBuffers& first, const std::vector<uint8_t>& pixel_pass, bool flat,
                  RenderedFrame* frame, WorkerStats* stats) const;

 private:
  // A packet of up to 16 rays waiting to be traced; `target` tells where each result goes.
  struct Batch {
    alignas(64) RTCRayHit16 rayhit;
    alignas(64) RTCRayHit16 mesh_rayhit;  // the same rays against the mesh scene (if any)
    alignas(64) int valid[kPacketSize];
    CameraRay rays[kPacketSize];
    int target[kPacketSize];
    int count = 0;
  };

  // Stage 3-5 for one traced lane: exact hit, material, radiance; *key and *aux filled.
  float ShadeLane(const Batch& batch, int lane, int* key, AuxSample* aux) const;
  // Pixel (x, y) of the auxiliary buffers from its chief ray's sample.
  void WriteAux(const AuxSample& a, int x, int y, RenderedFrame* frame) const {
    frame->depth_m(x, y) = a.depth_m;
    frame->marker_index(x, y) = a.marker_index;
    frame->marker_id(x, y) =
        a.marker_index >= 0 ? scene_.markers[static_cast<size_t>(a.marker_index)].model->id() : -1;
    frame->u_m(x, y) = a.u_m;
    frame->v_m(x, y) = a.v_m;
  }

  // Generates `count` samples of pixel (x, y) for `pass` and pushes them for tile-local
  // pixel `local`; samples the lens model cannot map are counted and add a black sample.
  template <typename Deliver>
  void PushPixelSamples(int x, int y, int local, int count, int pass, Batch& batch,
                        std::vector<PixelAccumulator>& accumulators, WorkerStats* stats,
                        Deliver&& deliver) const {
    const double footprint_px = 1.0 / std::max(1, ExactSqrt(count));
    for (int s = 0; s < count; ++s) {
      const PixelSample sample =
          SamplePosition(x, y, s, count, pass, options_.jitter, options_.sample_seed);
      CameraRay ray;
      if (!ray_generator_.Generate(sample, &ray)) {
        ++stats->invalid_samples;
        accumulators[static_cast<size_t>(local)].Add(0.0f, kKeyInvalid);
        continue;
      }
      ray.footprint_px = footprint_px;
      if (pass != kDefocusPass) {
        // The centre of the sample's stratum (SamplePosition's grid).
        const int n = static_cast<int>(std::lround(1.0 / footprint_px));
        const Eigen::Vector2d centre(x - 0.5 + (s % n + 0.5) * footprint_px,
                                     y - 0.5 + (s / n + 0.5) * footprint_px);
        ray.footprint_offset_px = centre - sample.position_px;
      }
      ++stats->primary_rays;
      Push(batch, ray, local, deliver);
    }
  }

  // Adds the ray to the batch; traces and delivers the results when it is full.
  template <typename Deliver>
  void Push(Batch& batch, const CameraRay& ray, int target, Deliver&& deliver) const {
    const int lane = batch.count++;
    batch.rays[lane] = ray;
    batch.target[lane] = target;
    if (batch.count == kPacketSize) Flush(batch, deliver);
  }

  template <typename Deliver>
  void Flush(Batch& batch, Deliver&& deliver) const {
    if (batch.count == 0) return;
    RTCRayHit16& rh = batch.rayhit;
    for (int lane = 0; lane < kPacketSize; ++lane) {
      const bool active = lane < batch.count;
      batch.valid[lane] = active ? -1 : 0;
      const CameraRay& ray = batch.rays[active ? lane : 0];
      SetPacketRay(&rh, lane, ray.origin_cam, ray.direction_cam, static_cast<float>(std::clamp(ray.time, 0.0, 1.0)));
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    if (embree_.mesh_handle()) {
      // Copy the rays before the marker trace overwrites tfar.
      RTCRayHit16& mesh = batch.mesh_rayhit;
      mesh.ray = rh.ray;
      for (int lane = 0; lane < kPacketSize; ++lane) {
        mesh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
        mesh.hit.primID[lane] = RTC_INVALID_GEOMETRY_ID;
        mesh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(batch.valid, embree_.mesh_handle(), &context, &mesh);
    }
    rtcIntersect16(batch.valid, embree_.handle(), &context, &rh);
    for (int lane = 0; lane < batch.count; ++lane) deliver(batch, lane);
    batch.count = 0;
  }

  const Scene& scene_;
  const EmbreeScene& embree_;
  const RenderOptions& options_;
  const RayGenerator& ray_generator_;
  const Shader& shader_;
};

float FrameRenderer::ShadeLane(const Batch& batch, int lane, int* key, AuxSample* aux) const {
  const CameraRay& ray = batch.rays[lane];
  const Eigen::Vector3d& o = ray.origin_cam;
  const Eigen::Vector3d& d = ray.direction_cam;
  const bool meshes = embree_.mesh_handle() != nullptr;
  const RTCRayHit16& mh = batch.mesh_rayhit;
  const SurfacePick pick = embree_.Resolve(
      o, d, batch.rayhit.hit.geomID[lane], batch.rayhit.ray.tfar[lane],
      meshes ? mh.hit.geomID[lane] : RTC_INVALID_GEOMETRY_ID,
      meshes ? mh.hit.primID[lane] : RTC_INVALID_GEOMETRY_ID, meshes ? mh.ray.tfar[lane] : 0.0f,
      meshes ? mh.hit.u[lane] : 0.0f, meshes ? mh.hit.v[lane] : 0.0f);
  SurfaceHit hit;
  hit.reflectance = scene_.background.reflectance;
  switch (pick.kind) {
    case SurfacePick::Kind::kMarker: {
      const int index = pick.index;
      const MarkerPlane& plane = embree_.planes()[static_cast<size_t>(index)];
      const bool front = plane.normal_cam.dot(d) < 0;
      hit.marker_index = index;
      hit.point_cam = o + pick.t * d;
      hit.point_plane_m = plane.ToMarker(hit.point_cam);
      hit.normal_cam = front ? plane.normal_cam : Eigen::Vector3d(-plane.normal_cam);
      // Embree may report a hit a hair outside the exact sheet (float edges): that is
      // the sheet's border, paper. The back of the sheet is plain paper.
      const MarkerModel& model = *scene_.markers[static_cast<size_t>(index)].model;
      if (front && model.Textured() && plane.OnSheet(hit.point_plane_m) &&
          std::abs(ray.direction_cam.z()) > 0 && std::abs(plane.normal_cam.dot(d)) > 0) {
        const FootprintBox box = SampleFootprint(plane, ray, pick.t, hit.point_plane_m, scene_.camera);
        const double coverage = std::clamp(model.InkCoverage(box.centre_m, box.half_m), 0.0, 1.0);
        hit.reflectance = options_.paper_reflectance +
                          coverage * (options_.ink_reflectance - options_.paper_reflectance);
        *key = TexturedMarkerKey(index, coverage);
        break;
      }
      const bool ink = front && plane.OnSheet(hit.point_plane_m) && model.IsInk(hit.point_plane_m);
      hit.reflectance = ink ? options_.ink_reflectance : options_.paper_reflectance;
      *key = MarkerKey(index, ink);
      break;
    }
    case SurfacePick::Kind::kMesh:
      hit.mesh_index = pick.index;
      hit.point_cam = o + pick.t * d;
      hit.normal_cam = embree_.MeshNormal(pick, d);
      hit.reflectance = embree_.MeshReflectance(pick);
      // A randomised scene's photo planes: silhouettes only (their texture would send every
      // pixel to the edge pass; its 16 first samples already average it).
      *key = MeshKey(pick.index, IsPhotoPlane(embree_.meshes()[static_cast<size_t>(pick.index)]) ? 0.0 : hit.reflectance,
                     hit.normal_cam);
      break;
    case SurfacePick::Kind::kBackground: {
      hit.on_background_plane = true;
      hit.point_cam = o + pick.t * d;
      const Eigen::Vector3d& n = embree_.background().normal_cam;
      hit.normal_cam = n.dot(d) < 0 ? n : Eigen::Vector3d(-n);
      *key = kKeyBackground;
      break;
    }
    case SurfacePick::Kind::kNothing:
      *key = kKeyBackdrop;
      break;
  }
  if (aux) {
    if (pick.kind != SurfacePick::Kind::kNothing) aux->depth_m = static_cast<float>(hit.point_cam.z());
    if (pick.kind == SurfacePick::Kind::kMarker) {
      aux->marker_index = hit.marker_index;
      aux->u_m = static_cast<float>(hit.point_plane_m.x());
      aux->v_m = static_cast<float>(hit.point_plane_m.y());
    }
  }
  return shader_.Radiance(hit, ray);
}

void FrameRenderer::FirstPass(int x0, int y0, int x1, int y1, std::vector<double>* tile_sum,
                              FirstPassBuffers* out, WorkerStats* stats) const {
  const int tile_w = x1 - x0, tile_h = y1 - y0;
  std::vector<PixelAccumulator> accumulators(static_cast<size_t>(tile_w * tile_h));
  std::vector<float> blur(accumulators.size(), -1.0f);  // min blur over the hit samples
  const bool track_blur = out->track_blur;
  Batch batch;
  auto deliver = [&](const Batch& b, int lane) {
    int key = 0;
    AuxSample aux;
    const float radiance = ShadeLane(b, lane, &key, track_blur ? &aux : nullptr);
    const size_t local = static_cast<size_t>(b.target[lane]);
    accumulators[local].Add(radiance, key);
    if (track_blur && aux.depth_m > 0) {
      const float c = static_cast<float>(ray_generator_.BlurDiameterPx(aux.depth_m));
      if (blur[local] < 0 || c < blur[local]) blur[local] = c;
    }
  };
  const int count = options_.samples_per_pixel;
  for (int local = 0; local < tile_w * tile_h; ++local) {
    PushPixelSamples(x0 + local % tile_w, y0 + local / tile_w, local, count, /*pass=*/0, batch,
                     accumulators, stats, deliver);
  }
  Flush(batch, deliver);
  tile_sum->resize(accumulators.size());
  for (int local = 0; local < tile_w * tile_h; ++local) {
    const size_t i = static_cast<size_t>(y0 + local / tile_w) * static_cast<size_t>(out->width) +
                     static_cast<size_t>(x0 + local % tile_w);
    const PixelAccumulator& a = accumulators[static_cast<size_t>(local)];
    (*tile_sum)[static_cast<size_t>(local)] = a.sum;
    out->key[i] = a.first_key;
    out->mixed[i] = a.mixed ? 1 : 0;
    out->blur_px[i] = blur[static_cast<size_t>(local)];
  }
}

bool FrameRenderer::FlatPass(int x0, int y0, int x1, int y1, std::vector<double>* tile_sum,
                             FirstPassBuffers* out, RenderedFrame* frame, WorkerStats* stats) const {
  // The tile and its ring, clipped to the image.
  const int rx0 = std::max(0, x0 - 1), ry0 = std::max(0, y0 - 1);
  const int rx1 = std::min(out->width, x1 + 1), ry1 = std::min(out->height, y1 + 1);
  const int ring_w = rx1 - rx0, ring_h = ry1 - ry0;
  const size_t n = static_cast<size_t>(ring_w) * static_cast<size_t>(ring_h);
  std::vector<AuxSample> aux(n);
  std::vector<float> radiance(n, 0.0f);
  std::vector<int> keys(n, kKeyInvalid);
  auto centre_ray = [&](int local, CameraRay* ray) {
    PixelSample centre;
    centre.position_px = Eigen::Vector2d(rx0 + local % ring_w, ry0 + local / ring_w);
    centre.lens = Eigen::Vector2d(0.5, 0.5);
    centre.time = 0.5;
    return ray_generator_.Generate(centre, ray);
  };
  if (!embree_.background().present) {
    // Nothing but the backdrop can be seen here (no marker can, FlatTileCandidates; no plane,
    // no mesh): each ray's answer is known without tracing, exactly what ShadeLane returns
    // for a ray that hits nothing.
    SurfaceHit nothing;
    nothing.reflectance = scene_.background.reflectance;
    // A shader whose backdrop does not depend on the ray is asked once for the tile.
    std::optional<float> uniform;
    for (int local = 0; local < ring_w * ring_h; ++local) {
      const int x = rx0 + local % ring_w, y = ry0 + local / ring_w;
      if (x < x0 || x >= x1 || y < y0 || y >= y1) continue;  // no ring needed
      keys[static_cast<size_t>(local)] = kKeyBackdrop;
      if (uniform) {
        radiance[static_cast<size_t>(local)] = *uniform;
        continue;
      }
      CameraRay ray;
      if (!centre_ray(local, &ray)) return false;
      radiance[static_cast<size_t>(local)] = shader_.Radiance(nothing, ray);
      if (shader_.UniformBackdrop()) uniform = radiance[static_cast<size_t>(local)];
    }
  } else {
    Batch batch;
    auto deliver = [&](const Batch& b, int lane) {
      const size_t local = static_cast<size_t>(b.target[lane]);
      radiance[local] = ShadeLane(b, lane, &keys[local], &aux[local]);
    };
    for (int local = 0; local < ring_w * ring_h; ++local) {
      CameraRay ray;
      if (!centre_ray(local, &ray)) return false;
      Push(batch, ray, local, deliver);
    }
    Flush(batch, deliver);
    for (size_t i = 1; i < n; ++i) {
      if (keys[i] != keys[0]) return false;
    }
  }
  const int spp = options_.samples_per_pixel;
  tile_sum->resize(static_cast<size_t>(x1 - x0) * static_cast<size_t>(y1 - y0));
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const size_t local = static_cast<size_t>(y - ry0) * static_cast<size_t>(ring_w) +
                           static_cast<size_t>(x - rx0);
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(out->width) + static_cast<size_t>(x);
      // sum / spp gives back the centre's radiance exactly (a float times a small integer
      // is exact in double), which is the first pass's value when all its samples agree.
      (*tile_sum)[static_cast<size_t>(y - y0) * static_cast<size_t>(x1 - x0) + static_cast<size_t>(x - x0)] =
          static_cast<double>(radiance[local]) * spp;
      out->key[i] = keys[local];
      out->mixed[i] = 0;
      const AuxSample& a = aux[local];
      out->blur_px[i] = out->track_blur && a.depth_m > 0
                            ? static_cast<float>(ray_generator_.BlurDiameterPx(a.depth_m))
                            : -1.0f;
      frame->radiance(x, y) = radiance[local];
      if (options_.auxiliary) WriteAux(a, x, y, frame);
    }
  }
  stats->primary_rays += embree_.background().present ? static_cast<int64_t>(n)
                                                       : static_cast<int64_t>(x1 - x0) * (y1 - y0);
  stats->flat_pixels += static_cast<int64_t>(x1 - x0) * (y1 - y0);
  return true;
}

void FrameRenderer::FinishTile(int x0, int y0, int x1, int y1, const std::vector<double>& tile_sum,
                               const FirstPassBuffers& first, const std::vector<uint8_t>& pixel_pass,
                               bool flat, RenderedFrame* frame, WorkerStats* stats) const {
  const int tile_w = x1 - x0, tile_h = y1 - y0;
  const int width = first.width;
  auto index = [&](int local) {
    return static_cast<size_t>(y0 + local / tile_w) * static_cast<size_t>(width) +
           static_cast<size_t>(x0 + local % tile_w);
  };
  std::vector<PixelAccumulator> accumulators(static_cast<size_t>(tile_w * tile_h));
  std::vector<int> result_count(accumulators.size(), options_.samples_per_pixel);
  for (int local = 0; local < tile_w * tile_h; ++local) {
    accumulators[static_cast<size_t>(local)].sum = tile_sum[static_cast<size_t>(local)];
  }
  Batch batch;
  auto deliver = [&](const Batch& b, int lane) {
    int key = 0;
    const float radiance = ShadeLane(b, lane, &key, nullptr);
    accumulators[static_cast<size_t>(b.target[lane])].Add(radiance, key);
  };
  // One pass of `count` samples over the listed tile pixels (which start from zero).
  auto run_pass = [&](const std::vector<int>& pixels, int count, int pass) {
    for (const int local : pixels) {
      accumulators[static_cast<size_t>(local)].Reset();
      result_count[static_cast<size_t>(local)] = count;
      PushPixelSamples(x0 + local % tile_w, y0 + local / tile_w, local, count, pass, batch,
                       accumulators, stats, deliver);
    }
    Flush(batch, deliver);
  };

  // Stage 6: pixels an edge runs through get the fine pass instead; strongly defocused
  // pixels near an edge get the aperture-stratified pass.
  std::vector<int> edge, defocus;
  for (int local = 0; local < tile_w * tile_h; ++local) {
    const uint8_t p = pixel_pass[index(local)];
    if (p == kPixelEdge) edge.push_back(local);
    if (p == kPixelDefocus) defocus.push_back(local);
  }
  stats->edge_pixels += static_cast<int64_t>(edge.size());
  stats->defocus_pixels += static_cast<int64_t>(defocus.size());
  if (!edge.empty()) run_pass(edge, options_.edge_samples_per_pixel, /*pass=*/1);
  if (!defocus.empty()) run_pass(defocus, options_.defocus_samples_per_pixel, kDefocusPass);
  if (flat) {
    // FlatPass wrote the radiance and the auxiliary buffers; only refined pixels change.
    for (const std::vector<int>* refined : {&edge, &defocus}) {
      for (const int local : *refined) {
        frame->radiance(x0 + local % tile_w, y0 + local / tile_w) = static_cast<float>(
            accumulators[static_cast<size_t>(local)].sum / result_count[static_cast<size_t>(local)]);
      }
    }
    return;
  }
  for (int local = 0; local < tile_w * tile_h; ++local) {
    const int x = x0 + local % tile_w, y = y0 + local / tile_w;
    frame->radiance(x, y) = static_cast<float>(accumulators[static_cast<size_t>(local)].sum /
                                               result_count[static_cast<size_t>(local)]);
  }

  if (!options_.auxiliary) return;
  // Auxiliary buffers: the chief ray through each pixel centre.
  std::vector<AuxSample> aux(accumulators.size());
  auto deliver_aux = [&](const Batch& b, int lane) {
    int key = 0;
    ShadeLane(b, lane, &key, &aux[static_cast<size_t>(b.target[lane])]);
  };
  for (int local = 0; local < tile_w * tile_h; ++local) {
    const int x = x0 + local % tile_w, y = y0 + local / tile_w;
    PixelSample centre;
    centre.position_px = Eigen::Vector2d(x, y);
    centre.lens = Eigen::Vector2d(0.5, 0.5);
    centre.time = 0.5;
    CameraRay ray;
    if (ray_generator_.Generate(centre, &ray)) Push(batch, ray, local, deliver_aux);
  }
  Flush(batch, deliver_aux);
  for (int local = 0; local < tile_w * tile_h; ++local) {
    const int x = x0 + local % tile_w, y = y0 + local / tile_w;
    WriteAux(aux[static_cast<size_t>(local)], x, y, frame);
  }
}

// Defocus policy. The edge pass exists to get the exact sub-pixel coverage of a sharp edge
// (256 samples: edge position noise < 0.01 px). Where the lens spreads every scene point over
// a disk of c >= defocus_threshold_px pixels, that target is meaningless: the pixel value is
// the mean of the sharp image over the blur disk, which varies by at most contrast / c per
// pixel of shift, and what matters is only that the aperture-sampling error of that mean
// stays well below the sensor's noise. Two facts follow:
//  1. The first pass's test "the pixel's samples disagree" is not the right trigger there: a
//     pixel whose blur disk covers an edge with a small fraction p of ink has its 4 samples
//     agree with probability (1-p)^4 and would keep 0 or 1 instead of p (a biased, speckled
//     fringe as wide as the blur). The trigger is "an edge of the first pass (a mixed pixel or
//     a key change between neighbours) lies within the blur disk" — a box query of half-width
//     ceil(c/2) + 1 on an integral image, conservative (the box contains the disk).
//  2. Sampling the aperture with independent random points leaves an error of
//     sigma_L / sqrt(N) per pixel (up to contrast / (2 sqrt N): 3 % of the contrast at
//     N = 256, far above a CMV4000's noise at mid-grey, ~0.7 % of the contrast at 3000 lx,
//     2 ms); per-pixel jittered strata give ~ contrast * N^{-3/4}. Here every defocused pixel
//     uses ONE aperture pattern (a Hammersley set, the same for all pixels): for a surface at
//     near-constant depth the pixel value becomes the mean of N shifted copies of the sharp
//     image, i.e. each blurred edge a fine staircase of N steps of contrast / N spread over
//     the c-px ramp (further smoothed by the per-pixel position jitter over the whole pixel),
//     instead of independent noise per pixel.
//  Measured (tests/render_defocus_policy_test.cc, 0.5 m, c = 47 px, 64 samples): 69 and
//  148 e- rms against a 16384-random-sample reference (itself ~30-45 e- rms off), where the
//  sensor's temporal noise is 112 and 77 e- rms; the edge pass alone is 870 and 1846 e- rms
//  off (the missed fringe). So the policy is 12x more accurate than the edge pass and, at 0.5 m
//  on the full 2048 x 2048 board, costs fewer rays (ringsim bench / render stats), but its
//  error is still of the order of the sensor noise, not far below it: reaching 0.25 sigma by
//  sampling would take thousands of samples per pixel. An estimator that integrates the disk
//  on the marker plane (or a gather over the pinhole image) is what would get there.
// In-focus pixels (c < threshold) follow the edge pass exactly as before, so frames with no
// strongly blurred pixel are bit-identical to the renderer without this policy.
// The choice of pass is made from frame-wide first-pass buffers before any refinement, so it
// does not depend on the tiles' order or the thread count.
std::vector<uint8_t> ChoosePixelPasses(const FirstPassBuffers& first, const RenderOptions& options) {
  const int w = first.width, h = first.height;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  std::vector<uint8_t> pass(n, kPixelFirst);
  const bool edge_on = options.edge_samples_per_pixel > 0;
  const bool defocus_on = first.track_blur &&
                          options.defocus_samples_per_pixel > options.samples_per_pixel &&
                          options.defocus_threshold_px > 0;
  float blur_max = 0;
  if (defocus_on) {
    for (size_t i = 0; i < n; ++i) blur_max = std::max(blur_max, first.blur_px[i]);
  }
  if (!defocus_on || blur_max < options.defocus_threshold_px) {
    if (edge_on) {
      for (size_t i = 0; i < n; ++i) {
        if (first.mixed[i]) pass[i] = kPixelEdge;
      }
    }
    return pass;
  }
  // Edge indicator: mixed pixels and key changes to the right / below; its integral image.
  auto at = [w](int x, int y) { return static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x); };
  std::vector<int32_t> integral(static_cast<size_t>(w + 1) * static_cast<size_t>(h + 1), 0);
  auto I = [&](int x, int y) -> int32_t& { return integral[static_cast<size_t>(y) * static_cast<size_t>(w + 1) + static_cast<size_t>(x)]; };
  for (int y = 0; y < h; ++y) {
    int32_t row = 0;
    for (int x = 0; x < w; ++x) {
      const size_t i = at(x, y);
      bool e = first.mixed[i] != 0;
      if (!e && x + 1 < w) e = first.mixed[at(x + 1, y)] || first.key[at(x + 1, y)] != first.key[i];
      if (!e && y + 1 < h) e = first.mixed[at(x, y + 1)] || first.key[at(x, y + 1)] != first.key[i];
      row += e ? 1 : 0;
      I(x + 1, y + 1) = I(x + 1, y) + row;
    }
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = at(x, y);
      // A pixel whose samples saw no surface (the backdrop) takes the frame's largest blur.
      const float c = first.blur_px[i] >= 0 ? first.blur_px[i] : blur_max;
      if (c < options.defocus_threshold_px) {
        if (edge_on && first.mixed[i]) pass[i] = kPixelEdge;
        continue;
      }
      const int r = static_cast<int>(std::ceil(0.5 * c)) + 1;
      const int xa = std::max(0, x - r), xb = std::min(w, x + r + 1);
      const int ya = std::max(0, y - r), yb = std::min(h, y + r + 1);
      if (I(xb, yb) - I(xa, yb) - I(xb, ya) + I(xa, ya) > 0) pass[i] = kPixelDefocus;
    }
  }
  return pass;
}

// A square of pixels handed to one worker; pixels [x0, x1) x [y0, y1).
struct Tile {
  int x0, y0, x1, y1;
};

// Flat background. Most pixels of a marker study see only the backdrop or the background
// plane, whose reflectance is uniform: there the first pass's samples all agree, no refinement
// follows, and the pixel's value is the mean of a smooth radiance over the pixel and the
// aperture. Such a pixel takes the radiance of its one centre ray instead (the midpoint rule;
// the same ray fills the auxiliary buffers), so it costs one ray instead of samples_per_pixel
// + 1. A tile is a candidate only when no ray of any of its samples can reach a marker sheet:
// its pixel squares lie farther than the sheet's blur radius (+ 2 px) from the box of the
// sheet's projected corners, in the undistorted image where the thin lens's ray bundle of a
// pixel meets a plane at depth z within a disk of CircleOfConfusionPx(z) / 2 around the
// pixel (render/lens.h). A candidate tile is flat only when the centre rays of the tile and
// of the one-pixel ring around it all see the same surface (FlatPass), else it is rendered as
// usual. Exactness:
//  - the backdrop and, with the ideal shader, the background plane have constant radiance: the
//    value is bit-identical to the full first pass;
//  - under a light, the plane's radiance varies smoothly (cos of the light angle); the centre
//    differs from the samples' mean by a fraction of the samples' own spread over the pixel
//    (tests/render_flat_background_test.cc bounds it against the full computation).
// The policy is off (every tile rendered as usual) for scenes with meshes (textures, edges
// anywhere), cameras with distortion (the sheet's image is not the hull of its corners), a
// sheet corner behind the camera, and a background plane whose horizon can be in view (its
// edge against the backdrop would be a sub-pixel feature no centre ray need see).
std::vector<uint8_t> FlatTileCandidates(const Scene& scene, const EmbreeScene& embree,
                                        const RayGenerator& rays, const std::vector<Tile>& tiles) {
  std::vector<uint8_t> candidate(tiles.size(), 0);
  const CameraIntrinsics& camera = scene.camera;
  if (embree.mesh_handle() || camera.HasDistortion()) return candidate;
  const double f_ratio = std::max(camera.fx, camera.fy) / camera.fx;  // blur is in px along x
  const double lens_radius_m = rays.ApertureRadiusM();
  const BackgroundPlane& plane = embree.background();
  if (plane.present) {
    // Every ray leaves the lens disk (radius lens_radius_m, z = 0) in a direction within the
    // image's rectangle of normalised coordinates dilated by the largest blur radius; the ray
    // meets the plane in front iff (p0 - a).n / (d.n) > 0. Both factors keep one sign over
    // the lens and over the rectangle (linear in a and in d): then all rays hit or all miss.
    const Eigen::Vector3d& n = plane.normal_cam;
    const double p0n = plane.origin_cam.dot(n);
    const double lens_term = lens_radius_m * std::hypot(n.x(), n.y());
    if (!(p0n - lens_term > 0 || p0n + lens_term < 0)) return candidate;
    const double margin_px = 0.5 * rays.BlurDiameterPx(1e12) * f_ratio + 2.0;
    int positive = 0, negative = 0;
    for (const double px : {-0.5 - margin_px, camera.width - 0.5 + margin_px}) {
      for (const double py : {-0.5 - margin_px, camera.height - 0.5 + margin_px}) {
        const Eigen::Vector3d d((px - camera.cx) / camera.fx, (py - camera.cy) / camera.fy, 1.0);
        const double dn = d.dot(n);
        positive += dn > 1e-12 ? 1 : 0;
        negative += dn < -1e-12 ? 1 : 0;
      }
    }
    if (positive != 4 && negative != 4) return candidate;
  }
  // Boxes (px) that the rays of a candidate tile's pixels must stay clear of.
  struct Box {
    double x0, y0, x1, y1;
  };
  std::vector<Box> boxes;
  for (size_t i = 0; i < scene.markers.size(); ++i) {
    const MarkerInstance& marker = scene.markers[i];
    const Eigen::Vector2d h = embree.planes()[i].half_extent_m;
    Box box{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    double blur_px = 0;
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d p = marker.cam_from_marker * Eigen::Vector3d(sx * h.x(), sy * h.y(), 0.0);
        if (!(p.z() > 1e-6)) return std::vector<uint8_t>(tiles.size(), 0);
        const double u = camera.fx * p.x() / p.z() + camera.cx;
        const double v = camera.fy * p.y() / p.z() + camera.cy;
        box = {std::min(box.x0, u), std::min(box.y0, v), std::max(box.x1, u), std::max(box.y1, v)};
        // |1/s - 1/z| is largest at an end of the sheet's depth range, i.e. at a corner.
        blur_px = std::max(blur_px, rays.BlurDiameterPx(p.z()));
      }
    }
    const double margin_px = 0.5 * blur_px * f_ratio + 2.0;
    boxes.push_back({box.x0 - margin_px, box.y0 - margin_px, box.x1 + margin_px, box.y1 + margin_px});
  }
  for (size_t t = 0; t < tiles.size(); ++t) {
    const Tile& tile = tiles[t];
    const double tx0 = tile.x0 - 0.5, ty0 = tile.y0 - 0.5, tx1 = tile.x1 - 0.5, ty1 = tile.y1 - 0.5;
    bool clear = true;
    for (const Box& b : boxes) {
      if (tx0 <= b.x1 && b.x0 <= tx1 && ty0 <= b.y1 && b.y0 <= ty1) {
        clear = false;
        break;
      }
    }
    candidate[t] = clear ? 1 : 0;
  }
  return candidate;
}

}  // namespace

RenderOptions RenderOptionsFromScene(const Scene& scene) {
  RenderOptions options = scene.render;
  if (options.samples_per_pixel >= options.edge_samples_per_pixel) options.edge_samples_per_pixel = 0;
  options.sample_seed = scene.seed;
  return options;
}

PinholeRayGenerator::PinholeRayGenerator(const CameraIntrinsics& camera)
    : camera_(camera), valid_radius_(camera.ValidRadius()) {}

bool PinholeRayGenerator::Generate(const PixelSample& sample, CameraRay* ray) const {
  const auto direction = camera_.UnprojectRay(sample.position_px, valid_radius_);
  if (!direction) return false;
  ray->origin_cam = Eigen::Vector3d::Zero();
  ray->direction_cam = *direction;
  ray->time = sample.time;
  return true;
}

PixelSample SamplePosition(int x, int y, int index, int count, int pass, bool jitter,
                           uint64_t sample_seed) {
  const int n = ExactSqrt(count);
  RINGSIM_CHECK_GT(n, 0);
  const int i = index % n, j = index / n;
  double jx = 0.5, jy = 0.5;
  PixelSample sample;
  sample.lens = Eigen::Vector2d(0.5, 0.5);
  sample.time = 0.5;
  if (jitter) {
    uint64_t h = Mix(sample_seed ^ Mix(static_cast<uint64_t>(pass)));
    h = Mix(h ^ static_cast<uint64_t>(static_cast<uint32_t>(x)));
    h = Mix(h ^ static_cast<uint64_t>(static_cast<uint32_t>(y)));
    h = Mix(h ^ static_cast<uint64_t>(index));
    jx = ToUnit(h);
    jy = ToUnit(Mix(h + 1));
    sample.lens = Eigen::Vector2d(ToUnit(Mix(h + 2)), ToUnit(Mix(h + 3)));
    sample.time = ToUnit(Mix(h + 4));
  }
  if (pass == kDefocusPass) {
    // The aperture point: point `index` of one Hammersley set of `count` points, the same
    // for every pixel (see "Defocus policy"); the position anywhere in the pixel (the lens
    // numbers of the jitter, or the centre without jitter).
    const Eigen::Vector2d position = sample.lens;
    sample.lens = Eigen::Vector2d((index + 0.5) / count, RadicalInverse2(static_cast<uint32_t>(index)));
    sample.position_px = Eigen::Vector2d(x - 0.5 + position.x(), y - 0.5 + position.y());
    return sample;
  }
  sample.position_px = Eigen::Vector2d(x - 0.5 + (i + jx) / n, y - 0.5 + (j + jy) / n);
  return sample;
}

RenderedFrame RenderFrame(const Scene& scene, const RenderOptions& options, RenderCounters* stats) {
  const PinholeRayGenerator generator(scene.camera);
  const ReflectanceShader shader;
  return RenderFrame(scene, options, generator, shader, stats);
}

RenderedFrame RenderFrame(const Scene& scene, const RenderOptions& options,
                          const RayGenerator& ray_generator, const Shader& shader,
                          RenderCounters* stats) {
  ThrowIfInvalid(options, scene.source_file);
  scene.camera.Check(scene.source_file);
  const auto build_start = std::chrono::steady_clock::now();
  const EmbreeScene embree(scene);
  const double build_ms = MsSince(build_start);

  const int width = scene.camera.width, height = scene.camera.height;
  RenderedFrame frame;
  frame.radiance = ImageF(width, height, 0.0f);
  if (options.auxiliary) {
    frame.depth_m = ImageF(width, height, 0.0f);
    frame.marker_index = ImageI32(width, height, -1);
    frame.marker_id = ImageI32(width, height, -1);
    frame.u_m = ImageF(width, height, std::numeric_limits<float>::quiet_NaN());
    frame.v_m = ImageF(width, height, std::numeric_limits<float>::quiet_NaN());
  }

  std::vector<Tile> tiles;
  const int ts = options.tile_size_px;
  for (int y = 0; y < height; y += ts) {
    for (int x = 0; x < width; x += ts) {
      tiles.push_back({x, y, std::min(x + ts, width), std::min(y + ts, height)});
    }
  }
  int num_threads = options.threads > 0 ? options.threads
                                        : static_cast<int>(std::thread::hardware_concurrency());
  num_threads = std::max(1, std::min<int>(num_threads, static_cast<int>(tiles.size())));

  const FrameRenderer renderer(scene, embree, options, ray_generator, shader);
  std::vector<FrameRenderer::WorkerStats> worker_stats(static_cast<size_t>(num_threads));
  const auto render_start = std::chrono::steady_clock::now();
  auto parallel_tiles = [&](auto&& per_tile) {
    std::atomic<size_t> next_tile{0};
    auto work = [&](int worker) {
      for (size_t t = next_tile++; t < tiles.size(); t = next_tile++) {
        per_tile(tiles[t], &worker_stats[static_cast<size_t>(worker)]);
      }
    };
    if (num_threads == 1) {
      work(0);
    } else {
      std::vector<std::thread> workers;
      for (int w = 0; w < num_threads; ++w) workers.emplace_back(work, w);
      for (auto& worker : workers) worker.join();
    }
  };
  FirstPassBuffers first;
  first.width = width;
  first.height = height;
  first.track_blur = options.defocus_samples_per_pixel > 0 && options.defocus_threshold_px > 0 &&
                     ray_generator.BlurDiameterPx(1.0) + ray_generator.BlurDiameterPx(100.0) > 0;
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  first.tile_sum.resize(tiles.size());
  first.key.assign(pixels, 0);
  first.mixed.assign(pixels, 0);
  first.blur_px.assign(pixels, -1.0f);
  const std::vector<uint8_t> candidate =
      options.flat_background ? FlatTileCandidates(scene, embree, ray_generator, tiles)
                              : std::vector<uint8_t>(tiles.size(), 0);
  std::vector<uint8_t> flat(tiles.size(), 0);  // each tile's entry is written by its worker only
  parallel_tiles([&](const Tile& tile, FrameRenderer::WorkerStats* ws) {
    const size_t t = static_cast<size_t>(&tile - tiles.data());
    if (candidate[t] &&
        renderer.FlatPass(tile.x0, tile.y0, tile.x1, tile.y1, &first.tile_sum[t], &first, &frame, ws)) {
      flat[t] = 1;
      return;
    }
    renderer.FirstPass(tile.x0, tile.y0, tile.x1, tile.y1, &first.tile_sum[t], &first, ws);
  });
  const std::vector<uint8_t> pixel_pass = ChoosePixelPasses(first, options);
  parallel_tiles([&](const Tile& tile, FrameRenderer::WorkerStats* ws) {
    const size_t t = static_cast<size_t>(&tile - tiles.data());
    renderer.FinishTile(tile.x0, tile.y0, tile.x1, tile.y1, first.tile_sum[t], first, pixel_pass,
                        flat[t] != 0, &frame, ws);
  });
  if (stats) {
    *stats = RenderCounters();
    for (const auto& w : worker_stats) {
      stats->primary_rays += w.primary_rays;
      stats->edge_pixels += w.edge_pixels;
      stats->defocus_pixels += w.defocus_pixels;
      stats->invalid_samples += w.invalid_samples;
      stats->flat_pixels += w.flat_pixels;
    }
    stats->build_ms = build_ms;
    stats->render_ms = MsSince(render_start);
  }
  return frame;
}

namespace {
template <typename T>
Image<T> IdealGrey(const ImageF& radiance, double full_scale) {
  // Radiance is stored as float: paper 0.9 becomes 0.89999998f, and 0.9 * 255 = 229.5 would
  // round down. Four float ulps of slack (2.5e-7 relative: 6e-5 DN at 8 bit, 0.016 DN at
  // 16 bit) makes the mapping round the value the scene meant.
  const double slack = full_scale * 2.5e-7;
  Image<T> grey(radiance.width(), radiance.height());
  for (size_t i = 0; i < radiance.size(); ++i) {
    const double v = std::clamp(static_cast<double>(radiance.data()[i]) * full_scale + slack, 0.0, full_scale);
    grey.data()[i] = static_cast<T>(std::floor(v + 0.5));
  }
  return grey;
}
}  // namespace

ImageU8 IdealGrey8(const ImageF& radiance) { return IdealGrey<uint8_t>(radiance, 255.0); }
ImageU16 IdealGrey16(const ImageF& radiance) { return IdealGrey<uint16_t>(radiance, 65535.0); }

}  // namespace ringsim
