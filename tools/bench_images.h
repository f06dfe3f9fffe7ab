// `ringsim bench --images FILE|DIR...` (tools/cmd_bench.cc): every detector through the
// registry on real image files, image by image, each Detect call timed with the thread's CPU
// clock in a child process that a timeout can stop.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/option_check.h"
#include "detector/detector.h"
#include "tools/bench_frames.h"
#include "validate/photo_set.h"

namespace ringsim::bench {

// What one Detect call on one image gave. Each call runs in a child process (fork), so a call
// that runs past its timeout can be stopped and a crash (an abort on a failed check) ends
// only that call, not the bench.
struct ImageCall {
  // Thread CPU time of the timed Detect call alone: the last of 1 + `warmup_calls` calls on
  // the image in one child. For a call that timed out or crashed: the child's CPU time until
  // it ended (a lower bound).
  double cpu_ms = 0;
  // Thread CPU time of the child's first call: what a fresh process pays once on top of the
  // steady state (lazy symbol binding, OpenCV's first-use set-up, first touch of fresh heap
  // pages). Equal to cpu_ms when there is no warm-up call.
  double first_call_cpu_ms = 0;
  bool timed_out = false;
  std::string failure;                // "" or what ended the call (an exception, a signal)
  std::vector<std::string> families;  // of each detection, in order
  std::vector<std::pair<std::string, double>> step_ms;  // Detector::LastStepMs()
  // The timed call used up the detector's own time budget (Detector::LastOverBudget, e.g.
  // the checkerboard's time_budget_ms); not the same as ImageResult::over_budget.
  bool over_time_budget = false;
};
// `timeout_s`: wall-clock limit of all the child's calls, s, >= 0; 0 = none. `warmup_calls`
// (>= 0) untimed calls run before the timed one. OpenCV's threads must be off
// (cv::setNumThreads(1), as BenchImages does) so the child has no thread pool to inherit.
ImageCall DetectInChild(Detector& detector, const ImageU8& image, const CameraIntrinsics& camera,
                        double timeout_s, int warmup_calls = 0);

struct ImageBenchOptions {
  double timeout_s = 0;  // wall-clock limit per Detect call, s, >= 0; 0 = none
  // A call over this many ms of CPU per megapixel is flagged (the ring's bound on photographs);
  // > 0.
  double budget_ms_per_mp = 100;
  // Detect calls on each image before the timed one, >= 0 (`--warmup`): with 1 (the default)
  // the figures are the steady state of a program that detects frame after frame; with 0 they
  // are the first call of a fresh process. Both are reported (ImageCall::first_call_cpu_ms).
  int warmup_calls = 1;
  // One camera for every image (`--camera`); nullopt: UncalibratedPinhole (validate/photo_set.h)
  // of each image.
  std::optional<CameraIntrinsics> camera;
  std::string camera_file;  // for the size-mismatch error
  bool progress = true;     // a line on stderr per image and detector, printed before the call
  void CheckInto(OptionCheck* c) const;  // keys: --timeout-s, --budget-ms-per-mp, --warmup
};

struct ImageResult {
  ImageCall call;
  double ms_per_mp = 0;             // call.cpu_ms per megapixel
  double first_call_ms_per_mp = 0;  // call.first_call_cpu_ms per megapixel
  int false_markers = -1;  // detections of a family the image does not show; -1: not judged
  bool over_budget = false;
};
struct ImageRow {
  PhotoImage image;
  int width = 0;
  int height = 0;
  double megapixels = 0;
  std::vector<ImageResult> results;  // one per detector, in the order given
};
// Reads each image (ReadImageAsGrey, as `ringsim detect`) and runs every detector on it,
// image by image, so only one image is in memory. Throws Error for an unreadable image or
// one whose size differs from `options.camera`.
std::vector<ImageRow> BenchImages(const std::vector<BenchDetector>& detectors,
                                  const PhotoSet& set, const ImageBenchOptions& options);

}  // namespace ringsim::bench
