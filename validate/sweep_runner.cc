#include "validate/sweep_runner.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iterator>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "core/json_reader.h"

namespace ringsim {
namespace {

using Clock = std::chrono::steady_clock;

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof(buf), "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%lds", s);
  }
  return buf;
}

// Progress on stderr: a redrawn bar on a terminal, a plain line every 5 s (and at the end)
// otherwise, so logs of batch jobs stay readable.
class Progress {
 public:
  Progress(ProgressMode mode, int64_t total, int64_t already)
      : total_(total), already_(already), start_(Clock::now()), last_line_(start_) {
    if (mode == ProgressMode::kAuto) mode = isatty(STDERR_FILENO) ? ProgressMode::kBar : ProgressMode::kLines;
    mode_ = mode;
  }
  void Update(int64_t done_new, bool final) {
    if (mode_ == ProgressMode::kNone) return;
    const auto now = Clock::now();
    if (mode_ == ProgressMode::kLines && !final &&
        std::chrono::duration<double>(now - last_line_).count() < 5.0) {
      return;
    }
    last_line_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const int64_t done = already_ + done_new;
    const double rate = elapsed > 0 ? done_new / elapsed : 0;
    const double eta = rate > 0 ? (total_ - done) / rate : NAN;
    char text[160];
    if (mode_ == ProgressMode::kBar) {
      const int width = 30;
      const int filled = total_ > 0 ? static_cast<int>(width * done / total_) : width;
      std::string bar(filled, '#');
      bar += std::string(width - filled, '.');
      std::snprintf(text, sizeof(text), "\r[%s] %lld/%lld frames  %.2f frames/s  ETA %s   ",
                    bar.c_str(), static_cast<long long>(done), static_cast<long long>(total_), rate,
                    final ? "0s" : FormatDuration(eta).c_str());
      std::fputs(text, stderr);
      if (final) std::fputs("\n", stderr);
    } else {
      std::snprintf(text, sizeof(text), "ringsim: %lld/%lld frames, %.2f frames/s, ETA %s\n",
                    static_cast<long long>(done), static_cast<long long>(total_), rate,
                    final ? "0s" : FormatDuration(eta).c_str());
      std::fputs(text, stderr);
    }
    std::fflush(stderr);
  }

 private:
  ProgressMode mode_;
  int64_t total_, already_;
  Clock::time_point start_, last_line_;
};

// Appends whole frame records to frames.csv. A record that cannot be written whole is cut
// back off the file, so a record is either all there or absent; each row also states its
// record's size (FrameRow::frame_rows) for the case a crash cuts one anyway.
class Appender {
 public:
  explicit Appender(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error(path, "", std::string("cannot open for appending: ") + std::strerror(errno));
  }
  ~Appender() {
    if (fd_ >= 0) ::close(fd_);
  }
  void Append(const std::string& bytes) {
    struct stat st {};
    if (::fstat(fd_, &st) != 0) throw Error(path_, "", std::string("cannot stat: ") + std::strerror(errno));
    size_t written = 0;
    while (written < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + written, bytes.size() - written);
      if (n > 0) {
        written += static_cast<size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      // The reason, then the cut record off again (the message used to show a stale errno).
      const std::string reason = n < 0 ? std::strerror(errno) : "write(2) wrote nothing";
      const bool cut_back = ::ftruncate(fd_, st.st_size) == 0;
      throw Error(path_, "", "cannot append a frame (" + std::to_string(written) + " of " +
                                 std::to_string(bytes.size()) + " bytes written): " + reason +
                                 (cut_back ? "" : "; the cut record stays and is redone on resume"));
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
};

void TruncateTo(const std::string& path, size_t size) {
  if (::truncate(path.c_str(), static_cast<off_t>(size)) != 0) {
    throw Error(path, "", std::string("cannot truncate the cut last line: ") + std::strerror(errno));
  }
}

}  // namespace

Shard ParseShard(const std::string& text, const std::string& option) {
  Shard s;
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(text);
    size_t used_k = 0, used_n = 0;
    const std::string k = text.substr(0, slash), n = text.substr(slash + 1);
    s.index = std::stoi(k, &used_k);
    s.count = std::stoi(n, &used_n);
    if (used_k != k.size() || used_n != n.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw Error("", option, "expected K/N (e.g. 0/4), got '" + text + "'");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count) {
    throw Error("", option, "need 0 <= K < N, got '" + text + "'");
  }
  return s;
}

std::string FramesCsvPath(const std::string& out_dir) { return out_dir + "/frames.csv"; }
std::string SummaryPath(const std::string& out_dir) { return out_dir + "/summary.json"; }
std::string ManifestPath(const std::string& out_dir) { return out_dir + "/sweep.json"; }

namespace {

// The manifest: a folder holds one sweep, so a manifest that names another config, seed,
// shard or frame count (or a merge) is refused; a new folder gets this sweep's.
void CheckOrWriteManifest(int64_t num_frames, const RunOptions& options) {
  const nlohmann::json manifest = {{"schema", "ringsim.sweep/1"},
                                   {"fingerprint", options.fingerprint},
                                   {"shard", options.shard.ToString()},
                                   {"planned_frames", num_frames}};
  const std::string manifest_path = ManifestPath(options.out_dir);
  if (FileExists(manifest_path)) {
    const SweepManifest old = ReadSweepManifest(manifest_path);
    if (old.fingerprint != options.fingerprint || old.shard.ToString() != options.shard.ToString() ||
        old.planned_frames != num_frames || !old.merged_from.empty()) {
      throw Error(manifest_path, "fingerprint",
                  "this folder holds another sweep (config, seed or shard differ); "
                  "use a new --out folder or delete this one");
    }
  } else {
    WriteFileAtomic(manifest_path, manifest.dump(2) + "\n");
  }
}

// Resume: the frames whose record in frames.csv is whole are done. Rows of a cut record (a
// crash, a short write, an edited file) are dropped and the frame is redone; a missing or
// empty file gets the header.
std::set<int64_t> ResumeFramesCsv(const std::string& csv, int64_t num_frames, const Shard& shard, RunCounters* stats) {
  std::set<int64_t> done;
  if (!FileExists(csv)) {
    WriteFileAtomic(csv, FramesCsvHeader());
    return done;
  }
  size_t tail = 0;
  struct stat st {};
  ::stat(csv.c_str(), &st);
  if (st.st_size == 0) {
    WriteFileAtomic(csv, FramesCsvHeader());
    return done;
  }
  std::vector<std::string> lines;
  const auto rows = ReadFramesCsv(csv, &tail, &lines);
  done = WholeFrames(rows);
  // A frame number this run never writes (an edited file) is no finished frame of it.
  for (auto it = done.begin(); it != done.end();) {
    it = *it < 0 || *it >= num_frames || !shard.Owns(*it) ? done.erase(it) : std::next(it);
  }
  size_t kept = 0;
  for (const auto& r : rows) kept += done.count(r.frame);
  if (kept < rows.size()) {
    std::string text = FramesCsvHeader();
    for (size_t i = 0; i < rows.size(); ++i) {
      if (done.count(rows[i].frame)) text += lines[i];
    }
    WriteFileAtomic(csv, text);
    stats->dropped_rows = rows.size() - kept;
    stats->truncated_bytes = tail;
  } else if (tail > 0) {
    TruncateTo(csv, static_cast<size_t>(st.st_size) - tail);
    stats->truncated_bytes = tail;
  }
  return done;
}

// The shard's frames not done yet, in order, cut to stop_after_frames when it is set.
std::vector<int64_t> PendingFrames(int64_t num_frames, const std::set<int64_t>& done, const RunOptions& options,
                                   RunCounters* stats) {
  std::vector<int64_t> pending;
  for (int64_t i = 0; i < num_frames; ++i) {
    if (!options.shard.Owns(i)) continue;
    ++stats->shard_frames;
    if (done.count(i)) {
      ++stats->resumed_frames;
    } else {
      pending.push_back(i);
    }
  }
  if (options.stop_after_frames >= 0 && static_cast<int64_t>(pending.size()) > options.stop_after_frames) {
    pending.resize(options.stop_after_frames);
  }
  return pending;
}

// Runs the pending frames on `threads` workers, each with its own processor, appending each
// frame's rows as one record; the first failure stops every worker and is rethrown. Returns
// the number of frames written.
int64_t ProcessPendingFrames(const std::vector<int64_t>& pending, const ProcessorFactory& factory, int threads,
                             const std::string& csv, Progress* progress) {
  Appender appender(csv);
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::exception_ptr failure;
  int64_t finished = 0;
  auto work = [&](int worker) {
    try {
      FrameProcessor process = factory(worker);
      while (!stop.load()) {
        const size_t k = next.fetch_add(1);
        if (k >= pending.size()) break;
        const std::vector<FrameRow> rows = process(pending[k]);
        RINGSIM_CHECK(!rows.empty());
        std::string bytes;
        for (FrameRow r : rows) {
          RINGSIM_CHECK_EQ(r.frame, pending[k]);
          r.frame_rows = static_cast<int>(rows.size());
          bytes += FormatRowLine(r);
        }
        std::lock_guard<std::mutex> lock(mutex);
        appender.Append(bytes);
        ++finished;
        progress->Update(finished, false);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  if (!pending.empty()) {
    std::vector<std::thread> pool;
    for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
    work(0);
    for (auto& t : pool) t.join();
  }
  if (failure) std::rethrow_exception(failure);
  return finished;
}

}  // namespace

RunCounters RunFrames(int64_t num_frames, const ProcessorFactory& factory, const RunOptions& options) {
  RINGSIM_CHECK_GE(num_frames, 0);
  const auto start = Clock::now();
  RunCounters stats;
  EnsureWritableDirectory(options.out_dir);
  // Two sweeps into one folder would each write every row: one at a time.
  const FolderLock lock(options.out_dir);
  CheckOrWriteManifest(num_frames, options);
  if (options.on_start) options.on_start();

  const std::string csv = FramesCsvPath(options.out_dir);
  const std::set<int64_t> done = ResumeFramesCsv(csv, num_frames, options.shard, &stats);
  const std::vector<int64_t> pending = PendingFrames(num_frames, done, options, &stats);
  int threads = options.threads > 0 ? options.threads
                                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min<int>(threads, static_cast<int>(pending.size())));

  Progress progress(options.progress, stats.shard_frames, stats.resumed_frames);
  const int64_t finished = ProcessPendingFrames(pending, factory, threads, csv, &progress);
  progress.Update(finished, true);
  stats.new_frames = finished;
  if (options.on_finish && options.stop_after_frames < 0) {
    options.on_finish();
  }
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return stats;
}

SweepManifest ReadSweepManifest(const std::string& path) {
  const nlohmann::json j = LoadJsonFile(path);
  const JsonNode root(j, path);
  if (!j.is_object()) root.Fail("expected a JSON object");
  if (root["schema"].json() != "ringsim.sweep/1") root["schema"].Fail("expected \"ringsim.sweep/1\"");
  SweepManifest m;
  m.fingerprint = root["fingerprint"].json();
  if (!m.fingerprint.is_object()) root["fingerprint"].Fail("expected an object");
  if (root["fingerprint"].Has("overrides")) {
    const JsonNode overrides = root["fingerprint"]["overrides"];
    for (size_t i = 0; i < overrides.ArraySize(); ++i) overrides[i].String();
  }
  try {
    m.shard = ParseShard(root["shard"].String());
  } catch (const Error&) {
    root["shard"].Fail("expected \"K/N\" with 0 <= K < N");
  }
  const JsonNode planned = root["planned_frames"];
  if (!planned.json().is_number_integer() || planned.Integer() < 0) planned.Fail("expected a whole number >= 0");
  m.planned_frames = planned.Integer();
  if (root.Has("merged_from")) {
    const JsonNode from = root["merged_from"];
    for (size_t i = 0; i < from.ArraySize(); ++i) m.merged_from.push_back(from[i].String());
  }
  return m;
}

namespace {

// A manifest fingerprint's overrides (`ringsim sweep --frames-per-point ...`) as one phrase;
// ReadSweepManifest has checked that they are strings.
std::string OverridesText(const nlohmann::json& fingerprint) {
  if (!fingerprint.is_object() || !fingerprint.contains("overrides")) return "no overrides";
  std::string text;
  for (const auto& o : fingerprint["overrides"]) text += (text.empty() ? "" : " ") + o.get<std::string>();
  return text.empty() ? "no overrides" : text;
}

bool SameFolder(const std::string& a, const std::string& b) {
  std::error_code ec;
  return std::filesystem::equivalent(a, b, ec);
}

}  // namespace

std::vector<FrameRow> MergeShardFolders(const std::vector<std::string>& dirs,
                                        const std::string& out_dir, nlohmann::json* manifest_out,
                                        std::vector<std::string>* warnings,
                                        const std::function<void()>& finish) {
  if (dirs.empty()) throw Error("", "DIR", "no folders to merge");
  nlohmann::json fingerprint;
  int64_t planned = -1;
  std::set<std::string> shards;
  std::set<int> shard_counts;
  std::map<std::tuple<int64_t, std::string, int>, std::string> seen;
  std::vector<FrameRow> merged;
  for (const auto& dir : dirs) {
    if (SameFolder(dir, out_dir)) throw Error("", "--out", "is the shard folder " + dir + "; merge into a new folder");
    const std::string mpath = ManifestPath(dir);
    const SweepManifest m = ReadSweepManifest(mpath);
    if (planned < 0) {
      fingerprint = m.fingerprint;
      planned = m.planned_frames;
    } else if (OverridesText(m.fingerprint) != OverridesText(fingerprint)) {
      // Named apart from the hash: a full-size shard beside a cut-down one is an easy mistake.
      throw Error(mpath, "fingerprint.overrides",
                  "this shard ran with " + OverridesText(m.fingerprint) + ", " + dirs.front() + " with " +
                      OverridesText(fingerprint) + "; shards of one sweep need the same overrides");
    } else if (m.fingerprint != fingerprint || m.planned_frames != planned) {
      throw Error(mpath, "fingerprint", "this shard belongs to another sweep than " + dirs.front());
    }
    const std::string shard = m.shard.ToString();
    if (!shards.insert(shard).second) throw Error(mpath, "shard", "shard " + shard + " given twice");
    shard_counts.insert(m.shard.count);
    size_t cut_tail = 0;
    const std::vector<FrameRow> rows = ReadFramesCsv(FramesCsvPath(dir), &cut_tail);
    if (cut_tail > 0) {
      throw Error(FramesCsvPath(dir), "", "its last line is cut (" + std::to_string(cut_tail) +
                                              " bytes); rerun that shard's sweep to redo its frame");
    }
    const std::set<int64_t> whole = WholeFrames(rows);
    for (const auto& row : rows) {
      if (!whole.count(row.frame)) {
        throw Error(FramesCsvPath(dir), "frame " + std::to_string(row.frame),
                    "its record is cut (fewer rows than frame_rows); rerun that shard's sweep to redo it");
      }
      if (row.frame < 0 || row.frame >= planned || !m.shard.Owns(row.frame)) {
        throw Error(FramesCsvPath(dir), "frame " + std::to_string(row.frame),
                    "is not a frame of shard " + shard + " of " + std::to_string(planned) + " frames");
      }
    }
    for (const auto& row : rows) {
      const auto key = std::make_tuple(row.frame, row.detector, row.marker);
      std::string line = FormatRowLine(row);
      auto it = seen.find(key);
      if (it != seen.end()) {
        // Same frame twice (overlapping shards): identical but for the timing is harmless.
        FrameRow a = row, b = ParseRowLine(it->second, dir, 0);
        a.time_ms = b.time_ms = 0;
        if (FormatRowLine(a) != FormatRowLine(b)) {
          throw Error(FramesCsvPath(dir), "frame " + std::to_string(row.frame),
                      "differs from the same frame in another folder");
        }
        continue;
      }
      seen.emplace(key, line);
      merged.push_back(row);
    }
  }
  if (shard_counts.size() > 1) throw Error("", "DIR", "shards of different N cannot be merged");
  SortRows(&merged);
  std::set<int64_t> frames;
  for (const auto& r : merged) frames.insert(r.frame);
  if (warnings && static_cast<int64_t>(frames.size()) < planned) {
    warnings->push_back(std::to_string(planned - static_cast<int64_t>(frames.size())) + " of " +
                        std::to_string(planned) + " planned frames are missing from the shards");
  }
  const nlohmann::json manifest = {{"schema", "ringsim.sweep/1"},
                                   {"fingerprint", fingerprint},
                                   {"shard", "0/1"},
                                   {"merged_from", dirs},
                                   {"planned_frames", planned}};
  EnsureWritableDirectory(out_dir);
  // One writer at a time: a sweep running in out_dir holds this lock, and its rows stay.
  const FolderLock lock(out_dir);
  const std::string out_manifest = ManifestPath(out_dir);
  if (FileExists(out_manifest)) {
    // Only an earlier merge of the same sweep is replaced; a sweep's own folder never is.
    const SweepManifest old = ReadSweepManifest(out_manifest);
    if (old.merged_from.empty() || old.fingerprint != fingerprint) {
      throw Error(out_manifest, "fingerprint",
                  "this folder holds another sweep; merge into a new --out folder");
    }
  } else if (FileExists(FramesCsvPath(out_dir))) {
    throw Error(FramesCsvPath(out_dir), "", "exists without sweep.json; merge into a new --out folder");
  }
  std::string text = FramesCsvHeader();
  for (const auto& r : merged) text += FormatRowLine(r);
  WriteFileAtomic(FramesCsvPath(out_dir), text);
  WriteFileAtomic(out_manifest, manifest.dump(2) + "\n");
  if (manifest_out) *manifest_out = manifest;
  if (finish) finish();
  return merged;
}

}  // namespace ringsim
