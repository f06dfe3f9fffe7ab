// `ringsim merge DIR... --out DIR`: combine shard outputs into the summary of one run.
#include <cstdio>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "core/json_io.h"
#include "tools/commands.h"
#include "validate/pipeline.h"

namespace ringsim::tools {

void AddMergeCommand(CLI::App& app) {
  struct Args {
    std::vector<std::string> dirs;
    std::string out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("merge", "Merge shard folders of one sweep");
  cmd->add_option("dirs", args->dirs, "Shard output folders")->required();
  cmd->add_option("--out", args->out, "Merged output folder")->required();
  cmd->callback([args]() {
    nlohmann::json manifest;
    std::vector<std::string> warnings;
    const auto rows = MergeShardFolders(args->dirs, args->out, &manifest, &warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "ringsim merge: warning: %s\n", w.c_str());
    // The experiment file and seed come from the first shard's summary, when it has one.
    SummaryInfo info;
    info.planned_frames = manifest.value("planned_frames", int64_t{0});
    std::string experiment_file;
    const std::string first_summary = SummaryPath(args->dirs.front());
    if (FileExists(first_summary)) {
      const nlohmann::json s = LoadJsonFile(first_summary);
      info.experiment = s.value("experiment", std::string());
      info.config = s.value("config", std::string());
      info.seed = s.value("seed", uint64_t{0});
      experiment_file = info.config;
    }
    if (!experiment_file.empty() && !FileExists(experiment_file)) experiment_file.clear();
    FinishOutput(args->out, info, /*write_report=*/true, experiment_file);
    std::fprintf(stderr, "ringsim merge: %zu rows from %zu folders -> %s/summary.json\n", rows.size(),
                 args->dirs.size(), args->out.c_str());
  });
}

}  // namespace ringsim::tools
