// A detector's options, then the detector run on small images (options that pass the checks
// but fail inside OpenCV or libapriltag only when an image is detected: a border of 2^31 - 1
// bits, a refinement window larger than the image). The first byte picks the detector (0
// apriltag, 1 aruco, 2 checkerboard, 3 ring); the rest is the YAML map of its options.
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "detector/detector.h"
#include "fuzz/fuzz_util.h"

namespace {

// A board of 8 px squares with a dark frame: quads and corners for every detector to chew on.
ringsim::ImageU8 TestImage(int width, int height) {
  ringsim::ImageU8 image(width, height, 255);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const bool frame = x < 4 || y < 4 || x >= width - 4 || y >= height - 4;
      image(x, y) = frame || ((x / 8 + y / 8) % 2 == 0) ? 20 : 235;
    }
  }
  return image;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const char* names[] = {"apriltag", "aruco", "checkerboard", "ring"};
  const int choice = data[0] % 4;
  const std::string path = ringsim::fuzz::WriteScratch("detector_run.yaml", data + 1, size - 1);
  static const std::vector<ringsim::ImageU8> images = {TestImage(1, 1), TestImage(12, 9), TestImage(64, 48)};
  ringsim::fuzz::ExpectOnlyErrors([&] {
    const ringsim::DetectorConfigFile file = ringsim::LoadDetectorConfigFile(path);
    ringsim::DetectorRequest request;
    request.name = file.detector.empty() ? names[choice] : file.detector;
    request.options = file.options;
    const auto detector = ringsim::CreateDetector(request);
    for (const ringsim::ImageU8& image : images) {
      ringsim::CameraIntrinsics camera;
      camera.width = image.width();
      camera.height = image.height();
      camera.fx = camera.fy = 100;
      camera.cx = (image.width() - 1) / 2.0;
      camera.cy = (image.height() - 1) / 2.0;
      detector->Detect(image, camera);
    }
  });
  return 0;
}
