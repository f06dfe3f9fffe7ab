// Files written whole or not at all: a crash or an error never leaves half a file behind.
#pragma once

#include <set>
#include <string>

namespace ringsim {

// The whole of `path` as bytes; throws Error(path, "", "cannot open file") when it cannot be
// read. Every input file of ringsim is read through here, so a FileReadRecorder sees them all.
std::string ReadFileBytes(const std::string& path);

// Records the path of every file ReadFileBytes reads on this thread while it lives (nested
// recorders all record). The sweep fingerprint hashes what a recorder saw while loading an
// experiment, so a camera preset, a detector `config:` file or a glTF buffer that changes
// also changes the fingerprint, without a list of file kinds to keep up to date.
class FileReadRecorder {
 public:
  FileReadRecorder();
  ~FileReadRecorder();
  FileReadRecorder(const FileReadRecorder&) = delete;
  FileReadRecorder& operator=(const FileReadRecorder&) = delete;
  // Lexically normalised absolute paths, sorted.
  const std::set<std::string>& paths() const { return paths_; }

 private:
  friend std::string ReadFileBytes(const std::string& path);
  std::set<std::string> paths_;
  FileReadRecorder* outer_;
};

// An exclusive advisory lock (flock) on the folder `dir`, held while the object lives and
// released by the kernel when the process dies, so a crashed sweep never leaves a stale lock.
// Throws Error(dir, "", ...) when another process holds it.
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Writes `bytes` to `path` through a temporary file in the same folder and rename(2).
// Throws Error(path, "", ...) when the folder is missing or not writable.
void WriteFileAtomic(const std::string& path, const std::string& bytes);

// Creates `dir` (and parents); throws Error(dir, "", ...) when that fails or it is not writable.
void EnsureWritableDirectory(const std::string& dir);

bool FileExists(const std::string& path);

// True when `relative` names something inside the folder it is relative to: not empty, not
// absolute, and no ".." component ("a/b.png" yes; "/etc/passwd", "../x.png", "a/../../x" no).
// Readers of a dataset apply it to every file name a label gives, as the scene loader does to
// a glTF's uris, so no file outside the dataset's folder is read or copied.
bool IsPathInsideFolder(const std::string& relative);

}  // namespace ringsim
