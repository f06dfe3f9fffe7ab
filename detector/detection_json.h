// A detection as JSON: the objects `ringsim detect` prints (DESIGN §6) and the Python
// module returns: family, id, center_px, keypoints [{name, image_px}], cam_from_marker
// ({rotation, translation_m} or null), reprojection_error_px, the alternative planar pose
// when there is one, time_ms. Pixels in the pixel-centre convention, metres.
#pragma once

#include <nlohmann/json.hpp>

#include "detector/detection.h"

namespace ringsim {

nlohmann::json DetectionToJson(const MarkerDetection& detection);

}  // namespace ringsim
