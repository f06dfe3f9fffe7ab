// One depth and node budget for every YAML and JSON file ringsim reads (configs, camera files,
// labels, sweep.json, summary.json, glTF): a file past it is refused with one line before any
// reader walks it, so no input can recurse a parser off its stack (a glTF 20,000 levels deep
// in `extras`) or expand into a tree far larger than its bytes (a YAML alias bomb).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace ringsim {

// Deepest nesting of maps/objects and lists/arrays accepted. No ringsim file needs more than
// about ten levels; yaml-cpp's own guard (2000) and tinygltf's recursion are far above it.
constexpr int kMaxInputDepth = 64;
// Most values (scalars, maps and lists, each counted once per place it appears, so a YAML
// alias counts as the nodes it expands to) accepted in one file: room for a COCO results
// file of a few hundred thousand detections, while nlohmann's tree of it stays under a GB
// and walking that many yaml-cpp nodes (an alias bomb's budget) takes a few seconds.
constexpr int64_t kMaxInputNodes = 10'000'000;

// Throws Error(file, "", ...) when the JSON `text` nests deeper than kMaxInputDepth or holds
// more than kMaxInputNodes values. A scan of the bytes, no parse: it runs before a library
// (nlohmann, tinygltf) builds anything, and counts brackets outside strings only, so it
// accepts all valid JSON within the budget and leaves malformed JSON to the parser's message.
void CheckJsonBudget(std::string_view text, const std::string& file);

}  // namespace ringsim
