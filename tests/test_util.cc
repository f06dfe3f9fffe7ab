#include "tests/test_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace ringsim::testing {

std::string SourcePath(const std::string& relative) {
  return std::string(RINGSIM_SOURCE_DIR) + "/" + relative;
}

std::string MakeTempDir(const std::string& tag) {
  std::string pattern = (std::filesystem::temp_directory_path() / ("ringsim_" + tag + "_XXXXXX")).string();
  char* made = ::mkdtemp(pattern.data());
  if (!made) std::abort();
  return made;
}

namespace {
std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

CommandResult RunRingsim(const std::string& args) {
  const std::string dir = MakeTempDir("cmd");
  const std::string out_path = dir + "/stdout", err_path = dir + "/stderr";
  const std::string command = std::string(RINGSIM_BINARY) + " " + args + " >" + out_path +
                              " 2>" + err_path + " </dev/null";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = ReadAll(out_path);
  result.err = ReadAll(err_path);
  std::filesystem::remove_all(dir);
  return result;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

int CountFiles(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return 0;
  int n = 0;
  for (auto it = std::filesystem::directory_iterator(dir, ec);
       it != std::filesystem::directory_iterator(); ++it) {
    ++n;
  }
  return n;
}

}  // namespace ringsim::testing
