// Each detector on arbitrary images. Bytes: detector (1), width and height (1 each, 8..263
// px), then the pixels (repeated to fill the image).
#include <memory>

#include "core/camera.h"
#include "core/image.h"
#include "detector/detector.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  static std::unique_ptr<ringsim::Detector> detectors[4];
  const char* names[] = {"apriltag", "aruco", "checkerboard", "ring"};
  const int choice = data[0] % 4;
  if (!detectors[choice]) {
    ringsim::DetectorRequest request;
    request.name = names[choice];
    detectors[choice] = ringsim::CreateDetector(request);
  }
  const int width = 8 + data[1], height = 8 + data[2];
  ringsim::ImageU8 image(width, height);
  const size_t n = size - 3;
  for (size_t i = 0; i < image.size(); ++i) image.data()[i] = data[3 + i % n];
  ringsim::CameraIntrinsics camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = 1.2 * width;
  camera.cx = (width - 1) / 2.0;
  camera.cy = (height - 1) / 2.0;
  ringsim::fuzz::ExpectOnlyErrors([&] { detectors[choice]->Detect(image, camera); });
  return 0;
}
