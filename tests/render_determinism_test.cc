// Determinism and the files a frame leaves behind.
//  - Same scene and seed -> the same radiance bits and the same PNG / EXR / JSON bytes with
//    1 and 2 threads (and with another tile size); another seed changes only the jitter.
//  - The written files read back: PNG 8/16 via OpenCV, the label JSON in the PNG's text
//    chunk, EXR channels (radiance, depth, marker id, u, v) consistent with the scene.
//  - WritePng8WithDpi's pHYs chunk; no temporary file is left next to the outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "render/frame_job.h"
#include "render/image_io.h"
#include "render/label.h"
#include "render/renderer.h"
#include "scene/marker_model.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Scene MixedScene() {
  Scene scene;
  scene.source_file = "render_determinism_test";
  scene.camera.width = 320;
  scene.camera.height = 240;
  scene.camera.fx = scene.camera.fy = 300;
  scene.camera.cx = 161.2;
  scene.camera.cy = 118.9;
  scene.camera.distortion = {-0.2, 0.05, 0.001, -0.001, 0};
  auto add = [&](const MarkerSpec& spec, const Eigen::Vector3d& rvec, const Eigen::Vector3d& t) {
    MarkerInstance m;
    m.model = CreateMarkerModel(spec, "render_determinism_test");
    m.cam_from_marker = Rigid3d::FromRvecTvec(rvec, t);
    scene.markers.push_back(m);
  };
  MarkerSpec ring;
  ring.family = "ring";
  ring.size_m = 0.09;
  add(ring, {3.0, 0.2, 0.1}, {-0.08, 0.0, 0.5});
  MarkerSpec tag;
  tag.family = "apriltag";
  tag.id = 3;
  tag.size_m = 0.05;
  add(tag, {2.9, -0.3, 0.0}, {0.09, -0.03, 0.45});
  // A checkerboard partly hidden behind the ring and partly outside the image.
  MarkerSpec board;
  board.family = "checkerboard";
  board.size_m = 0.14;
  add(board, {M_PI, 0, 0}, {-0.2, 0.1, 0.7});
  scene.background.reflectance = 0.4;
  scene.background.cam_from_plane = Rigid3d::FromRvecTvec({M_PI, 0, 0}, {0, 0, 0.9});
  scene.render.samples_per_pixel = 16;
  scene.seed = 42;
  return scene;
}

TEST(RenderDeterminism, SameBytesWithOneAndTwoThreads) {
  const Scene scene = MixedScene();
  RenderOptions options = RenderOptionsFromScene(scene);
  options.threads = 1;
  const RenderedFrame one = RenderFrame(scene, options);
  options.threads = 2;
  const RenderedFrame two = RenderFrame(scene, options);
  options.tile_size_px = 13;  // tiles that do not divide the image
  const RenderedFrame odd_tiles = RenderFrame(scene, options);
  for (const RenderedFrame* other : {&two, &odd_tiles}) {
    ASSERT_EQ(one.radiance.size(), other->radiance.size());
    EXPECT_EQ(std::memcmp(one.radiance.data(), other->radiance.data(), one.radiance.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(one.depth_m.data(), other->depth_m.data(), one.depth_m.size() * sizeof(float)), 0);
    EXPECT_EQ(one.marker_id.pixels(), other->marker_id.pixels());
    EXPECT_EQ(std::memcmp(one.u_m.data(), other->u_m.data(), one.u_m.size() * sizeof(float)), 0);
  }
  // Another seed moves the jitter: edge pixels change, flat areas do not.
  options.sample_seed = scene.seed + 1;
  const RenderedFrame reseeded = RenderFrame(scene, options);
  int changed = 0, flat_changed = 0;
  for (int y = 1; y + 1 < scene.camera.height; ++y) {
    for (int x = 1; x + 1 < scene.camera.width; ++x) {
      if (one.radiance(x, y) == reseeded.radiance(x, y)) continue;
      ++changed;
      bool flat = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) flat = flat && one.radiance(x + dx, y + dy) == one.radiance(x, y);
      flat_changed += flat;
    }
  }
  EXPECT_GT(changed, 100);
  EXPECT_EQ(flat_changed, 0);
}

TEST(RenderDeterminism, FrameFilesAreIdenticalAcrossThreadCounts) {
  const Scene scene = MixedScene();
  const std::string dir_a = testing::MakeTempDir("det_a"), dir_b = testing::MakeTempDir("det_b");
  FrameJobOptions job;
  job.write_exr = true;
  job.threads = 1;
  const FrameJobResult a = RenderFrameToFiles(scene, dir_a, 3, 1234, job);
  job.threads = 2;
  const FrameJobResult b = RenderFrameToFiles(scene, dir_b, 3, 1234, job);
  EXPECT_EQ(a.image_path, dir_a + "/000003.png");
  for (const auto& [pa, pb] : {std::pair{a.image_path, b.image_path}, std::pair{a.label_path, b.label_path},
                               std::pair{a.exr_path, b.exr_path}}) {
    const std::string bytes_a = ReadBytes(pa), bytes_b = ReadBytes(pb);
    EXPECT_FALSE(bytes_a.empty()) << pa;
    EXPECT_TRUE(bytes_a == bytes_b) << pa << " differs from " << pb;
  }
  // Exactly three files, no temporaries left behind.
  EXPECT_EQ(testing::CountFiles(dir_a), 3);
  std::filesystem::remove_all(dir_a);
  std::filesystem::remove_all(dir_b);
}

TEST(RenderDeterminism, WrittenFilesReadBack) {
  const Scene scene = MixedScene();
  const std::string dir = testing::MakeTempDir("readback");
  FrameJobOptions job;
  job.write_exr = true;
  job.threads = 2;
  const FrameJobResult result = RenderFrameToFiles(scene, dir, 0, 99, job);

  // The label.
  const nlohmann::json label = nlohmann::json::parse(ReadBytes(result.label_path));
  EXPECT_EQ(label["schema"], "ringsim.frame/1");
  EXPECT_EQ(label["image"], "000000.png");
  EXPECT_EQ(label["seed"].get<uint64_t>(), 99u);
  ASSERT_EQ(label["markers"].size(), 3u);
  EXPECT_EQ(label["markers"][0]["family"], "ring");
  EXPECT_EQ(label["markers"][0]["keypoints"].size(), 6u);  // A..E and F
  EXPECT_DOUBLE_EQ(label["camera"]["fx"].get<double>(), 300.0);
  const double ring_visible = label["markers"][0]["visible_fraction"].get<double>();
  const double board_visible = label["markers"][2]["visible_fraction"].get<double>();
  EXPECT_NEAR(ring_visible, 1.0, 1e-9);
  EXPECT_GT(board_visible, 0.05);
  EXPECT_LT(board_visible, 0.99);  // partly outside the image

  // PNG: 8 bit grey, the ideal mapping, the label in a text chunk.
  const cv::Mat png = cv::imread(result.image_path, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.type(), CV_8UC1);
  EXPECT_EQ(png.cols, 320);
  const std::string png_bytes = ReadBytes(result.image_path);
  EXPECT_NE(png_bytes.find("ringsim.label"), std::string::npos);

  // EXR channels agree with the PNG and the scene.
  const ImageF y = ReadExrChannel(result.exr_path, "Y");
  const ImageF z = ReadExrChannel(result.exr_path, "Z");
  const ImageF id = ReadExrChannel(result.exr_path, "marker_id");
  const ImageF index = ReadExrChannel(result.exr_path, "marker_index");
  const ImageF u = ReadExrChannel(result.exr_path, "u");
  const ImageF v = ReadExrChannel(result.exr_path, "v");
  ASSERT_EQ(y.width(), 320);
  int on_ring = 0;
  for (int row = 0; row < 240; ++row) {
    for (int col = 0; col < 320; ++col) {
      EXPECT_LE(std::abs(png.at<uint8_t>(row, col) - y(col, row) * 255.0), 0.5 + 1e-3);
      const int i = static_cast<int>(index(col, row));
      if (i < 0) {
        EXPECT_TRUE(std::isnan(u(col, row)));
        EXPECT_NEAR(z(col, row), 0.9, 1e-6);  // the background plane z = 0.9 m
        continue;
      }
      // u, v on the sheet, and the camera-frame point they name has the EXR's depth.
      const Eigen::Vector3d p = scene.markers[static_cast<size_t>(i)].cam_from_marker *
                                Eigen::Vector3d(u(col, row), v(col, row), 0);
      EXPECT_NEAR(p.z(), z(col, row), 1e-5);
      EXPECT_EQ(static_cast<int>(id(col, row)), scene.markers[static_cast<size_t>(i)].model->id());
      on_ring += i == 0;
    }
  }
  EXPECT_GT(on_ring, 1000);
  const ImageMetadata exr_metadata = ReadExrMetadata(result.exr_path);
  ASSERT_TRUE(exr_metadata.count("ringsim.label"));
  EXPECT_EQ(nlohmann::json::parse(exr_metadata.at("ringsim.label")), label);
  std::filesystem::remove_all(dir);
}

TEST(RenderLabel, VisibleFractionOfAMarkerHalfOutOfTheImage) {
  // A sheet facing the camera whose centre projects onto the image's left border
  // (x = -0.5 px): half of it is inside the image. A second, smaller sheet in front of the
  // inside half hides a known share of it.
  Scene scene;
  scene.camera.width = 200;
  scene.camera.height = 200;
  scene.camera.fx = scene.camera.fy = 400;
  scene.camera.cx = scene.camera.cy = 99.5;
  MarkerSpec ring;
  ring.family = "ring";
  ring.size_m = 0.09;
  MarkerInstance m;
  m.model = CreateMarkerModel(ring, "render_determinism_test");
  const double z = 1.0;
  const double x = (-0.5 - scene.camera.cx) / scene.camera.fx * z;
  m.cam_from_marker = Rigid3d::FromRvecTvec({M_PI, 0, 0}, {x, 0, z});
  scene.markers.push_back(m);
  EXPECT_NEAR(VisibleFractions(scene)[0], 0.5, /*grid_tol=*/0.01);
  // A 45 mm square sheet 0.5 m away, centred on the inside half's middle: it hides a
  // 90 mm x 90 mm patch of the far sheet (half the distance), [x - 22.5, x + 67.5] mm,
  // which holds the whole inside half; its own left quarter lies outside the image.
  MarkerInstance front = m;
  MarkerSpec small = ring;
  small.size_m = 0.045;
  front.model = CreateMarkerModel(small, "render_determinism_test");
  front.cam_from_marker = Rigid3d::FromRvecTvec({M_PI, 0, 0}, {(x + 0.0225) / 2, 0, 0.5});
  scene.markers.push_back(front);
  const auto fractions = VisibleFractions(scene);
  EXPECT_NEAR(fractions[0], 0.0, /*grid_tol=*/0.01);
  EXPECT_NEAR(fractions[1], 0.75, /*grid_tol=*/0.01);
}

TEST(RenderImageIo, Png16AndDpiRoundTrip) {
  const std::string dir = testing::MakeTempDir("png16");
  ImageU16 image(7, 5);
  for (size_t i = 0; i < image.size(); ++i) image.data()[i] = static_cast<uint16_t>(i * 1800 + 3);
  WritePng16(dir + "/a.png", image, {{"ringsim.note", "x"}});
  const cv::Mat back = cv::imread(dir + "/a.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_16UC1);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) EXPECT_EQ(back.at<uint16_t>(y, x), image(x, y));

  ImageU8 small(4, 3, 200);
  WritePng8WithDpi(dir + "/b.png", small, 600);
  const std::string bytes = ReadBytes(dir + "/b.png");
  const auto phys = bytes.find("pHYs");
  ASSERT_NE(phys, std::string::npos);
  auto be32 = [&](size_t at) {
    return (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at])) << 24) |
           (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 1])) << 16) |
           (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 2])) << 8) |
           static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 3]));
  };
  EXPECT_EQ(be32(phys + 4), static_cast<uint32_t>(std::lround(600 / 0.0254)));  // pixels per metre
  EXPECT_EQ(bytes[phys + 12], 1);                                                // unit: metre
  // A missing folder: an error naming the file, and nothing written.
  EXPECT_THROW(WritePng8(dir + "/missing/c.png", small), Error);
  EXPECT_EQ(testing::CountFiles(dir), 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ringsim
