#include "calib/board_view.h"

#include "render/renderer.h"
#include "scene/marker_model.h"

namespace ringsim {

void BoardViewOptions::CheckInto(OptionCheck* c) const {
  c->Within("background_reflectance", background_reflectance, 0.0, 1.0);
  c->Within("samples_per_pixel", samples_per_pixel, 1, 1024);
  c->Within("edge_samples_per_pixel", edge_samples_per_pixel, samples_per_pixel, 4096);
  c->AtLeast("threads", threads, 0);
}

std::optional<MarkerDetection> FindBoard(const ImageU8& image, const CameraIntrinsics& camera,
                                         const CheckerboardLayout& layout, Detector& detector) {
  const size_t corners = static_cast<size_t>(layout.squares_x - 1) * (layout.squares_y - 1);
  for (MarkerDetection& d : detector.Detect(image, camera)) {
    if (d.family == "checkerboard" && d.keypoints.size() == corners && d.cam_from_marker) return d;
  }
  return std::nullopt;
}

Scene BoardScene(const CameraIntrinsics& camera, const CheckerboardLayout& layout,
                 const Rigid3d& cam_from_board, const BoardViewOptions& options,
                 const BoardShape& shape) {
  RINGSIM_CHECK_OPTIONS(options);
  MarkerSpec spec;
  spec.family = "checkerboard";
  spec.squares_x = layout.squares_x;
  spec.squares_y = layout.squares_y;
  spec.size_m = layout.square_m * layout.squares_x;
  Scene scene;
  scene.source_file = "(board view)";
  scene.camera = camera;
  scene.render.samples_per_pixel = options.samples_per_pixel;
  scene.render.threads = options.threads;
  scene.background.reflectance = options.background_reflectance;
  scene.markers.push_back({MakeShapedMarker(CreateMarkerModel(spec, "(board view)"), shape,
                                            cam_from_board.Inverse().translation),
                           cam_from_board});
  return scene;
}

BoardView RenderBoardView(const CameraIntrinsics& camera, const CheckerboardLayout& layout,
                          const Rigid3d& cam_from_board, uint64_t seed,
                          const BoardViewOptions& options, const BoardShape& shape) {
  BoardView view;
  view.scene = BoardScene(camera, layout, cam_from_board, options, shape);
  RenderOptions render = RenderOptionsFromScene(view.scene);
  render.edge_samples_per_pixel = options.edge_samples_per_pixel;
  render.sample_seed = seed;
  RenderedFrame frame = RenderFrame(view.scene, render);
  view.reflectance = std::move(frame.radiance);
  view.u_m = std::move(frame.u_m);
  view.v_m = std::move(frame.v_m);
  return view;
}

}  // namespace ringsim
