// The ring detector on frames from the real renderer (render/renderer.h, scene models from
// scene/marker_model.h), scored against the frame label (render/label.h), not against the
// test rasteriser of tests/ring_synth.h: in-process centre accuracy on noise-free 16-spp
// renders, and `ringsim detect --detector ring --camera LABEL.json` end to end on a PNG and a
// JPEG of the same frame.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/rng.h"
#include "detector/ring_detector.h"
#include "render/label.h"
#include "render/renderer.h"
#include "scene/marker_model.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using testing::FacingPoseDeg;
using testing::Median;
using testing::PixelNear;
using testing::SmallCamera;

struct RenderedCase {
  ImageU8 image;
  nlohmann::json label;
  std::map<std::string, Eigen::Vector2d> label_px;  // keypoint name -> image_px
  CameraIntrinsics camera;
};

RenderedCase RenderRing(const Rigid3d& cam_from_marker, uint64_t seed) {
  Scene scene;
  scene.source_file = "ring_render_test";
  scene.camera = SmallCamera();
  MarkerSpec spec;
  spec.family = "ring";
  spec.id = 0;
  spec.size_m = 0.09;
  scene.markers.push_back({CreateMarkerModel(spec, "ring_render_test"), cam_from_marker});
  scene.background.reflectance = 0.5;
  scene.seed = seed;
  RenderOptions render;
  render.samples_per_pixel = 16;
  render.sample_seed = seed;
  render.auxiliary = false;
  const RenderedFrame frame = RenderFrame(scene, render);
  RenderedCase out;
  out.image = IdealGrey8(frame.radiance);
  FrameLabelInfo info;
  info.image = "frame.png";
  info.seed = seed;
  info.render = render;
  info.visible_fraction = {1.0};
  out.label = MakeFrameLabel(scene, info);
  for (const auto& k : out.label.at("markers").at(0).at("keypoints")) {
    if (k.at("image_px").is_null()) continue;
    out.label_px[k.at("name").get<std::string>()] = {k.at("image_px")[0].get<double>(),
                                                     k.at("image_px")[1].get<double>()};
  }
  out.camera = scene.camera;
  return out;
}

// Noise-free 16-spp renders, 0.5-1.5 m, tilt 0-50 deg, any roll: `default` finds every
// marker and its A..E centres have median error <= 0.02 px against the label.
TEST(RingRender, DefaultCentresMatchLabelOnRealRenders) {
  Rng rng(4711);
  const RingDetectorOptions options = RingDetectorOptions::Default();
  std::vector<double> errors;
  int found = 0;
  constexpr int kFrames = 10;
  for (int i = 0; i < kFrames; ++i) {
    const Rigid3d pose = FacingPoseDeg(rng.Uniform(0, 50), rng.Uniform(0, 360), rng.Uniform(0, 360),
                                    rng.Uniform(0.5, 1.5), {rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1)});
    const RenderedCase c = RenderRing(pose, 300 + i);
    const auto dets = DetectRings(c.image, c.camera, options);
    ASSERT_EQ(dets.size(), 1u) << "frame " << i << " pose " << pose;
    EXPECT_EQ(dets[0].id, c.label.at("markers").at(0).at("id").get<int>());
    ++found;
    for (const auto& k : dets[0].keypoints) {
      if (k.name.size() != 1 || k.name[0] < 'A' || k.name[0] > 'E') continue;
      ASSERT_TRUE(c.label_px.count(k.name)) << k.name;
      EXPECT_THAT(k.image_px, PixelNear(c.label_px.at(k.name), 0.1)) << "frame " << i << " " << k.name;
      errors.push_back((k.image_px - c.label_px.at(k.name)).norm());
    }
  }
  EXPECT_EQ(found, kFrames);
  const double median = Median(errors);
  std::printf("real renders: %d/%d found, A..E centre error median %.4f px max %.4f px (n=%zu)\n",
              found, kFrames, median, *std::max_element(errors.begin(), errors.end()), errors.size());
  EXPECT_LE(median, 0.02);
}

// `ringsim detect --detector ring --camera LABEL.json` on a rendered PNG and on a JPEG of it.
TEST(RingRender, DetectCommandOnRenderedPngAndJpeg) {
  const std::string dir = testing::MakeTempDir("ring_render_cli");
  const RenderedCase c = RenderRing(FacingPoseDeg(25, 30, 70, 0.8, {0.03, -0.02}), 77);
  cv::Mat mat(c.image.height(), c.image.width(), CV_8UC1);
  for (int y = 0; y < mat.rows; ++y) std::copy(c.image.row(y), c.image.row(y) + mat.cols, mat.ptr<uint8_t>(y));
  const std::string png = dir + "/frame.png", jpg = dir + "/frame.jpg", label = dir + "/frame.json";
  ASSERT_TRUE(cv::imwrite(png, mat));
  ASSERT_TRUE(cv::imwrite(jpg, mat, {cv::IMWRITE_JPEG_QUALITY, 95}));
  std::ofstream(label) << c.label.dump(2) << "\n";

  for (const std::string& image : {png, jpg}) {
    const bool is_png = image == png;
    const auto r = testing::RunRingsim("detect --detector ring --camera " + label + " " + image);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    const auto j = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
    EXPECT_EQ(j.at("image"), image);
    ASSERT_EQ(j.at("detections").size(), 1u) << r.out;
    const auto& d = j.at("detections")[0];
    EXPECT_EQ(d.at("family"), "ring");
    EXPECT_EQ(d.at("id"), 0);
    EXPECT_GE(d.at("keypoints").size(), 5u);
    int matched = 0;
    double worst = 0;
    for (const auto& k : d.at("keypoints")) {
      const std::string name = k.at("name");
      if (!c.label_px.count(name)) continue;
      const Eigen::Vector2d p(k.at("image_px")[0].get<double>(), k.at("image_px")[1].get<double>());
      worst = std::max(worst, (p - c.label_px.at(name)).norm());
      ++matched;
    }
    EXPECT_GE(matched, 5);
    // PNG: lossless, the label tolerance; JPEG q95 moves edges by its block artefacts.
    EXPECT_LT(worst, is_png ? 0.1 : 0.3) << image;
    std::printf("%s: %d keypoints matched, worst %.4f px\n", image.c_str(), matched, worst);
    EXPECT_TRUE(d.at("cam_from_marker").is_object());
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ringsim
