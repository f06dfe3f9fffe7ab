// Detector configs (detector/*: the --detector-config files and experiments' options:).
// The first byte picks the detector; the rest is the YAML map. The ring detector is fuzzed
// only when RINGSIM_FUZZ_RING is set: its option checks are being rewritten (issue 16's
// brief), so CI fuzzes the other three.
#include <cstdlib>

#include "detector/detector.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const bool with_ring = std::getenv("RINGSIM_FUZZ_RING") != nullptr;
  const char* names[] = {"apriltag", "aruco", "checkerboard", "ring"};
  const int choice = data[0] % (with_ring ? 4 : 3);
  const std::string path = ringsim::fuzz::WriteScratch("detector.yaml", data + 1, size - 1);
  ringsim::fuzz::ExpectOnlyErrors([&] {
    // As `ringsim detect --detector-config` reads it: the file may name its detector.
    const ringsim::DetectorConfigFile file = ringsim::LoadDetectorConfigFile(path);
    ringsim::DetectorRequest request;
    request.name = file.detector.empty() ? names[choice] : file.detector;
    if (request.name == "ring" && !with_ring) return;
    request.options = file.options;
    ringsim::CreateDetector(request);
  });
  return 0;
}
