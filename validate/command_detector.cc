#include "validate/command_detector.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <utility>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "detector/detection_json.h"
#include "render/image_io.h"

extern char** environ;

namespace ringsim {
namespace {

using Clock = std::chrono::steady_clock;

bool IsFamilyName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

void CloseFd(int* fd) {
  if (*fd >= 0) ::close(*fd);
  *fd = -1;
}

// Milliseconds left until `deadline` for poll(), at least 0.
int MsLeft(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left <= 0 ? 0 : static_cast<int>(std::min<int64_t>(left, 1 << 30));
}

// A line cut for a message: at most 120 characters, control characters as '?'.
std::string Excerpt(const std::string& text) {
  std::string out = text.substr(0, 120);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  }
  return text.size() > 120 ? out + "..." : out;
}

std::string DescribeStatus(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
  return "stopped (status " + std::to_string(status) + ")";
}

// Writes all of `bytes` to the non-blocking descriptor `fd` before `deadline`. SIGPIPE is
// blocked in this thread while it writes, and a pending one consumed, so a command that has
// closed its stdin makes the write fail with EPIPE instead of killing ringsim. Returns "" or
// what went wrong.
std::string WriteAll(int fd, const std::string& bytes, Clock::time_point deadline) {
  sigset_t pipe_set, old_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  std::string problem;
  size_t done = 0;
  while (done < bytes.size() && problem.empty()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && errno == EAGAIN) {
      pollfd p{fd, POLLOUT, 0};
      const int r = ::poll(&p, 1, MsLeft(deadline));
      if (r == 0) problem = "did not read its request within the timeout";
      if (r > 0 && (p.revents & (POLLERR | POLLHUP))) problem = "closed its stdin";
    } else {
      problem = errno == EPIPE ? "closed its stdin" : std::string("write failed: ") + std::strerror(errno);
    }
  }
  if (problem == "closed its stdin") {
    const timespec zero{0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);  // the SIGPIPE this write raised, if any
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  return problem;
}

}  // namespace

void CommandDetectorOptions::CheckInto(OptionCheck* c) const {
  if (command.empty()) c->Fail(key + ".command", "expected a non-empty list of words");
  for (size_t i = 0; i < command.size(); ++i) {
    if (command[i].empty() || command[i].find('\0') != std::string::npos) {
      c->Fail(key + ".command[" + std::to_string(i) + "]", "expected a non-empty word");
    }
  }
  if (!IsFamilyName(family)) {
    c->Fail(key + ".family", "expected a marker family name ([a-z0-9_]+), got '" + family + "'");
  }
  if (!(timeout_s > 0 && timeout_s <= 86400)) {
    c->Fail(key + ".timeout_s", "must be in (0, 86400], got " + std::to_string(timeout_s));
  }
}

std::string CommandDetectorOptions::Words() const {
  std::string out;
  for (const auto& w : command) out += (out.empty() ? "" : " ") + w;
  return out;
}

CommandDetector::CommandDetector(CommandDetectorOptions options) : options_(std::move(options)) {
  ThrowIfInvalid(options_, options_.file);
}

CommandDetector::~CommandDetector() {
  Stop(/*kill_now=*/false);
  if (!temp_dir_.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(temp_dir_, ignored);
  }
}

void CommandDetector::Fail(int64_t frame, const std::string& what, bool add_stderr) {
  std::string message = "frame " + std::to_string(frame) + ": command '" + options_.Words() + "' " + what;
  if (add_stderr) {
    const std::string tail = StderrTail();
    if (!tail.empty()) message += " (its stderr ends: " + Excerpt(tail) + ")";
  }
  throw Error(options_.file, options_.key, message);
}

std::string CommandDetector::StderrTail() const {
  if (temp_dir_.empty()) return "";
  std::ifstream in(temp_dir_ + "/stderr.txt");
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  return last;
}

void CommandDetector::Start(int64_t frame) {
  if (temp_dir_.empty()) {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ringsim-command-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) {
      Fail(frame, std::string("cannot start: no temporary folder (") + std::strerror(errno) + ")", false);
    }
    temp_dir_ = pattern;
  }
  // Both pipes close on exec, so no other worker's command inherits them (an inherited write
  // end would keep a dead command's stdout open and a reader waiting for its timeout).
  int in_pipe[2], out_pipe[2];
  if (::pipe2(in_pipe, O_CLOEXEC) != 0) Fail(frame, std::string("cannot start: pipe: ") + std::strerror(errno), false);
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    ::close(in_pipe[0]);
    ::close(in_pipe[1]);
    Fail(frame, std::string("cannot start: pipe: ") + std::strerror(errno), false);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in_pipe[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  const std::string stderr_path = temp_dir_ + "/stderr.txt";
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  // No other descriptor of ringsim's (frames.csv, the folder lock, other workers' files)
  // reaches the command.
  posix_spawn_file_actions_addclosefrom_np(&actions, STDERR_FILENO + 1);
  if (!options_.working_dir.empty()) {
    posix_spawn_file_actions_addchdir_np(&actions, options_.working_dir.c_str());
  }
  // The command starts with no signal blocked and SIGPIPE at its default, whatever the
  // calling process set (Python ignores SIGPIPE).
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);

  std::string program = options_.command[0];
  if (program.find('/') != std::string::npos && program[0] != '/' && !options_.working_dir.empty()) {
    program = options_.working_dir + "/" + program;
  }
  std::vector<char*> argv;
  for (auto& w : options_.command) argv.push_back(const_cast<char*>(w.c_str()));
  argv[0] = program.data();
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, program.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(in_pipe[0]);
  ::close(out_pipe[1]);
  if (rc != 0) {
    ::close(in_pipe[1]);
    ::close(out_pipe[0]);
    Fail(frame, std::string("cannot start: ") + std::strerror(rc), false);
  }
  pid_ = pid;
  to_child_ = in_pipe[1];
  from_child_ = out_pipe[0];
  ::fcntl(to_child_, F_SETFL, ::fcntl(to_child_, F_GETFL) | O_NONBLOCK);
  buffer_.clear();
}

std::string CommandDetector::Stop(bool kill_now) {
  CloseFd(&to_child_);  // EOF on its stdin: a well-behaved command exits
  CloseFd(&from_child_);
  if (pid_ < 0) return "";
  int status = 0;
  pid_t done = 0;
  if (!kill_now) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(kExitGrace_s);
    while ((done = ::waitpid(pid_, &status, WNOHANG)) == 0 && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  if (done == 0 || kill_now) {
    ::kill(pid_, SIGKILL);
    while ((done = ::waitpid(pid_, &status, 0)) < 0 && errno == EINTR) {
    }
  }
  pid_ = -1;
  return done > 0 ? DescribeStatus(status) : "";
}

std::vector<MarkerDetection> CommandDetector::Detect(const FrameInput& input) {
  RINGSIM_CHECK(input.image != nullptr && input.camera != nullptr);
  if (pid_ < 0) Start(input.frame);

  // Step 1. The image as a file: the saved one, or the grey image in the private folder.
  std::string image_path;
  std::string temp_image;
  if (!input.image_path.empty()) {
    image_path = std::filesystem::absolute(input.image_path).lexically_normal().string();
  } else {
    char name[32];
    std::snprintf(name, sizeof(name), "/frame_%06lld.png", static_cast<long long>(input.frame));
    temp_image = temp_dir_ + name;
    WritePng8(temp_image, *input.image);
    image_path = temp_image;
  }
  struct RemoveFile {
    std::string path;
    ~RemoveFile() {
      if (!path.empty()) std::remove(path.c_str());
    }
  } remove_temp{temp_image};

  // Step 2. The request line.
  const nlohmann::json request = {{"frame", input.frame},
                                  {"image", image_path},
                                  {"camera", CameraToJson(*input.camera)},
                                  {"size_m", input.size_m},
                                  {"family", options_.family}};
  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.timeout_s));
  const std::string problem = WriteAll(to_child_, request.dump() + "\n", deadline);
  if (!problem.empty()) {
    const std::string how = Stop(/*kill_now=*/problem != "closed its stdin");
    Fail(input.frame, problem + (how.empty() ? "" : " (it " + how + ")"), true);
  }

  // Step 3. One reply line within the deadline.
  size_t newline;
  while ((newline = buffer_.find('\n')) == std::string::npos) {
    if (buffer_.size() > kMaxReplyBytes) {
      Stop(true);
      Fail(input.frame, "wrote a reply line longer than " + std::to_string(kMaxReplyBytes) + " bytes", false);
    }
    pollfd p{from_child_, POLLIN, 0};
    const int r = ::poll(&p, 1, MsLeft(deadline));
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) {
      Stop(true);
      std::ostringstream what;
      what << "wrote no reply within timeout_s = " << options_.timeout_s << " s (it was killed)";
      Fail(input.frame, what.str(), true);
    }
    char chunk[65536];
    const ssize_t n = ::read(from_child_, chunk, sizeof(chunk));
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) {
      // Closed stdout: give it a moment to exit so the message tells its status.
      const std::string how = Stop(/*kill_now=*/false);
      Fail(input.frame, "closed its stdout before replying" + (how.empty() ? "" : " (it " + how + ")"), true);
    }
    buffer_.append(chunk, static_cast<size_t>(n));
  }
  const std::string line = buffer_.substr(0, newline);
  buffer_.erase(0, newline + 1);
  last_time_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  // Step 4. The reply, checked as every detection is (DetectionsFromJson).
  const nlohmann::json reply = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  auto bad_reply = [&](const std::string& what) {
    Stop(true);
    Fail(input.frame, what, true);
  };
  if (reply.is_discarded()) bad_reply("wrote a line that is not JSON: '" + Excerpt(line) + "'");
  if (!reply.is_object() || reply.size() != 1 || !(reply.contains("detections") || reply.contains("error"))) {
    bad_reply("wrote '" + Excerpt(line) + "', expected {\"detections\": [...]} or {\"error\": \"...\"}");
  }
  if (reply.contains("error")) {
    const std::string text = reply["error"].is_string() ? reply["error"].get<std::string>() : reply["error"].dump();
    bad_reply("reported an error: " + Excerpt(text));
  }
  if (!reply["detections"].is_array()) bad_reply("wrote 'detections' that is not a list");
  std::vector<MarkerDetection> detections;
  try {
    detections = DetectionsFromJson(JsonNode(reply, "reply", "")["detections"]);
  } catch (const Error& err) {
    bad_reply(std::string("wrote an invalid detection: ") + err.what());
  }
  for (size_t i = 0; i < detections.size(); ++i) {
    if (detections[i].family != options_.family) {
      bad_reply("wrote a detection of family '" + detections[i].family + "' (detections[" + std::to_string(i) +
                "]); this entry's family is '" + options_.family + "'");
    }
  }
  return detections;
}

FrameDetectorFactory MakeCommandDetectorFactory(const CommandDetectorOptions& options) {
  ThrowIfInvalid(options, options.file);
  return [options](int /*worker*/) -> std::unique_ptr<FrameDetector> {
    return std::make_unique<CommandDetector>(options);
  };
}

}  // namespace ringsim
