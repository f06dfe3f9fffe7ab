// Camera files (core/camera_io.cc): OpenCV, ROS 1 and ROS 2 calibration YAML, ringsim presets,
// frame labels (.json, read through validate/frame_label.cc as well), and ringsim camera models
// (scene/camera_model.cc, what `ringsim camera fit` writes). The first byte picks: 0 camera
// YAML, 1 label as camera, 2 label, 3 camera model.
#include "core/camera_io.h"
#include "fuzz/fuzz_util.h"
#include "scene/camera_model.h"
#include "validate/frame_label.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int kind = data[0] % 4;
  const std::string path = ringsim::fuzz::WriteScratch(kind == 0 || kind == 3 ? "camera.yaml" : "000000.json", data + 1, size - 1);
  ringsim::fuzz::ExpectOnlyErrors([&] {
    if (kind == 2) {
      ringsim::LoadFrameTruth(path);
    } else if (kind == 3) {
      ringsim::LoadCameraModelFile(path);
    } else {
      ringsim::LoadCameraFile(path);
    }
  });
  return 0;
}
