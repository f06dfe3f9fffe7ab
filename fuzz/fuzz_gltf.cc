// glTF + buffers (scene/gltf_scene.cc through tinygltf). The first byte picks .gltf or .glb.
// The scratch folder holds a small buffer beside the file (seeds refer to it as buffer.bin),
// and a file one level up that no input may read (the outside-folder rule, issue 16).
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
