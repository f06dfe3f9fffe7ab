// Detector configs (detector/*: the --detector-config files and experiments' options:).
// The first byte picks the detector (0 apriltag, 1 aruco, 2 checkerboard, 3 ring); the rest
// is the YAML map.
#include "detector/detector.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const char* names[] = {"apriltag", "aruco", "checkerboard", "ring"};
  const int choice = data[0] % 4;
  const std::string path = ringsim::fuzz::WriteScratch("detector.yaml", data + 1, size - 1);
  ringsim::fuzz::ExpectOnlyErrors([&] {
    // As `ringsim detect --detector-config` reads it: the file may name its detector.
    const ringsim::DetectorConfigFile file = ringsim::LoadDetectorConfigFile(path);
    ringsim::DetectorRequest request;
    request.name = file.detector.empty() ? names[choice] : file.detector;
    request.options = file.options;
    ringsim::CreateDetector(request);
  });
  return 0;
}
