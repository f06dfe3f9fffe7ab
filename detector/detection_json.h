// A detection as JSON: the objects `ringsim detect` prints (DESIGN §6) and the Python
// module returns: family, id, center_px, keypoints [{name, image_px}], cam_from_marker
// ({rotation, translation_m} or null), reprojection_error_px, the alternative planar pose
// when there is one, time_ms. Pixels in the pixel-centre convention, metres.
//
// DetectionFromJson reads the same objects back, as a user's detector writes them
// (docs/detection.schema.json): it is the one reader behind detection files, detector
// commands and Python callables, so every way in checks a detection the same way.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "core/json_reader.h"
#include "detector/detection.h"

namespace ringsim {

nlohmann::json DetectionToJson(const MarkerDetection& detection);

// One detection object. Required: `family` (string), `id` (integer >= 0) and at least one of
// `keypoints` (a non-empty list of {name, image_px}) and `cam_from_marker` (a pose, or null).
// Optional: `center_px` (default: the mean of the keypoints; required without keypoints),
// `reprojection_error_px`, `alternative_cam_from_marker` (+ `_reprojection_error_px`),
// `time_ms`, `score` in [0, 1], `checks` ({name: number}). Every number must be finite, a
// rotation a proper rotation (orthonormal, determinant +1), keypoint names distinct, and no
// other key is allowed (a misspelt key would otherwise be ignored). Throws Error(file, path,
// ...) naming the key.
MarkerDetection DetectionFromJson(const JsonNode& node);

// A list of detection objects (`detections` of a `ringsim detect` line).
std::vector<MarkerDetection> DetectionsFromJson(const JsonNode& list);

}  // namespace ringsim
