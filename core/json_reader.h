// Reading JSON files ringsim wrote (summary.json, frame labels): typed values out,
// `file:key: message` errors on bad input.
//
// A JsonNode remembers its file and key path ("detectors.ring.points[2].translation_mm.mean")
// so that every error names both; a hand-edited or truncated file then says where it is wrong
// instead of failing inside nlohmann::json with no key.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"

namespace ringsim {

class JsonNode {
 public:
  // `json` must outlive the node and every node taken from it.
  JsonNode(const nlohmann::json& json, std::string file, std::string path = "");

  const nlohmann::json& json() const { return json_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

  bool Has(const std::string& key) const { return json_.is_object() && json_.contains(key); }
  bool IsNull() const { return json_.is_null(); }

  // The value at `key` of an object; throws when this is no object or the key is missing.
  JsonNode operator[](const std::string& key) const;
  // Entry `i` of an array; throws when this is no array or has no entry `i`.
  JsonNode operator[](size_t i) const;

  // Throws Error(file, path, what): for checks only the caller knows.
  [[noreturn]] void Fail(const std::string& what) const;

  double Number() const;
  // A number, or NaN for null (summary.json writes a statistic of no samples as null).
  double NumberOrNull() const;
  int64_t Integer() const;
  int Int() const;  // an integer within int's range
  uint64_t Unsigned() const;
  std::string String() const;
  size_t ArraySize() const;
  // Keys of an object, in the document's (sorted) order.
  std::vector<std::string> Keys() const;
  // [x, y] / [x, y, z] of numbers; anything else fails with that form as the message.
  Eigen::Vector2d Vector2() const;
  Eigen::Vector3d Vector3() const;
  // [x, y, z] whose entries may be null (NaN), as NumberOrNull.
  Eigen::Vector3d Vector3OrNulls() const;

 private:
  const nlohmann::json& json_;
  std::string file_;
  std::string path_;
};

}  // namespace ringsim
