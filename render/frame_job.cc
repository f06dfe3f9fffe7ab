#include "render/frame_job.h"

#include <cstdio>

#include "core/error.h"
#include "core/file_io.h"
#include "render/image_io.h"
#include "render/label.h"

namespace ringsim {

std::string FrameStem(int frame_index) {
  RINGSIM_CHECK_GE(frame_index, 0);
  char stem[32];
  std::snprintf(stem, sizeof(stem), "%06d", frame_index);
  return stem;
}

FrameJobResult RenderFrameToFiles(const Scene& scene_in, const std::string& out_dir, int frame_index,
                                  uint64_t frame_seed, const FrameJobOptions& options) {
  Scene scene = scene_in;
  scene.seed = frame_seed;
  RenderOptions render = RenderOptionsFromScene(scene);
  if (options.threads >= 0) render.threads = options.threads;
  render.auxiliary = true;  // the visible check and EXR use the marker buffer

  FrameJobResult result;
  const std::string stem = FrameStem(frame_index);
  const std::string prefix = out_dir.empty() ? stem : out_dir + "/" + stem;
  result.image_path = prefix + ".png";
  result.label_path = prefix + ".json";
  if (options.write_exr) result.exr_path = prefix + ".exr";

  const RenderedFrame frame = RenderFrame(scene, render, &result.stats);

  FrameLabelInfo info;
  info.image = stem + ".png";
  info.seed = frame_seed;
  info.visible_fraction = VisibleFractions(scene);
  info.render = render;
  const nlohmann::json label = MakeFrameLabel(scene, info);
  const std::string label_text = label.dump(2) + "\n";
  const ImageMetadata metadata = {{"ringsim.label", label.dump()}, {"Software", "ringsim"}};

  if (scene.render.bit_depth == 16) {
    WritePng16(result.image_path, IdealGrey16(frame.radiance), metadata);
  } else {
    WritePng8(result.image_path, IdealGrey8(frame.radiance), metadata);
  }
  if (options.write_exr) {
    ImageF marker_index(frame.marker_index.width(), frame.marker_index.height());
    ImageF marker_id(frame.marker_id.width(), frame.marker_id.height());
    for (size_t i = 0; i < marker_index.size(); ++i) {
      marker_index.data()[i] = static_cast<float>(frame.marker_index.data()[i]);
      marker_id.data()[i] = static_cast<float>(frame.marker_id.data()[i]);
    }
    WriteExr(result.exr_path,
             {{"Y", &frame.radiance}, {"Z", &frame.depth_m}, {"marker_index", &marker_index},
              {"marker_id", &marker_id}, {"u", &frame.u_m}, {"v", &frame.v_m}},
             metadata);
  }
  // The label last: a label on disk means its image is complete.
  WriteFileAtomic(result.label_path, label_text);
  return result;
}

}  // namespace ringsim
