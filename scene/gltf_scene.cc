#include "scene/gltf_scene.h"

// tinygltf 2.7 from Debian (libtinygltf-dev): the implementation lives in libtinygltf.so,
// built with nlohmann-json and stb_image, so this file only includes the declarations.
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <string_view>

#include "core/error.h"
#include "core/checked_math.h"
#include "core/config.h"
#include "core/file_io.h"
#include "core/image_header.h"
#include "core/input_budget.h"

namespace ringsim {
namespace {

std::string EndsLower(const std::string& path, size_t n) {
  std::string tail = path.size() >= n ? path.substr(path.size() - n) : path;
  std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return std::tolower(c); });
  return tail;
}

double SrgbToLinear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// SrgbToLinear of each 8-bit code, built once: a photo plane looks up three texels per
// sample, and std::pow there was the largest single cost of rendering one. The entries are
// SrgbToLinear(code / 255.0) itself, so a lookup returns the same double as the call.
const std::array<double, 256>& SrgbCodeToLinear() {
  static const std::array<double, 256> table = [] {
    std::array<double, 256> t{};
    for (int code = 0; code < 256; ++code) t[code] = SrgbToLinear(code / 255.0);
    return t;
  }();
  return table;
}

// The local transform of a node: its matrix, or translation * rotation * scale.
Eigen::Matrix4d LocalMatrix(const tinygltf::Node& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[4 * c + r];  // column-major
    }
    return m;
  }
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity(), r = Eigen::Matrix4d::Identity(),
                  s = Eigen::Matrix4d::Identity();
  if (node.translation.size() == 3) {
    t.topRightCorner<3, 1>() << node.translation[0], node.translation[1], node.translation[2];
  }
  if (node.rotation.size() == 4) {  // glTF order: x, y, z, w
    const Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1],
                               node.rotation[2]);
    r.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
  }
  if (node.scale.size() == 3) {
    s.diagonal().head<3>() << node.scale[0], node.scale[1], node.scale[2];
  }
  return t * r * s;
}

// The rigid part of an affine matrix (closest rotation, by SVD; scale and shear dropped).
Rigid3d RigidPart(const Eigen::Matrix4d& m) {
  const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  if ((u * v.transpose()).determinant() < 0) u.col(2) *= -1;  // a mirror: keep a rotation
  return Rigid3d(Eigen::Matrix3d(u * v.transpose()), Eigen::Vector3d(m.topRightCorner<3, 1>()));
}

// tinygltf's file system, narrowed. Its default ExpandFilePath runs wordexp(3) on every uri
// (expanding `~` and `$VAR`), and its reads go wherever a uri points; ours does no expansion
// and, unless allowed, refuses a buffer or image that resolves outside the glTF file's folder
// (so a buffer uri ../../../../etc/passwd is an error, not a read). Symbolic links are
// resolved before the test, so a link inside the folder cannot point out of it either.
// Budgets after instancing: a node listed as a child twice, or a root listed many times,
// instances its meshes again each time, so a 1 KB file can ask for 2^40 copies. Counted as
// the scene is built, each checked before the memory it bounds is taken.
constexpr int64_t kMaxGltfInstances = 100'000;       // node visits
constexpr int64_t kMaxGltfVertices = int64_t{1} << 23;  // vertices of all instances (8.4 M)
constexpr int64_t kMaxGltfTriangles = int64_t{1} << 23;
// Texture pixels summed over the file's images: each image is decoded to RGBA8 by tinygltf
// and copied once more, so 2^26 px (8192^2) is at most 512 MB, however often one image file
// is listed.
constexpr int64_t kMaxGltfTexturePixels = int64_t{1} << 26;

struct FsGuard {
  std::filesystem::path root;  // canonical folder of the glTF file
  bool allow_outside = false;
  std::string refused;         // the first path refused, for the error message
  std::string image_error;     // the first image refused by the header check
  ImageLimits image_limits;
  int64_t texture_pixels = 0;  // of the images decoded so far
};

bool Inside(const FsGuard& guard, const std::string& path) {
  if (guard.allow_outside) return true;
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  if (ec) return false;
  const std::string root = guard.root.string();
  const std::string s = p.string();
  return s.size() > root.size() && s.compare(0, root.size(), root) == 0 &&
         (root.back() == '/' || s[root.size()] == '/');
}

bool GuardedFileExists(const std::string& path, void* user) {
  auto* guard = static_cast<FsGuard*>(user);
  if (!Inside(*guard, path)) {
    // tinygltf also tries a uri against the working folder; only a file that is there and
    // refused is worth an error (a missing one keeps its "missing" message).
    if (guard->refused.empty() && FileExists(path)) guard->refused = path;
    return false;
  }
  return FileExists(path);
}

std::string NoExpansion(const std::string& path, void*) { return path; }

bool GuardedReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                          void* user) {
  auto* guard = static_cast<FsGuard*>(user);
  if (!Inside(*guard, path)) {
    if (guard->refused.empty()) guard->refused = path;
    if (err) *err += "refused " + path + "\n";
    return false;
  }
  try {
    const std::string bytes = ReadFileBytes(path);
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const Error& e) {
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
}

bool RefuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not supported\n";
  return false;
}

// Checks an image's header against the limits before stb_image allocates for it.
bool GuardedLoadImage(tinygltf::Image* image, const int index, std::string* err, std::string* warn,
                      int req_width, int req_height, const unsigned char* bytes, int size, void* user) {
  auto* guard = static_cast<FsGuard*>(user);
  const std::string name = "images[" + std::to_string(index) + "]";
  try {
    const ImageHeader header = ReadImageHeader(bytes, size > 0 ? static_cast<size_t>(size) : 0, name);
    CheckImageBytes(header, bytes, size > 0 ? static_cast<size_t>(size) : 0, guard->image_limits, name);
    guard->texture_pixels += header.width * header.height;  // each at most 2^32 by the limits
    if (guard->texture_pixels > kMaxGltfTexturePixels) {
      throw Error(name, "", "the images of the file together exceed " + std::to_string(kMaxGltfTexturePixels) +
                                " pixels");
    }
  } catch (const Error& e) {
    if (guard->image_error.empty()) guard->image_error = e.what();
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
  return tinygltf::LoadImageData(image, index, err, warn, req_width, req_height, bytes, size, nullptr);
}

// The JSON chunk of a GLB (header: magic, version, length; then the first chunk: length,
// type "JSON", bytes); empty when the file is too short for it, which tinygltf then refuses.
std::string_view GlbJsonChunk(const std::string& bytes) {
  if (bytes.size() < 20) return {};
  uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);  // little-endian, as the host
  return std::string_view(bytes).substr(20, length);
}

class Reader {
 public:
  Reader(const tinygltf::Model& model, const std::string& path) : model_(model), path_(path) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw Error(path_, key, what);
  }

  // Accessor `index` as count x components doubles (normalised integers mapped to [0, 1]).
  std::vector<double> Floats(int index, int components, const std::string& key) const {
    const tinygltf::Accessor& acc = AccessorAt(index, key);
    if (tinygltf::GetNumComponentsInType(acc.type) != components) {
      Fail(key, "expected " + std::to_string(components) + " components per element");
    }
    const Span span = SpanOf(acc, key);  // checks the bounds before anything is allocated
    const auto read = [&](const unsigned char* p) -> double {
      switch (acc.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
          float f;
          std::memcpy(&f, p, 4);
          return f;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          if (acc.normalized) return p[0] / 255.0;
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
          if (acc.normalized) {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return v / 65535.0;
          }
          break;
        default:
          break;
      }
      Fail(key, "unsupported component type " + std::to_string(acc.componentType) +
                    " (expected float or normalised unsigned byte/short)");
    };
    // count * components fits: count * element bytes fit in the buffer (SpanOf).
    std::vector<double> out(span.count * components);
    for (size_t i = 0; i < span.count; ++i) {
      const unsigned char* element = span.first + i * span.stride;
      for (int k = 0; k < components; ++k) {
        out[i * components + k] = read(element + k * span.component_bytes);
      }
    }
    for (double v : out) {
      if (!std::isfinite(v)) Fail(key, "non-finite value");
    }
    return out;
  }

  std::vector<uint32_t> Indices(int index, const std::string& key) const {
    const tinygltf::Accessor& acc = AccessorAt(index, key);
    if (acc.type != TINYGLTF_TYPE_SCALAR) Fail(key, "indices must be scalars");
    if (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      Fail(key, "indices must be unsigned byte, short or int");
    }
    const Span span = SpanOf(acc, key);
    std::vector<uint32_t> out(span.count);
    for (size_t i = 0; i < span.count; ++i) {
      const unsigned char* p = span.first + i * span.stride;
      if (span.component_bytes == 1) {
        out[i] = p[0];
      } else if (span.component_bytes == 2) {
        uint16_t v;
        std::memcpy(&v, p, 2);
        out[i] = v;
      } else {
        std::memcpy(&out[i], p, 4);
      }
    }
    return out;
  }

 private:
  const tinygltf::Accessor& AccessorAt(int index, const std::string& key) const {
    if (index < 0 || index >= static_cast<int>(model_.accessors.size())) {
      Fail(key, "accessor " + std::to_string(index) + " does not exist");
    }
    const tinygltf::Accessor& acc = model_.accessors[index];
    if (acc.sparse.isSparse) Fail(key, "sparse accessors are not supported");
    if (acc.bufferView < 0) Fail(key, "accessor without a bufferView is not supported");
    return acc;
  }

  // Where an accessor's elements sit in memory, every bound checked in size_t arithmetic
  // that cannot wrap (a count near 2^64 / 3 would wrap `(count - 1) * stride`).
  struct Span {
    const unsigned char* first = nullptr;
    size_t count = 0;
    size_t stride = 0;           // bytes from one element to the next
    size_t component_bytes = 0;  // bytes of one component
  };
  Span SpanOf(const tinygltf::Accessor& acc, const std::string& key) const {
    if (acc.bufferView >= static_cast<int>(model_.bufferViews.size())) {
      Fail(key, "bufferView " + std::to_string(acc.bufferView) + " does not exist");
    }
    const tinygltf::BufferView& view = model_.bufferViews[acc.bufferView];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size())) {
      Fail(key, "buffer " + std::to_string(view.buffer) + " does not exist");
    }
    const tinygltf::Buffer& buffer = model_.buffers[view.buffer];
    const int component_bytes = tinygltf::GetComponentSizeInBytes(acc.componentType);
    const int components = tinygltf::GetNumComponentsInType(acc.type);
    if (component_bytes <= 0) Fail(key, "unknown componentType " + std::to_string(acc.componentType));
    if (components <= 0) Fail(key, "unknown type " + std::to_string(acc.type));
    const size_t element = static_cast<size_t>(component_bytes) * components;
    const size_t stride = view.byteStride > 0 ? view.byteStride : element;
    if (stride < element) Fail(key, "byteStride " + std::to_string(stride) + " is smaller than an element");
    const auto past = [&] {
      Fail(key, "accessor runs past the end of its buffer (buffer data missing or truncated?)");
    };
    const auto view_end = CheckedAdd(view.byteOffset, view.byteLength);
    if (!view_end || *view_end > buffer.data.size()) past();
    Span span;
    span.count = acc.count;
    span.stride = stride;
    span.component_bytes = component_bytes;
    const auto start = CheckedAdd(view.byteOffset, acc.byteOffset);
    if (!start) past();
    if (acc.count > 0) {
      const auto last = CheckedMul(acc.count - 1, stride);
      const auto end = last ? CheckedAdd(*start, *last) : std::nullopt;
      const auto end_element = end ? CheckedAdd(*end, element) : std::nullopt;
      if (!end_element || *end_element > *view_end) past();
      span.first = buffer.data.data() + *start;
    }
    return span;
  }

  const tinygltf::Model& model_;
  const std::string& path_;
};

GltfTexture::Wrap WrapOf(int mode) {
  switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
      return GltfTexture::Wrap::kClamp;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
      return GltfTexture::Wrap::kMirror;
    default:
      return GltfTexture::Wrap::kRepeat;
  }
}

int WrapIndex(double x, int n, GltfTexture::Wrap wrap) {
  int i = static_cast<int>(std::floor(x * n));
  switch (wrap) {
    case GltfTexture::Wrap::kClamp:
      return std::clamp(i, 0, n - 1);
    case GltfTexture::Wrap::kMirror: {
      const int period = 2 * n;
      i = ((i % period) + period) % period;
      return i < n ? i : period - 1 - i;
    }
    case GltfTexture::Wrap::kRepeat:
    default:
      return ((i % n) + n) % n;
  }
}

}  // namespace

Eigen::Vector4d GltfTexture::SampleLinear(const Eigen::Vector2d& uv) const {
  RINGSIM_CHECK(width > 0 && height > 0);
  const int x = WrapIndex(uv.x(), width, wrap_s);
  const int y = WrapIndex(uv.y(), height, wrap_t);
  const uint8_t* p = &rgba[(static_cast<size_t>(y) * width + x) * 4];
  const std::array<double, 256>& linear = SrgbCodeToLinear();
  return {linear[p[0]], linear[p[1]], linear[p[2]], p[3] / 255.0};
}

Eigen::Vector4d GltfMaterial::BaseColor(const std::vector<GltfTexture>& textures,
                                        const Eigen::Vector2d& uv) const {
  if (base_color_texture < 0) return base_color_factor;
  return base_color_factor.cwiseProduct(textures.at(base_color_texture).SampleLinear(uv));
}

int GltfScene::FindMesh(const std::string& node_name) const {
  for (size_t i = 0; i < meshes.size(); ++i) {
    if (meshes[i].node_name == node_name) return static_cast<int>(i);
  }
  return -1;
}

GltfMesh TransformMesh(const GltfMesh& mesh, const Rigid3d& world_from_new) {
  GltfMesh out = mesh;
  const Rigid3d new_from_old = world_from_new * mesh.world_from_node.Inverse();
  for (Eigen::Vector3d& v : out.vertices_world) v = new_from_old * v;
  out.world_from_node = world_from_new;
  return out;
}

GltfScene LoadGltfScene(const std::string& path, const GltfLoadOptions& options) {
  if (!FileExists(path)) throw Error(path, "", "glTF file not found");
  return LoadGltfSceneFromBytes(ReadFileBytes(path), path, options);
}

namespace {

// Parses the file with tinygltf behind the folder guard, the JSON budget and the image
// limits; a refused uri or image is reported before tinygltf's own error, which it causes.
tinygltf::Model ParseGltfModel(const std::string& bytes, const std::string& path,
                               const GltfLoadOptions& options) {
  tinygltf::TinyGLTF loader;
  FsGuard guard;
  guard.allow_outside = options.allow_outside_folder;
  guard.image_limits = options.image_limits;
  {
    std::error_code ec;
    const std::string dir = ParentDirectory(path);
    guard.root = std::filesystem::weakly_canonical(dir.empty() ? "." : dir, ec);
    if (ec) throw Error(path, "", "cannot resolve the glTF file's folder: " + ec.message());
  }
  loader.SetFsCallbacks({&GuardedFileExists, &NoExpansion, &GuardedReadWholeFile, &RefuseWrite, &guard});
  loader.SetImageLoader(&GuardedLoadImage, &guard);
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = EndsLower(path, 4) == ".glb";
  const std::string base_dir = ParentDirectory(path);
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) throw Error(path, "", "file larger than 4 GB");
  CheckJsonBudget(binary ? GlbJsonChunk(bytes) : std::string_view(bytes), path);
  const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data,
                                                       static_cast<unsigned int>(bytes.size()), base_dir)
                         : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                                      static_cast<unsigned int>(bytes.size()), base_dir);
  if (!guard.refused.empty()) {
    throw Error(path, "uri", "'" + guard.refused +
                                 "' is outside the glTF file's folder (refused by default; set "
                                 "allow_outside_folder: true in the scene's entry to allow it)");
  }
  if (!guard.image_error.empty()) throw Error(path, "", guard.image_error);
  if (!ok) {
    std::string what = err.empty() ? warn : err;
    std::replace(what.begin(), what.end(), '\n', ' ');
    while (!what.empty() && what.back() == ' ') what.pop_back();
    throw Error(path, "", "malformed or unreadable glTF: " + what);
  }
  return model;
}

// A decoded image as RGBA8: grey fills the three colours, grey + alpha its alpha, and a
// 16-bit sample keeps its high byte (tinygltf stores it little-endian).
void CopyToRgba(const tinygltf::Image& image, size_t pixels, GltfTexture* out) {
  const int comp = image.component;
  const int bytes_per_sample = image.bits / 8;
  out->width = image.width;
  out->height = image.height;
  out->rgba.assign(pixels * 4, 255);
  for (size_t i = 0; i < pixels; ++i) {
    for (int c = 0; c < comp; ++c) {
      const uint8_t v = image.image[(i * comp + c) * bytes_per_sample + (bytes_per_sample - 1)];
      if (comp <= 2 && c == 0) {
        out->rgba[i * 4 + 0] = out->rgba[i * 4 + 1] = out->rgba[i * 4 + 2] = v;
      } else if (comp == 2 && c == 1) {
        out->rgba[i * 4 + 3] = v;
      } else {
        out->rgba[i * 4 + c] = v;
      }
    }
  }
}

// The textures with their samplers' wrap modes. A texture whose image did not load (a
// missing file: tinygltf only warns) stays empty here; ReadMaterials refuses it when a
// material refers to it.
std::vector<GltfTexture> ReadTextures(const tinygltf::Model& model, const Reader& reader) {
  std::vector<GltfTexture> textures(model.textures.size());
  for (size_t t = 0; t < model.textures.size(); ++t) {
    const tinygltf::Texture& tex = model.textures[t];
    GltfTexture& out = textures[t];
    if (tex.sampler >= 0 && tex.sampler < static_cast<int>(model.samplers.size())) {
      out.wrap_s = WrapOf(model.samplers[tex.sampler].wrapS);
      out.wrap_t = WrapOf(model.samplers[tex.sampler].wrapT);
    }
    if (tex.source < 0 || tex.source >= static_cast<int>(model.images.size())) continue;
    const tinygltf::Image& image = model.images[tex.source];
    out.name = !image.uri.empty() && image.uri.rfind("data:", 0) != 0 ? image.uri : image.name;
    if (image.image.empty() || image.width <= 0 || image.height <= 0) continue;
    if (image.bits != 8 && image.bits != 16) continue;
    const int comp = image.component;
    const auto pixels = CheckedMul(image.width, image.height);
    const auto samples = pixels ? CheckedMul(*pixels, comp > 0 ? comp : 0, image.bits / 8) : std::nullopt;
    if (comp < 1 || comp > 4 || !samples || image.image.size() < *samples) {
      reader.Fail("images[" + std::to_string(tex.source) + "]", "decoded size does not match its width, height and components");
    }
    CopyToRgba(image, *pixels, &out);
  }
  return textures;
}

// The base-colour texture of material `key`, refused when it does not exist or did not load.
int BaseColorTexture(const tinygltf::Model& model, const tinygltf::Material& mat,
                     const std::vector<GltfTexture>& textures, const std::string& key, const Reader& reader) {
  const int tex = mat.pbrMetallicRoughness.baseColorTexture.index;
  if (tex < 0) return -1;
  if (tex >= static_cast<int>(textures.size())) {
    reader.Fail(key, "baseColorTexture " + std::to_string(tex) + " does not exist");
  }
  if (textures[tex].width == 0) {
    const tinygltf::Texture& t = model.textures[tex];
    std::string uri = t.source >= 0 && t.source < static_cast<int>(model.images.size())
                          ? model.images[t.source].uri
                          : "";
    if (uri.rfind("data:", 0) == 0) uri = "<embedded>";
    reader.Fail(key + ".baseColorTexture",
                "texture image " + (uri.empty() ? std::string("<none>") : "'" + uri + "'") +
                    " is missing or unreadable");
  }
  if (mat.pbrMetallicRoughness.baseColorTexture.texCoord != 0) {
    reader.Fail(key + ".baseColorTexture", "only texCoord 0 is supported");
  }
  return tex;
}

std::vector<GltfMaterial> ReadMaterials(const tinygltf::Model& model, const std::vector<GltfTexture>& textures,
                                        const Reader& reader) {
  std::vector<GltfMaterial> materials;
  for (size_t m = 0; m < model.materials.size(); ++m) {
    const tinygltf::Material& mat = model.materials[m];
    GltfMaterial out;
    out.name = mat.name;
    out.double_sided = mat.doubleSided;
    const auto& factor = mat.pbrMetallicRoughness.baseColorFactor;
    if (factor.size() == 4) out.base_color_factor << factor[0], factor[1], factor[2], factor[3];
    out.base_color_texture =
        BaseColorTexture(model, mat, textures, "materials[" + std::to_string(m) + "]", reader);
    materials.push_back(out);
  }
  return materials;
}

// Each node's parent (-1 for none), every child index checked.
std::vector<int> NodeParents(const tinygltf::Model& model, const Reader& reader) {
  const int num_nodes = static_cast<int>(model.nodes.size());
  std::vector<int> parent(num_nodes, -1);
  for (int n = 0; n < num_nodes; ++n) {
    for (int c : model.nodes[n].children) {
      if (c < 0 || c >= num_nodes) reader.Fail("nodes[" + std::to_string(n) + "]", "bad child index");
      parent[c] = n;
    }
  }
  return parent;
}

// The nodes to instance: the named ones, else the chosen (or default) scene's, else every
// node without a parent.
std::vector<int> RootNodes(const tinygltf::Model& model, const std::vector<int>& parent,
                           const GltfLoadOptions& options, const Reader& reader) {
  const int num_nodes = static_cast<int>(model.nodes.size());
  std::vector<int> roots;
  if (!options.node_names.empty()) {
    for (const std::string& name : options.node_names) {
      int found = -1;
      for (int n = 0; n < num_nodes && found < 0; ++n) {
        if (model.nodes[n].name == name) found = n;
      }
      if (found < 0) reader.Fail("nodes", "no node named '" + name + "'");
      roots.push_back(found);
    }
  } else if (!model.scenes.empty()) {
    int s = options.scene >= 0 ? options.scene : std::max(model.defaultScene, 0);
    if (s >= static_cast<int>(model.scenes.size())) {
      reader.Fail("scenes", "scene " + std::to_string(s) + " does not exist");
    }
    roots = model.scenes[s].nodes;
  } else {
    for (int n = 0; n < num_nodes; ++n) {
      if (parent[n] < 0) roots.push_back(n);
    }
  }
  return roots;
}

// Walks the node tree from the roots and turns each primitive of each node instance into a
// world-space GltfMesh, counting instances, vertices and triangles against their budgets as
// it goes (a node listed twice as a child is instanced twice).
class MeshInstancer {
 public:
  MeshInstancer(const tinygltf::Model& model, const Reader& reader, std::vector<int> parent,
                const Rigid3d& world_from_gltf, int num_materials)
      : model_(model), reader_(reader), parent_(std::move(parent)), num_materials_(num_materials) {
    world_from_gltf_.topLeftCorner<3, 3>() = world_from_gltf.RotationMatrix();
    world_from_gltf_.topRightCorner<3, 1>() = world_from_gltf.translation;
  }

  void InstanceRoot(int root, std::vector<GltfMesh>* meshes) {
    // Checked here too: GlobalOf reads the node before Visit could check it (fuzz_gltf).
    if (root < 0 || root >= NumNodes()) reader_.Fail("scenes", "bad node index " + std::to_string(root));
    Visit(root, GlobalOf(root), 0, meshes);
  }

 private:
  int NumNodes() const { return static_cast<int>(model_.nodes.size()); }

  Eigen::Matrix4d GlobalOf(int n) const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    int depth = 0;
    for (int k = n; k >= 0; k = parent_[k]) {
      if (++depth > NumNodes()) reader_.Fail("nodes", "the node hierarchy has a cycle");
      m = LocalMatrix(model_.nodes[k]) * m;
    }
    return Eigen::Matrix4d(world_from_gltf_ * m);
  }

  void Visit(int n, const Eigen::Matrix4d& world_from_node, int depth, std::vector<GltfMesh>* meshes) {
    if (n < 0 || n >= NumNodes()) reader_.Fail("scenes", "bad node index " + std::to_string(n));
    if (depth > NumNodes()) reader_.Fail("nodes", "the node hierarchy has a cycle");
    if (++instances_ > kMaxGltfInstances) {
      reader_.Fail("nodes", "more than " + std::to_string(kMaxGltfInstances) +
                                " node instances (a node listed as a child or root many times?)");
    }
    const tinygltf::Node& node = model_.nodes[n];
    if (node.mesh >= 0) {
      if (node.mesh >= static_cast<int>(model_.meshes.size())) {
        reader_.Fail("nodes[" + std::to_string(n) + "].mesh", "mesh does not exist");
      }
      const tinygltf::Mesh& mesh = model_.meshes[node.mesh];
      for (size_t p = 0; p < mesh.primitives.size(); ++p) {
        meshes->push_back(Primitive(node, node.mesh, p, world_from_node));
      }
    }
    for (int c : node.children) Visit(c, world_from_node * LocalMatrix(model_.nodes[c]), depth + 1, meshes);
  }

  GltfMesh Primitive(const tinygltf::Node& node, int mesh_index, size_t p, const Eigen::Matrix4d& world_from_node) {
    const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
    const tinygltf::Primitive& prim = mesh.primitives[p];
    const std::string key = "meshes[" + std::to_string(mesh_index) + "].primitives[" + std::to_string(p) + "]";
    if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) {
      reader_.Fail(key + ".mode", "only triangles (mode 4) are supported, got " + std::to_string(prim.mode));
    }
    const auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) reader_.Fail(key + ".attributes", "no POSITION");
    GltfMesh out;
    out.node_name = node.name;
    out.mesh_name = mesh.name;
    out.primitive = static_cast<int>(p);
    out.world_from_node = RigidPart(world_from_node);
    out.material = prim.material;
    if (out.material >= num_materials_) reader_.Fail(key + ".material", "material does not exist");
    const std::vector<double> xyz = reader_.Floats(pos->second, 3, key + ".attributes.POSITION");
    const size_t num_vertices = xyz.size() / 3;
    vertices_ += static_cast<int64_t>(num_vertices);
    if (vertices_ > kMaxGltfVertices) {
      reader_.Fail(key, "the scene's instances hold more than " + std::to_string(kMaxGltfVertices) + " vertices");
    }
    for (size_t v = 0; v < num_vertices; ++v) {
      const Eigen::Vector4d local(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2], 1.0);
      out.vertices_world.push_back((world_from_node * local).head<3>());
    }
    const auto tex = prim.attributes.find("TEXCOORD_0");
    if (tex != prim.attributes.end()) {
      const std::vector<double> uv = reader_.Floats(tex->second, 2, key + ".attributes.TEXCOORD_0");
      if (uv.size() / 2 != num_vertices) reader_.Fail(key + ".attributes.TEXCOORD_0", "count differs from POSITION");
      for (size_t v = 0; v < num_vertices; ++v) out.uv.emplace_back(uv[2 * v], uv[2 * v + 1]);
    }
    const bool mirrored = world_from_node.topLeftCorner<3, 3>().determinant() < 0;
    out.triangles = Triangles(prim, key, num_vertices, mirrored);
    return out;
  }

  // The primitive's triangles (its indices, or its vertices in order), each index checked;
  // a mirroring transform swaps two corners to keep the front face in front.
  std::vector<std::array<uint32_t, 3>> Triangles(const tinygltf::Primitive& prim, const std::string& key,
                                                 size_t num_vertices, bool mirrored) {
    std::vector<uint32_t> indices;
    if (prim.indices >= 0) {
      indices = reader_.Indices(prim.indices, key + ".indices");
    } else {
      for (size_t v = 0; v < num_vertices; ++v) indices.push_back(static_cast<uint32_t>(v));
    }
    if (indices.size() % 3 != 0) reader_.Fail(key + ".indices", "count is not a multiple of 3");
    triangles_ += static_cast<int64_t>(indices.size() / 3);
    if (triangles_ > kMaxGltfTriangles) {
      reader_.Fail(key, "the scene's instances hold more than " + std::to_string(kMaxGltfTriangles) + " triangles");
    }
    std::vector<std::array<uint32_t, 3>> out;
    for (size_t t = 0; t < indices.size(); t += 3) {
      std::array<uint32_t, 3> tri = {indices[t], indices[t + 1], indices[t + 2]};
      for (uint32_t i : tri) {
        if (i >= num_vertices) reader_.Fail(key + ".indices", "index " + std::to_string(i) + " out of range");
      }
      if (mirrored) std::swap(tri[1], tri[2]);
      out.push_back(tri);
    }
    return out;
  }

  const tinygltf::Model& model_;
  const Reader& reader_;
  const std::vector<int> parent_;
  const int num_materials_;
  Eigen::Matrix4d world_from_gltf_ = Eigen::Matrix4d::Identity();
  int64_t instances_ = 0, vertices_ = 0, triangles_ = 0;
};

}  // namespace

GltfScene LoadGltfSceneFromBytes(const std::string& bytes, const std::string& path,
                                 const GltfLoadOptions& options) {
  ThrowIfInvalid(options);
  const tinygltf::Model model = ParseGltfModel(bytes, path, options);
  const Reader reader(model, path);
  GltfScene scene;
  scene.source_file = path;
  scene.textures = ReadTextures(model, reader);
  scene.materials = ReadMaterials(model, scene.textures, reader);
  std::vector<int> parent = NodeParents(model, reader);
  const std::vector<int> roots = RootNodes(model, parent, options, reader);
  MeshInstancer instancer(model, reader, std::move(parent), options.world_from_gltf,
                          static_cast<int>(scene.materials.size()));
  for (int root : roots) instancer.InstanceRoot(root, &scene.meshes);
  return scene;
}

}  // namespace ringsim
