// Reading YAML configs at the edge: typed values out, `file:key: message` errors on bad input.
//
// A ConfigNode remembers its file and dotted key path so every error names both. Callers
// list the keys a section may hold (CheckKeys); anything else is rejected, since a
// misspelt key that is silently ignored gives a plausible but wrong experiment.
#pragma once

#include <yaml-cpp/yaml.h>

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"

namespace ringsim {

class ConfigNode {
 public:
  // Reads and parses `path`; throws Error(path, "", ...) for a missing or malformed file.
  static ConfigNode LoadFile(const std::string& path);
  static ConfigNode FromString(const std::string& yaml, const std::string& file_name);

  ConfigNode(YAML::Node node, std::string file, std::string key_path);

  const std::string& file() const { return file_; }
  const std::string& key_path() const { return key_path_; }
  const YAML::Node& yaml() const { return node_; }

  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }
  bool IsScalar() const { return node_.IsScalar(); }
  bool Has(const std::string& key) const;

  // The child at `key`; throws when missing.
  ConfigNode Child(const std::string& key) const;
  std::optional<ConfigNode> FindChild(const std::string& key) const;
  // This node's text; throws "expected <what>" when it is a map or a list (a list element of
  // the wrong kind, `groups: [{a: 1}]`, is named by its key path).
  std::string Text(const std::string& what = "a string") const;
  // Elements of a sequence (throws when this is not a sequence).
  std::vector<ConfigNode> Elements() const;
  // Keys of a map, in file order.
  std::vector<std::string> Keys() const;

  // Throws for any key of this map not in `allowed`; throws when this is not a map.
  void CheckKeys(const std::vector<std::string>& allowed) const;

  // Typed scalars. `Number` checks [min, max]; the exclusive flag makes min strict.
  double Number(const std::string& key, std::optional<double> fallback = std::nullopt,
                double min = -std::numeric_limits<double>::infinity(),
                double max = std::numeric_limits<double>::infinity(),
                bool min_exclusive = false) const;
  // `Integer` and `Integer64` are one reader: an integer scalar in [min, max] (a value beyond
  // int's range is out of Integer's default range), and errors that quote the bad value.
  int Integer(const std::string& key, std::optional<int> fallback = std::nullopt,
              int min = std::numeric_limits<int>::min(),
              int max = std::numeric_limits<int>::max()) const;
  int64_t Integer64(const std::string& key, std::optional<int64_t> fallback = std::nullopt,
                    int64_t min = std::numeric_limits<int64_t>::min(),
                    int64_t max = std::numeric_limits<int64_t>::max()) const;
  bool Boolean(const std::string& key, std::optional<bool> fallback = std::nullopt) const;
  std::string String(const std::string& key,
                     std::optional<std::string> fallback = std::nullopt) const;
  // One of `choices`.
  std::string Choice(const std::string& key, const std::vector<std::string>& choices,
                     std::optional<std::string> fallback = std::nullopt) const;
  // A sequence of numbers, of exactly `size` entries when size >= 0.
  std::vector<double> Numbers(const std::string& key, int size = -1,
                              std::optional<std::vector<double>> fallback = std::nullopt) const;

  // An Error naming this node's file and `key` under this node.
  Error MakeError(const std::string& key, const std::string& what) const;
  std::string KeyPath(const std::string& key) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string key_path_;
};

// Directory part of a path ("" for a bare file name), for resolving relative references.
std::string ParentDirectory(const std::string& path);
// `relative` resolved against the directory of `base_file` unless it is absolute.
std::string ResolvePath(const std::string& base_file, const std::string& relative);

}  // namespace ringsim
