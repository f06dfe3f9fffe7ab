#include "core/input_budget.h"

#include "core/error.h"

namespace ringsim {

void CheckJsonBudget(std::string_view text, const std::string& file) {
  int depth = 0;
  int64_t values = 1;  // the top-level value
  bool in_string = false;
  bool escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    switch (c) {
      case '"':
        in_string = true;
        break;
      case '[':
      case '{':
        if (++depth > kMaxInputDepth) {
          throw Error(file, "", "nested deeper than " + std::to_string(kMaxInputDepth) + " levels");
        }
        break;
      case ']':
      case '}':
        --depth;
        break;
      case ',':
        // Each comma starts one more value (in an object: one more key and its value).
        if (++values > kMaxInputNodes) {
          throw Error(file, "", "more than " + std::to_string(kMaxInputNodes) + " values");
        }
        break;
      default:
        break;
    }
  }
}

}  // namespace ringsim
