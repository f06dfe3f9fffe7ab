// Command-line habits shared by the subcommands: detector lists with their old spellings,
// and warnings.
#pragma once

#include <string>
#include <vector>

#include "detector/detector.h"

namespace ringsim::tools {

// `--detector LIST` (ParseDetectorList) plus the old `--preset paper|default` of detect and
// bench (`old_preset` empty when it was not given): `--preset paper` turns every plain `ring`
// into `ring_paper`. Both old habits add a warning naming the new spelling; a preset other
// than paper or default throws Error("", "--preset", ...).
std::vector<DetectorSpec> ParseDetectorOption(const std::string& list, const std::string& old_preset,
                                              std::vector<std::string>* warnings);

// Prints each warning as one stderr line `ringsim COMMAND: warning: TEXT`.
void PrintWarnings(const char* command, const std::vector<std::string>& warnings);

}  // namespace ringsim::tools
