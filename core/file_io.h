// Files written whole or not at all: a crash or an error never leaves half a file behind.
#pragma once

#include <string>

namespace ringsim {

// Writes `bytes` to `path` through a temporary file in the same folder and rename(2).
// Throws Error(path, "", ...) when the folder is missing or not writable.
void WriteFileAtomic(const std::string& path, const std::string& bytes);

// Creates `dir` (and parents); throws Error(dir, "", ...) when that fails or it is not writable.
void EnsureWritableDirectory(const std::string& dir);

bool FileExists(const std::string& path);

}  // namespace ringsim
