// Helpers shared by the tests: paths, running the CLI, temporary folders.
#pragma once

#include <functional>
#include <string>

namespace ringsim::testing {

// Absolute path of a file in the source tree ("configs/cameras/x.yaml").
std::string SourcePath(const std::string& relative);

// A fresh empty folder under the system temp dir, unique to this test.
std::string MakeTempDir(const std::string& tag);

struct CommandResult {
  int exit_code = 0;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs `build/ringsim <args>` (args already shell-quoted where needed).
CommandResult RunRingsim(const std::string& args);

// The message of the ringsim::Error that `f` throws, or "<no error>" when it throws none.
std::string ErrorOf(const std::function<void()>& f);

// Number of entries in a folder (0 when it does not exist).
int CountFiles(const std::string& dir);

}  // namespace ringsim::testing
