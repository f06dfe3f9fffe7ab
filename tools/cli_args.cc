#include "tools/cli_args.h"

#include <cstdio>

#include "core/error.h"

namespace ringsim::tools {

std::vector<DetectorSpec> ParseDetectorOption(const std::string& list, const std::string& old_preset,
                                              std::vector<std::string>* warnings) {
  std::vector<DetectorSpec> specs = ParseDetectorList(list, "", "--detector", warnings);
  if (old_preset.empty()) return specs;
  if (old_preset != "paper" && old_preset != "default") {
    throw Error("", "--preset", "expected paper or default, got '" + old_preset + "'");
  }
  if (old_preset == "paper") {
    for (auto& spec : specs) {
      if (spec.label == "ring") spec = ParseDetectorSpec("ring_paper", "", "--detector", nullptr);
    }
    for (size_t i = 0; i < specs.size(); ++i) {
      for (size_t j = 0; j < i; ++j) {
        if (specs[i].label == specs[j].label) {
          throw Error("", "--preset", "paper makes 'ring' a second 'ring_paper'; drop --preset");
        }
      }
    }
    warnings->push_back("--preset paper is the old spelling of --detector ring_paper; it still works");
  } else {
    warnings->push_back("--preset default is the old spelling of --detector ring; it still works");
  }
  return specs;
}

void PrintWarnings(const char* command, const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::fprintf(stderr, "ringsim %s: warning: %s\n", command, w.c_str());
  std::fflush(stderr);
}

}  // namespace ringsim::tools
