// `ringsim merge DIR... --out DIR`: combine shard outputs into the summary of one run.
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "tools/commands.h"
#include "validate/pipeline.h"
#include "validate/report.h"
#include "validate/summary.h"

#include <filesystem>
#include <map>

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
    // Everything is read and checked before the first byte is written: the first shard's
    // summary (the experiment file and seed come from it, when it has one) and lab.json.
    SummaryInfo info;
    std::string experiment_file;
    const std::string first_summary = SummaryPath(args->dirs.front());
    if (FileExists(first_summary)) {
      const Summary s = LoadSummaryFile(first_summary);
      info.experiment = s.experiment;
      info.config = s.config;
      info.seed = s.seed;
      experiment_file = info.config;
    }
    if (!experiment_file.empty() && !FileExists(experiment_file)) experiment_file.clear();
    // The lab's conditions and calibrations (scene/lab.h): every shard wrote the same.
    const std::string lab_json = args->dirs.front() + "/lab.json";
    const std::string lab_bytes = FileExists(lab_json) ? ReadFileBytes(lab_json) : std::string();
    nlohmann::json manifest;
    std::vector<std::string> warnings;
    // The summary, lab.json and the report are written under the merge's folder lock.
    const auto finish = [&] {
      info.planned_frames = manifest.value("planned_frames", int64_t{0});
      // MergeShardFolders has checked that every shard ran with the same overrides.
      const nlohmann::json& fingerprint = manifest["fingerprint"];
      if (fingerprint.is_object() && fingerprint.contains("overrides")) {
        info.overrides = fingerprint["overrides"].get<std::vector<std::string>>();
      }
      if (!lab_bytes.empty()) WriteFileAtomic(args->out + "/lab.json", lab_bytes);
      FinishOutput(args->out, info, /*write_report=*/true, experiment_file);
    };
    const auto rows = MergeShardFolders(args->dirs, args->out, &manifest, &warnings, finish);
    for (const auto& w : warnings) std::fprintf(stderr, "ringsim merge: warning: %s\n", w.c_str());
    std::fprintf(stderr, "ringsim merge: %zu rows from %zu folders -> %s/summary.json\n", rows.size(),
                 args->dirs.size(), args->out.c_str());
  });
}

// `ringsim table11 --results DIR`: the paper's Table 11 (ratios to the ring's mean error) from
// the summary.json of every experiment folder under DIR (DIR/<experiment>/summary.json).
void AddTable11Command(CLI::App& app) {
  struct Args {
    std::string results;
    std::string out;
    std::string paper_tables = "configs/experiments/paper_tables.yaml";
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("table11", "Paper Table 11 from the experiments' summaries");
  cmd->add_option("--results", args->results, "Folder holding one output folder per experiment")->required();
  cmd->add_option("--out", args->out, "Markdown file to write (default: standard output)");
  cmd->add_option("--paper-tables", args->paper_tables, "paper_tables.yaml");
  cmd->callback([args]() {
    if (!FileExists(args->paper_tables)) throw Error("", "--paper-tables", "no such file: " + args->paper_tables);
    std::error_code ec;
    if (!std::filesystem::is_directory(args->results, ec)) {
      throw Error("", "--results", "not a folder: " + args->results);
    }
    std::map<std::string, Summary> summaries;
    std::vector<std::string> folders;
    for (const auto& entry : std::filesystem::directory_iterator(args->results)) {
      if (entry.is_directory()) folders.push_back(entry.path().string());
    }
    std::sort(folders.begin(), folders.end());
    for (const auto& folder : folders) {
      const std::string path = SummaryPath(folder);
      if (!FileExists(path)) continue;
      Summary s = LoadSummaryFile(path);
      const std::string name = s.experiment;
      summaries[name] = std::move(s);
    }
    const std::string md = Table11Markdown(summaries, LoadPaperTables(args->paper_tables));
    if (args->out.empty()) {
      std::fputs(md.c_str(), stdout);
    } else {
      WriteFileAtomic(args->out, md);
      std::fprintf(stderr, "ringsim table11: %zu summaries -> %s\n", summaries.size(), args->out.c_str());
    }
  });
}

}  // namespace ringsim::tools
