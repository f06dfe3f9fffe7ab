// `ringsim validate --dataset DIR --detector NAME[,NAME...] --out DIR`: score detectors on a
// labelled dataset (as `ringsim render` or `ringsim sweep` with save_images writes it).
#include <cstdio>
#include <string>
#include <vector>

#include "tools/cli_args.h"
#include "tools/commands.h"
#include "validate/pipeline.h"

namespace ringsim::tools {

void AddValidateCommand(CLI::App& app) {
  struct Args {
    std::string dataset, detectors, out, shard = "0/1";
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("validate", "Score detectors on a labelled dataset");
  cmd->add_option("--dataset", args->dataset, "Folder of NNNNNN.json labels and their images")->required();
  cmd->add_option("--detector", args->detectors, "Comma list: ring, ring_paper, apriltag, aruco, checkerboard")->required();
  cmd->add_option("--out", args->out, "Output folder")->required();
  cmd->add_option("--shard", args->shard, "K/N");
  cmd->add_option("--threads", args->threads, "Frame workers (0: all cores)")->check(CLI::Range(0, 256));
  cmd->callback([args]() {
    std::vector<std::string> warnings;
    std::vector<std::string> names;
    for (const DetectorSpec& spec : ParseDetectorOption(args->detectors, "", &warnings)) {
      names.push_back(spec.label);
    }
    PrintWarnings("validate", warnings);
    PipelineOptions options;
    options.shard = ParseShard(args->shard);
    options.threads = args->threads;
    const RunStats stats = RunDatasetValidation(args->dataset, names, args->out, options);
    std::fprintf(stderr, "ringsim validate: %lld frames (%lld resumed) in %.1f s; %s/summary.json\n",
                 static_cast<long long>(stats.shard_frames), static_cast<long long>(stats.resumed_frames),
                 stats.seconds, args->out.c_str());
  });
}

}  // namespace ringsim::tools
