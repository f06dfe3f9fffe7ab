// Subcommands of the `ringsim` tool. Each Add*Command registers its options and a
// callback on `app`; callbacks throw ringsim::Error on bad input, main() prints it.
#pragma once

#include <CLI/CLI.hpp>

namespace ringsim::tools {

void AddRenderCommand(CLI::App& app);
void AddMarkerCommand(CLI::App& app);
void AddDetectCommand(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddArmCommand(CLI::App& app);
void AddSweepCommand(CLI::App& app);
void AddValidateCommand(CLI::App& app);
void AddGateCommand(CLI::App& app);
void AddMergeCommand(CLI::App& app);
void AddExportCommand(CLI::App& app);
void AddTable11Command(CLI::App& app);  // in cmd_merge.cc
void AddCameraCommand(CLI::App& app);
void AddTwinCommand(CLI::App& app);

}  // namespace ringsim::tools
