// Camera files (core/camera_io.cc): OpenCV and ROS calibration YAML, ringsim presets, and
// frame labels (.json, read through validate/frame_label.cc as well). The first byte picks.
#include "core/camera_io.h"
#include "fuzz/fuzz_util.h"
#include "validate/frame_label.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int kind = data[0] % 3;
  const std::string path = ringsim::fuzz::WriteScratch(kind == 0 ? "camera.yaml" : "000000.json", data + 1, size - 1);
  ringsim::fuzz::ExpectOnlyErrors([&] {
    if (kind == 2) {
      ringsim::LoadFrameTruth(path);
    } else {
      ringsim::LoadCameraFile(path);
    }
  });
  return 0;
}
