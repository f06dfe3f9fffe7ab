#include "fuzz/fuzz_util.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace ringsim::fuzz {

std::string SourceDir() { return RINGSIM_SOURCE_DIR; }

const std::string& ScratchDir() {
  static const std::string dir = [] {
    namespace fs = std::filesystem;
    const std::string d = (fs::temp_directory_path() / ("ringsim_fuzz_" + std::to_string(::getpid()))).string();
    fs::create_directories(d + "/experiments");
    fs::create_directories(d + "/scene_in");
    std::error_code ec;
    fs::create_directory_symlink(SourceDir() + "/configs/experiments/scenes", d + "/experiments/scenes", ec);
    // The layout of configs/, so relative references in seeds (../cameras, ../scenes) resolve.
    for (const char* sub : {"cameras", "scenes", "detectors", "arms", "trajectories"}) {
      std::error_code ec;
      fs::create_directory_symlink(SourceDir() + "/configs/" + sub, d + "/" + sub, ec);
    }
    return d;
  }();
  return dir;
}

std::string WriteScratch(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = ScratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace ringsim::fuzz
