// CommandDetector (validate/command_detector.h): the protocol round trip with a small program
// that answers from what it was sent, every way a command can fail (each stops with one
// message naming the frame and the command, within a bounded time, the child reaped), and
// the experiment's `{name, command, family, timeout_s}` entry.
#include "validate/command_detector.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "core/image.h"
#include "tests/test_util.h"
#include "validate/experiment.h"
#include "validate/pipeline.h"

namespace ringsim {
namespace {

using Clock = std::chrono::steady_clock;
using ::ringsim::testing::ErrorOf;
using ::ringsim::testing::MakeTempDir;
using ::ringsim::testing::SourcePath;

// The longest any failing call may take: the timeout under test plus kExitGrace_s and slack
// for a loaded machine; a hang would take the command's own 30-60 s sleep.
constexpr double kBoundS = 10.0;

CameraIntrinsics TestCamera() {
  CameraIntrinsics c;
  c.width = 64;
  c.height = 48;
  c.fx = 100;
  c.fy = 101;
  c.cx = 31.5;
  c.cy = 23.5;
  return c;
}

struct Frame {
  ImageU8 image{64, 48};
  CameraIntrinsics camera = TestCamera();
  FrameInput input;
  explicit Frame(int64_t frame, double size_m = 0.09) {
    for (int y = 0; y < image.height(); ++y) {
      for (int x = 0; x < image.width(); ++x) image(x, y) = static_cast<uint8_t>((x * 7 + y * 3) & 0xff);
    }
    input.frame = frame;
    input.image = &image;
    input.camera = &camera;
    input.size_m = size_m;
  }
};

CommandDetectorOptions Sh(const std::string& script, double timeout_s = 5) {
  CommandDetectorOptions o;
  o.command = {"sh", "-c", script};
  o.family = "aruco";
  o.timeout_s = timeout_s;
  o.file = "exp.yaml";
  o.key = "detectors[1]";
  return o;
}

bool Alive(pid_t pid) { return pid > 0 && (::kill(pid, 0) == 0 || errno != ESRCH); }

// The message of a Detect that must fail, with how long it took.
std::string FailingDetect(const CommandDetectorOptions& options, int64_t frame, double* seconds,
                          pid_t* pid = nullptr) {
  CommandDetector detector(options);
  Frame f(frame);
  const auto t0 = Clock::now();
  const std::string message = ErrorOf([&] { detector.Detect(f.input); });
  *seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (pid != nullptr) *pid = detector.pid();
  return message;
}

void ExpectNamesFrameAndCommand(const std::string& message, int64_t frame, const std::string& words) {
  EXPECT_NE(message.find("exp.yaml:detectors[1]: frame " + std::to_string(frame) + ": command '" + words + "'"),
            std::string::npos)
      << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

// Answers each request with one detection built from it: id = frame, center_px = (size in mm,
// fx), and a keypoint at (PNG width, PNG height) read from the image file's IHDR, so the test
// sees that every field arrived and the image is the frame's PNG.
const char* kEchoScript = R"(
import json, struct, sys
for line in sys.stdin:
    r = json.loads(line)
    with open(r["image"], "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", head
    w, h = struct.unpack(">II", head[16:24])
    d = {"family": r["family"], "id": r["frame"], "center_px": [r["size_m"] * 1000, r["camera"]["fx"]],
         "keypoints": [{"name": "top_left", "image_px": [w, h]}]}
    print(json.dumps({"detections": [d]}), flush=True)
)";

TEST(CommandDetector, RequestFieldsReachTheCommandAndItsReplyIsParsed) {
  CommandDetectorOptions o;
  o.command = {"python3", "-c", kEchoScript};
  o.family = "aruco";
  o.timeout_s = 30;
  CommandDetector detector(o);
  pid_t first_pid = -1;
  for (int64_t frame : {4, 9, 13}) {
    Frame f(frame, /*size_m=*/0.05 + 0.01 * static_cast<double>(frame));
    const auto detections = detector.Detect(f.input);
    ASSERT_EQ(detections.size(), 1u);
    EXPECT_EQ(detections[0].family, "aruco");
    EXPECT_EQ(detections[0].id, frame);
    EXPECT_NEAR(detections[0].centre_px.x(), f.input.size_m * 1000, /*tol=*/1e-9);
    EXPECT_EQ(detections[0].centre_px.y(), f.camera.fx);
    ASSERT_EQ(detections[0].keypoints.size(), 1u);
    EXPECT_EQ(detections[0].keypoints[0].image_px.x(), f.image.width());
    EXPECT_EQ(detections[0].keypoints[0].image_px.y(), f.image.height());
    ASSERT_TRUE(detector.LastTimeMs().has_value());
    // One process per detector (per worker), however many frames.
    if (first_pid < 0) first_pid = detector.pid();
    EXPECT_EQ(detector.pid(), first_pid);
  }
}

TEST(CommandDetector, SavedImagePathIsSentAbsolute) {
  const std::string dir = MakeTempDir("command_saved");
  {
    std::ofstream(dir + "/frame.png") << "x";
  }
  // Replies with the path it was given as a keypoint name.
  CommandDetectorOptions o;
  o.command = {"python3", "-c",
               "import json,sys\nfor l in sys.stdin:\n r=json.loads(l)\n print(json.dumps({'detections': "
               "[{'family': 'aruco', 'id': 0, 'keypoints': [{'name': r['image'], 'image_px': [0, 0]}]}]}), flush=True)"};
  o.family = "aruco";
  CommandDetector detector(o);
  Frame f(0);
  f.input.image_path = dir + "/./frame.png";
  const auto detections = detector.Detect(f.input);
  ASSERT_EQ(detections.size(), 1u);
  EXPECT_EQ(detections[0].keypoints[0].name, dir + "/frame.png");
}

TEST(CommandDetector, TheCommandInheritsNoOtherDescriptor) {
  // A descriptor the process opened without O_CLOEXEC (as a lock or an output file may be).
  const int fd = ::open("/dev/null", O_RDONLY);
  ASSERT_GE(fd, 3);
  CommandDetectorOptions o;
  o.command = {"python3", "-c",
               "import json, os, sys\nfor l in sys.stdin:\n try:\n  os.fstat(" + std::to_string(fd) +
                   ")\n  print(json.dumps({'error': 'inherited'}), flush=True)\n except OSError:\n"
                   "  print(json.dumps({'detections': []}), flush=True)"};
  o.family = "aruco";
  CommandDetector detector(o);
  Frame f(0);
  EXPECT_EQ(ErrorOf([&] { detector.Detect(f.input); }), "<no error>");
  ::close(fd);
}

TEST(CommandDetector, ExitingAtOnceStopsWithItsStatusAndStderr) {
  double seconds = 0;
  const std::string message = FailingDetect(Sh("echo 'no model file' >&2; exit 3"), 5, &seconds);
  ExpectNamesFrameAndCommand(message, 5, "sh -c echo 'no model file' >&2; exit 3");
  EXPECT_NE(message.find("exited with status 3"), std::string::npos) << message;
  EXPECT_NE(message.find("no model file"), std::string::npos) << message;
  EXPECT_LT(seconds, kBoundS);
}

TEST(CommandDetector, SleepingPastTheTimeoutIsKilledInTime) {
  double seconds = 0;
  pid_t pid = -1;
  const std::string message = FailingDetect(Sh("sleep 60", /*timeout_s=*/0.4), 2, &seconds, &pid);
  ExpectNamesFrameAndCommand(message, 2, "sh -c sleep 60");
  EXPECT_NE(message.find("no reply within timeout_s = 0.4 s"), std::string::npos) << message;
  EXPECT_GE(seconds, 0.4);
  EXPECT_LT(seconds, 0.4 + kBoundS);
  EXPECT_EQ(pid, -1);  // killed and reaped before the throw
}

TEST(CommandDetector, GarbageIsRefused) {
  double seconds = 0;
  const std::string message = FailingDetect(Sh("read l; echo 'detections: none'; sleep 60"), 7, &seconds);
  ExpectNamesFrameAndCommand(message, 7, "sh -c read l; echo 'detections: none'; sleep 60");
  EXPECT_NE(message.find("not JSON: 'detections: none'"), std::string::npos) << message;
  EXPECT_LT(seconds, kBoundS);
}

TEST(CommandDetector, ReplyOfTheWrongShapeIsRefused) {
  double seconds = 0;
  const std::string message = FailingDetect(Sh("read l; echo '[1, 2]'"), 1, &seconds);
  EXPECT_NE(message.find("expected {\"detections\": [...]}"), std::string::npos) << message;
}

TEST(CommandDetector, NanAndMisspeltKeysAreRefusedAsInvalidDetections) {
  // NaN as Python's json.dumps writes it and an overflowing number (no JSON numbers), a
  // reflection for a rotation, a misspelt key, another family.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"detections": [{"family": "aruco", "id": 0, "center_px": [NaN, 1], "cam_from_marker": null, "keypoints": [{"name": "a", "image_px": [1, 2]}]}]})",
       "not JSON"},
      {R"({"detections": [{"family": "aruco", "id": 0, "keypoints": [{"name": "a", "image_px": [1e999, 2]}]}]})",
       "not JSON"},
      {R"({"detections": [{"family": "aruco", "id": 0, "center_px": [1, 2], "cam_from_marker": {"rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "translation_m": [0, 0, 1]}}]})",
       "wrote an invalid detection: reply:detections[0].cam_from_marker"},
      {R"({"detections": [{"family": "aruco", "id": 0, "keypionts": [{"name": "a", "image_px": [1, 2]}]}]})",
       "detections[0].keypionts: unknown key"},
      {R"({"detections": [{"family": "ring", "id": 0, "keypoints": [{"name": "A", "image_px": [1, 2]}]}]})",
       "family 'ring'"},
  };
  for (const auto& [reply, expected] : cases) {
    double seconds = 0;
    const std::string message = FailingDetect(Sh("read l; echo '" + reply + "'; sleep 60"), 11, &seconds);
    EXPECT_NE(message.find("exp.yaml:detectors[1]: frame 11: command 'sh -c"), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
    EXPECT_LT(seconds, kBoundS);
  }
}

TEST(CommandDetector, AnErrorReplyStopsWithItsText) {
  double seconds = 0;
  const std::string message = FailingDetect(Sh(R"(read l; echo '{"error": "model not loaded"}')"), 3, &seconds);
  EXPECT_NE(message.find("reported an error: model not loaded"), std::string::npos) << message;
}

TEST(CommandDetector, ClosingStdoutStopsAndTheCommandIsReaped) {
  double seconds = 0;
  pid_t pid = -1;
  const std::string message = FailingDetect(Sh("exec 1>&-; sleep 60"), 0, &seconds, &pid);
  ExpectNamesFrameAndCommand(message, 0, "sh -c exec 1>&-; sleep 60");
  EXPECT_NE(message.find("closed its stdout"), std::string::npos) << message;
  EXPECT_LT(seconds, kExitGrace_s + kBoundS);
  EXPECT_EQ(pid, -1);
}

TEST(CommandDetector, ClosingStdinMidRequestDoesNotKillRingsim) {
  // The command closes its stdin and exits after a pause: the next write gets EPIPE (SIGPIPE
  // blocked), not a signal that would end the test process.
  CommandDetector detector(Sh(R"(read l; echo '{"detections": []}'; exec 0<&-; sleep 0.2; exit 4)"));
  Frame f(0);
  EXPECT_TRUE(detector.Detect(f.input).empty());
  ::usleep(500 * 1000);
  Frame g(1);
  const std::string message = ErrorOf([&] { detector.Detect(g.input); });
  EXPECT_NE(message.find("frame 1: command"), std::string::npos) << message;
  EXPECT_NE(message.find("status 4"), std::string::npos) << message;
}

TEST(CommandDetector, UnknownProgramCannotStart) {
  CommandDetectorOptions o = Sh("");
  o.command = {"/nonexistent/ringsim_no_such_program"};
  double seconds = 0;
  const std::string message = FailingDetect(o, 6, &seconds);
  EXPECT_NE(message.find("frame 6: command '/nonexistent/ringsim_no_such_program' cannot start"), std::string::npos)
      << message;
}

TEST(CommandDetector, DestructorKillsACommandThatIgnoresEndOfInput) {
  auto detector = std::make_unique<CommandDetector>(Sh(R"(trap '' TERM; read l; echo '{"detections": []}'; sleep 60)"));
  Frame f(0);
  EXPECT_TRUE(detector->Detect(f.input).empty());
  const pid_t pid = detector->pid();
  ASSERT_TRUE(Alive(pid));
  const auto t0 = Clock::now();
  detector.reset();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_FALSE(Alive(pid));
  EXPECT_LT(seconds, kExitGrace_s + kBoundS);
}

TEST(CommandDetectorOptions, CheckNamesTheKey) {
  CommandDetectorOptions o = Sh("true");
  o.timeout_s = 0;
  EXPECT_EQ(ErrorOf([&] { ThrowIfInvalid(o, o.file); }), "exp.yaml:detectors[1].timeout_s: must be in (0, 86400], got 0.000000");
  o = Sh("true");
  o.family = "ArUco";
  EXPECT_NE(ErrorOf([&] { ThrowIfInvalid(o, o.file); }).find("detectors[1].family: expected a marker family name"), std::string::npos);
  o = Sh("true");
  o.command.clear();
  EXPECT_EQ(ErrorOf([&] { ThrowIfInvalid(o, o.file); }), "exp.yaml:detectors[1].command: expected a non-empty list of words");
}

// ---------------------------------------------------------------------------------------
// The experiment's entry.

std::string WriteExperiment(const std::string& dir, const std::string& detectors) {
  const std::string path = dir + "/exp.yaml";
  std::ofstream(path) << "name: cmd\nscene: " << SourcePath("tests/user_detector/scene.yaml")
                      << "\nmarkers: [{family: aruco, id: 3, size_mm: 90}]\ndetectors: " << detectors
                      << "\nsweep: {distance_m: [0.8, 1.0]}\nseed: 3\n";
  return path;
}

TEST(CommandExperiment, EntryIsParsedAndItsWordsJoinTheFingerprint) {
  const std::string dir = MakeTempDir("command_experiment");
  const Experiment a = LoadExperiment(
      WriteExperiment(dir, "[aruco, {name: mine, command: [python3, det.py], family: aruco, timeout_s: 3}]"));
  ASSERT_EQ(a.detectors.size(), 2u);
  EXPECT_EQ(a.detectors[1].label, "mine");
  EXPECT_EQ(a.detectors[1].Family(), "aruco");
  EXPECT_EQ(a.detectors[1].source, "command: python3 det.py");
  EXPECT_FALSE(a.detectors[1].BuiltIn());
  // The same file with other words is another sweep, also through --detectors.
  const Experiment b = LoadExperiment(
      WriteExperiment(dir, "[aruco, {name: mine, command: [python3, det2.py], family: aruco, timeout_s: 3}]"));
  EXPECT_NE(a.fingerprint, b.fingerprint);
  ExperimentOverrides o1, o2;
  o1.detectors = "[{name: mine, command: [sh, a.sh], family: aruco}]";
  o2.detectors = "[{name: mine, command: [sh, b.sh], family: aruco}]";
  EXPECT_NE(LoadExperiment(dir + "/exp.yaml", "", o1).fingerprint, LoadExperiment(dir + "/exp.yaml", "", o2).fingerprint);
}

TEST(CommandExperiment, BadEntriesNameTheirKey) {
  const std::string dir = MakeTempDir("command_experiment_bad");
  const std::string p = dir + "/exp.yaml";
  auto error_of = [&](const std::string& entry) {
    WriteExperiment(dir, "[" + entry + "]");
    return ErrorOf([&] { LoadExperiment(p); });
  };
  EXPECT_NE(error_of("{name: mine, command: [sh], family: aruco, timeout: 3}").find(p + ":detectors[0]"),
            std::string::npos);
  EXPECT_NE(error_of("{name: mine, command: [sh], family: aruco, timeout_s: 0}").find(p + ":detectors[0].timeout_s"),
            std::string::npos);
  EXPECT_NE(error_of("{name: mine, command: sh, family: aruco}").find(p + ":detectors[0].command: expected a list"),
            std::string::npos);
  EXPECT_NE(error_of("{name: aruco, command: [sh], family: aruco}").find("built-in detector's name"), std::string::npos);
  EXPECT_NE(error_of("{name: mine, command: [sh], family: ring}").find("no detector for marker 0"), std::string::npos);
  EXPECT_NE(error_of("{name: mine, command: [sh], family: aruco}, {name: mine, command: [sh], family: aruco}")
                .find("label 'mine' used twice"),
            std::string::npos);
}

TEST(CommandExperiment, AFailingCommandStopsTheSweepNamingFileFrameAndCommand) {
  // The command answers frame 0 with no detections, then exits: the sweep stops at frame 1
  // with the message, and frame 0 stays in frames.csv. The command runs in the experiment's
  // folder, so its relative script path works.
  const std::string dir = MakeTempDir("command_sweep");
  std::ofstream(dir + "/once.sh") << "read l; echo '{\"detections\": []}'; read l; exit 9\n";
  const std::string path = WriteExperiment(dir, "[{name: mine, command: [sh, once.sh], family: aruco, timeout_s: 20}]");
  const Experiment e = LoadExperiment(path);
  PipelineOptions options;
  options.threads = 1;
  options.progress = ProgressMode::kNone;
  const auto t0 = Clock::now();
  const std::string message = ErrorOf([&] { RunExperiment(e, dir + "/out", options); });
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 60.0);
  EXPECT_NE(message.find(path + ":detectors[0]: frame 1: command 'sh once.sh' "), std::string::npos) << message;
  EXPECT_NE(message.find("exited with status 9"), std::string::npos) << message;
  std::ifstream csv(dir + "/out/frames.csv");
  std::string header, row;
  std::getline(csv, header);
  ASSERT_TRUE(static_cast<bool>(std::getline(csv, row)));
  EXPECT_EQ(row.rfind("0,mine,", 0), 0u) << row;
}

}  // namespace
}  // namespace ringsim
