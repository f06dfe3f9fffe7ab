// `ringsim validate --dataset DIR [--detector NAME,...] [--detections FILE --name NAME]...
// --out DIR`: score detectors on a labelled dataset (as `ringsim render` or `ringsim sweep`
// with save_images writes it): built-in detectors run on its images, a user's detections are
// read from files (validate/recorded_detections.h) and scored the same way.
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "tools/cli_args.h"
#include "tools/commands.h"
#include "validate/pipeline.h"
#include "validate/recorded_detections.h"

namespace ringsim::tools {
namespace {

// An option given once applies to every --detections; else once per --detections, in order.
std::string PerFile(const std::vector<std::string>& values, size_t i, size_t files, const char* option) {
  if (values.empty()) return "";
  if (values.size() == 1) return values[0];
  if (values.size() != files) {
    throw Error("", option,
                "given " + std::to_string(values.size()) + " times for " + std::to_string(files) +
                    " --detections: give it once (for all) or once per --detections");
  }
  return values[i];
}

}  // namespace

void AddValidateCommand(CLI::App& app) {
  struct Args {
    std::string dataset, detectors, out, shard = "0/1";
    std::vector<std::string> files, names, formats, families, exports;
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("validate", "Score detectors, or a user's detections, on a labelled dataset");
  cmd->add_option("--dataset", args->dataset, "Folder of NNNNNN.json labels and their images")->required();
  cmd->add_option("--detector", args->detectors, "Comma list: ring, ring_paper, apriltag, aruco, checkerboard");
  cmd->add_option("--detections", args->files,
                  "A user's detections: ringsim detect's JSON lines, a BOP results CSV or COCO keypoint results "
                  "(repeatable; each with a --name)");
  cmd->add_option("--name", args->names, "The detector name of each --detections file, in order");
  cmd->add_option("--detections-format", args->formats, "ringsim|bop|coco (default: from the content)");
  cmd->add_option("--family", args->families, "The marker family the detections are of (default: theirs)");
  cmd->add_option("--export", args->exports, "The dataset's BOP or COCO export (needed for bop and coco files)");
  // One value per occurrence, so `--detections A --name a --detections B --name b` pairs by
  // order and a stray second value is an error rather than another file.
  for (const char* name : {"--detections", "--name", "--detections-format", "--family", "--export"}) {
    cmd->get_option(name)->allow_extra_args(false);
  }
  cmd->add_option("--out", args->out, "Output folder")->required();
  cmd->add_option("--shard", args->shard, "K/N");
  cmd->add_option("--threads", args->threads, "Frame workers (0: all cores)")->check(CLI::Range(0, 256));
  cmd->callback([args]() {
    if (args->detectors.empty() && args->files.empty()) {
      throw Error("", "--detector", "give --detector NAMES, --detections FILE --name NAME, or both");
    }
    if (args->names.size() != args->files.size()) {
      throw Error("", "--name",
                  std::to_string(args->names.size()) + " --name for " + std::to_string(args->files.size()) +
                      " --detections: each file needs its name");
    }
    std::vector<std::string> warnings;
    std::vector<ExperimentDetector> detectors;
    if (!args->detectors.empty()) {
      for (const DetectorSpec& spec : ParseDetectorOption(args->detectors, "", &warnings)) {
        detectors.push_back(DatasetDetector(spec.label));
      }
    }
    // Every detection file is read and checked against the dataset before the output folder
    // exists: a bad file leaves nothing behind.
    std::set<std::string> input_files;
    const size_t n = args->files.size();
    const std::vector<DatasetFrame> frames = n > 0 ? LoadDatasetFrames(args->dataset) : std::vector<DatasetFrame>();
    for (size_t i = 0; i < n; ++i) {
      DetectionsRequest request;
      request.file = args->files[i];
      request.name = args->names[i];
      request.format = PerFile(args->formats, i, n, "--detections-format");
      request.family = PerFile(args->families, i, n, "--family");
      request.export_dir = PerFile(args->exports, i, n, "--export");
      auto recorded = std::make_shared<const RecordedDetections>(ReadRecordedDetections(request, frames));
      input_files.insert(recorded->files.begin(), recorded->files.end());
      std::fprintf(stderr, "ringsim validate: %s: %lld detections on %zu of %zu images (%s)\n", request.name.c_str(),
                   static_cast<long long>(recorded->detections), recorded->frames.size(), frames.size(),
                   recorded->format.c_str());
      detectors.push_back(RecordedDetector(recorded));
    }
    PrintWarnings("validate", warnings);
    PipelineOptions options;
    options.shard = ParseShard(args->shard);
    options.threads = args->threads;
    const RunCounters stats = RunDatasetValidation(args->dataset, detectors, args->out, options, input_files);
    std::fprintf(stderr, "ringsim validate: %lld frames (%lld resumed) in %.1f s; %s/summary.json\n",
                 static_cast<long long>(stats.shard_frames), static_cast<long long>(stats.resumed_frames),
                 stats.seconds, args->out.c_str());
  });
}

}  // namespace ringsim::tools
