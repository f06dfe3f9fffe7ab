#include "core/error.h"

#include <cstdio>
#include <cstdlib>

namespace ringsim {

std::string Error::Format(const std::string& file, const std::string& key,
                          const std::string& what) {
  std::string message;
  if (!file.empty()) message += file + ":";
  if (!key.empty()) message += key + ":";
  if (!message.empty()) message += " ";
  message += what;
  return message;
}

namespace internal {
void CheckFailed(const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "%s:%d: %s\n", file, line, message.c_str());
  std::fflush(stderr);
  std::abort();
}
}  // namespace internal

}  // namespace ringsim
