// glTF 2.0 scenes (Khronos glTF 2.0 specification) as world-space triangle lists for the
// renderer: positions with node transforms applied, per-vertex UV (TEXCOORD_0), and the
// material's base colour (factor times texture, the metallic-roughness model's
// baseColorFactor / baseColorTexture; the rest of the material is ignored).
//
// Units: glTF metres. Frames: the glTF file's own frame ("gltf", y up by the specification)
// is placed in the world by `world_from_gltf`. The loader reads .gltf (with external or
// base64 data: URIs) and .glb through tinygltf; it is the only file that includes it.
//
// For the renderer: every GltfMesh is an independent triangle soup in the world frame
// (Embree: one rtcNewGeometry(RTC_GEOMETRY_TYPE_TRIANGLE) per mesh, vertices_world as the
// vertex buffer, triangles as the index buffer), and base colour at a hit is
//   material.base_color_factor * texture(uv interpolated with the hit's barycentrics).
// A mesh can be re-posed (the arm's links move with its joints) by TransformMesh, since
// the node's own frame is kept as world_from_node.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/image_header.h"
#include "core/rigid3d.h"

namespace ringsim {

// An 8-bit RGBA texture, rows top to bottom as stored in the image file (glTF's UV origin
// is the top-left corner: texel row = v * height).
struct GltfTexture {
  std::string name;    // the image's name or URI, for messages
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4, sRGB-encoded as in the file
  enum class Wrap { kRepeat, kClamp, kMirror };
  Wrap wrap_s = Wrap::kRepeat;
  Wrap wrap_t = Wrap::kRepeat;

  // Nearest-texel lookup, sRGB decoded to linear [0, 1] RGBA (alpha stays linear).
  Eigen::Vector4d SampleLinear(const Eigen::Vector2d& uv) const;
};

struct GltfMaterial {
  std::string name;
  Eigen::Vector4d base_color_factor = Eigen::Vector4d::Ones();  // linear RGBA
  int base_color_texture = -1;  // index into GltfScene::textures, -1: none
  bool double_sided = false;

  // Linear base colour at uv: factor * texture.
  Eigen::Vector4d BaseColor(const std::vector<GltfTexture>& textures,
                            const Eigen::Vector2d& uv) const;
};

struct GltfMesh {
  std::string node_name;  // the glTF node that instanced it ("" when unnamed)
  std::string mesh_name;
  int primitive = 0;      // index of the primitive within the mesh
  Rigid3d world_from_node;  // the node's frame (rigid part of its global transform)
  std::vector<Eigen::Vector3d> vertices_world;   // metres
  std::vector<Eigen::Vector2d> uv;               // per vertex; empty without TEXCOORD_0
  std::vector<std::array<uint32_t, 3>> triangles;  // indices into vertices_world
  int material = -1;  // index into GltfScene::materials, -1: the default (white) material
};

struct GltfScene {
  std::string source_file;
  std::vector<GltfMesh> meshes;
  std::vector<GltfMaterial> materials;
  std::vector<GltfTexture> textures;

  // Index of the first mesh instanced by node `name`, -1 when none.
  int FindMesh(const std::string& node_name) const;
};

struct GltfLoadOptions {
  Rigid3d world_from_gltf;  // where the file's frame sits in the world
  // Load only these nodes and their descendants (names as in the file); empty: the whole
  // default scene. A name that no node has is an error.
  std::vector<std::string> node_names;
  int scene = -1;  // glTF scene index; -1: the file's default scene (or 0)
  // Buffer and image uris must resolve (symbolic links followed) inside the glTF file's own
  // folder; true lifts that rule (scene key `allow_outside_folder`). Default false: a scene
  // from elsewhere must not read arbitrary files (docs/decisions.md).
  bool allow_outside_folder = false;
  // Texture images larger than this are refused from their header, before decoding.
  ImageLimits image_limits;
  void CheckInto(OptionCheck* c) const { image_limits.CheckInto(c); }
};

// Throws Error("<path>:<what>: ...") for a missing, malformed or unsupported file (no
// positions, non-triangle primitives, sparse accessors), a missing texture image, an
// unknown node name. Non-rigid node scales are applied to the vertices; world_from_node
// then keeps only the rotation and translation.
GltfScene LoadGltfScene(const std::string& path, const GltfLoadOptions& options = {});
// The same from the file's bytes; `path` names it in errors, says .glb or .gltf and gives the
// folder that relative uris resolve against (for tests and the fuzz harness).
GltfScene LoadGltfSceneFromBytes(const std::string& bytes, const std::string& path,
                                 const GltfLoadOptions& options = {});

// The mesh moved rigidly: vertices_world <- world_from_new * world_from_node^-1 * v, and
// world_from_node <- world_from_new.
GltfMesh TransformMesh(const GltfMesh& mesh, const Rigid3d& world_from_new);

}  // namespace ringsim
