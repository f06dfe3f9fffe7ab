// Scene YAML (scene/scene.cc and everything it parses: markers, optics, arm, glTF entries).
#include "fuzz/fuzz_util.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // One level down, so that seeds' ../arms/ur5e.yaml resolves.
  const std::string path = ringsim::fuzz::WriteScratch("scene_in/input.yaml", data, size);
  ringsim::fuzz::ExpectOnlyErrors([&] {
    ringsim::LoadSceneFile(path, ringsim::fuzz::SourceDir() + "/configs/cameras");
  });
  return 0;
}
