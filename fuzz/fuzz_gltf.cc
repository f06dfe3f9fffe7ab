// glTF + buffers + images (scene/gltf_scene.cc through tinygltf). The first byte picks .gltf
// or .glb. The scratch folder holds a small buffer and a 2 x 2 RGBA PNG beside the file (seeds
// refer to them as buffer.bin and image.png), and a file one level up that no input may read
// (a uri must stay inside the glTF's own folder).
#include <filesystem>
#include <fstream>

#include "core/file_io.h"
#include "fuzz/fuzz_util.h"
#include "scene/gltf_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const std::string dir = [] {
    const std::string d = ringsim::fuzz::ScratchDir() + "/gltf";
    std::filesystem::create_directories(d);
    std::ofstream buffer(d + "/buffer.bin", std::ios::binary);
    // Two triangles' worth of floats and indices, so seeds can point accessors at it.
    const float xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    const uint16_t idx[] = {0, 1, 2, 1, 3, 2};
    buffer.write(reinterpret_cast<const char*>(xyz), sizeof(xyz));
    buffer.write(reinterpret_cast<const char*>(idx), sizeof(idx));
    // A 2 x 2 RGBA PNG (red, green / blue, white) for textured seeds.
    static const unsigned char kPng[] = {
        0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
        0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x06, 0x00, 0x00, 0x00, 0x72,
        0xb6, 0x0d, 0x24, 0x00, 0x00, 0x00, 0x12, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xf8,
        0xcf, 0xc0, 0xf0, 0x1f, 0x0c, 0x81, 0x34, 0x18, 0x00, 0x00, 0x49, 0xc8, 0x09, 0xf7, 0xf9,
        0xab, 0xb6, 0x0d, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
    std::ofstream image(d + "/image.png", std::ios::binary);
    image.write(reinterpret_cast<const char*>(kPng), sizeof(kPng));
    return d;
  }();
  const bool binary = data[0] & 1;
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::string path = dir + (binary ? "/input.glb" : "/input.gltf");
  const ringsim::FileReadRecorder recorder;
  ringsim::fuzz::ExpectOnlyErrors([&] { ringsim::LoadGltfSceneFromBytes(bytes, path); });
  for (const std::string& read : recorder.paths()) {
    if (read.compare(0, dir.size() + 1, dir + "/") != 0) {
      std::fprintf(stderr, "fuzz: read %s, outside %s\n", read.c_str(), dir.c_str());
      std::abort();
    }
  }
  return 0;
}
