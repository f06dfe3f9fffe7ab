// `ringsim sweep --config configs/experiments/X.yaml --out DIR [--shard K/N] [--threads T]
// [--lab configs/lab/paper_lab.yaml] [--frames-per-point N] [--detectors LIST]`:
// render -> detect -> match -> frames.csv, then summary.json and report.md/html.
#include <cstdio>
#include <exception>
#include <string>

#include "core/error.h"
#include "tools/cli_args.h"
#include "tools/commands.h"
#include "validate/experiment.h"
#include "validate/pipeline.h"
#include "validate/report.h"
#include "validate/summary.h"
#include "validate/sweep_runner.h"

namespace ringsim::tools {

void AddSweepCommand(CLI::App& app) {
  struct Args {
    std::string config, out, shard = "0/1", progress = "auto", lab, frames_per_point, detectors;
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run an experiment: render, detect, match, summarise, report");
  cmd->add_option("--config", args->config, "Experiment YAML (configs/experiments/)")->required();
  cmd->add_option("--out", args->out, "Output folder (frames.csv, summary.json, report.md)")->required();
  cmd->add_option("--shard", args->shard, "Run only frames i with i mod N == K (K/N)");
  cmd->add_option("--threads", args->threads, "Frame workers (0: all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--progress", args->progress, "auto | bar | lines | none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  cmd->add_option("--lab", args->lab,
                  "A file holding lab: (configs/lab/paper_lab.yaml) that replaces the experiment's lab sources");
  // Overrides of the file's keys (a full-size run of a cut-down file without a copy of it);
  // summary.json and the report record them, and merge refuses shards whose overrides differ.
  cmd->add_option("--frames-per-point", args->frames_per_point,
                  "Replace the file's frames_per_point (1-100000); recorded as an override");
  CLI::Option* detectors_option = cmd->add_option("--detectors", args->detectors,
                  "Replace the file's detectors: a comma list of names, or the YAML list as the file "
                  "writes it ('[ring, {name: checkerboard, options: {time_budget_ms: 2000}}]'); recorded as an override");
  cmd->callback([args, detectors_option]() {
    ExperimentOverrides overrides;
    if (!args->frames_per_point.empty()) {
      // Read here rather than by CLI11, so a bad value is one `--frames-per-point: ...` line.
      const std::string& text = args->frames_per_point;
      size_t used = 0;
      long long n = 0;
      try {
        n = std::stoll(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != text.size()) {
        throw Error("", "--frames-per-point", "expected a whole number of frames, got '" + text + "'");
      }
      overrides.frames_per_point = n;
    }
    if (detectors_option->count() > 0 && args->detectors.find_first_not_of(" \t") == std::string::npos) {
      throw Error("", "--detectors", "expected a list of detectors, got an empty value");
    }
    overrides.detectors = args->detectors;
    PipelineOptions options;
    options.shard = ParseShard(args->shard);
    options.threads = args->threads;
    options.progress = args->progress == "bar"     ? ProgressMode::kBar
                       : args->progress == "lines" ? ProgressMode::kLines
                       : args->progress == "none"  ? ProgressMode::kNone
                                                   : ProgressMode::kAuto;
    // Everything in the config is checked here, before any frame is rendered.
    const Experiment experiment = LoadExperiment(args->config, args->lab, overrides);
    PrintWarnings("sweep", experiment.warnings);
    for (const std::string& o : experiment.overrides) {
      std::fprintf(stderr, "ringsim sweep: %s: override %s (recorded in summary.json)\n", experiment.name.c_str(), o.c_str());
    }
    const RunCounters stats = RunExperiment(experiment, args->out, options);
    if (stats.dropped_rows > 0) {
      std::fprintf(stderr, "ringsim sweep: dropped %zu rows of cut frame records from frames.csv; those frames were redone\n",
                   stats.dropped_rows);
    }
    if (options.shard.count == 1) {
      // The report's answer, on the terminal: the headline as plain text.
      std::string headline = ReportHeadline(LoadSummaryFile(SummaryPath(args->out)),
                                            ReadFramesCsv(FramesCsvPath(args->out)));
      for (size_t at = headline.find("**"); at != std::string::npos; at = headline.find("**")) headline.erase(at, 2);
      std::fprintf(stderr, "ringsim sweep: %s\n", headline.c_str());
    }
    std::fprintf(stderr, "ringsim sweep: %s: %lld frames in this shard (%lld resumed, %lld new) in %.1f s; %s\n",
                 experiment.name.c_str(), static_cast<long long>(stats.shard_frames),
                 static_cast<long long>(stats.resumed_frames), static_cast<long long>(stats.new_frames),
                 stats.seconds, (args->out + "/summary.json").c_str());
  });
}

}  // namespace ringsim::tools
