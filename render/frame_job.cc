#include "render/frame_job.h"

#include <cstdio>

#include "core/error.h"
#include "core/file_io.h"
#include "render/image_io.h"
#include "render/label.h"
#include "render/physical_camera.h"

namespace ringsim {

std::string FrameStem(int frame_index) {
  RINGSIM_CHECK_GE(frame_index, 0);
  char stem[32];
  std::snprintf(stem, sizeof(stem), "%06d", frame_index);
  return stem;
}

FrameInMemory RenderFrameToMemory(const Scene& scene_in, int frame_index, uint64_t frame_seed,
                                  const FrameJobOptions& options) {
  Scene scene = scene_in;
  scene.seed = frame_seed;
  RenderOptions render = RenderOptionsFromScene(scene);
  if (options.threads >= 0) render.threads = options.threads;
  render.auxiliary = options.auxiliary || options.write_exr;  // the EXR's channels

  FrameInMemory out;
  out.stem = FrameStem(frame_index);
  // optics: light, lens, motion, PSF and sensor when the scene has them, else the ideal render.
  out.camera = RenderCameraFrame(scene, render, &out.stats);

  FrameLabelInfo info;
  info.image = out.stem + ".png";
  info.seed = frame_seed;
  info.visible_fraction = VisibleFractions(scene);
  info.render = render;
  info.exposure_us = scene.physics.exposure_us;  // optics
  out.truth = MakeFrameTruth(scene, info);
  AddCameraPhysicsToTruth(scene, out.camera, &out.truth);  // optics: shutter poses, settings
  return out;
}

ImageU8 GreyU8(const FrameInMemory& frame) {
  return frame.sixteen_bit() ? Grey16To8(frame.camera.grey16) : frame.camera.grey8;
}

FrameJobResult WriteFrameFiles(const FrameInMemory& in, const std::string& out_dir,
                               const FrameJobOptions& options, const FrameTruth* truth_override) {
  FrameJobResult result;
  result.stats = in.stats;
  const std::string prefix = out_dir.empty() ? in.stem : out_dir + "/" + in.stem;
  result.image_path = prefix + ".png";
  result.label_path = prefix + ".json";
  if (options.write_exr) result.exr_path = prefix + ".exr";
  // The file edge: the only place a rendered frame's truth becomes JSON.
  const nlohmann::json label = FrameTruthToJson(truth_override ? *truth_override : in.truth);
  const std::string label_text = label.dump(2) + "\n";
  const ImageMetadata metadata = {{"ringsim.label", label.dump()}, {"Software", "ringsim"}};
  const CameraFrame& camera_frame = in.camera;
  const RenderedFrame& frame = camera_frame.rendered;

  if (!camera_frame.grey16.empty()) {  // optics: the sensor's (or the ideal) grey levels
    WritePng16(result.image_path, camera_frame.grey16, metadata);
  } else {
    WritePng8(result.image_path, camera_frame.grey8, metadata);
  }
  if (options.write_exr) {
    ImageF marker_index(frame.marker_index.width(), frame.marker_index.height());
    ImageF marker_id(frame.marker_id.width(), frame.marker_id.height());
    for (size_t i = 0; i < marker_index.size(); ++i) {
      marker_index.data()[i] = static_cast<float>(frame.marker_index.data()[i]);
      marker_id.data()[i] = static_cast<float>(frame.marker_id.data()[i]);
    }
    std::vector<ExrChannel> channels = {
        {"Y", &frame.radiance}, {"Z", &frame.depth_m}, {"marker_index", &marker_index},
        {"marker_id", &marker_id}, {"u", &frame.u_m}, {"v", &frame.v_m}};
    // optics: irradiance at the pixel [lx] and mean electrons before noise.
    if (!camera_frame.irradiance_lux.empty()) channels.push_back({"E_lux", &camera_frame.irradiance_lux});
    if (!camera_frame.electrons.empty()) channels.push_back({"electrons", &camera_frame.electrons});
    WriteExr(result.exr_path, channels, metadata);
  }
  // The label last: a label on disk means its image is complete. When it cannot be written
  // (a full disk), the frame's image and EXR go too, so no image is left without its label.
  try {
    WriteFileAtomic(result.label_path, label_text);
  } catch (const Error&) {
    std::remove(result.image_path.c_str());
    if (options.write_exr) std::remove(result.exr_path.c_str());
    throw;
  }
  return result;
}

FrameJobResult RenderFrameToFiles(const Scene& scene, const std::string& out_dir, int frame_index,
                                  uint64_t frame_seed, const FrameJobOptions& options) {
  return WriteFrameFiles(RenderFrameToMemory(scene, frame_index, frame_seed, options), out_dir, options);
}

}  // namespace ringsim
