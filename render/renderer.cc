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
#include "render/embree_scene.h"

namespace ringsim {
namespace {

constexpr int kPacketSize = 16;

// Surface keys: which surface and material a sample saw. A pixel whose samples do not
// share one key has an edge through it.
constexpr int kKeyInvalid = -3;   // no ray (beyond the valid radius)
constexpr int kKeyBackdrop = -2;  // nothing hit
constexpr int kKeyBackground = -1;
int MarkerKey(int marker_index, bool ink) { return 2 * marker_index + (ink ? 1 : 0); }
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

double ToUnit(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

int ExactSqrt(int n) {
  const int r = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
  return r * r == n ? r : -1;
}

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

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

class FrameRenderer {
 public:
  FrameRenderer(const Scene& scene, const EmbreeScene& embree, const RenderOptions& options,
                const RayGenerator& ray_generator, const Shader& shader)
      : scene_(scene), embree_(embree), options_(options), ray_generator_(ray_generator),
        shader_(shader) {}

  struct WorkerStats {
    int64_t primary_rays = 0;
    int64_t edge_pixels = 0;
    int64_t invalid_samples = 0;
  };

  void RenderTile(int x0, int y0, int x1, int y1, RenderedFrame* frame, WorkerStats* stats) const;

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
      rh.ray.org_x[lane] = static_cast<float>(ray.origin_cam.x());
      rh.ray.org_y[lane] = static_cast<float>(ray.origin_cam.y());
      rh.ray.org_z[lane] = static_cast<float>(ray.origin_cam.z());
      rh.ray.dir_x[lane] = static_cast<float>(ray.direction_cam.x());
      rh.ray.dir_y[lane] = static_cast<float>(ray.direction_cam.y());
      rh.ray.dir_z[lane] = static_cast<float>(ray.direction_cam.z());
      rh.ray.tnear[lane] = 0.0f;
      rh.ray.tfar[lane] = std::numeric_limits<float>::infinity();
      rh.ray.time[lane] = static_cast<float>(std::clamp(ray.time, 0.0, 1.0));
      rh.ray.mask[lane] = 0xffffffffu;
      rh.ray.id[lane] = static_cast<unsigned>(lane);
      rh.ray.flags[lane] = 0;
      rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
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
      const bool ink = front && plane.OnSheet(hit.point_plane_m) &&
                       scene_.markers[static_cast<size_t>(index)].model->IsInk(hit.point_plane_m);
      hit.reflectance = ink ? options_.ink_reflectance : options_.paper_reflectance;
      *key = MarkerKey(index, ink);
      break;
    }
    case SurfacePick::Kind::kMesh:
      hit.mesh_index = pick.index;
      hit.point_cam = o + pick.t * d;
      hit.normal_cam = embree_.MeshNormal(pick, d);
      hit.reflectance = embree_.MeshReflectance(pick);
      *key = MeshKey(pick.index, hit.reflectance, hit.normal_cam);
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

void FrameRenderer::RenderTile(int x0, int y0, int x1, int y1, RenderedFrame* frame,
                               WorkerStats* stats) const {
  const int tile_w = x1 - x0, tile_h = y1 - y0;
  std::vector<PixelAccumulator> accumulators(static_cast<size_t>(tile_w * tile_h));
  Batch batch;
  auto deliver = [&](const Batch& b, int lane) {
    int key = 0;
    const float radiance = ShadeLane(b, lane, &key, nullptr);
    accumulators[static_cast<size_t>(b.target[lane])].Add(radiance, key);
  };

  // One pass of `count` samples over the listed tile pixels.
  auto run_pass = [&](const std::vector<int>& pixels, int count, int pass) {
    for (const int local : pixels) {
      const int x = x0 + local % tile_w, y = y0 + local / tile_w;
      for (int s = 0; s < count; ++s) {
        const PixelSample sample =
            SamplePosition(x, y, s, count, pass, options_.jitter, options_.sample_seed);
        CameraRay ray;
        if (!ray_generator_.Generate(sample, &ray)) {
          ++stats->invalid_samples;
          accumulators[static_cast<size_t>(local)].Add(0.0f, kKeyInvalid);
          continue;
        }
        ++stats->primary_rays;
        Push(batch, ray, local, deliver);
      }
    }
    Flush(batch, deliver);
  };

  std::vector<int> all(static_cast<size_t>(tile_w * tile_h));
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  run_pass(all, options_.samples_per_pixel, /*pass=*/0);
  std::vector<int> result_count(all.size(), options_.samples_per_pixel);

  // Stage 6: pixels an edge runs through get the fine pass instead.
  if (options_.edge_samples_per_pixel > 0) {
    std::vector<int> edge;
    for (const int local : all) {
      if (accumulators[static_cast<size_t>(local)].mixed) edge.push_back(local);
    }
    for (const int local : edge) {
      accumulators[static_cast<size_t>(local)].Reset();
      result_count[static_cast<size_t>(local)] = options_.edge_samples_per_pixel;
    }
    stats->edge_pixels += static_cast<int64_t>(edge.size());
    run_pass(edge, options_.edge_samples_per_pixel, /*pass=*/1);
  }
  for (const int local : all) {
    const int x = x0 + local % tile_w, y = y0 + local / tile_w;
    frame->radiance(x, y) = static_cast<float>(accumulators[static_cast<size_t>(local)].sum /
                                               result_count[static_cast<size_t>(local)]);
  }

  if (!options_.auxiliary) return;
  // Auxiliary buffers: the chief ray through each pixel centre.
  std::vector<AuxSample> aux(all.size());
  auto deliver_aux = [&](const Batch& b, int lane) {
    int key = 0;
    ShadeLane(b, lane, &key, &aux[static_cast<size_t>(b.target[lane])]);
  };
  for (const int local : all) {
    const int x = x0 + local % tile_w, y = y0 + local / tile_w;
    PixelSample centre;
    centre.position_px = Eigen::Vector2d(x, y);
    centre.lens = Eigen::Vector2d(0.5, 0.5);
    centre.time = 0.5;
    CameraRay ray;
    if (ray_generator_.Generate(centre, &ray)) Push(batch, ray, local, deliver_aux);
  }
  Flush(batch, deliver_aux);
  for (const int local : all) {
    const int x = x0 + local % tile_w, y = y0 + local / tile_w;
    const AuxSample& a = aux[static_cast<size_t>(local)];
    frame->depth_m(x, y) = a.depth_m;
    frame->marker_index(x, y) = a.marker_index;
    frame->marker_id(x, y) =
        a.marker_index >= 0 ? scene_.markers[static_cast<size_t>(a.marker_index)].model->id() : -1;
    frame->u_m(x, y) = a.u_m;
    frame->v_m(x, y) = a.v_m;
  }
}

}  // namespace

void RenderOptions::Check(const std::string& file) const {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw Error(file, "render." + key, what);
  };
  if (samples_per_pixel < 1 || samples_per_pixel > 1024 || ExactSqrt(samples_per_pixel) < 0) {
    fail("samples_per_pixel", "must be a perfect square in [1, 1024], got " +
                                  std::to_string(samples_per_pixel));
  }
  if (edge_samples_per_pixel != 0 &&
      (edge_samples_per_pixel < samples_per_pixel || edge_samples_per_pixel > 4096 ||
       ExactSqrt(edge_samples_per_pixel) < 0)) {
    fail("edge_samples_per_pixel", "must be 0 or a perfect square in [samples_per_pixel, 4096], got " +
                                       std::to_string(edge_samples_per_pixel));
  }
  if (threads < 0) fail("threads", "must be >= 0 (0: all cores)");
  if (tile_size_px < 4 || tile_size_px > 1024) fail("tile_size_px", "must be in [4, 1024]");
  if (!(paper_reflectance >= 0 && paper_reflectance <= 1)) {
    fail("paper_reflectance", "must be in [0, 1]");
  }
  if (!(ink_reflectance >= 0 && ink_reflectance <= paper_reflectance)) {
    fail("ink_reflectance", "must be in [0, paper_reflectance]");
  }
}

RenderOptions RenderOptionsFromScene(const Scene& scene) {
  RenderOptions options;
  options.samples_per_pixel = scene.render.samples_per_pixel;
  options.edge_samples_per_pixel = scene.render.samples_per_pixel >= 256 ? 0 : 256;
  options.paper_reflectance = scene.render.paper_reflectance;
  options.ink_reflectance = scene.render.ink_reflectance;
  options.threads = scene.render.threads;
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
  sample.position_px = Eigen::Vector2d(x - 0.5 + (i + jx) / n, y - 0.5 + (j + jy) / n);
  return sample;
}

RenderedFrame RenderFrame(const Scene& scene, const RenderOptions& options, RenderStats* stats) {
  const PinholeRayGenerator generator(scene.camera);
  const ReflectanceShader shader;
  return RenderFrame(scene, options, generator, shader, stats);
}

RenderedFrame RenderFrame(const Scene& scene, const RenderOptions& options,
                          const RayGenerator& ray_generator, const Shader& shader,
                          RenderStats* stats) {
  options.Check(scene.source_file);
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

  struct Tile {
    int x0, y0, x1, y1;
  };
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
  std::atomic<size_t> next_tile{0};
  const auto render_start = std::chrono::steady_clock::now();
  auto work = [&](int worker) {
    for (size_t t = next_tile++; t < tiles.size(); t = next_tile++) {
      const Tile& tile = tiles[t];
      renderer.RenderTile(tile.x0, tile.y0, tile.x1, tile.y1, &frame,
                          &worker_stats[static_cast<size_t>(worker)]);
    }
  };
  if (num_threads == 1) {
    work(0);
  } else {
    std::vector<std::thread> workers;
    for (int w = 0; w < num_threads; ++w) workers.emplace_back(work, w);
    for (auto& worker : workers) worker.join();
  }
  if (stats) {
    *stats = RenderStats();
    for (const auto& w : worker_stats) {
      stats->primary_rays += w.primary_rays;
      stats->edge_pixels += w.edge_pixels;
      stats->invalid_samples += w.invalid_samples;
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
