// The frames and the timing loop behind `ringsim bench` (tools/cmd_bench.cc) and
// bench/baselines_bench.cc: both time the same detectors, built by the registry
// (detector/detector.h, the code path of `ringsim detect` and the sweeps), on the same frames.
//
// A frame holds one marker of each family (ring, apriltag, aruco, checkerboard; or of the
// families FrameSetOptions::families names) in a 2 x 2 grid (ring top-left, apriltag
// top-right, aruco bottom-left, checkerboard bottom-right),
// cells as wide as the largest sheet's diagonal so no two sheets can touch, the grid at a
// random distance in [distance_min_m, distance_max_m] and each marker with its own random
// tilt (up to 30 deg) and spin. What each family's marker is (AprilTag family, ArUco
// dictionary, checkerboard squares and square size) follows the detector configs, so a
// detector always has its own kind of marker in view. Frames of frame index i have the same
// poses at every resolution and noise level.
//
// Camera: the camera preset's intrinsics scaled to the requested resolution (fx, fy times
// width / preset width: the same field of view on fewer or more pixels), principal point at
// the centre, no distortion.
// Noise:
//   clean      the ideal renderer, reflectance mapped linearly to grey (render/renderer.h).
//   sensor     the physical camera (render/physical_camera.h) with the preset's `sensor:`
//              section (EMVA 1288: shot, dark, DSNU, PRNU, read noise, ADC; render/sensor.h)
//              and its optics' f-number, pixel pitch and transmittance for the radiometry,
//              under the default light (800 lx), at `exposure_us`. No PSF, defocus or
//              vignetting: the only difference from `clean` is what the sensor does.
//   sensor:G   the same with the gain times G and the exposure divided by G (G >= 1): the
//              same brightness from G times fewer photons, as a camera's gain (ISO) setting
//              does; the shot noise grows as sqrt(G), the read noise in DN as G.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "detector/detector.h"
#include "scene/marker_model.h"
#include "scene/physics_config.h"

namespace ringsim::bench {

struct NoiseSpec {
  std::string name = "clean";  // as given: clean | sensor | sensor:G
  bool sensor = false;
  double gain_factor = 1;      // G
};
// Throws Error("", "--noise", ...) on anything else.
NoiseSpec ParseNoise(const std::string& text);

// "WIDTHxHEIGHT"; throws Error("", "--resolution", ...).
void ParseResolution(const std::string& text, int* width, int* height);

// One row of the table: a registry detector and the marker it should find.
struct BenchDetector {
  std::string label;       // ring | ring_paper | apriltag | aruco | checkerboard
  DetectorRequest request;
  std::string config_file;  // the --detector-config that set its options ("" for defaults)
  MarkerSpec marker;        // what the frames show for this detector's family
};

// `specs` from ParseDetectorList (distinct labels). Each config file (LoadDetectorConfigFile,
// the format of `ringsim detect --detector-config`) must name its detector with the
// `detector:` key; a `ring` file configures both ring and ring_paper. Throws Error for an
// empty list, a file without the key, two files for one detector, a file for a detector not in
// `specs`, an apriltag file with nthreads != 1 (the bench times one thread) and any bad
// option (each detector is created once here, before any frame is rendered).
std::vector<BenchDetector> MakeBenchDetectors(const std::vector<DetectorSpec>& specs,
                                              const std::vector<std::string>& config_files,
                                              double size_m);

struct FrameSetOptions {
  int width = 2048;
  int height = 2048;
  int frames = 20;
  uint64_t seed = 1;
  double distance_min_m = 2;
  double distance_max_m = 4;
  int samples_per_pixel = 4;
  NoiseSpec noise;
  CameraIntrinsics preset_camera;   // scaled to width x height
  PhysicsSettings preset_physics;   // needs a sensor (and uses its optics) for sensor noise
  double exposure_us = 6000;        // sensor noise, before dividing by G
  int render_threads = 0;           // 0: all cores (rendering is not timed)
  // The families the frames show, each in its grid cell (the others' cells stay empty, their
  // poses still drawn so that a marker's pose does not depend on this list). Empty: all four.
  std::vector<std::string> families;
};

// The families of `--frame-markers` ("ring,aruco", ...); throws Error("", "--frame-markers",
// ...) on an unknown or repeated family or an empty list.
std::vector<std::string> ParseFrameFamilies(const std::vector<std::string>& names);

struct FrameSet {
  CameraIntrinsics camera;
  std::vector<ImageU8> frames;
  double mean_grey = 0;  // over all pixels of all frames, for the table's header
};

// The markers the frames show: one per family; a detector's own marker spec replaces the
// family's default (ring_paper and ring share the ring).
std::vector<MarkerSpec> BenchMarkers(const std::vector<BenchDetector>& detectors, double size_m);

FrameSet RenderFrameSet(const FrameSetOptions& options, const std::vector<MarkerSpec>& markers);

struct TimingRow {
  std::string detector;
  std::vector<double> ms;  // thread CPU time per frame
  int found = 0;           // frames in which the detector reported its marker (family and id)
  int other = 0;           // detections of anything else (wrong id or family), over all frames
  int frames = 0;
  int over_budget = 0;     // frames on which the detector used up its time budget (LastOverBudget)
  std::vector<std::vector<std::pair<std::string, double>>> step_ms;  // Detector::LastStepMs()
};

// Creates the detector through the registry and runs it once per frame on this thread
// (OpenCV's own threads off), timing each call with the thread's CPU clock.
TimingRow TimeDetector(const BenchDetector& detector, const FrameSet& frames);

double ThreadCpuMs();
double Median(std::vector<double> values);

}  // namespace ringsim::bench
