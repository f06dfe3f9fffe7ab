#include "detector/detector.h"

#include "core/error.h"
#include "detector/apriltag_detector.h"
#include "detector/aruco_detector.h"
#include "detector/checkerboard_detector.h"
#include "detector/ring_detector.h"

namespace ringsim {

std::vector<std::string> DetectorNames() { return {"ring", "apriltag", "aruco", "checkerboard"}; }

std::unique_ptr<Detector> CreateDetector(const DetectorRequest& request) {
  if (!(request.size_m > 0)) throw Error("", "size_m", "marker size must be > 0");
  if (request.name == "ring") return CreateRingDetector(request);
  if (request.name == "apriltag") return CreateAprilTagDetector(request);
  if (request.name == "aruco") return CreateArucoDetector(request);
  if (request.name == "checkerboard") return CreateCheckerboardDetector(request);
  throw Error("", "detector", "unknown detector '" + request.name +
                                  "' (expected one of: ring, apriltag, aruco, checkerboard)");
}

}  // namespace ringsim
