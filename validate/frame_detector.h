// The detectors a sweep or a validation runs, built in or brought by the user (a detection
// file, a command, a Python callable), behind one interface. A FrameDetector sees a frame as
// a detector may: the image, the camera and marker size it is told, and where the image is
// for detectors that read files or look up recorded detections by image. Never the truth.
//
// After Detect, the pipeline poses a user's detections that carry keypoints and no pose with
// the built-ins' PnP backend (PoseFromKeypoints), so a detector that only finds points is
// scored on pose like the others.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/config.h"
#include "core/image.h"
#include "detector/detection.h"
#include "detector/detector.h"
#include "render/frame_truth.h"

namespace ringsim {

struct FrameInput {
  int64_t frame = 0;                          // the frame's index in the sweep or dataset
  const ImageU8* image = nullptr;             // the grey image the built-ins see
  std::string image_path;                     // the image file; "" when it is only in memory
  std::string image_name;                     // the label's `image` (the file's name in its folder)
  const CameraIntrinsics* camera = nullptr;   // the camera the detector is told
  double size_m = 0.09;                       // the marker size it is told (DESIGN §3's rule)
};

class FrameDetector {
 public:
  virtual ~FrameDetector() = default;
  virtual std::vector<MarkerDetection> Detect(const FrameInput& input) = 0;
  // The time to report for the last Detect, ms; nullopt: the wall time the pipeline measured
  // (recorded detections carry the time their program measured, or none).
  virtual std::optional<double> LastTimeMs() const { return std::nullopt; }
  // As Detector::LastOverBudget.
  virtual bool LastOverBudget() const { return false; }
};

// Makes the FrameDetector of worker `worker` (0-based): detectors are thread-compatible, so
// each worker has its own.
using FrameDetectorFactory = std::function<std::unique_ptr<FrameDetector>(int worker)>;

// A registry detector (CreateDetector) as a FrameDetector: one Detector per marker size told,
// created on first use. Throws as CreateDetector on bad options.
class BuiltInFrameDetector : public FrameDetector {
 public:
  BuiltInFrameDetector(std::string name, std::string preset, std::optional<ConfigNode> options);
  std::vector<MarkerDetection> Detect(const FrameInput& input) override;
  bool LastOverBudget() const override { return last_ != nullptr && last_->LastOverBudget(); }

 private:
  std::string name_, preset_;
  std::optional<ConfigNode> options_;
  std::map<double, std::unique_ptr<Detector>> by_size_;
  Detector* last_ = nullptr;
};

// Poses the detections that have keypoints and no cam_from_marker: each keypoint is paired by
// name with the keypoint of that name on the label's marker of the detection's family and id
// (its `marker_m`, the printed geometry, not the pose), and EstimatePlanarPose (IPPE + LM, the
// built-ins' default) solves the pose and its alternative. A detection with fewer than four
// named points on such a marker, or whose points give no pose, stays unposed (a miss on pose,
// not an error). Returns how many detections were posed.
int PoseFromKeypoints(const FrameTruth& label, const CameraIntrinsics& camera,
                      std::vector<MarkerDetection>* detections);

}  // namespace ringsim
