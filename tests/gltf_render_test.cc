// Meshes in the renderer (render/embree_scene.h): occlusion of markers by meshes (visible
// fraction against the analytic shadow of a box edge, cross-checked with the EXR
// marker_index pixels), depth and marker_index on meshes, coplanar markers, textures at
// their projected texel centres, the physical and motion paths, determinism, and the
// scene's `gltf:` / `arm:` sections (FK chain computed here independently, repeatability
// noise, links that move with the joints, bad input).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/rng.h"
#include "render/embree_scene.h"
#include "render/frame_job.h"
#include "render/image_io.h"
#include "render/label.h"
#include "render/optics.h"
#include "render/physical_camera.h"
#include "render/renderer.h"
#include "scene/marker_model.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;
using testing::ErrorOf;

// Rec. 709 luminance, written out here (not the renderer's helper).
double Luma(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }
double SrgbDecode(int c) {
  const double x = c / 255.0;
  return x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4);
}

Scene CameraOnly(int width, int height, double f) {
  Scene scene;
  scene.source_file = "gltf_render_test";
  scene.camera.width = width;
  scene.camera.height = height;
  scene.camera.fx = scene.camera.fy = f;
  scene.camera.cx = 0.5 * (width - 1);
  scene.camera.cy = 0.5 * (height - 1);
  scene.render.samples_per_pixel = 4;
  scene.seed = 3;
  return scene;
}

MarkerInstance Ring(const Rigid3d& cam_from_marker) {
  MarkerSpec spec;
  spec.family = "ring";
  spec.size_m = 0.09;
  MarkerInstance m;
  m.model = CreateMarkerModel(spec, "gltf_render_test");
  m.cam_from_marker = cam_from_marker;
  return m;
}

// An axis-aligned box (12 triangles, outward faces) with a plain base colour.
std::shared_ptr<const GltfScene> Box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                     const Eigen::Vector4d& color) {
  auto scene = std::make_shared<GltfScene>();
  scene->source_file = "box";
  GltfMaterial material;
  material.base_color_factor = color;
  scene->materials.push_back(material);
  GltfMesh mesh;
  mesh.node_name = "box";
  mesh.material = 0;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices_world.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  }
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    mesh.triangles.push_back({uint32_t(f[0]), uint32_t(f[1]), uint32_t(f[2])});
    mesh.triangles.push_back({uint32_t(f[0]), uint32_t(f[2]), uint32_t(f[3])});
  }
  scene->meshes.push_back(mesh);
  return scene;
}

// A quad (two triangles) through the four corners, counter-clockwise.
std::shared_ptr<const GltfScene> Quad(const std::array<Eigen::Vector3d, 4>& corners, double grey) {
  auto scene = std::make_shared<GltfScene>();
  GltfMaterial material;
  material.base_color_factor = Eigen::Vector4d(grey, grey, grey, 1);
  scene->materials.push_back(material);
  GltfMesh mesh;
  mesh.material = 0;
  mesh.vertices_world.assign(corners.begin(), corners.end());
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  scene->meshes.push_back(mesh);
  return scene;
}

int CountMarkerPixels(const RenderedFrame& frame, int marker) {
  int n = 0;
  for (size_t i = 0; i < frame.marker_index.size(); ++i) n += frame.marker_index.data()[i] == marker;
  return n;
}

// A vertical box edge at camera-frame x = e between depths z0 and z1 hides, of a sheet
// turned by theta about the camera y axis (marker = RotY(theta) RotX(pi), centre t), every
// point whose ray has x / z below k = max(e / z0, e / z1) (the box's silhouette). On the
// sheet, x_cam = c xm + tx and z_cam = tz - s xm, so the hidden part is xm < (k tz - tx) /
// (c + k s): a band of the sheet's width, whose fraction follows in closed form.
double CoveredFraction(double e, double z0, double z1, double theta, const Eigen::Vector3d& t,
                       double half_extent) {
  const double k = std::max(e / z0, e / z1);
  const double c = std::cos(theta), s = std::sin(theta);
  const double xm = (k * t.z() - t.x()) / (c + k * s);
  return std::clamp((xm + half_extent) / (2 * half_extent), 0.0, 1.0);
}

TEST(GltfRender, BoxHidesTheMarkerByItsAnalyticShadow) {
  // Fronto-parallel first (the pixel count cross-check is exact there), then tilted sheets.
  for (const double theta_deg : {0.0, 25.0, -35.0}) {
    for (const double edge_m : {-0.011, 0.004, 0.017}) {
      SCOPED_TRACE("theta " + std::to_string(theta_deg) + " deg, edge " + std::to_string(edge_m) + " m");
      Scene scene = CameraOnly(256, 256, 1500);
      const double theta = theta_deg * M_PI / 180;
      const Eigen::Vector3d t(0.006, -0.004, 0.8);
      const Eigen::Matrix3d r = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
      scene.markers.push_back(Ring(Rigid3d(r, t)));
      scene.background.cam_from_plane = Rigid3d::FromRvecTvec({M_PI, 0, 0}, {0, 0, 1.5});
      const double half = scene.markers[0].model->HalfExtent_m().x();
      ASSERT_NEAR(half, scene.markers[0].model->HalfExtent_m().y(), 1e-12);
      const double z0 = 0.6, z1 = 0.65;
      const Scene uncovered = scene;
      scene.meshes.push_back(Box({-1, -1, z0}, {edge_m, 1, z1}, {0.2, 0.4, 0.6, 1}));

      const double truth = 1.0 - CoveredFraction(edge_m, z0, z1, theta, t, half);
      ASSERT_GT(truth, 0.2);
      ASSERT_LT(truth, 0.8);
      const double visible = VisibleFractions(scene)[0];
      std::printf("theta %6.1f deg, edge %+.3f m: visible_fraction %.4f, analytic %.4f\n", theta_deg, edge_m,
                  visible, truth);
      EXPECT_NEAR(visible, truth, /*fraction_tol=*/0.02);
      EXPECT_NEAR(VisibleFractions(uncovered)[0], 1.0, 1e-12);

      RenderOptions options = RenderOptionsFromScene(scene);
      const RenderedFrame covered_frame = RenderFrame(scene, options);
      const RenderedFrame full_frame = RenderFrame(uncovered, options);
      if (theta_deg == 0.0) {
        // Fronto-parallel: image area is proportional to sheet area.
        const double ratio = static_cast<double>(CountMarkerPixels(covered_frame, 0)) /
                             CountMarkerPixels(full_frame, 0);
        std::printf("  marker_index pixels with / without the box: %.4f\n", ratio);
        EXPECT_NEAR(ratio, truth, /*fraction_tol=*/0.02);
        EXPECT_GT(CountMarkerPixels(full_frame, 0), 10000);
      }
      // Where the box is seen: depth z0 on its front face, marker_index -1, the box's
      // luminance as radiance. Pixel (20, 128) looks at x/z = -108/1500, inside the box.
      const double x_px = 20;
      ASSERT_LT((x_px - scene.camera.cx) / scene.camera.fx, std::min(edge_m / z0, edge_m / z1));
      EXPECT_EQ(covered_frame.marker_index(20, 128), -1);
      EXPECT_NEAR(covered_frame.depth_m(20, 128), z0, 1e-6);
      EXPECT_NEAR(covered_frame.radiance(20, 128), Luma(0.2, 0.4, 0.6), 1e-6);
      EXPECT_TRUE(std::isnan(covered_frame.u_m(20, 128)));
    }
  }
}

// The written files: the EXR's marker_index channel counts the pixels the analytic shadow
// leaves visible (a rectangle in the image for a fronto-parallel sheet), and the label's
// visible_fraction is the analytic fraction.
TEST(GltfRender, ExrMarkerPixelsAndLabelMatchTheAnalyticShadow) {
  Scene scene = CameraOnly(256, 256, 1500);
  const Eigen::Vector3d t(0.006, -0.004, 0.8);
  scene.markers.push_back(Ring(Rigid3d::FromRvecTvec({M_PI, 0, 0}, t)));
  const double z0 = 0.6, z1 = 0.65, edge_m = 0.0031;
  scene.meshes.push_back(Box({-1, -1, z0}, {edge_m, 1, z1}, {0.5, 0.5, 0.5, 1}));
  const double half = scene.markers[0].model->HalfExtent_m().x();
  const double truth = 1.0 - CoveredFraction(edge_m, z0, z1, 0.0, t, half);
  const std::string dir = testing::MakeTempDir("gltf_render_exr");
  FrameJobOptions job;
  job.write_exr = true;
  job.threads = 2;
  const FrameJobResult result = RenderFrameToFiles(scene, dir, 0, 17, job);
  auto label_fraction = [](const std::string& path) {
    return nlohmann::json::parse(std::ifstream(path))["markers"][0]["visible_fraction"].get<double>();
  };
  const ImageF index = ReadExrChannel(result.exr_path, "marker_index");
  int pixels = 0;
  for (size_t i = 0; i < index.size(); ++i) pixels += index.data()[i] == 0.0f;
  // Visible rectangle: x_cam from k z (the shadow edge, k = e / z0) to tx + h, y over 2 h.
  const double k = std::max(edge_m / z0, edge_m / z1);
  const double width_px = scene.camera.fx * (t.x() + half - k * t.z()) / t.z();
  const double height_px = scene.camera.fy * 2 * half / t.z();
  std::printf("EXR marker_index pixels %d, analytic visible rectangle %.1f px^2 (ratio %.4f); "
              "label visible_fraction %.4f, analytic %.4f\n",
              pixels, width_px * height_px, pixels / (width_px * height_px),
              label_fraction(result.label_path), truth);
  EXPECT_NEAR(pixels / (width_px * height_px), 1.0, /*area_tol=*/0.02);
  const nlohmann::json label = nlohmann::json::parse(std::ifstream(result.label_path));
  EXPECT_NEAR(label["markers"][0]["visible_fraction"].get<double>(), truth, /*fraction_tol=*/0.02);
  EXPECT_FALSE(label.contains("arm"));
  EXPECT_EQ(label["meshes"].size(), 1u);
  // Z on the box: its front face.
  EXPECT_NEAR(ReadExrChannel(result.exr_path, "Z")(10, 128), z0, 1e-6);
}

TEST(GltfRender, MarkerOnAMeshSurfaceWinsAndAMeshInFrontHidesIt) {
  // A wall quad at z = 1.2 and a ring stuck on it; then the ring 1e-7 m behind the wall
  // (within the coplanar tolerance: still seen), then 1e-5 m behind (hidden).
  for (const double behind_m : {0.0, 1e-7, -3e-7, 1e-5}) {
    SCOPED_TRACE(behind_m);
    Scene scene = CameraOnly(160, 120, 400);
    const double z = 1.2;
    scene.markers.push_back(Ring(Rigid3d::FromRvecTvec({M_PI, 0, 0}, {0.01, 0.02, z + behind_m})));
    scene.meshes.push_back(Quad({Eigen::Vector3d(-2, -2, z), {2, -2, z}, {2, 2, z}, {-2, 2, z}}, 0.3));
    const RenderedFrame frame = RenderFrame(scene, RenderOptionsFromScene(scene));
    const int marker_pixels = CountMarkerPixels(frame, 0);
    const double visible = VisibleFractions(scene)[0];
    if (behind_m <= 1e-6) {
      // The sheet, 2 h f / z pixels wide, fully seen (pixel-centre count, +-1 row / column).
      const double side_px = 2 * scene.markers[0].model->HalfExtent_m().x() * 400 / z;
      EXPECT_NEAR(marker_pixels, side_px * side_px, 2 * side_px + 1);
      EXPECT_NEAR(visible, 1.0, 1e-12);
    } else {
      EXPECT_EQ(marker_pixels, 0);
      EXPECT_NEAR(visible, 0.0, 1e-12);
    }
    // Off the marker the wall: depth z, radiance 0.3 (grey 0.3 has luminance 0.3).
    EXPECT_NEAR(frame.depth_m(5, 5), z, 1e-5);
    EXPECT_NEAR(frame.radiance(5, 5), 0.3, 1e-6);
  }
}

TEST(GltfRender, BackgroundPlaneInFrontOfAMeshHidesIt) {
  Scene scene = CameraOnly(64, 48, 100);
  scene.background.reflectance = 0.7;
  scene.background.cam_from_plane = Rigid3d::FromRvecTvec({M_PI, 0, 0}, {0, 0, 1.0});
  scene.meshes.push_back(Quad({Eigen::Vector3d(-2, -2, 1.5), {2, -2, 1.5}, {2, 2, 1.5}, {-2, 2, 1.5}}, 0.2));
  RenderedFrame frame = RenderFrame(scene, RenderOptionsFromScene(scene));
  EXPECT_NEAR(frame.radiance(30, 20), 0.7, 1e-6);
  EXPECT_NEAR(frame.depth_m(30, 20), 1.0, 1e-6);
  scene.background.cam_from_plane = Rigid3d::FromRvecTvec({M_PI, 0, 0}, {0, 0, 2.0});
  frame = RenderFrame(scene, RenderOptionsFromScene(scene));
  EXPECT_NEAR(frame.radiance(30, 20), 0.2, 1e-6);
  EXPECT_NEAR(frame.depth_m(30, 20), 1.5, 1e-6);
}

// --- glTF files written here: external buffer and PNG texture beside the .gltf. -----------

template <typename T>
void Append(std::string& bytes, const std::vector<T>& values) {
  bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

// A quad with corners (0,0,0), (w,0,0), (w,h,0), (0,h,0) in its node frame, uv (0,1) at
// the first corner and (1,0) at the third (glTF: v = 0 is the image's top row), a
// base-colour texture `texture.png` and factor `factor`.
nlohmann::json QuadGltf(double w, double h, const std::string& texture_uri, const std::string& buffer_uri,
                        const std::string& dir, double factor) {
  std::string bytes;
  Append(bytes, std::vector<float>{0, 0, 0, float(w), 0, 0, float(w), float(h), 0, 0, float(h), 0});
  Append(bytes, std::vector<float>{0, 1, 1, 1, 1, 0, 0, 0});
  Append(bytes, std::vector<uint16_t>{0, 1, 2, 0, 2, 3});
  std::ofstream(dir + "/" + buffer_uri, std::ios::binary) << bytes;
  nlohmann::json j;
  j["asset"] = {{"version", "2.0"}};
  j["buffers"] = {{{"byteLength", bytes.size()}, {"uri", buffer_uri}}};
  j["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                      {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 32}},
                      {{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 12}}};
  j["accessors"] = {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
                     {"min", {0, 0, 0}}, {"max", {w, h, 0}}},
                    {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
                    {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}};
  j["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}},
                                   {"indices", 2}, {"material", 0}}}}}};
  j["images"] = {{{"uri", texture_uri}}};
  j["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
  j["textures"] = {{{"source", 0}, {"sampler", 0}}};
  j["materials"] = {{{"pbrMetallicRoughness",
                      {{"baseColorFactor", {factor, factor, factor, 1.0}}, {"baseColorTexture", {{"index", 0}}}}}}};
  j["nodes"] = {{{"name", "panel"}, {"mesh", 0}}};
  j["scenes"] = {{{"nodes", {0}}}};
  j["scene"] = 0;
  return j;
}

std::string Write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

TEST(GltfRender, TexturedQuadShowsEachTexelWhereItProjects) {
  const std::string dir = testing::MakeTempDir("gltf_render");
  // A seeded 6 x 5 texture of random grey levels (a checker with random squares), RGB.
  constexpr int kTexW = 6, kTexH = 5;
  Rng rng(77);
  cv::Mat bgr(kTexH, kTexW, CV_8UC3);
  for (int y = 0; y < kTexH; ++y) {
    for (int x = 0; x < kTexW; ++x) {
      const int base = ((x + y) % 2) ? 200 : 40;
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(base + rng.Uniform(0, 40)), uint8_t(base + rng.Uniform(0, 40)),
                                          uint8_t(base + rng.Uniform(0, 40)));
    }
  }
  ASSERT_TRUE(cv::imwrite(dir + "/checker.png", bgr));
  const double w = 0.6, h = 0.5, factor = 0.8;
  Write(dir + "/quad.gltf", QuadGltf(w, h, "checker.png", "quad.bin", dir, factor).dump());
  // The quad in the world, the camera elsewhere in it, with distortion.
  const Rigid3d world_from_gltf = Rigid3d::FromRvecTvec({0.2, -0.3, 0.1}, {0.3, -0.2, 0.4});
  const Rigid3d world_from_cam = Rigid3d::FromRvecTvec({0.05, 0.1, -0.02}, {0.5, 0.0, -1.6});
  auto pose = [](const Rigid3d& p) {
    const Eigen::Vector3d r = p.Rvec(), t = p.translation;
    char buf[256];
    std::snprintf(buf, sizeof(buf), "{rvec_rad: [%.17g, %.17g, %.17g], translation_m: [%.17g, %.17g, %.17g]}", r.x(),
                  r.y(), r.z(), t.x(), t.y(), t.z());
    return std::string(buf);
  };
  const std::string scene_path = Write(
      dir + "/scene.yaml",
      "camera: {width: 320, height: 240, fx: 420, fy: 421, cx: 158.3, cy: 121.7, distortion: [-0.1, 0.02, 0, 0, 0]}\n"
      "render: {samples_per_pixel: 4}\n"
      "world_from_cam: " + pose(world_from_cam) + "\n"
      "gltf:\n  - {file: quad.gltf, world_from_gltf: " + pose(world_from_gltf) + "}\n"
      "markers: []\n");
  const Scene scene = LoadSceneFile(scene_path, "");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const RenderedFrame frame = RenderFrame(scene, RenderOptionsFromScene(scene));
  const Rigid3d cam_from_gltf = world_from_cam.Inverse() * world_from_gltf;
  int checked = 0;
  for (int ty = 0; ty < kTexH; ++ty) {
    for (int tx = 0; tx < kTexW; ++tx) {
      // Texel centre (u, v) -> node point: u runs along x, v = 1 - y / h (uv (0,1) at y = 0).
      const double u = (tx + 0.5) / kTexW, v = (ty + 0.5) / kTexH;
      const Eigen::Vector3d p_cam = cam_from_gltf * Eigen::Vector3d(u * w, (1 - v) * h, 0);
      const auto px = scene.camera.Project(p_cam);
      ASSERT_TRUE(px.has_value());
      const int x = static_cast<int>(std::lround(px->x())), y = static_cast<int>(std::lround(px->y()));
      ASSERT_TRUE(x >= 0 && y >= 0 && x < 320 && y < 240) << x << " " << y;
      const cv::Vec3b c = bgr.at<cv::Vec3b>(ty, tx);
      const double expected = factor * Luma(SrgbDecode(c[2]), SrgbDecode(c[1]), SrgbDecode(c[0]));
      EXPECT_NEAR(frame.radiance(x, y), expected, 1e-5) << tx << "," << ty;
      EXPECT_NEAR(frame.depth_m(x, y), p_cam.z(), 2e-3);  // pixel centre vs texel centre
      ++checked;
    }
  }
  EXPECT_EQ(checked, kTexW * kTexH);
  // Far off the quad: the backdrop (no background plane).
  EXPECT_EQ(frame.depth_m(0, 0), 0.0f);
}

TEST(GltfRender, SameBytesWithOneAndTwoThreadsAndUnderThePhysicalCamera) {
  Scene scene = CameraOnly(96, 80, 120);
  scene.markers.push_back(Ring(Rigid3d::FromRvecTvec({3.0, 0.1, 0.0}, {0.0, 0.0, 0.5})));
  scene.meshes.push_back(Box({-0.3, -0.3, 0.4}, {-0.01, 0.02, 0.45}, {0.5, 0.5, 0.5, 1}));
  scene.meshes.push_back(Quad({Eigen::Vector3d(-2, -2, 0.9), {2, -2, 0.9}, {2, 2, 0.9}, {-2, 2, 0.9}}, 0.35));
  RenderOptions options = RenderOptionsFromScene(scene);
  options.threads = 1;
  const RenderedFrame one = RenderFrame(scene, options);
  options.threads = 2;
  options.tile_size_px = 16;
  const RenderedFrame two = RenderFrame(scene, options);
  ASSERT_EQ(one.radiance.size(), two.radiance.size());
  EXPECT_EQ(std::memcmp(one.radiance.data(), two.radiance.data(), one.radiance.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(one.depth_m.data(), two.depth_m.data(), one.depth_m.size() * sizeof(float)), 0);
  // And the written files (PNG, EXR, label), byte for byte.
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  FrameJobOptions job;
  job.write_exr = true;
  job.threads = 1;
  const FrameJobResult file_one = RenderFrameToFiles(scene, testing::MakeTempDir("gltf_det1"), 0, 5, job);
  job.threads = 2;
  const FrameJobResult file_two = RenderFrameToFiles(scene, testing::MakeTempDir("gltf_det2"), 0, 5, job);
  EXPECT_EQ(bytes(file_one.image_path), bytes(file_two.image_path));
  EXPECT_EQ(bytes(file_one.exr_path), bytes(file_two.exr_path));
  EXPECT_EQ(bytes(file_one.label_path), bytes(file_two.label_path));
  EXPECT_GT(bytes(file_one.exr_path).size(), 1000u);

  // Light and motion: the box and the wall are lit as Lambertian surfaces; the wall pixel
  // far from the marker does not change when the marker moves during the exposure.
  Scene physical = scene;
  physical.physics.light = LightSettings();
  physical.physics.light->illuminance_lux = 1000;
  physical.physics.exposure_us = 1000;
  MotionSettings motion;
  motion.velocity_m_per_s = Eigen::Vector3d(0.5, 0, 0);
  motion.time_samples = 4;
  physical.physics.motion = motion;
  const CameraFrame lit = RenderCameraFrame(physical, RenderOptionsFromScene(physical));
  // Pixel (90, 75) sees the wall at z = 0.9 (the box spans x/z < -0.01/0.45 only).
  const Eigen::Vector3d ray((90 - scene.camera.cx) / 120, (75 - scene.camera.cy) / 120, 1.0);
  const Eigen::Vector3d point = ray * 0.9;
  const double expected = LambertianRadiance(
      0.35, SurfaceIlluminanceLux(*physical.physics.light, point, Eigen::Vector3d(0, 0, -1)));
  EXPECT_NEAR(lit.rendered.radiance(90, 75), expected, 1e-4 * expected);
  EXPECT_EQ(lit.rendered.marker_index(90, 75), -1);
  EXPECT_NEAR(lit.rendered.depth_m(90, 75), 0.9, 1e-5);
  // The box (pixel (5, 40): x/z = -0.36) is lit too, darker than white paper would be.
  EXPECT_GT(lit.rendered.radiance(5, 40), 0.0f);
  EXPECT_NEAR(lit.rendered.depth_m(5, 40), 0.4, 1e-5);

  // Every stage at once (thin-lens defocus, rolling shutter, PSF, sensor): the wall is still
  // the wall, and the box (darker, nearer) still hides it on the left.
  Scene everything = physical;
  OpticsSettings optics;
  optics.focus_distance_m = 0.9;
  optics.psf = PsfModel::kGaussian;
  optics.psf_sigma_px = 0.7;
  optics.pixel_pitch_um = 25.0 / 120 * 1000;  // fx = f / pitch
  everything.physics.optics = optics;
  everything.physics.sensor = SensorSettings();
  everything.physics.motion->rolling_shutter_line_us = 20;
  const CameraFrame all = RenderCameraFrame(everything, RenderOptionsFromScene(everything));
  ASSERT_FALSE(all.grey8.empty() && all.grey16.empty());
  EXPECT_NEAR(all.rendered.depth_m(90, 75), 0.9, 1e-5);
  EXPECT_NEAR(all.rendered.depth_m(5, 40), 0.4, 1e-5);
  EXPECT_EQ(all.rendered.marker_index(5, 40), -1);
  EXPECT_GT(all.irradiance_lux(5, 40), 0.0f);
  EXPECT_GT(all.electrons(90, 75), 0.0f);
}

// --- Scene files with an arm. ---------------------------------------------------------

// Standard DH, typed from the formula (not the library's code).
Eigen::Matrix4d Dh(double theta, double d, double a, double alpha) {
  Eigen::Matrix4d m;
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  m << ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0, sa, ca, d, 0, 0, 0, 1;
  return m;
}

Eigen::Matrix4d PoseFromYaml(const YAML::Node& n) {
  Eigen::Vector3d r(0, 0, 0), t(0, 0, 0);
  for (int i = 0; i < 3; ++i) {
    if (n["rvec_deg"]) r[i] = n["rvec_deg"][i].as<double>() * M_PI / 180;
    if (n["translation_m"]) t[i] = n["translation_m"][i].as<double>();
  }
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (r.norm() > 0) m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(r.norm(), r / r.norm()).toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return m;
}

Eigen::Matrix4d JsonPose(const nlohmann::json& j) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = j.at("rotation")[r][c].get<double>();
    m(r, 3) = j.at("translation_m")[r].get<double>();
  }
  return m;
}

// cam_from_marker of the arm file's frames at joints q (deg), computed from the YAML here.
Eigen::Matrix4d IndependentCamFromMarker(const std::string& arm_file, const std::vector<double>& q_deg) {
  const YAML::Node arm = YAML::LoadFile(arm_file);
  Eigen::Matrix4d base_from_flange = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    const YAML::Node j = arm["joints"][i];
    base_from_flange = base_from_flange * Dh(q_deg[i] * M_PI / 180, j["d_m"].as<double>(), j["a_m"].as<double>(),
                                             j["alpha_deg"].as<double>() * M_PI / 180);
  }
  return PoseFromYaml(arm["world_from_cam"]).inverse() * PoseFromYaml(arm["world_from_base"]) * base_from_flange *
         PoseFromYaml(arm["flange_from_marker"]);
}

class ArmSceneTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("gltf_arm"); }
  // A scene file in dir_ with the given arm section (and optional extra top-level text).
  std::string ArmScene(const std::string& arm_section, const std::string& extra = "",
                       const std::string& camera = "{width: 160, height: 120, fx: 110, fy: 110, cx: 79.5, cy: 59.5}") {
    const std::string path = dir_ + "/arm_scene_" + std::to_string(count_++) + ".yaml";
    Write(path, "camera: " + camera + "\nrender: {samples_per_pixel: 1}\narm:\n  file: " + ArmFile() + "\n" +
                    arm_section + "\nmarkers:\n  - {family: ring, id: 0, size_mm: 90}\n" + extra + "seed: 4\n");
    return path;
  }
  static std::string ArmFile() { return testing::SourcePath("configs/arms/ur5e.yaml"); }
  static std::string LabFile() { return testing::SourcePath("assets/lab/lab_scene.gltf"); }
  std::string dir_;
  int count_ = 0;
};

TEST_F(ArmSceneTest, LabelPosesAreTheFkChainAndTheActualOneCarriesTheNoise) {
  const std::vector<double> q_deg = {5, -80, 100, 155, -85, 20};
  const std::string path = ArmScene("  joints_deg: [5, -80, 100, 155, -85, 20]\n  marker: 0\n");
  const Scene scene = LoadSceneFile(path, "");
  ASSERT_TRUE(scene.arm.has_value());
  FrameLabelInfo info;
  info.image = "x.png";
  info.visible_fraction = VisibleFractions(scene);
  const nlohmann::json label = MakeFrameLabel(scene, info);
  ASSERT_TRUE(label.contains("arm"));
  EXPECT_EQ(label["arm"]["name"], "UR5e");
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(label["arm"]["joints_deg"][i].get<double>(), q_deg[i], 1e-9);
  const Eigen::Matrix4d expected = IndependentCamFromMarker(ArmFile(), q_deg);
  const Eigen::Matrix4d commanded = JsonPose(label["arm"]["commanded"]["cam_from_marker"]);
  std::printf("commanded cam_from_marker vs the FK chain computed here: max |difference| %.3g\n",
              (commanded - expected).cwiseAbs().maxCoeff());
  EXPECT_LT((commanded - expected).cwiseAbs().maxCoeff(), 1e-12);
  // The marker is drawn at the actual pose, and the validator's key holds the commanded one.
  const Eigen::Matrix4d actual = JsonPose(label["arm"]["actual"]["cam_from_marker"]);
  EXPECT_LT((JsonPose(label["markers"][0]["cam_from_marker"]) - actual).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((JsonPose(label["markers"][0]["arm_cam_from_marker"]) - commanded).cwiseAbs().maxCoeff(), 1e-15);
  const double dt = (actual.topRightCorner<3, 1>() - commanded.topRightCorner<3, 1>()).norm();
  EXPECT_GT(dt, 1e-7);
  EXPECT_LT(dt, 6 * 0.03e-3);

  // Over seeds: the per-axis spread of the marker position is the flange's 0.03 mm (the
  // 0.003 deg rotation error adds 0.003 deg x 10 mm = 5e-7 m, negligible), and the
  // rotation error's per-axis spread is 0.003 deg.
  constexpr int kSeeds = 150;
  double sum_t2 = 0, sum_r2 = 0;
  for (int s = 0; s < kSeeds; ++s) {
    const Scene seeded = LoadSceneFile(
        ArmScene("  joints_deg: [5, -80, 100, 155, -85, 20]\n  repeatability: {seed: " + std::to_string(1000 + s) + "}\n"),
        "");
    const Rigid3d& c = seeded.arm->cam_from_marker_commanded;
    const Rigid3d& a = seeded.arm->cam_from_marker_actual;
    sum_t2 += (a.translation - c.translation).squaredNorm();
    sum_r2 += std::pow(RotationAngleBetween(a.rotation, c.rotation), 2);
  }
  const double sigma_t_mm = std::sqrt(sum_t2 / (3 * kSeeds)) * 1e3;
  const double sigma_r_deg = std::sqrt(sum_r2 / (3 * kSeeds)) * 180 / M_PI;
  std::printf("repeatability over %d seeds: translation %.5f mm per axis (arm file 0.03), rotation %.6f deg "
              "per axis (arm file 0.003)\n", kSeeds, sigma_t_mm, sigma_r_deg);
  // 450 squared normals: the estimate's relative standard error is 1/sqrt(2 * 450) = 3.3 %.
  EXPECT_NEAR(sigma_t_mm, 0.03, 0.03 * 0.15);
  EXPECT_NEAR(sigma_r_deg, 0.003, 0.003 * 0.15);
  // Turning the noise off makes actual == commanded.
  const Scene exact = LoadSceneFile(
      ArmScene("  joints_deg: [5, -80, 100, 155, -85, 20]\n"
               "  repeatability: {translation_sigma_mm: 0, rotation_sigma_deg: 0}\n"), "");
  EXPECT_LT((exact.arm->cam_from_marker_actual.translation - exact.arm->cam_from_marker_commanded.translation).norm(),
            1e-15);
}

TEST_F(ArmSceneTest, TargetIsReachedByIk) {
  // A target 2.9 m in front of the camera, tilted: the commanded pose is the target.
  const Scene scene = LoadSceneFile(
      ArmScene("  target: {rvec_deg: [170, 10, 5], translation_m: [0.05, -0.03, 2.9]}\n"
               "  repeatability: {seed: 9}\n"), "");
  ASSERT_TRUE(scene.arm.has_value());
  const Rigid3d target = Rigid3d::FromRvecTvec(Eigen::Vector3d(170, 10, 5) * M_PI / 180, {0.05, -0.03, 2.9});
  EXPECT_LT((scene.arm->cam_from_marker_commanded.translation - target.translation).norm(), 1e-6);
  EXPECT_LT(RotationAngleBetween(scene.arm->cam_from_marker_commanded.rotation, target.rotation), 1e-6);
  // And the joints reproduce it through the independent chain.
  std::vector<double> q_deg;
  for (double q : scene.arm->joints_rad) q_deg.push_back(q * 180 / M_PI);
  const Eigen::Matrix4d fk = IndependentCamFromMarker(ArmFile(), q_deg);
  EXPECT_LT((fk.topRightCorner<3, 1>() - target.translation).norm(), 1e-6);
}

// Pixels where a mesh is the first surface (depth > 0, no marker).
std::vector<bool> MeshMask(const RenderedFrame& frame) {
  std::vector<bool> mask(frame.depth_m.size());
  for (size_t i = 0; i < mask.size(); ++i) mask[i] = frame.depth_m.data()[i] > 0 && frame.marker_index.data()[i] < 0;
  return mask;
}

TEST_F(ArmSceneTest, LinksMoveWithTheJointsAndOccludeTheMarker) {
  const std::string links = "  links: {file: " + LabFile() + "}\n";
  const std::string camera = "{width: 160, height: 120, fx: 300, fy: 300, cx: 79.5, cy: 59.5}";
  const Scene home = LoadSceneFile(ArmScene("  joints_deg: [0, -75, 105, 150, -90, 0]\n" + links, "", camera), "");
  const Scene turned = LoadSceneFile(ArmScene("  joints_deg: [25, -60, 80, 150, -90, 0]\n" + links, "", camera), "");
  ASSERT_EQ(home.meshes.size(), 1u);
  ASSERT_EQ(home.meshes[0]->meshes.size(), 7u);
  const RenderedFrame a = RenderFrame(home, RenderOptionsFromScene(home));
  const RenderedFrame b = RenderFrame(turned, RenderOptionsFromScene(turned));
  const auto mask_a = MeshMask(a), mask_b = MeshMask(b);
  int count_a = 0, count_b = 0, differ = 0;
  for (size_t i = 0; i < mask_a.size(); ++i) {
    count_a += mask_a[i];
    count_b += mask_b[i];
    differ += mask_a[i] != mask_b[i];
  }
  EXPECT_GT(count_a, 400);
  EXPECT_GT(count_b, 400);
  EXPECT_GT(differ, count_a / 4);
  // The elbow (DH frame 3's origin, computed here) is drawn where it projects, at each pose.
  for (const auto& [scene, frame, q] :
       {std::tuple<const Scene*, const RenderedFrame*, std::vector<double>>{&home, &a, {0, -75, 105, 150, -90, 0}},
        {&turned, &b, {25, -60, 80, 150, -90, 0}}}) {
    const YAML::Node arm = YAML::LoadFile(ArmFile());
    Eigen::Matrix4d m = PoseFromYaml(arm["world_from_cam"]).inverse() * PoseFromYaml(arm["world_from_base"]);
    for (int i = 0; i < 2; ++i) {
      const YAML::Node j = arm["joints"][i];
      m = m * Dh(q[i] * M_PI / 180, j["d_m"].as<double>(), j["a_m"].as<double>(), j["alpha_deg"].as<double>() * M_PI / 180);
    }
    const auto px = scene->camera.Project(Eigen::Vector3d(m.topRightCorner<3, 1>()));
    ASSERT_TRUE(px.has_value());
    const int x = static_cast<int>(std::lround(px->x())), y = static_cast<int>(std::lround(px->y()));
    ASSERT_TRUE(x >= 0 && y >= 0 && x < 160 && y < 120);
    EXPECT_TRUE(MeshMask(*frame)[static_cast<size_t>(y) * 160 + x]) << x << "," << y;
  }
  // A second marker (camera-relative) 0.4 m behind the middle of link 3's bar at home: the
  // bar hides part of it in the label's visible_fraction at home, and not once the arm has
  // turned away.
  const YAML::Node arm = YAML::LoadFile(ArmFile());
  Eigen::Matrix4d m = PoseFromYaml(arm["world_from_cam"]).inverse() * PoseFromYaml(arm["world_from_base"]);
  Eigen::Vector3d frame_origin[4];
  frame_origin[0] = m.topRightCorner<3, 1>();
  const std::vector<double> q_home = {0, -75, 105, 150, -90, 0};
  for (int i = 0; i < 3; ++i) {
    const YAML::Node j = arm["joints"][i];
    m = m * Dh(q_home[i] * M_PI / 180, j["d_m"].as<double>(), j["a_m"].as<double>(), j["alpha_deg"].as<double>() * M_PI / 180);
    frame_origin[i + 1] = m.topRightCorner<3, 1>();
  }
  const Eigen::Vector3d bar_mid = 0.5 * (frame_origin[2] + frame_origin[3]);
  const Eigen::Vector3d behind = bar_mid * (bar_mid.z() + 0.4) / bar_mid.z();
  char second[256];
  std::snprintf(second, sizeof(second),
                "  - {family: ring, id: 1, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], "
                "translation_m: [%.9f, %.9f, %.9f]}}\n",
                behind.x(), behind.y(), behind.z());
  const Scene home2 = LoadSceneFile(ArmScene("  joints_deg: [0, -75, 105, 150, -90, 0]\n" + links, second, camera), "");
  const Scene turned2 = LoadSceneFile(ArmScene("  joints_deg: [25, -60, 80, 150, -90, 0]\n" + links, second, camera), "");
  Scene bare = home2;
  bare.meshes.clear();
  const double hidden_home = VisibleFractions(home2)[1], hidden_turned = VisibleFractions(turned2)[1];
  std::printf("link pixels: %d at home, %d turned, %d differ; marker behind link 3: visible_fraction %.3f at "
              "home, %.3f turned, %.3f without links\n",
              count_a, count_b, differ, hidden_home, hidden_turned, VisibleFractions(bare)[1]);
  EXPECT_NEAR(VisibleFractions(home)[0], 1.0, 1e-12);  // the carried marker is in front
  EXPECT_NEAR(VisibleFractions(bare)[1], 1.0, 1e-12);
  EXPECT_LT(hidden_home, 0.9);
  EXPECT_GT(hidden_turned, hidden_home + 0.1);
}

TEST_F(ArmSceneTest, BadInputNamesTheFileAndKey) {
  struct Case {
    std::string arm_section, extra, key, what;
  };
  const std::vector<Case> cases = {
      {"  joints_deg: [0, -75, 400, 150, -90, 0]\n", "", "arm.joints_deg[2]", "outside the limits"},
      {"  joints_deg: [0, -75, 105]\n", "", "arm.joints_deg", ""},
      {"  target: {translation_m: [0, 0, 9.0]}\n", "", "arm.target", "unreachable"},
      {"  target: {translation_m: [0, 0, 3]}\n  joints_deg: [0, 0, 0, 0, 0, 0]\n", "", "arm.target", "not both"},
      {"  marker: 3\n", "", "arm.marker", "1 marker"},
      {"  jionts_deg: [0, 0, 0, 0, 0, 0]\n", "", "arm", "jionts_deg"},
      {"  links: {file: absent.gltf}\n", "", "arm.links.file", "glTF file not found"},
      {"  links: {file: " + LabFile() + ", nodes: {3: elbow}}\n", "", "arm.links.file", "no node named 'elbow'"},
      {"  links: {file: " + LabFile() + ", nodes: {9: link3}}\n", "", "arm.links.nodes.9", "link index"},
      {"", "gltf:\n  - {file: missing.gltf}\n", "gltf[0].file", "glTF file not found"},
      {"", "gltf:\n  - {file: " + LabFile() + ", nodes: [floor, sofa]}\n", "gltf[0].file", "no node named 'sofa'"},
      {"", "gltf:\n  - {file: " + LabFile() + ", scale: 2}\n", "gltf[0]", "scale"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.arm_section + c.extra);
    const std::string path = ArmScene(c.arm_section, c.extra);
    const std::string error = ErrorOf([&] { LoadSceneFile(path, ""); });
    EXPECT_THAT(error, HasSubstr(path + ":" + c.key));
    EXPECT_THAT(error, HasSubstr(c.what));
  }
  // A carried marker with its own pose is ambiguous.
  const std::string posed = dir_ + "/posed.yaml";
  Write(posed, "camera: {width: 64, height: 48, fx: 50, fy: 50, cx: 31.5, cy: 23.5}\narm: {file: " + ArmFile() +
                   "}\nmarkers:\n  - {family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_rad: [3.14, 0, 0], "
                   "translation_m: [0, 0, 2]}}\n");
  EXPECT_THAT(ErrorOf([&] { LoadSceneFile(posed, ""); }), HasSubstr(posed + ":markers[0].cam_from_marker"));
  // A texture missing beside a glTF file.
  const std::string dir = testing::MakeTempDir("gltf_arm_tex");
  Write(dir + "/quad.gltf", QuadGltf(1, 1, "gone.png", "quad.bin", dir, 1.0).dump());
  const std::string scene = Write(dir + "/s.yaml", "camera: {width: 64, height: 48, fx: 50, fy: 50, cx: 31.5, cy: 23.5}\n"
                                                   "gltf: [{file: quad.gltf}]\nmarkers: []\n");
  const std::string error = ErrorOf([&] { LoadSceneFile(scene, ""); });
  EXPECT_THAT(error, HasSubstr(scene + ":gltf[0].file"));
  EXPECT_THAT(error, HasSubstr(dir + "/quad.gltf:materials[0].baseColorTexture"));
  EXPECT_THAT(error, HasSubstr("'gone.png' is missing"));
}

}  // namespace
}  // namespace ringsim

namespace ringsim {
namespace {

// The bundled lab scene: the arm section's joints, the room and the links, and a closed room
// (every pixel-centre ray meets a surface), rendered at 1/8 of its resolution.
TEST(GltfLabScene, LoadsWithTheArmAndRendersAClosedRoom) {
  const std::string path = testing::SourcePath("configs/scenes/lab.yaml");
  Scene scene = LoadSceneFile(path, "");
  ASSERT_TRUE(scene.arm.has_value());
  const YAML::Node yaml = YAML::LoadFile(path);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(scene.arm->joints_rad[i] * 180 / M_PI, yaml["arm"]["joints_deg"][i].as<double>(), 1e-9);
  }
  ASSERT_EQ(scene.meshes.size(), 2u);  // the room, the links
  EXPECT_EQ(scene.meshes[1]->meshes.size(), 7u);
  const int m = scene.arm->marker_index;
  EXPECT_LT((scene.markers[m].cam_from_marker.translation - scene.arm->cam_from_marker_actual.translation).norm(), 1e-15);
  EXPECT_NEAR(VisibleFractions(scene)[m], 1.0, 1e-12);

  scene.camera.width /= 8;
  scene.camera.height /= 8;
  scene.camera.fx /= 8;
  scene.camera.fy /= 8;
  scene.camera.cx = (scene.camera.cx + 0.5) / 8 - 0.5;
  scene.camera.cy = (scene.camera.cy + 0.5) / 8 - 0.5;
  RenderOptions options = RenderOptionsFromScene(scene);
  options.samples_per_pixel = 1;
  options.edge_samples_per_pixel = 0;
  const CameraFrame frame = RenderCameraFrame(scene, options);
  int empty = 0;
  for (size_t i = 0; i < frame.rendered.depth_m.size(); ++i) empty += !(frame.rendered.depth_m.data()[i] > 0);
  EXPECT_EQ(empty, 0);
  const auto centre = scene.camera.Project(scene.markers[m].cam_from_marker.translation);
  ASSERT_TRUE(centre.has_value());
  EXPECT_EQ(frame.rendered.marker_index(static_cast<int>(std::lround(centre->x())),
                                        static_cast<int>(std::lround(centre->y()))),
            m);
}

}  // namespace
}  // namespace ringsim
