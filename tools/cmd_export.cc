// `ringsim export --format bop|coco --dataset DIR [DIR...] --out DIR [--split NAME] [--scene-id N]`
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "export/bop.h"
#include "export/coco.h"
#include "tools/commands.h"

namespace ringsim::tools {
namespace {

struct ExportArgs {
  std::string format;
  std::vector<std::string> dataset;
  std::string out;
  BopExportOptions bop;
};

void RunExport(const ExportArgs& args) {
  if (args.format == "bop") {
    const BopExportCounters s = ExportBop(args.dataset, args.out, args.bop);
    std::printf("ringsim export: BOP, %d image(s), %d annotation(s), %d object(s) -> %s\n", s.images,
                s.annotations, s.objects, args.out.c_str());
  } else if (args.format == "coco") {
    const CocoExportCounters s = ExportCoco(args.dataset, args.out);
    std::printf("ringsim export: COCO keypoints, %d image(s), %d annotation(s), %d categor%s -> %s\n",
                s.images, s.annotations, s.categories, s.categories == 1 ? "y" : "ies",
                args.out.c_str());
  } else {
    throw Error("", "--format", "expected bop or coco, got '" + args.format + "'");
  }
}

}  // namespace

void AddExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Write a labelled dataset (render --exr, or a sweep with save_exr) as BOP or COCO");
  cmd->add_option("--format", args->format, "bop | coco")->required();
  cmd->add_option("--dataset", args->dataset,
                  "Folders of NNNNNN.json labels, images and EXRs, or sweep outputs (their images/, "
                  "save_exr: true); several (a sweep's shards) make one dataset")
      ->required();
  cmd->add_option("--out", args->out, "Output folder (created; must not hold files)")->required();
  cmd->add_option("--split", args->bop.split, "BOP split folder (default test)");
  cmd->add_option("--scene-id", args->bop.scene_id, "BOP scene folder number (default 0)");
  cmd->callback([args]() { RunExport(*args); });
}

}  // namespace ringsim::tools
