#include "tools/bench_images.h"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <opencv2/core.hpp>

#include "core/error.h"

namespace ringsim::bench {
namespace {

// The child's result travels back over a pipe as raw bytes (a process boundary, not text:
// the times arrive bit for bit).
class Writer {
 public:
  void Double(double v) { Raw(&v, sizeof v); }
  void Size(uint32_t v) { Raw(&v, sizeof v); }
  void String(const std::string& s) {
    Size(static_cast<uint32_t>(s.size()));
    Raw(s.data(), s.size());
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void Raw(const void* p, size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  bool ok() const { return ok_; }
  double Double() {
    double v = 0;
    Raw(&v, sizeof v);
    return v;
  }
  uint32_t Size() {
    uint32_t v = 0;
    Raw(&v, sizeof v);
    return v;
  }
  std::string String() {
    const uint32_t n = Size();
    if (!ok_ || n > bytes_.size() - pos_) {
      ok_ = false;
      return "";
    }
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  void Raw(void* p, size_t n) {
    if (!ok_ || n > bytes_.size() - pos_) {
      ok_ = false;
      return;
    }
    std::memcpy(p, bytes_.data() + pos_, n);
    pos_ += n;
  }
  const std::string& bytes_;
  size_t pos_ = 0;
  bool ok_ = true;
};

[[noreturn]] void RunChild(int fd, Detector& detector, const ImageU8& image,
                           const CameraIntrinsics& camera, int warmup_calls) {
  Writer w;
  std::string failure;
  double first_ms = 0, ms = 0;
  std::vector<MarkerDetection> detections;
  try {
    for (int call = 0; call <= warmup_calls; ++call) {
      const double start = ThreadCpuMs();
      detections = detector.Detect(image, camera);
      ms = ThreadCpuMs() - start;
      if (call == 0) first_ms = ms;
    }
  } catch (const std::exception& e) {
    failure = std::string("exception: ") + e.what();
  }
  w.Double(first_ms);
  w.Double(ms);
  w.String(failure);
  w.Size(static_cast<uint32_t>(detections.size()));
  for (const auto& d : detections) w.String(d.family);
  const auto steps = detector.LastStepMs();
  w.Size(static_cast<uint32_t>(steps.size()));
  for (const auto& [name, step_ms] : steps) {
    w.String(name);
    w.Double(step_ms);
  }
  w.Size(detector.LastOverBudget() ? 1 : 0);
  const std::string& bytes = w.bytes();
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  close(fd);
  _exit(0);  // no atexit handlers, no flushing of the parent's stdio buffers
}

}  // namespace

ImageCall DetectInChild(Detector& detector, const ImageU8& image, const CameraIntrinsics& camera,
                        double timeout_s, int warmup_calls) {
  RINGSIM_CHECK_GE(warmup_calls, 0);
  int fds[2];
  RINGSIM_CHECK_EQ(pipe(fds), 0);
  std::fflush(nullptr);
  const pid_t pid = fork();
  RINGSIM_CHECK_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    RunChild(fds[1], detector, image, camera, warmup_calls);
  }
  close(fds[1]);

  ImageCall call;
  std::string bytes;
  const auto start = std::chrono::steady_clock::now();
  char buffer[4096];
  while (true) {
    int wait_ms = -1;
    if (timeout_s > 0) {
      const double left_s =
          timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (left_s <= 0) {
        call.timed_out = true;
        break;
      }
      wait_ms = static_cast<int>(std::ceil(left_s * 1e3));
    }
    pollfd p = {fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, wait_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) continue;  // the deadline is checked at the top
    const ssize_t n = read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF: the child is done (or died)
    bytes.append(buffer, static_cast<size_t>(n));
  }
  if (call.timed_out) kill(pid, SIGKILL);
  close(fds[0]);
  int status = 0;
  rusage usage;
  std::memset(&usage, 0, sizeof usage);
  while (wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  const double child_cpu_ms = 1e3 * (usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                              1e-3 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  Reader r(bytes);
  if (!call.timed_out) {
    call.first_call_cpu_ms = r.Double();
    call.cpu_ms = r.Double();
    call.failure = r.String();
    const uint32_t n = r.Size();
    for (uint32_t i = 0; r.ok() && i < n; ++i) call.families.push_back(r.String());
    const uint32_t m = r.Size();
    for (uint32_t i = 0; r.ok() && i < m; ++i) {
      std::string name = r.String();
      const double ms = r.Double();
      call.step_ms.emplace_back(std::move(name), ms);
    }
    call.over_time_budget = r.Size() != 0;
  }
  if (call.timed_out) {
    call.cpu_ms = call.first_call_cpu_ms = child_cpu_ms;
    char text[64];
    std::snprintf(text, sizeof text, "timed out after %g s", timeout_s);
    call.failure = text;
  } else if (!r.ok() || WIFSIGNALED(status) || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    call.cpu_ms = call.first_call_cpu_ms = child_cpu_ms;
    call.families.clear();
    call.step_ms.clear();
    call.failure = WIFSIGNALED(status)
                       ? "crashed (signal " + std::to_string(WTERMSIG(status)) + ", " +
                             strsignal(WTERMSIG(status)) + ")"
                       : "the detector's process ended without a result";
  }
  return call;
}

void ImageBenchOptions::CheckInto(OptionCheck* c) const {
  if (!(timeout_s >= 0)) c->Fail("--timeout-s", "must be >= 0 (0: no limit)");
  if (!(budget_ms_per_mp > 0)) c->Fail("--budget-ms-per-mp", "must be > 0");
  if (warmup_calls < 0 || warmup_calls > 100) c->Fail("--warmup", "must be 0-100");
}

std::vector<ImageRow> BenchImages(const std::vector<BenchDetector>& detectors,
                                  const PhotoSet& set, const ImageBenchOptions& options) {
  ThrowIfInvalid(options);
  cv::setNumThreads(1);
  std::vector<std::unique_ptr<Detector>> instances;
  for (const auto& d : detectors) instances.push_back(CreateDetector(d.request));
  std::vector<ImageRow> rows;
  const int total = static_cast<int>(set.images.size());
  for (int index = 0; index < total; ++index) {
    ImageRow row;
    row.image = set.images[index];
    const ImageU8 image = ReadImageAsGrey(row.image.path);
    row.width = image.width();
    row.height = image.height();
    row.megapixels = 1e-6 * image.width() * image.height();
    if (options.camera &&
        (options.camera->width != image.width() || options.camera->height != image.height())) {
      throw Error(row.image.path, "", "image is " + std::to_string(image.width()) + "x" +
                                          std::to_string(image.height()) + " but the camera (" +
                                          options.camera_file + ") is " +
                                          std::to_string(options.camera->width) + "x" +
                                          std::to_string(options.camera->height));
    }
    const CameraIntrinsics camera =
        options.camera ? *options.camera : UncalibratedPinhole(image.width(), image.height());
    for (size_t k = 0; k < detectors.size(); ++k) {
      if (options.progress) {
        // Printed before the call, so a slow image shows which one it is while it runs.
        std::fprintf(stderr, "bench: [%d/%d] %s %dx%d %s ... ", index + 1, total,
                     row.image.path.c_str(), image.width(), image.height(),
                     detectors[k].label.c_str());
        std::fflush(stderr);
      }
      ImageResult result;
      result.call =
          DetectInChild(*instances[k], image, camera, options.timeout_s, options.warmup_calls);
      result.ms_per_mp = result.call.cpu_ms / row.megapixels;
      result.first_call_ms_per_mp = result.call.first_call_cpu_ms / row.megapixels;
      result.over_budget = result.ms_per_mp > options.budget_ms_per_mp;
      if (row.image.shows) {
        result.false_markers = 0;
        for (const auto& family : result.call.families) {
          const auto& shows = *row.image.shows;
          if (std::find(shows.begin(), shows.end(), family) == shows.end()) ++result.false_markers;
        }
      }
      if (options.progress) {
        std::fprintf(stderr, "%.0f ms (%.0f ms/MP%s; first call %.0f ms), %zu detections%s%s\n",
                     result.call.cpu_ms, result.ms_per_mp, result.over_budget ? ", over budget" : "",
                     result.call.first_call_cpu_ms,
                     result.call.families.size(),
                     result.call.failure.empty() ? "" : ", ", result.call.failure.c_str());
      }
      row.results.push_back(std::move(result));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace ringsim::bench
