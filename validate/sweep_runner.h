// Running the frames of a sweep: sharding, parallel workers, atomic appends, resume, progress.
//
// Output folder layout (one per shard or per unsharded run):
//   sweep.json    what runs here: experiment fingerprint, shard K/N, planned frames;
//   frames.csv    one line per (frame, detector, truth marker), see frame_rows.h. All lines of a
//                 frame go out in ONE write(2) on a descriptor opened O_APPEND, so a kill leaves
//                 either the whole frame or, at worst, one cut line at the end, which a restart
//                 truncates before appending. A frame with any line in the file is finished.
//   summary.json  computed from frames.csv when the run completes.
//
// Sharding: frame i belongs to shard i mod N. A frame's seed is DeriveSeed(sweep seed, i), set
// by the caller's processor, never by the runner, so it does not depend on the sharding.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "validate/frame_rows.h"

namespace ringsim {

struct Shard {
  int index = 0;  // K in [0, N)
  int count = 1;  // N >= 1
  bool Owns(int64_t frame) const { return frame % count == index; }
  std::string ToString() const { return std::to_string(index) + "/" + std::to_string(count); }
};
// "K/N"; throws Error("", option, ...) when malformed or K >= N.
Shard ParseShard(const std::string& text, const std::string& option = "--shard");

// Processes one frame; returns its rows (at least one). Called from one worker thread only
// (a FrameProcessor may own detectors, which are thread-compatible, not thread-safe).
using FrameProcessor = std::function<std::vector<FrameRow>(int64_t frame)>;
// Makes the processor of worker `worker` (0-based).
using ProcessorFactory = std::function<FrameProcessor(int worker)>;

enum class ProgressMode { kAuto, kBar, kLines, kNone };

struct RunOptions {
  std::string out_dir;
  Shard shard;
  int threads = 0;  // worker threads, 0: hardware concurrency; [0, 256]
  ProgressMode progress = ProgressMode::kAuto;  // kAuto: a bar on a terminal, lines otherwise
  // Identifies the sweep; a restart into a folder holding another fingerprint is refused.
  nlohmann::json fingerprint;
  int64_t stop_after_frames = -1;  // for tests: stop (as if killed) after this many new frames
  // Called with the folder locked, after sweep.json is checked and before the first frame
  // (the sweep's lab.json is written here, so a refused sweep writes nothing).
  std::function<void()> on_start;
  // Called with the folder still locked after the last frame, unless stop_after_frames is set (summary.json and the report are written here, by the lock's holder).
  std::function<void()> on_finish;
};

struct RunCounters {
  int64_t shard_frames = 0;   // frames owned by this shard
  int64_t resumed_frames = 0; // already in frames.csv at start
  int64_t new_frames = 0;     // processed now
  size_t truncated_bytes = 0; // cut tail removed at start
  size_t dropped_rows = 0;    // rows of cut frame records dropped at start (those frames are redone)
  double seconds = 0;
};

// Runs every frame of [0, num_frames) owned by the shard and not yet in frames.csv.
// Returns when all are done (or stop_after_frames is reached). Rethrows the first exception
// a processor throws, after the other workers stop. Holds the folder's FolderLock from before
// the first byte it writes until on_finish has returned. Rows in frames.csv of a frame this
// shard does not own, or outside [0, num_frames), are dropped like cut records.
RunCounters RunFrames(int64_t num_frames, const ProcessorFactory& factory, const RunOptions& options);

// Path helpers.
std::string FramesCsvPath(const std::string& out_dir);
std::string SummaryPath(const std::string& out_dir);
std::string ManifestPath(const std::string& out_dir);

// sweep.json as read back: every key checked, so a hand-edited or damaged file is one
// `sweep.json:key: message` error.
struct SweepManifest {
  nlohmann::json fingerprint;            // an object
  Shard shard;
  int64_t planned_frames = 0;            // >= 0
  std::vector<std::string> merged_from;  // the shard folders of a merge; empty otherwise
};
// Throws Error(path, key, ...) for a missing file, malformed JSON or any key out of form.
SweepManifest ReadSweepManifest(const std::string& path);

// Merges shard folders: checks that their fingerprints agree, that the shards are distinct and
// together complete (a warning list is returned for missing frames), and that every record is
// whole with frame numbers the shard owns; then, holding `out_dir`'s FolderLock, writes
// frames.csv (canonical order) and sweep.json there and calls `finish` (the summary and the
// report) before the lock is released. Returns the merged rows. Throws Error on conflicting
// folders, duplicate rows that differ, an `out_dir` that is one of `dirs` or holds another
// sweep, and a second writer of `out_dir`; nothing is written then.
std::vector<FrameRow> MergeShardFolders(const std::vector<std::string>& dirs,
                                        const std::string& out_dir, nlohmann::json* manifest,
                                        std::vector<std::string>* warnings,
                                        const std::function<void()>& finish = nullptr);

}  // namespace ringsim
