// Median detection time per frame for every detector (ring, apriltag, aruco, checkerboard)
// on the same rendered frames at 640x480, 1280x1024 and 2048x2048, clean and with noise.
//
// Frames: one per family and resolution, the 90 mm marker (checkerboard: 7 x 6 squares, 90 mm
// wide) facing the camera, tilted 20 degrees, at the distance where it spans 20% of the image
// width (fx from the camera presets in configs/cameras). Rendered ideal (4 spp, 64 on
// edges: timing does not need the 16-spp fidelity of the accuracy tests).
// Noise: the sensor model (render/sensor.h) needs a radiometric scene; this harness adds
// its own seeded Gaussian noise of sigma = 5 grey levels (clamped to [0, 255]) to the ideal
// 8-bit frame, which is what matters for the detectors' timing (AprilTag's segmentation grows
// with noise).
//
// Usage: build/bench/baselines_bench [repetitions (default 9)]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "core/camera_io.h"
#include "core/rng.h"
#include "detector/detector.h"
#include "render/renderer.h"
#include "scene/marker_model.h"
#include "scene/scene.h"

namespace ringsim {
namespace {

ImageU8 RenderMarker(const CameraIntrinsics& camera, const std::string& family) {
  MarkerSpec spec;
  spec.family = family;
  spec.size_m = 0.09;
  spec.id = (family == "apriltag" || family == "aruco") ? 3 : 0;
  Scene scene;
  scene.camera = camera;
  const double distance_m = camera.fx * spec.size_m / (0.2 * camera.width);
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized()) *
       Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  scene.markers.push_back({CreateMarkerModel(spec, "bench"), Rigid3d(r, {0.01, -0.01, distance_m})});
  RenderOptions options;
  options.samples_per_pixel = 4;
  options.edge_samples_per_pixel = 64;
  options.auxiliary = false;
  return IdealGrey8(RenderFrame(scene, options).radiance);
}

ImageU8 AddNoise(const ImageU8& image, double sigma, uint64_t seed) {
  Rng rng(seed);
  ImageU8 out = image;
  for (auto& v : out.pixels()) {
    v = static_cast<uint8_t>(std::clamp(std::lround(v + rng.Normal(0, sigma)), 0L, 255L));
  }
  return out;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace
}  // namespace ringsim

int main(int argc, char** argv) {
  using namespace ringsim;
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 9;
  const std::string dir = std::string(RINGSIM_SOURCE_DIR) + "/configs/cameras/";
  const std::vector<std::string> cameras = {"jhsm130bs_640x480.yaml", "jhsm130bs_1280x1024.yaml",
                                            "ts4mcl_180m_25mm.yaml"};
  const std::vector<std::string> detectors = DetectorNames();
  std::printf("median ms per frame over %d runs (found = markers detected)\n", repetitions);
  std::printf("%-11s %-6s", "resolution", "noise");
  for (const auto& d : detectors) std::printf(" %18s", d.c_str());
  std::printf("\n");
  for (const auto& file : cameras) {
    const CameraIntrinsics camera = LoadCameraFile(dir + file);
    std::vector<ImageU8> clean;
    for (const auto& d : detectors) clean.push_back(RenderMarker(camera, d));
    for (double sigma : {0.0, 5.0}) {
      std::printf("%4dx%-6d %-6s", camera.width, camera.height, sigma > 0 ? "s=5" : "clean");
      for (size_t i = 0; i < detectors.size(); ++i) {
        const ImageU8 frame = sigma > 0 ? AddNoise(clean[i], sigma, 1234 + i) : clean[i];
        DetectorRequest request;
        request.name = detectors[i];
        request.size_m = 0.09;
        auto detector = CreateDetector(request);
        std::vector<double> ms;
        size_t found = 0;
        for (int r = 0; r < repetitions; ++r) {
          const auto start = std::chrono::steady_clock::now();
          found = detector->Detect(frame, camera).size();
          ms.push_back(std::chrono::duration<double, std::milli>(
                           std::chrono::steady_clock::now() - start).count());
        }
        std::printf(" %10.2f (found %zu)", Median(ms), found);
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  return 0;
}
