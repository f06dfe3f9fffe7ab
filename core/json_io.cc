#include "core/json_io.h"

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/input_budget.h"

namespace ringsim {

nlohmann::json RigidToJson(const Rigid3d& b_from_a) {
  const Eigen::Matrix3d r = b_from_a.RotationMatrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({r(i, 0), r(i, 1), r(i, 2)});
  return {{"rotation", rows},
          {"translation_m",
           {b_from_a.translation.x(), b_from_a.translation.y(), b_from_a.translation.z()}}};
}

Rigid3d RigidFromJson(const nlohmann::json& j, const std::string& file, const std::string& key) {
  try {
    const auto& rows = j.at("rotation");
    const auto& t = j.at("translation_m");
    if (!rows.is_array() || rows.size() != 3 || !t.is_array() || t.size() != 3) {
      throw Error(file, key, "expected rotation 3x3 and translation_m [x, y, z]");
    }
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i) {
      if (!rows[i].is_array() || rows[i].size() != 3) {
        throw Error(file, key + ".rotation", "expected 3 rows of 3 numbers");
      }
      for (int c = 0; c < 3; ++c) r(i, c) = rows[i][c].get<double>();
    }
    if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6)) {
      throw Error(file, key + ".rotation", "not a rotation matrix");
    }
    // Orthonormal with determinant -1 is a reflection: as a quaternion it would turn into
    // some other rotation, and a label's truth or a detection would be silently wrong.
    if (!(r.determinant() > 0)) {
      throw Error(file, key + ".rotation", "a reflection (determinant -1), not a rotation");
    }
    const Eigen::Vector3d translation(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
    if (!translation.allFinite()) throw Error(file, key + ".translation_m", "not finite");
    return Rigid3d(r, translation);
  } catch (const nlohmann::json::exception& e) {
    throw Error(file, key, std::string("malformed pose: ") + e.what());
  }
}

nlohmann::json LoadJsonFile(const std::string& path) {
  const std::string text = ReadFileBytes(path);
  CheckJsonBudget(text, path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number beyond double (a fuzzed -1.2e373).
    throw Error(path, "", std::string("malformed JSON: ") + e.what());
  }
}

}  // namespace ringsim
