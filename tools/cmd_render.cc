// `ringsim render --scene X.yaml --out DIR [--frames N] [--seed S] [--exr] [--threads T]`
#include <cstdio>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/file_io.h"
#include "core/rng.h"
#include "render/frame_job.h"
#include "scene/randomize.h"
#include "scene/scene.h"
#include "tools/commands.h"

namespace ringsim::tools {
namespace {

struct RenderArgs {
  std::string scene;
  std::string out;
  int frames = 1;
  int64_t seed = -1;
  bool exr = false;
  int threads = -1;
};

void RunRender(const RenderArgs& args) {
  // Everything that can be checked is checked before the first file is written.
  if (args.out == "-") {
    // Frames are several files each (PNG, label, EXR): there is no single stream to print.
    throw Error("", "--out", "must be a folder: '-' (stdout) is not supported");
  }
  if (!FileExists(args.scene)) throw Error(args.scene, "", "scene file not found");
  const Scene scene = LoadSceneFile(args.scene, "");
  if (args.frames < 1) throw Error("", "--frames", "must be >= 1");
  const uint64_t seed = args.seed >= 0 ? static_cast<uint64_t>(args.seed) : scene.seed;
  EnsureWritableDirectory(args.out);
  // One writer per folder: a sweep, merge or another render there is refused, not mixed in.
  const FolderLock lock(args.out);

  FrameJobOptions options;
  options.write_exr = args.exr;
  options.threads = args.threads;
  for (int i = 0; i < args.frames; ++i) {
    const uint64_t frame_seed = DeriveSeed(seed, static_cast<uint64_t>(i));
    // With `randomize:` every frame draws its own scene from its seed (scene/randomize.h),
    // and the label records the draws.
    FrameInMemory frame;
    if (scene.randomize) {
      RandomDraws draws;
      frame = RenderFrameToMemory(DrawRandomScene(scene, frame_seed, &draws), i, frame_seed, options);
      frame.truth.randomize = RandomDrawsToJson(draws);
    } else {
      frame = RenderFrameToMemory(scene, i, frame_seed, options);
    }
    const FrameJobResult result = WriteFrameFiles(frame, args.out, options);
    std::fprintf(stderr,
                 "ringsim render: frame %d/%d  %s  (%.0f ms, %lld rays, %lld edge pixels, %lld defocus "
                 "pixels)\n",
                 i + 1, args.frames, result.image_path.c_str(), result.stats.render_ms,
                 static_cast<long long>(result.stats.primary_rays),
                 static_cast<long long>(result.stats.edge_pixels),
                 static_cast<long long>(result.stats.defocus_pixels));
  }
  std::printf("ringsim render: %d frame(s) of %s\n", args.frames, args.scene.c_str());
  std::printf("  images: %s/%s.png .. %s.png%s\n", args.out.c_str(), FrameStem(0).c_str(),
              FrameStem(args.frames - 1).c_str(), args.exr ? " (+ .exr)" : "");
  std::printf("  labels: %s/%s.json .. %s.json\n", args.out.c_str(), FrameStem(0).c_str(),
              FrameStem(args.frames - 1).c_str());
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene to PNG (+ EXR) images and JSON labels");
  cmd->add_option("--scene", args->scene, "Scene YAML (configs/scenes/*.yaml)")->required();
  cmd->add_option("--out", args->out, "Output folder (created if missing)")->required();
  cmd->add_option("--frames", args->frames,
                  "Number of frames; frame i uses DeriveSeed(seed, i) (with randomize: its own scene)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", args->seed, "Sweep seed (default: the scene's seed)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--exr", args->exr, "Also write OpenEXR: radiance, depth, marker id, u, v");
  cmd->add_option("--threads", args->threads, "Worker threads (0: all cores; output is identical)")
      ->check(CLI::Range(0, 1024));
  cmd->callback([args]() { RunRender(*args); });
}

}  // namespace ringsim::tools
