// Render cost of the ideal renderer against bare Embree loops tracing the same rays.
//
// Frame: the paper's 2048 x 2048 camera (fx = fy = 4545.45 px), one 90 mm ring marker 2 m
// away facing the camera, a background plane at 2.5 m, 16 samples per pixel.
//  1. ours:      RenderFrame (ray generation through the distortion model, 16-wide packets,
//                exact double hits, IsInk, edge refinement, auxiliary buffers)
//  2. bare x1:   the same sample positions and UnprojectRay rays, rtcIntersect1 one by one
//  3. bare x16:  the same rays, one rtcIntersect16 packet per pixel (16 samples)
// All three on one thread (--threads changes ours only, for the scaling figure), in the
// same run; then the full frame job with EXR output, and the peak resident memory.
//  5. mesh:      (--mesh, one thread) the same frame with meshes: the background plane
//                replaced by a 2-triangle wall mesh at 2.5 m and a 12-triangle box hiding
//                half the marker, against ours (every ray then traces both Embree scenes).
//
// Usage: render_bench [--distortion] [--threads T] [--exr-dir DIR] [--mesh]
#include <embree3/rtcore.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "core/rng.h"
#include "render/embree_scene.h"
#include "render/frame_job.h"
#include "render/renderer.h"
#include "scene/marker_model.h"
#include "scene/scene.h"

namespace ringsim {
namespace {

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// CPU seconds of the process: on a shared, loaded machine the single-thread comparisons
// are made on CPU time, which other processes do not inflate.
double CpuSeconds() {
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

Scene BenchScene(bool distortion) {
  Scene scene;
  scene.source_file = "render_bench";
  scene.camera.width = 2048;
  scene.camera.height = 2048;
  scene.camera.fx = scene.camera.fy = 4545.45;
  scene.camera.cx = scene.camera.cy = 1023.5;
  if (distortion) scene.camera.distortion = {-0.12, 0.08, 0.0005, -0.0004, 0.0};
  MarkerSpec spec;
  spec.family = "ring";
  spec.id = 0;
  spec.size_m = 0.09;
  MarkerInstance marker;
  marker.model = CreateMarkerModel(spec, "render_bench");
  marker.cam_from_marker = Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0, 0, 2.0));
  scene.markers.push_back(marker);
  scene.background.reflectance = 0.5;
  scene.background.cam_from_plane =
      Rigid3d::FromRvecTvec(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0, 0, 2.5));
  scene.render.samples_per_pixel = 16;
  scene.seed = 1;
  return scene;
}

// The bench frame with meshes: a wall (2 triangles) instead of the analytic plane and a box
// (12 triangles, 0.1 m in front of the marker) covering its left half.
Scene MeshBenchScene(bool distortion) {
  Scene scene = BenchScene(distortion);
  scene.background.cam_from_plane.reset();
  auto meshes = std::make_shared<GltfScene>();
  meshes->source_file = "render_bench";
  GltfMaterial grey;
  grey.base_color_factor = Eigen::Vector4d(0.5, 0.5, 0.5, 1);
  meshes->materials.push_back(grey);
  GltfMesh wall;
  wall.material = 0;
  wall.vertices_world = {{-5, -5, 2.5}, {5, -5, 2.5}, {5, 5, 2.5}, {-5, 5, 2.5}};
  wall.triangles = {{0, 1, 2}, {0, 2, 3}};
  meshes->meshes.push_back(wall);
  GltfMesh box;
  box.material = 0;
  const Eigen::Vector3d lo(-1, -1, 1.9), hi(0.0, 1, 1.95);
  for (int i = 0; i < 8; ++i) {
    box.vertices_world.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  }
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    box.triangles.push_back({uint32_t(f[0]), uint32_t(f[1]), uint32_t(f[2])});
    box.triangles.push_back({uint32_t(f[0]), uint32_t(f[2]), uint32_t(f[3])});
  }
  meshes->meshes.push_back(box);
  scene.meshes.push_back(meshes);
  return scene;
}

void SetRay(RTCRayHit& rh, const CameraRay& ray) {
  rh.ray.org_x = static_cast<float>(ray.origin_cam.x());
  rh.ray.org_y = static_cast<float>(ray.origin_cam.y());
  rh.ray.org_z = static_cast<float>(ray.origin_cam.z());
  rh.ray.dir_x = static_cast<float>(ray.direction_cam.x());
  rh.ray.dir_y = static_cast<float>(ray.direction_cam.y());
  rh.ray.dir_z = static_cast<float>(ray.direction_cam.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = 0.5f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

// CPU and wall seconds of one timed stage.
struct Timing {
  double cpu_s = 0, wall_s = 0;
};

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()), cpu_start_(CpuSeconds()) {}
  Timing Stop() const { return {CpuSeconds() - cpu_start_, Seconds(start_)}; }

 private:
  std::chrono::steady_clock::time_point start_;
  double cpu_start_;
};

// 1. Ours, one thread (and with `threads` if different: its wall time in *threaded_wall_s).
Timing TimeOurs(const Scene& scene, int threads, double* threaded_wall_s) {
  RenderOptions options = RenderOptionsFromScene(scene);
  options.threads = 1;
  RenderCounters stats;
  const Stopwatch watch;
  RenderFrame(scene, options, &stats);
  const Timing ours = watch.Stop();
  std::printf("ours (1 thread):        %7.3f s cpu, %7.3f s wall  (%lld rays incl. %lld edge pixels x 256, build %.2f ms)\n",
              ours.cpu_s, ours.wall_s, static_cast<long long>(stats.primary_rays),
              static_cast<long long>(stats.edge_pixels), stats.build_ms);
  if (threads != 1) {
    options.threads = threads;
    const Stopwatch threaded;
    RenderFrame(scene, options, &stats);
    *threaded_wall_s = threaded.Stop().wall_s;
    std::printf("ours (%d threads):       %7.3f s wall\n", threads, *threaded_wall_s);
  }
  return ours;
}

// 2. Bare rtcIntersect1 on the same rays: same sample positions, same generator.
Timing TimeBare1(const Scene& scene, const EmbreeScene& embree, int spp) {
  const PinholeRayGenerator generator(scene.camera);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  long long hits = 0;
  const Stopwatch watch;
  for (int y = 0; y < scene.camera.height; ++y) {
    for (int x = 0; x < scene.camera.width; ++x) {
      for (int s = 0; s < spp; ++s) {
        CameraRay ray;
        if (!generator.Generate(SamplePosition(x, y, s, spp, 0, true, scene.seed), &ray)) continue;
        RTCRayHit rh;
        SetRay(rh, ray);
        rtcIntersect1(embree.handle(), &context, &rh);
        hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      }
    }
  }
  const Timing t = watch.Stop();
  std::printf("bare rtcIntersect1:     %7.3f s cpu, %7.3f s wall  (%lld marker hits)\n", t.cpu_s, t.wall_s, hits);
  return t;
}

// 3. Bare rtcIntersect16, one packet per pixel.
Timing TimeBare16(const Scene& scene, const EmbreeScene& embree, int spp) {
  const PinholeRayGenerator generator(scene.camera);
  RTCIntersectContext coherent;
  rtcInitIntersectContext(&coherent);
  coherent.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  long long hits = 0;
  const Stopwatch watch;
  for (int y = 0; y < scene.camera.height; ++y) {
    for (int x = 0; x < scene.camera.width; ++x) {
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      for (int s = 0; s < 16; ++s) {
        CameraRay ray;
        valid[s] = (s < spp && generator.Generate(SamplePosition(x, y, s, spp, 0, true, scene.seed), &ray)) ? -1 : 0;
        SetPacketRay(&rh, s, ray.origin_cam, ray.direction_cam, 0.5f);
      }
      rtcIntersect16(valid, embree.handle(), &coherent, &rh);
      for (int s = 0; s < 16; ++s) hits += valid[s] && rh.hit.geomID[s] != RTC_INVALID_GEOMETRY_ID;
    }
  }
  const Timing t = watch.Stop();
  std::printf("bare rtcIntersect16:    %7.3f s cpu, %7.3f s wall  (%lld marker hits)\n", t.cpu_s, t.wall_s, hits);
  return t;
}

// 4. The whole frame job with EXR, then the peak memory of the process.
void TimeFrameJob(const Scene& scene, int threads, const std::string& exr_dir) {
  std::filesystem::create_directories(exr_dir);
  FrameJobOptions job;
  job.write_exr = true;
  job.threads = threads;
  const Stopwatch watch;
  const FrameJobResult result = RenderFrameToFiles(scene, exr_dir, 0, DeriveSeed(scene.seed, 0), job);
  const double job_s = watch.Stop().wall_s;
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  std::printf("frame job with EXR:     %7.3f s  -> %s (%.1f MB)\n", job_s, result.exr_path.c_str(),
              std::filesystem::file_size(result.exr_path) / 1e6);
  std::printf("peak memory (maxrss):   %7.1f MiB (floor: < 1024)\n", usage.ru_maxrss / 1024.0);
}

// 5. The same frame with meshes, one thread, against ours.
void TimeMeshes(bool distortion, const Timing& ours) {
  const Scene mesh_scene = MeshBenchScene(distortion);
  RenderOptions mesh_options = RenderOptionsFromScene(mesh_scene);
  mesh_options.threads = 1;
  RenderCounters mesh_stats;
  const Stopwatch watch;
  RenderFrame(mesh_scene, mesh_options, &mesh_stats);
  const Timing t = watch.Stop();
  std::printf("ours with meshes:       %7.3f s cpu, %7.3f s wall  (%lld rays, %lld edge pixels, 14 triangles)\n",
              t.cpu_s, t.wall_s, static_cast<long long>(mesh_stats.primary_rays),
              static_cast<long long>(mesh_stats.edge_pixels));
  std::printf("ratio meshes / ours:    %7.2f  (%.2f)\n", t.cpu_s / ours.cpu_s, t.wall_s / ours.wall_s);
}

}  // namespace
}  // namespace ringsim

int main(int argc, char** argv) {
  using namespace ringsim;
  bool distortion = false;
  bool mesh = false;
  int threads = 1;
  std::string exr_dir = (std::filesystem::temp_directory_path() / "ringsim_render_bench").string();
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--distortion")) distortion = true;
    else if (!std::strcmp(argv[i], "--mesh")) mesh = true;
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--exr-dir") && i + 1 < argc) exr_dir = argv[++i];
    else {
      std::fprintf(stderr, "usage: render_bench [--distortion] [--threads T] [--exr-dir DIR] [--mesh]\n");
      return 2;
    }
  }
  const Scene scene = BenchScene(distortion);
  const int spp = RenderOptionsFromScene(scene).samples_per_pixel;
  std::printf("frame %dx%d, %d spp, distortion %s, one 90 mm ring marker at 2 m\n", scene.camera.width,
              scene.camera.height, spp, distortion ? "on" : "off");
  double threaded_wall_s = 0;
  const Timing ours = TimeOurs(scene, threads, &threaded_wall_s);
  const EmbreeScene embree(scene);
  const Timing bare1 = TimeBare1(scene, embree, spp);
  const Timing bare16 = TimeBare16(scene, embree, spp);
  std::printf("ratios on cpu time (wall-time ratios in parentheses):\n");
  std::printf("ratio ours / bare x16:  %7.2f  (%.2f)  floor: <= 2\n", ours.cpu_s / bare16.cpu_s, ours.wall_s / bare16.wall_s);
  std::printf("ratio ours / bare x1:   %7.2f  (%.2f)\n", ours.cpu_s / bare1.cpu_s, ours.wall_s / bare1.wall_s);
  std::printf("ratio bare x1 / x16:    %7.2f  (%.2f)\n", bare1.cpu_s / bare16.cpu_s, bare1.wall_s / bare16.wall_s);
  if (threads != 1) std::printf("wall speed-up with %d threads: %.2f\n", threads, ours.wall_s / threaded_wall_s);
  TimeFrameJob(scene, threads, exr_dir);
  if (mesh) TimeMeshes(distortion, ours);
  return 0;
}
