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
#include <utility>
#include <vector>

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

// The effects in the order they are timed: each scene adds one to the light's (the last is
// all of them, then the ideal again for the machine's drift over the run).
std::vector<std::pair<std::string, Scene>> EffectScenes(const Scene& ideal, const PhysicsSettings& camera) {
  std::vector<std::pair<std::string, Scene>> scenes;
  scenes.push_back({"ideal (no physics)", ideal});
  Scene light = ideal;
  light.physics.light = LightSettings();
  scenes.push_back({"+ light (radiometry, cos4)", light});
  Scene defocus = light;
  defocus.physics.optics = camera.optics;
  defocus.physics.optics->psf = PsfModel::kNone;
  defocus.physics.optics->focus_distance_m = 2.0;  // marker 1 m behind focus: c ~ 4.7 px
  scenes.push_back({"+ thin-lens defocus (c 4.7 px)", defocus});
  Scene airy = light;
  airy.physics.optics = camera.optics;
  airy.physics.optics->defocus = false;
  scenes.push_back({"+ Airy PSF r=8 (no defocus)", airy});
  Scene sensor = light;
  sensor.physics.sensor = camera.sensor;
  scenes.push_back({"+ sensor (EMVA 1288)", sensor});
  Scene motion = light;
  motion.physics.motion = MotionSettings();
  motion.physics.motion->velocity_m_per_s = {1.0, 0, 0};
  scenes.push_back({"+ motion blur (16 instants)", motion});
  Scene rolling = motion;
  rolling.physics.motion->rolling_shutter_line_us = 10;
  scenes.push_back({"+ rolling shutter 10 us/line", rolling});
  Scene all = defocus;
  all.physics.optics->psf = PsfModel::kDiffraction;
  all.physics.sensor = camera.sensor;
  all.physics.motion = motion.physics.motion;
  scenes.push_back({"all (defocus, Airy, sensor, motion)", all});
  scenes.push_back({"ideal again (machine drift)", ideal});
  return scenes;
}

// Times RenderCameraFrame, the fastest of `repeat` runs, and prints it beside the first
// scene's (the ideal) time.
class EffectTimer {
 public:
  EffectTimer(const RenderOptions& options, int repeat) : options_(options), repeat_(repeat) {}

  void Run(const std::string& name, const Scene& scene) {
    RenderCounters stats;
    double s = 1e30, cpu = 1e30;
    for (int r = 0; r < repeat_; ++r) {
      double w = 0;
      const double c = CpuSeconds([&] { w = Seconds([&] { RenderCameraFrame(scene, options_, &stats); }); });
      s = std::min(s, w);
      cpu = std::min(cpu, c);
    }
    if (ideal_s_ == 0) {
      ideal_s_ = s;
      ideal_cpu_ = cpu;
    }
    std::printf("%-36s %9.3f %7.2f %9.3f %7.2f  (rays %lld, edge px %lld)\n", name.c_str(), s, s / ideal_s_, cpu,
                cpu / ideal_cpu_, static_cast<long long>(stats.primary_rays),
                static_cast<long long>(stats.edge_pixels));
    std::fflush(stdout);
  }
  double ideal_cpu() const { return ideal_cpu_; }

 private:
  const RenderOptions options_;
  const int repeat_;
  double ideal_s_ = 0, ideal_cpu_ = 0;
};

// Image stages alone, on a frame-sized float image.
void TimeImageStages(int size, int threads, const PhysicsSettings& camera, const Scene& ideal, double ideal_cpu) {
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
  std::printf("%-36s %9s %7s %9s %7s\n", "effect", "wall s", "ratio", "cpu s", "ratio");
  EffectTimer timer(options, repeat);
  for (const auto& [name, scene] : EffectScenes(ideal, camera)) timer.Run(name, scene);
  TimeImageStages(size, threads, camera, ideal, timer.ideal_cpu());
  return 0;
}
