// JSON forms of core types, as written in frame labels (DESIGN §5).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/rigid3d.h"

namespace ringsim {

// {"rotation": [[r00,r01,r02],[...],[...]], "translation_m": [x, y, z]}
nlohmann::json RigidToJson(const Rigid3d& b_from_a);
// Throws Error(file, key, ...) when malformed: a rotation that is not orthonormal with
// determinant +1 (a reflection included), a non-finite number.
Rigid3d RigidFromJson(const nlohmann::json& j, const std::string& file, const std::string& key);

// Reads a JSON file; throws Error(path, "", ...) when missing or malformed.
nlohmann::json LoadJsonFile(const std::string& path);

}  // namespace ringsim
