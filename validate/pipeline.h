// The two runs users start: a sweep from an experiment config (render -> detect -> match ->
// rows) and validation of an existing labelled dataset (read -> detect -> match -> rows).
// Both write frames.csv and sweep.json through RunFrames, then summary.json and the report.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/image.h"
#include "validate/experiment.h"
#include "validate/summary.h"
#include "validate/sweep_runner.h"

namespace ringsim {

struct PipelineOptions {
  Shard shard;
  int threads = 0;  // frame workers, 0: all cores (each frame renders on one thread)
  ProgressMode progress = ProgressMode::kAuto;
  bool write_report = true;  // report.md / report.html beside summary.json
  int64_t stop_after_frames = -1;  // tests: stop as if killed after this many new frames
};

RunCounters RunExperiment(const Experiment& experiment, const std::string& out_dir,
                       const PipelineOptions& options);

// Validates the detectors on a labelled dataset. `detectors`: built-ins (DatasetDetector) and
// a user's (RecordedDetector of validate/recorded_detections.h, ...), labels distinct. Frame
// index = the label's NNNNNN. `input_files`: files beyond the labels whose bytes the
// fingerprint includes (detection files, exports), so an edited one is not resumed.
RunCounters RunDatasetValidation(const std::string& dataset_dir, const std::vector<ExperimentDetector>& detectors,
                              const std::string& out_dir, const PipelineOptions& options,
                              const std::set<std::string>& input_files = {});

// A built-in detector by its label as ParseDetectorSpec reads it (ring, ring_paper, ...);
// throws Error("", "--detector", ...) for an unknown one.
ExperimentDetector DatasetDetector(const std::string& label);

// Reads out_dir/frames.csv, writes summary.json (and the report when asked). `sources`: by
// detector label, where a user's detector's detections came from (DetectorSummary::source).
void FinishOutput(const std::string& out_dir, const SummaryInfo& info, bool write_report,
                  const std::string& experiment_file,
                  const std::map<std::string, std::string>& sources = {});

// The keys a sweep adds to a frame's truth beyond the contract (render/frame_truth.h):
// experiment, group, sweep (point and axis values), lab_condition, the lab's sources and,
// with an arm, each marker's arm_cam_from_marker (the commanded pose).
void AddSweepKeys(const Experiment& experiment, const FramePlan& plan,
                  const std::vector<Rigid3d>& commanded, FrameTruth* truth);

}  // namespace ringsim
