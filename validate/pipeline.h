// The two runs users start: a sweep from an experiment config (render -> detect -> match ->
// rows) and validation of an existing labelled dataset (read -> detect -> match -> rows).
// Both write frames.csv and sweep.json through RunFrames, then summary.json and the report.
#pragma once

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

RunStats RunExperiment(const Experiment& experiment, const std::string& out_dir,
                       const PipelineOptions& options);

// `detectors`: labels as ParseDetectorSpec reads them (ring, ring_paper, ...). Frame index = the
// label's NNNNNN.
RunStats RunDatasetValidation(const std::string& dataset_dir, const std::vector<std::string>& detectors,
                              const std::string& out_dir, const PipelineOptions& options);
// The same with a user's detectors (ExperimentDetector::make set) after the named ones. A
// user detector whose `family` is "" takes the family of the dataset's markers when they all
// have one (Error otherwise). Their labels, families and sources join the fingerprint.
RunStats RunDatasetValidation(const std::string& dataset_dir, const std::vector<std::string>& detectors,
                              std::vector<ExperimentDetector> user_detectors, const std::string& out_dir,
                              const PipelineOptions& options);

// Reads out_dir/frames.csv, writes summary.json (and the report when asked).
void FinishOutput(const std::string& out_dir, const SummaryInfo& info, bool write_report,
                  const std::string& experiment_file);

// The keys a sweep adds to a frame's truth beyond the contract (render/frame_truth.h):
// experiment, group, sweep (point and axis values), lab_condition, the lab's sources and,
// with an arm, each marker's arm_cam_from_marker (the commanded pose).
void AddSweepKeys(const Experiment& experiment, const FramePlan& plan,
                  const std::vector<Rigid3d>& commanded, FrameTruth* truth);

}  // namespace ringsim
