// Cost of each optics/sensor effect per frame, relative to the ideal render of the same
// scene in the same run: the paper's camera (2048 x 2048, TS4MCL-180M preset), one 90 mm ring
// marker at 3 m on a background plane, 16 samples per pixel (256 at edges).
//
//   physics_bench [--size N] [--threads T] [--repeat R]
//
// Each line: effect, wall time of the whole RenderCameraFrame (the fastest of R runs, since
// the machine is shared), ratio to ideal. The ideal render is timed again at the end to show
// the drift of the machine over the run. Image stages alone (PSF, sensor) are timed too.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>

#include "render/optics.h"
#include "render/physical_camera.h"
#include "render/sensor.h"
#include "scene/physics_config.h"

using namespace ringsim;

namespace {

double Seconds(const std::function<void()>& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Process CPU time (all threads), s: less disturbed than wall time on a shared machine.
double CpuSeconds(const std::function<void()>& fn) {
  const std::clock_t c0 = std::clock();
  fn();
  return static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
}

Scene BenchScene(int size) {
  Scene scene;
  scene.source_file = "physics_bench";
  scene.camera.width = scene.camera.height = size;
  scene.camera.fx = scene.camera.fy = 4545.45;
  scene.camera.cx = scene.camera.cy = (size - 1) / 2.0;
  const ConfigNode node = ConfigNode::FromString("{family: ring, id: 0, size_mm: 90}", "bench");
  MarkerInstance m;
  m.model = CreateMarkerModel(node, {});
  m.cam_from_marker = Rigid3d::FromRvecTvec({3.14159265358979, 0.3, 0}, {0.02, -0.01, 3.0});
  scene.markers.push_back(m);
  scene.background.reflectance = 0.5;
  scene.background.cam_from_plane = Rigid3d::FromRvecTvec({3.14159265358979, 0, 0}, {0, 0, 3.2});
  scene.seed = 1;
  return scene;
}

}  // namespace

int main(int argc, char** argv) {
  int size = 2048, threads = 0, repeat = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--size")) size = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--repeat")) repeat = std::max(1, std::atoi(argv[i + 1]));
  }
  const std::string preset = std::string(RINGSIM_SOURCE_DIR) + "/configs/cameras/ts4mcl_180m_25mm.yaml";
  const PhysicsSettings camera = LoadCameraPresetPhysics(preset);
  const Scene ideal = BenchScene(size);
  RenderOptions options;
  options.samples_per_pixel = 16;
  options.edge_samples_per_pixel = 256;
  options.threads = threads;
  options.sample_seed = 1;
  options.auxiliary = true;

  std::printf("physics_bench: %d x %d, 16 spp (256 at edges), threads %d, best of %d\n", size,
              size, threads, repeat);
  double ideal_s = 0, ideal_cpu = 0;
  std::printf("%-36s %9s %7s %9s %7s\n", "effect", "wall s", "ratio", "cpu s", "ratio");
  auto run = [&](const char* name, const Scene& scene) {
    RenderStats stats;
    double s = 1e30, cpu = 1e30;
    for (int r = 0; r < repeat; ++r) {
      double w = 0;
      const double c = CpuSeconds([&] { w = Seconds([&] { RenderCameraFrame(scene, options, &stats); }); });
      s = std::min(s, w);
      cpu = std::min(cpu, c);
    }
    if (ideal_s == 0) {
      ideal_s = s;
      ideal_cpu = cpu;
    }
    std::printf("%-36s %9.3f %7.2f %9.3f %7.2f  (rays %lld, edge px %lld)\n", name, s, s / ideal_s,
                cpu, cpu / ideal_cpu, static_cast<long long>(stats.primary_rays),
                static_cast<long long>(stats.edge_pixels));
    std::fflush(stdout);
  };
  run("ideal (no physics)", ideal);

  Scene light = ideal;
  light.physics.light = LightSettings();
  run("+ light (radiometry, cos4)", light);

  Scene defocus = light;
  defocus.physics.optics = camera.optics;
  defocus.physics.optics->psf = PsfModel::kNone;
  defocus.physics.optics->focus_distance_m = 2.0;  // marker 1 m behind focus: c ~ 4.7 px
  run("+ thin-lens defocus (c 4.7 px)", defocus);

  Scene airy = light;
  airy.physics.optics = camera.optics;
  airy.physics.optics->defocus = false;
  run("+ Airy PSF r=8 (no defocus)", airy);

  Scene sensor = light;
  sensor.physics.sensor = camera.sensor;
  run("+ sensor (EMVA 1288)", sensor);

  Scene motion = light;
  motion.physics.motion = MotionSettings();
  motion.physics.motion->velocity_m_per_s = {1.0, 0, 0};
  run("+ motion blur (16 instants)", motion);

  Scene rolling = motion;
  rolling.physics.motion->rolling_shutter_line_us = 10;
  run("+ rolling shutter 10 us/line", rolling);

  Scene all = defocus;
  all.physics.optics->psf = PsfModel::kDiffraction;
  all.physics.sensor = camera.sensor;
  all.physics.motion = motion.physics.motion;
  run("all (defocus, Airy, sensor, motion)", all);
  run("ideal again (machine drift)", ideal);

  // Image stages alone, on a frame-sized float image.
  const ImageF irradiance(size, size, 10.0f);
  const PsfKernel k = MakePsfKernel(*camera.optics);
  const double psf_cpu = CpuSeconds([&] { ConvolvePsf(irradiance, k, threads); });
  const double kernel_cpu = CpuSeconds([&] { MakePsfKernel(*camera.optics); });
  const ImageF electrons(size, size, 5000.0f);
  const double sensor_cpu = CpuSeconds([&] { ApplySensor(electrons, *camera.sensor, 1000, 1, threads); });
  const double vignetting_cpu = CpuSeconds([&] { RelativeIllumination(ideal.camera, *camera.optics); });
  std::printf("stage alone (cpu s, ratio to ideal cpu):\n");
  std::printf("  Airy kernel build        %8.3f  %7.4f\n", kernel_cpu, kernel_cpu / ideal_cpu);
  std::printf("  PSF convolution 17x17    %8.3f  %7.4f\n", psf_cpu, psf_cpu / ideal_cpu);
  std::printf("  sensor noise (5000 e-)   %8.3f  %7.4f\n", sensor_cpu, sensor_cpu / ideal_cpu);
  std::printf("  cos4 map                 %8.3f  %7.4f\n", vignetting_cpu, vignetting_cpu / ideal_cpu);
  return 0;
}
