// A user's detector as a program in any language (DESIGN §8, "Detector commands"): ringsim
// starts the command once per worker and speaks one JSON line per frame over its stdin and
// stdout.
//
//   ringsim -> command (stdin), one line per frame:
//     {"frame": 12, "image": "/abs/path/000012.png", "camera": {...DESIGN §5 camera...},
//      "size_m": 0.09, "family": "aruco"}
//   command -> ringsim (stdout), one line per request, in order:
//     {"detections": [{...detection, detector/detection_json.h...}, ...]}  or  {"error": "..."}
//
// `image` is an absolute path to a PNG: the sweep's saved image when it keeps its images (as
// stored, 8 or 16 bit), otherwise the 8-bit grey image the built-in detectors see, written to
// a private temporary folder and removed after the reply. The command's stderr goes to a file
// in that folder; its last line joins the message when the command fails.
//
// Failure (the command cannot start, exits, is killed, closes stdout, writes no line within
// timeout_s of the request, writes a line that is no JSON object of the form above, an
// invalid detection, or {"error": ...}) throws Error(file, key, "frame N: command 'WORDS':
// what"), with file and key those of the experiment's entry. A failed command is killed
// (SIGKILL) and reaped at once, so no call ever waits longer than timeout_s; the destructor
// closes stdin, waits up to kExitGrace_s for the command to exit, then kills and reaps it.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

#include "core/option_check.h"
#include "validate/frame_detector.h"

namespace ringsim {

struct CommandDetectorOptions {
  // The program and its arguments, passed to execvp as they are (no shell). A first word
  // holding a '/' is a path (relative: to working_dir); otherwise PATH is searched.
  std::vector<std::string> command;
  // The family every detection must have (the frame's markers of it are the truth), [a-z0-9_]+.
  std::string family;
  // Seconds a reply may take, counted from the request; the first request also covers the
  // command's start-up. (0, 86400].
  double timeout_s = 10;
  // The command's working directory: the experiment file's folder ("" keeps ringsim's).
  std::string working_dir;
  // Where the entry was written, for messages: the experiment file and its key path
  // ("detectors[1]").
  std::string file, key;

  // The first field out of range as (key + ".<field>", reason); ThrowIfInvalid(options, file)
  // turns it into the Error naming the experiment file.
  void CheckInto(OptionCheck* c) const;
  // The command as the report and messages show it: the words joined by spaces.
  std::string Words() const;
};

// How long the destructor lets a command exit by itself after its stdin closes, s.
constexpr double kExitGrace_s = 2.0;
// The longest reply line read, bytes: a longer one is refused as garbage rather than
// buffered without end.
constexpr size_t kMaxReplyBytes = size_t{64} << 20;

class CommandDetector : public FrameDetector {
 public:
  explicit CommandDetector(CommandDetectorOptions options);
  ~CommandDetector() override;
  CommandDetector(const CommandDetector&) = delete;
  CommandDetector& operator=(const CommandDetector&) = delete;

  // Starts the command on the first call. Detections of another family than options.family
  // are refused as an invalid reply.
  std::vector<MarkerDetection> Detect(const FrameInput& input) override;
  // The request-to-reply time of the last Detect (the command's start-up included on the
  // first), ms: writing the temporary image is ringsim's work, not the detector's.
  std::optional<double> LastTimeMs() const override { return last_time_ms_; }

  // The child's process id, -1 when none runs (tests).
  pid_t pid() const { return pid_; }

 private:
  void Start(int64_t frame);
  // Kills (SIGKILL) and reaps the child and closes the pipes; returns how it ended, as a
  // message ("exited with status 3", "was killed by signal 9"), "" when none ran.
  std::string Stop(bool kill_now);
  [[noreturn]] void Fail(int64_t frame, const std::string& what, bool add_stderr);
  std::string StderrTail() const;

  CommandDetectorOptions options_;
  std::string temp_dir_;  // private (0700) folder for images and the command's stderr
  pid_t pid_ = -1;
  int to_child_ = -1;    // the command's stdin, write end
  int from_child_ = -1;  // the command's stdout, read end
  std::string buffer_;   // bytes read past the last reply line
  std::optional<double> last_time_ms_;
};

// The factory of ExperimentDetector::make for a command entry: one CommandDetector per worker.
FrameDetectorFactory MakeCommandDetectorFactory(const CommandDetectorOptions& options);

}  // namespace ringsim
