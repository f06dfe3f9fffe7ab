#include "core/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <yaml-cpp/depthguard.h>

#include "core/file_io.h"
#include "core/input_budget.h"

namespace ringsim {
namespace {

// Counts the nodes of `node` as a reader walking it meets them (an alias once per place it is
// used), stopping at the budget: a 900-byte alias bomb expands to billions.
// Also refuses a nesting deeper than kMaxInputDepth, so the walk's own recursion is bounded.
void CountNodes(const YAML::Node& node, const std::string& file, int depth, int64_t* count) {
  if (depth > kMaxInputDepth) {
    throw Error(file, "", "nested deeper than " + std::to_string(kMaxInputDepth) + " levels");
  }
  if (++*count > kMaxInputNodes) {
    throw Error(file, "", "more than " + std::to_string(kMaxInputNodes) +
                              " values once its aliases are expanded");
  }
  if (node.IsMap()) {
    for (const auto& kv : node) {
      ++*count;  // the key
      CountNodes(kv.second, file, depth + 1, count);
    }
  } else if (node.IsSequence()) {
    for (const auto& element : node) CountNodes(element, file, depth + 1, count);
  }
}

// Duplicate keys: yaml-cpp keeps both and a lookup returns the first, so `fx: 900` followed
// by `fx: 1200` would silently use 900. Refused anywhere in the file, with the key path.
void CheckTree(const YAML::Node& node, const std::string& file, const std::string& key_path, int depth) {
  if (depth > kMaxInputDepth) {
    throw Error(file, key_path, "nested deeper than " + std::to_string(kMaxInputDepth) + " levels");
  }
  const auto child_path = [&](const std::string& key) {
    return key_path.empty() ? key : key_path + "." + key;
  };
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("<complex key>");
      if (!kv.first.IsScalar()) throw Error(file, key_path, "map keys must be plain scalars");
      if (!seen.insert(key).second) {
        throw Error(file, child_path(key), "duplicate key (line " + std::to_string(kv.first.Mark().line + 1) + ")");
      }
      CheckTree(kv.second, file, child_path(key), depth + 1);
    }
  } else if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i) {
      CheckTree(node[i], file, key_path + "[" + std::to_string(i) + "]", depth + 1);
    }
  }
}

std::string Describe(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

ConfigNode ConfigNode::LoadFile(const std::string& path) {
  return FromString(ReadFileBytes(path), path);
}

ConfigNode ConfigNode::FromString(const std::string& yaml, const std::string& file_name) {
  try {
    YAML::Node root = YAML::Load(yaml);
    // The budget first, then CheckTree's slower walk (key paths, duplicate keys) within it.
    int64_t count = 0;
    CountNodes(root, file_name, 0, &count);
    CheckTree(root, file_name, "", 0);
    return ConfigNode(root, file_name, "");
  } catch (const YAML::DeepRecursion& e) {
    throw Error(file_name, "", "malformed YAML at line " + std::to_string(e.mark.line + 1) +
                                   ": nested deeper than " + std::to_string(e.depth()) + " levels");
  } catch (const YAML::Exception& e) {
    std::ostringstream what;
    what << "malformed YAML at line " << e.mark.line + 1 << ", column " << e.mark.column + 1
         << ": " << e.msg;
    throw Error(file_name, "", what.str());
  }
}

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string key_path)
    : node_(std::move(node)), file_(std::move(file)), key_path_(std::move(key_path)) {}

std::string ConfigNode::KeyPath(const std::string& key) const {
  if (key_path_.empty()) return key;
  if (key.empty()) return key_path_;
  if (key[0] == '[') return key_path_ + key;
  return key_path_ + "." + key;
}

Error ConfigNode::MakeError(const std::string& key, const std::string& what) const {
  return Error(file_, KeyPath(key), what);
}

bool ConfigNode::Has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

std::optional<ConfigNode> ConfigNode::FindChild(const std::string& key) const {
  if (!Has(key)) return std::nullopt;
  return ConfigNode(node_[key], file_, KeyPath(key));
}

ConfigNode ConfigNode::Child(const std::string& key) const {
  if (!node_.IsMap()) throw MakeError("", "expected a map with key '" + key + "'");
  auto child = FindChild(key);
  if (!child) throw MakeError(key, "missing required key");
  return *child;
}

std::string ConfigNode::Text(const std::string& what) const {
  if (!node_.IsScalar()) throw MakeError("", "expected " + what);
  return node_.Scalar();
}

std::vector<ConfigNode> ConfigNode::Elements() const {
  if (!node_.IsSequence()) throw MakeError("", "expected a list");
  std::vector<ConfigNode> out;
  for (size_t i = 0; i < node_.size(); ++i) {
    out.emplace_back(node_[i], file_, KeyPath("[" + std::to_string(i) + "]"));
  }
  return out;
}

std::vector<std::string> ConfigNode::Keys() const {
  std::vector<std::string> keys;
  if (!node_.IsMap()) return keys;
  for (const auto& kv : node_) keys.push_back(kv.first.as<std::string>());
  return keys;
}

void ConfigNode::CheckKeys(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) throw MakeError("", "expected a map");
  for (const std::string& key : Keys()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw MakeError(key, "unknown key (allowed: " + list + ")");
    }
  }
}

double ConfigNode::Number(const std::string& key, std::optional<double> fallback, double min,
                          double max, bool min_exclusive) const {
  double value = 0;
  if (!Has(key)) {
    if (!fallback) throw MakeError(key, "missing required key");
    value = *fallback;
  } else {
    const YAML::Node n = node_[key];
    if (!n.IsScalar()) throw MakeError(key, "expected a number");
    try {
      value = n.as<double>();
    } catch (const YAML::Exception&) {
      throw MakeError(key, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(value)) throw MakeError(key, "must be finite");
  }
  if (min_exclusive ? !(value > min) : !(value >= min)) {
    throw MakeError(key, "must be " + std::string(min_exclusive ? "> " : ">= ") + Describe(min) +
                             ", got " + Describe(value));
  }
  if (!(value <= max)) {
    throw MakeError(key, "must be <= " + Describe(max) + ", got " + Describe(value));
  }
  return value;
}

int ConfigNode::Integer(const std::string& key, std::optional<int> fallback, int min,
                        int max) const {
  return static_cast<int>(Integer64(key, fallback, min, max));
}

int64_t ConfigNode::Integer64(const std::string& key, std::optional<int64_t> fallback,
                              int64_t min, int64_t max) const {
  int64_t value = 0;
  if (!Has(key)) {
    if (!fallback) throw MakeError(key, "missing required key");
    value = *fallback;
  } else {
    const YAML::Node n = node_[key];
    try {
      if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
      value = n.as<int64_t>();
    } catch (const YAML::Exception&) {
      throw MakeError(key, "expected an integer" + (n.IsScalar() ? ", got '" + n.Scalar() + "'"
                                                                 : std::string()));
    }
  }
  if (value < min) throw MakeError(key, "must be >= " + std::to_string(min) + ", got " +
                                            std::to_string(value));
  if (value > max) throw MakeError(key, "must be <= " + std::to_string(max) + ", got " +
                                            std::to_string(value));
  return value;
}

bool ConfigNode::Boolean(const std::string& key, std::optional<bool> fallback) const {
  if (!Has(key)) {
    if (!fallback) throw MakeError(key, "missing required key");
    return *fallback;
  }
  try {
    return node_[key].as<bool>();
  } catch (const YAML::Exception&) {
    throw MakeError(key, "expected true or false");
  }
}

std::string ConfigNode::String(const std::string& key,
                               std::optional<std::string> fallback) const {
  if (!Has(key)) {
    if (!fallback) throw MakeError(key, "missing required key");
    return *fallback;
  }
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) throw MakeError(key, "expected a string");
  return n.Scalar();
}

std::string ConfigNode::Choice(const std::string& key, const std::vector<std::string>& choices,
                               std::optional<std::string> fallback) const {
  const std::string value = String(key, fallback);
  if (std::find(choices.begin(), choices.end(), value) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    throw MakeError(key, "unknown value '" + value + "' (expected one of: " + list + ")");
  }
  return value;
}

std::vector<double> ConfigNode::Numbers(const std::string& key, int size,
                                        std::optional<std::vector<double>> fallback) const {
  if (!Has(key)) {
    if (!fallback) throw MakeError(key, "missing required key");
    return *fallback;
  }
  const YAML::Node n = node_[key];
  if (!n.IsSequence()) throw MakeError(key, "expected a list of numbers");
  if (size >= 0 && static_cast<int>(n.size()) != size) {
    throw MakeError(key, "expected " + std::to_string(size) + " numbers, got " +
                             std::to_string(n.size()));
  }
  std::vector<double> out;
  for (size_t i = 0; i < n.size(); ++i) {
    try {
      out.push_back(n[i].as<double>());
    } catch (const YAML::Exception&) {
      throw MakeError(key + "[" + std::to_string(i) + "]", "expected a number");
    }
    if (!std::isfinite(out.back())) throw MakeError(key, "numbers must be finite");
  }
  return out;
}

std::string ParentDirectory(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return "";
  return path.substr(0, slash);
}

std::string ResolvePath(const std::string& base_file, const std::string& relative) {
  if (relative.empty() || relative[0] == '/') return relative;
  const std::string dir = ParentDirectory(base_file);
  return dir.empty() ? relative : dir + "/" + relative;
}

}  // namespace ringsim
