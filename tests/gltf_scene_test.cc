// glTF loading: a tiny file written here (base64 buffer, embedded PNG texture) comes back as
// world-space triangles with the node transforms applied; bad files give errors that name
// them; the project's lab scene loads and its arm links sit where the kinematics put them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/input_budget.h"
#include "scene/arm.h"
#include "scene/gltf_scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8) | uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += kAlphabet[(v >> (6 * k)) & 63];
  }
  if (i + 1 == bytes.size()) {
    const uint32_t v = uint8_t(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

template <typename T>
void Append(std::string& bytes, const std::vector<T>& values) {
  bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

// A unit quad in its node's xy plane (4 vertices, 2 triangles, UVs), under a parent node.
const std::vector<float> kPositions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
const std::vector<float> kUv = {0, 1, 1, 1, 1, 0, 0, 0};
const std::vector<uint16_t> kIndices = {0, 1, 2, 0, 2, 3};

// A 2x2 texture: top-left red, top-right green, bottom-left blue, bottom-right white.
std::string TexturePng() {
  cv::Mat bgr(2, 2, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  bgr.at<cv::Vec3b>(0, 1) = {0, 255, 0};
  bgr.at<cv::Vec3b>(1, 0) = {255, 0, 0};
  bgr.at<cv::Vec3b>(1, 1) = {255, 255, 255};
  std::vector<uint8_t> png;
  cv::imencode(".png", bgr, png);
  return std::string(png.begin(), png.end());
}

nlohmann::json TinyGltf(const std::string& image_uri) {
  std::string bytes;
  Append(bytes, kPositions);  // 48 bytes
  Append(bytes, kUv);         // 32 bytes
  Append(bytes, kIndices);    // 12 bytes
  nlohmann::json j;
  j["asset"] = {{"version", "2.0"}, {"generator", "ringsim gltf_scene_test"}};
  j["buffers"] = {{{"byteLength", bytes.size()},
                   {"uri", "data:application/octet-stream;base64," + Base64(bytes)}}};
  j["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                      {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 32}},
                      {{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 12}}};
  j["accessors"] = {
      {{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
       {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
      {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
      {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}};
  j["meshes"] = {{{"name", "quad"},
                  {"primitives",
                   {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}},
                     {"indices", 2},
                     {"material", 0}}}}}};
  j["images"] = {{{"uri", image_uri}}};
  j["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
  j["textures"] = {{{"source", 0}, {"sampler", 0}}};
  j["materials"] = {{{"name", "tinted"},
                     {"pbrMetallicRoughness",
                      {{"baseColorFactor", {0.5, 1.0, 1.0, 1.0}}, {"baseColorTexture", {{"index", 0}}}}}}};
  // parent: translate (1, 2, 3), turn 90 deg about z; child: scale 2, translate (0, 0, 0.5).
  const double s = std::sqrt(0.5);
  j["nodes"] = {{{"name", "parent"}, {"translation", {1, 2, 3}}, {"rotation", {0, 0, s, s}},
                 {"children", {1}}},
                {{"name", "panel"}, {"mesh", 0}, {"translation", {0, 0, 0.5}}, {"scale", {2, 2, 2}}},
                {{"name", "spare"}, {"mesh", 0}, {"translation", {10, 0, 0}}}};
  j["scenes"] = {{{"nodes", {0}}}};
  j["scene"] = 0;
  return j;
}

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

using testing::ErrorOf;

std::string EmbeddedPngUri() { return "data:image/png;base64," + Base64(TexturePng()); }

TEST(GltfScene, LoadsTrianglesWithNodeTransformsUvAndTexture) {
  const std::string dir = testing::MakeTempDir("gltf");
  const std::string path = Write(dir, "tiny.gltf", TinyGltf(EmbeddedPngUri()).dump());
  const GltfScene scene = LoadGltfScene(path);
  ASSERT_EQ(scene.meshes.size(), 1u);  // "spare" is not in the scene
  const GltfMesh& mesh = scene.meshes[0];
  EXPECT_EQ(mesh.node_name, "panel");
  ASSERT_EQ(mesh.vertices_world.size(), 4u);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  ASSERT_EQ(mesh.uv.size(), 4u);
  // By hand: child p -> (2 x, 2 y, 2 z + 0.5); parent: RotZ(90) (x, y, z) = (-y, x, z), + (1, 2, 3).
  for (int v = 0; v < 4; ++v) {
    const double x = 2 * kPositions[3 * v], y = 2 * kPositions[3 * v + 1],
                 z = 2 * kPositions[3 * v + 2] + 0.5;
    const Eigen::Vector3d expected(-y + 1, x + 2, z + 3);
    EXPECT_LT((mesh.vertices_world[v] - expected).norm(), 1e-6) << v;
    EXPECT_NEAR(mesh.uv[v].x(), kUv[2 * v], 1e-7);
    EXPECT_NEAR(mesh.uv[v].y(), kUv[2 * v + 1], 1e-7);
  }
  EXPECT_EQ(mesh.triangles[1], (std::array<uint32_t, 3>{0, 2, 3}));
  // The node frame keeps the rigid part (scale 2 lives in the vertices).
  EXPECT_LT((mesh.world_from_node.translation - Eigen::Vector3d(1, 2, 3.5)).norm(), 1e-12);

  ASSERT_EQ(scene.materials.size(), 1u);
  const GltfMaterial& material = scene.materials[0];
  EXPECT_EQ(material.base_color_factor, Eigen::Vector4d(0.5, 1, 1, 1));
  ASSERT_EQ(material.base_color_texture, 0);
  const GltfTexture& texture = scene.textures[0];
  ASSERT_EQ(texture.width, 2);
  ASSERT_EQ(texture.height, 2);
  // uv origin top-left: (0.25, 0.25) is the red texel, (0.75, 0.75) the white one.
  EXPECT_LT((material.BaseColor(scene.textures, {0.25, 0.25}) - Eigen::Vector4d(0.5, 0, 0, 1)).norm(), 1e-9);
  EXPECT_LT((material.BaseColor(scene.textures, {0.75, 0.25}) - Eigen::Vector4d(0, 1, 0, 1)).norm(), 1e-9);
  EXPECT_LT((material.BaseColor(scene.textures, {0.25, 0.75}) - Eigen::Vector4d(0, 0, 1, 1)).norm(), 1e-9);
  EXPECT_LT((material.BaseColor(scene.textures, {0.75, 0.75}) - Eigen::Vector4d(0.5, 1, 1, 1)).norm(), 1e-9);
  // Clamp-to-edge sampler.
  EXPECT_LT((texture.SampleLinear({-3.0, 7.0}) - texture.SampleLinear({0.0, 0.99})).norm(), 1e-12);
}

TEST(GltfScene, SelectsNodesByNameAndRejectsUnknownNames) {
  const std::string dir = testing::MakeTempDir("gltf");
  const std::string path = Write(dir, "tiny.gltf", TinyGltf(EmbeddedPngUri()).dump());
  GltfLoadOptions options;
  options.node_names = {"spare"};
  options.world_from_gltf = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 1));
  const GltfScene spare = LoadGltfScene(path, options);
  ASSERT_EQ(spare.meshes.size(), 1u);
  EXPECT_EQ(spare.FindMesh("spare"), 0);
  EXPECT_EQ(spare.FindMesh("panel"), -1);
  EXPECT_LT((spare.meshes[0].vertices_world[2] - Eigen::Vector3d(11, 1, 1)).norm(), 1e-6);

  options.node_names = {"panel", "door"};
  const std::string error = ErrorOf([&] { LoadGltfScene(path, options); });
  EXPECT_THAT(error, HasSubstr(path));
  EXPECT_THAT(error, HasSubstr("no node named 'door'"));
}

TEST(GltfScene, BadFilesGiveErrorsNamingThem) {
  const std::string dir = testing::MakeTempDir("gltf");
  EXPECT_THAT(ErrorOf([&] { LoadGltfScene(dir + "/absent.gltf"); }),
              HasSubstr(dir + "/absent.gltf: glTF file not found"));

  const std::string broken = Write(dir, "broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  EXPECT_THAT(ErrorOf([&] { LoadGltfScene(broken); }), HasSubstr(broken + ": malformed"));

  const std::string no_texture = Write(dir, "no_texture.gltf", TinyGltf("missing.png").dump());
  const std::string error = ErrorOf([&] { LoadGltfScene(no_texture); });
  EXPECT_THAT(error, HasSubstr(no_texture + ":materials[0].baseColorTexture"));
  EXPECT_THAT(error, HasSubstr("'missing.png' is missing or unreadable"));

  nlohmann::json truncated = TinyGltf(EmbeddedPngUri());
  truncated["bufferViews"][0]["byteLength"] = 400;
  truncated["accessors"][0]["count"] = 40;
  const std::string short_buffer = Write(dir, "short.gltf", truncated.dump());
  EXPECT_THAT(ErrorOf([&] { LoadGltfScene(short_buffer); }), HasSubstr(short_buffer));

  nlohmann::json no_buffer = TinyGltf(EmbeddedPngUri());
  no_buffer["buffers"][0]["uri"] = "missing.bin";
  const std::string missing_bin = Write(dir, "no_buffer.gltf", no_buffer.dump());
  const std::string bin_error = ErrorOf([&] { LoadGltfScene(missing_bin); });
  EXPECT_THAT(bin_error, HasSubstr(missing_bin + ": malformed or unreadable glTF"));
  EXPECT_THAT(bin_error, HasSubstr("missing.bin"));

  nlohmann::json lines = TinyGltf(EmbeddedPngUri());
  lines["meshes"][0]["primitives"][0]["mode"] = 1;
  const std::string line_mode = Write(dir, "lines.gltf", lines.dump());
  EXPECT_THAT(ErrorOf([&] { LoadGltfScene(line_mode); }),
              HasSubstr(line_mode + ":meshes[0].primitives[0].mode: only triangles"));
}

TEST(GltfScene, TransformMeshMovesRigidly) {
  const std::string dir = testing::MakeTempDir("gltf");
  const GltfScene scene = LoadGltfScene(Write(dir, "tiny.gltf", TinyGltf(EmbeddedPngUri()).dump()));
  const GltfMesh& mesh = scene.meshes[0];
  const Rigid3d target = Rigid3d::FromRvecTvec({0.3, -0.2, 1.0}, {5, 6, 7});
  const GltfMesh moved = TransformMesh(mesh, target);
  for (size_t v = 0; v < mesh.vertices_world.size(); ++v) {
    const Eigen::Vector3d in_node = mesh.world_from_node.Inverse() * mesh.vertices_world[v];
    EXPECT_LT((moved.vertices_world[v] - target * in_node).norm(), 1e-9);
  }
  // Distances between vertices are kept.
  EXPECT_NEAR((moved.vertices_world[0] - moved.vertices_world[2]).norm(),
              (mesh.vertices_world[0] - mesh.vertices_world[2]).norm(), 1e-9);
}

TEST(GltfScene, LabSceneLoadsAndItsArmLinksFollowTheKinematics) {
  const std::string path = testing::SourcePath("assets/lab/lab_scene.gltf");
  GltfLoadOptions options;  // the file is y up (glTF); the lab world is z up
  options.world_from_gltf = Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero());
  const GltfScene scene = LoadGltfScene(path, options);
  for (const char* name : {"floor", "walls", "table", "camera_stand", "link0", "link1", "link2",
                           "link3", "link4", "link5", "link6"}) {
    const int m = scene.FindMesh(name);
    ASSERT_GE(m, 0) << name;
    EXPECT_FALSE(scene.meshes[m].triangles.empty()) << name;
  }
  const int floor = scene.FindMesh("floor");
  ASSERT_GE(scene.meshes[floor].material, 0);
  const GltfMaterial& floor_material = scene.materials[scene.meshes[floor].material];
  ASSERT_GE(floor_material.base_color_texture, 0);
  EXPECT_GT(scene.textures[floor_material.base_color_texture].width, 0);
  EXPECT_EQ(scene.meshes[floor].uv.size(), scene.meshes[floor].vertices_world.size());

  // The generator placed link i at world_from_base * base_from_link_i(home), computed by its
  // own DH code; ours must agree.
  const ArmModel arm = LoadArmFile(testing::SourcePath("configs/arms/ur5e.yaml"));
  const auto links = BaseFromLinks(arm.chain, arm.home_joints_rad);
  for (int i = 0; i <= 6; ++i) {
    const GltfMesh& link = scene.meshes[scene.FindMesh("link" + std::to_string(i))];
    const Rigid3d expected = arm.world_from_base * links[i];
    EXPECT_LT((link.world_from_node.translation - expected.translation).norm(), 1e-6) << i;
    EXPECT_LT(RotationAngleBetween(link.world_from_node.rotation, expected.rotation), 1e-6) << i;
  }
  // At home the marker is the part of the arm nearest the camera (all of it faces -x).
  const double marker_x = (arm.world_from_base * BaseFromFlange(arm.chain, arm.home_joints_rad) *
                           arm.flange_from_marker).translation.x();
  for (int i = 0; i <= 6; ++i) {
    for (const Eigen::Vector3d& v : scene.meshes[scene.FindMesh("link" + std::to_string(i))].vertices_world) {
      EXPECT_GT(v.x(), marker_x) << i;
    }
  }
  // Re-posing the links for other joints puts link 6 at the flange.
  JointVector q;
  q << 0.3, -1.2, 1.5, 2.0, -1.4, 0.5;
  const auto posed = PoseArmLinks(arm, scene, q, arm.world_from_base);
  ASSERT_EQ(posed.size(), 7u);
  EXPECT_LT((posed[6].world_from_node.translation -
             (arm.world_from_base * BaseFromFlange(arm.chain, q)).translation).norm(), 1e-9);
  // The camera's optical axis passes the marker at home: no wall or table in between
  // (every vertex of the table lies below the line of sight).
  const Eigen::Vector3d cam = arm.world_from_cam.translation;
  for (const Eigen::Vector3d& v : scene.meshes[scene.FindMesh("table")].vertices_world) {
    EXPECT_LT(v.z(), cam.z());
  }
}

// A count whose product with the element size wraps size_t passed the
// bounds check and overflowed the heap (SIGSEGV); 2^62 gave "internal error". Every count
// that does not fit its buffer must be refused with a one-line error, for each accessor kind.
TEST(GltfScene, AccessorCountsThatWrapSizeArithmeticAreRefused) {
  const std::string dir = testing::MakeTempDir("gltf");
  const uint64_t kWrapping[] = {6148914691236517206ull, uint64_t{1} << 62, ~uint64_t{0},
                                (~uint64_t{0}) / 12 + 2, (~uint64_t{0}) / 2 + 1};
  for (const uint64_t count : kWrapping) {
    for (int accessor = 0; accessor < 3; ++accessor) {  // POSITION, TEXCOORD_0, indices
      nlohmann::json j = TinyGltf(EmbeddedPngUri());
      j["accessors"][accessor]["count"] = count;
      const std::string path = Write(dir, "wrap.gltf", j.dump());
      const std::string error = ErrorOf([&] { LoadGltfScene(path); });
      EXPECT_THAT(error, HasSubstr(path)) << count << " " << accessor;
      EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    }
    // A byteStride and a byteOffset near the top of size_t too.
    nlohmann::json j = TinyGltf(EmbeddedPngUri());
    j["accessors"][0]["byteOffset"] = count;
    const std::string path = Write(dir, "offset.gltf", j.dump());
    EXPECT_THAT(ErrorOf([&] { LoadGltfScene(path); }), HasSubstr(path)) << count;
  }
}

// Buffer and image uris may not leave the glTF file's folder unless the
// scene allows it; a link inside the folder that points out is refused as well.
TEST(GltfScene, UrisOutsideTheFileFolderAreRefusedUnlessAllowed) {
  const std::string root = testing::MakeTempDir("gltf_outside");
  const std::string dir = root + "/model";
  std::filesystem::create_directories(dir);
  std::string bytes;
  Append(bytes, kPositions);
  Append(bytes, kUv);
  Append(bytes, kIndices);
  Write(root, "secret.bin", bytes);   // beside the folder, not in it
  Write(dir, "inside.bin", bytes);
  std::filesystem::create_symlink(root + "/secret.bin", dir + "/link.bin");
  const auto with_buffer = [&](const std::string& name, const std::string& uri) {
    nlohmann::json j = TinyGltf(EmbeddedPngUri());
    j["buffers"][0]["uri"] = uri;
    return Write(dir, name, j.dump());
  };
  EXPECT_EQ(LoadGltfScene(with_buffer("inside.gltf", "inside.bin")).meshes.size(), 1u);
  for (const std::string uri : {"../secret.bin", "link.bin", "./../model/../secret.bin"}) {
    const std::string path = with_buffer("outside.gltf", uri);
    const std::string error = ErrorOf([&] { LoadGltfScene(path); });
    EXPECT_THAT(error, HasSubstr("outside the glTF file's folder")) << uri;
    EXPECT_THAT(error, HasSubstr("allow_outside_folder")) << uri;
  }
  GltfLoadOptions allow;
  allow.allow_outside_folder = true;
  EXPECT_EQ(LoadGltfScene(with_buffer("outside.gltf", "../secret.bin"), allow).meshes.size(), 1u);

  // An image uri is held to the same rule.
  Write(root, "texture.png", TexturePng());
  const std::string image_out = Write(dir, "image_out.gltf", TinyGltf("../texture.png").dump());
  EXPECT_THAT(ErrorOf([&] { LoadGltfScene(image_out); }), HasSubstr("outside the glTF file's folder"));
  EXPECT_EQ(LoadGltfScene(image_out, allow).textures.at(0).width, 2);
}

// A texture whose header claims a huge size is refused before decoding.
TEST(GltfScene, TextureHeaderAboveTheLimitIsRefusedBeforeDecoding) {
  const std::string dir = testing::MakeTempDir("gltf");
  std::string png = TexturePng();
  // IHDR width and height (big-endian at bytes 16 and 20): 100000 x 100000.
  for (int offset : {16, 20}) {
    png[offset] = 0;
    png[offset + 1] = 0x01;
    png[offset + 2] = static_cast<char>(0x86);
    png[offset + 3] = static_cast<char>(0xA0);
  }
  const std::string path = Write(dir, "huge.gltf", TinyGltf("data:image/png;base64," + Base64(png)).dump());
  EXPECT_THAT(ErrorOf([&] { LoadGltfScene(path); }), HasSubstr("100000x100000 pixels, above the limit"));
}

// A node listed twice as a child instances its subtree twice: 2^depth meshes from a 1 KB
// file. Counted after instancing, so a small DAG loads with every instance and a deep one
// (2^40, which took 6 GB) or one root listed 200,000 times (37 s) is refused at once.
TEST(GltfScene, InstancesAreCountedAfterInstancingAndBudgeted) {
  const std::string dir = testing::MakeTempDir("gltf_dag");
  const auto dag = [&](int depth) {
    nlohmann::json j = TinyGltf(EmbeddedPngUri());
    j["nodes"] = nlohmann::json::array();
    for (int k = 0; k < depth; ++k) j["nodes"].push_back({{"children", {k + 1, k + 1}}});
    j["nodes"].push_back({{"mesh", 0}});
    return j;
  };
  for (int depth : {0, 1, 4, 8}) {
    const std::string path = Write(dir, "dag.gltf", dag(depth).dump());
    EXPECT_EQ(LoadGltfScene(path).meshes.size(), size_t{1} << depth) << depth;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::string deep = Write(dir, "deep.gltf", dag(40).dump());
  EXPECT_THAT(ErrorOf([&] { LoadGltfScene(deep); }), HasSubstr("node instances"));
  nlohmann::json many = TinyGltf(EmbeddedPngUri());
  many["scenes"][0]["nodes"] = std::vector<int>(200000, 2);
  const std::string roots = Write(dir, "roots.gltf", many.dump());
  EXPECT_THAT(ErrorOf([&] { LoadGltfScene(roots); }), HasSubstr("node instances"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), /*max_s=*/20.0);
}

// tinygltf parses `extras` recursively: 20,000 levels (40 KB) overflowed the stack. The
// JSON's nesting is checked before tinygltf sees it.
TEST(GltfScene, DeeplyNestedJsonIsRefusedBeforeTinygltfParsesIt) {
  const std::string dir = testing::MakeTempDir("gltf_deep");
  for (const int depth : {10, 20000}) {
    nlohmann::json j = TinyGltf(EmbeddedPngUri());
    std::string text = j.dump();
    text.insert(1, "\"extras\": " + std::string(depth, '[') + std::string(depth, ']') + ", ");
    const std::string path = Write(dir, "deep.gltf", text);
    if (depth <= kMaxInputDepth - 2) {
      EXPECT_EQ(LoadGltfScene(path).meshes.size(), 1u);
    } else {
      EXPECT_THAT(ErrorOf([&] { LoadGltfScene(path); }), HasSubstr("nested deeper than"));
    }
  }
}

// One image file listed as several images is decoded once for each: the texture pixels are
// summed over the file's images (a 16384^2 PNG listed four times took 7.2 GB).
TEST(GltfScene, TexturePixelsAreBudgetedOverAllImages) {
  const std::string dir = testing::MakeTempDir("gltf_textures");
  std::vector<uint8_t> png;
  cv::imencode(".png", cv::Mat(6000, 6000, CV_8UC1, cv::Scalar(128)), png);
  Write(dir, "big.png", std::string(png.begin(), png.end()));
  nlohmann::json j = TinyGltf("big.png");
  EXPECT_EQ(LoadGltfScene(Write(dir, "one.gltf", j.dump())).textures.at(0).width, 6000);
  j["images"].push_back({{"uri", "big.png"}});  // 2 x 36 Mpx > 2^26 px
  EXPECT_THAT(ErrorOf([&] { LoadGltfScene(Write(dir, "two.gltf", j.dump())); }),
              HasSubstr("the images of the file together exceed"));
}

}  // namespace
}  // namespace ringsim
