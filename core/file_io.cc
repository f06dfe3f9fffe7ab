#include "core/file_io.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "core/error.h"

namespace ringsim {
namespace {
thread_local FileReadRecorder* current_recorder = nullptr;
}  // namespace

FileReadRecorder::FileReadRecorder() : outer_(current_recorder) { current_recorder = this; }
FileReadRecorder::~FileReadRecorder() { current_recorder = outer_; }

std::string ReadFileBytes(const std::string& path) {
  // A folder opens as an ifstream on Linux and then fails in read(), which libstdc++'s filebuf
  // reports by throwing std::ios_base::failure through the iterator (a fuzzed scene path).
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path, "", "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "", "cannot open file");
  std::string bytes;
  try {
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::ios_base::failure& e) {
    throw Error(path, "", std::string("read error: ") + e.what());
  }
  if (in.bad()) throw Error(path, "", "read error");
  if (current_recorder) {
    const std::string key = std::filesystem::absolute(path, ec).lexically_normal().string();
    for (FileReadRecorder* r = current_recorder; r; r = r->outer_) r->paths_.insert(key);
  }
  return bytes;
}

FolderLock::FolderLock(const std::string& dir) {
  // The folder itself is locked (flock works on a directory's descriptor), so no lock file
  // is left among the outputs.
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throw Error(dir, "", std::string("cannot open the folder to lock it: ") + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      throw Error(dir, "", "another ringsim process is writing to this folder; wait for it or use another --out");
    }
    throw Error(dir, "", std::string("cannot lock: ") + std::strerror(err));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  // A per-process suffix keeps two writers of the same path from sharing a temporary.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." +
                          std::to_string(std::random_device{}());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path, "", std::string("cannot write: ") + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw Error(path, "", "write failed (disk full?)");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(path, "", "cannot rename temporary file into place: " + reason);
  }
}

void EnsureWritableDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir, "", "cannot create output folder: " + ec.message());
  if (!std::filesystem::is_directory(dir)) throw Error(dir, "", "not a folder");
  if (::access(dir.c_str(), W_OK) != 0) throw Error(dir, "", "output folder is not writable");
}

bool FileExists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

bool IsPathInsideFolder(const std::string& relative) {
  const std::filesystem::path p(relative);
  if (relative.empty() || p.is_absolute() || p.has_root_path()) return false;
  for (const auto& part : p) {
    if (part == "..") return false;
  }
  return true;
}

}  // namespace ringsim
