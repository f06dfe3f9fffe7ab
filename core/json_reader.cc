#include "core/json_reader.h"

#include <cmath>
#include <cstdint>
#include <utility>

namespace ringsim {

JsonNode::JsonNode(const nlohmann::json& json, std::string file, std::string path)
    : json_(json), file_(std::move(file)), path_(std::move(path)) {}

JsonNode JsonNode::operator[](const std::string& key) const {
  if (!json_.is_object()) Fail("expected an object");
  const std::string child = path_.empty() ? key : path_ + "." + key;
  const auto it = json_.find(key);
  if (it == json_.end()) throw Error(file_, child, "missing");
  return JsonNode(*it, file_, child);
}

JsonNode JsonNode::operator[](size_t i) const {
  const std::string child = path_ + "[" + std::to_string(i) + "]";
  if (i >= ArraySize()) {
    throw Error(file_, child, "missing (the array has " + std::to_string(json_.size()) + " entries)");
  }
  return JsonNode(json_[i], file_, child);
}

void JsonNode::Fail(const std::string& what) const { throw Error(file_, path_, what); }

double JsonNode::Number() const {
  if (!json_.is_number()) Fail("expected a number");
  return json_.get<double>();
}

double JsonNode::NumberOrNull() const {
  if (json_.is_null()) return NAN;
  if (!json_.is_number()) Fail("expected a number or null");
  return json_.get<double>();
}

int64_t JsonNode::Integer() const {
  if (!json_.is_number_integer()) Fail("expected an integer");
  return json_.get<int64_t>();
}

int JsonNode::Int() const {
  const int64_t v = Integer();
  if (v < INT32_MIN || v > INT32_MAX) Fail("out of range");
  return static_cast<int>(v);
}

uint64_t JsonNode::Unsigned() const {
  if (!json_.is_number_unsigned()) Fail("expected a non-negative integer");
  return json_.get<uint64_t>();
}

std::string JsonNode::String() const {
  if (!json_.is_string()) Fail("expected a string");
  return json_.get<std::string>();
}

size_t JsonNode::ArraySize() const {
  if (!json_.is_array()) Fail("expected an array");
  return json_.size();
}

std::vector<std::string> JsonNode::Keys() const {
  if (!json_.is_object()) Fail("expected an object");
  std::vector<std::string> keys;
  for (auto it = json_.begin(); it != json_.end(); ++it) keys.push_back(it.key());
  return keys;
}

namespace {
bool IsNumbers(const nlohmann::json& j, size_t n) {
  if (!j.is_array() || j.size() != n) return false;
  for (const auto& v : j) {
    if (!v.is_number()) return false;
  }
  return true;
}
}  // namespace

Eigen::Vector2d JsonNode::Vector2() const {
  if (!IsNumbers(json_, 2)) Fail("expected [x, y]");
  return {json_[0].get<double>(), json_[1].get<double>()};
}

Eigen::Vector3d JsonNode::Vector3() const {
  if (!IsNumbers(json_, 3)) Fail("expected [x, y, z]");
  return {json_[0].get<double>(), json_[1].get<double>(), json_[2].get<double>()};
}

Eigen::Vector3d JsonNode::Vector3OrNulls() const {
  if (ArraySize() != 3) Fail("expected [x, y, z]");
  const JsonNode& self = *this;
  return {self[0].NumberOrNull(), self[1].NumberOrNull(), self[2].NumberOrNull()};
}

}  // namespace ringsim
