// Per-frame results: one row per (frame, detector, truth marker of the detector's family) in
// frames.csv, and the pipeline from (label, detections) to rows.
//
// A frame with no truth marker of a detector's family still gets one row (marker = -1) that
// carries the detector's false positives, so every (frame, detector) pair that ran leaves a
// trace and a restarted sweep can tell finished frames from unfinished ones. False positives
// and the detector's time are written on the row with the lowest marker index of the pair.
//
// Numbers are written with 17 significant digits, so reading a row back gives the same
// doubles and a summary from merged shards equals the one from a single run.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/rigid3d.h"
#include "detector/detection.h"
#include "validate/frame_label.h"
#include "validate/metrics.h"

namespace ringsim {

// The sweep-axis values of a frame (nominal, as configured; NaN when not swept).
struct SweepValues {
  int point = 0;  // index of the sweep point (combination of axis values)
  double distance_m = NAN, yaw_deg = NAN, pitch_deg = NAN, roll_deg = NAN;
  double exposure_us = NAN, size_mm = NAN, offset_x_mm = NAN, offset_y_mm = NAN;
  double width_px = NAN, height_px = NAN;
};

struct FrameRow {
  int64_t frame = 0;
  std::string detector;  // the detector's label in the experiment (e.g. "ring", "ring_paper")
  int marker = -1;       // index of the truth marker in the label, -1: none of this family
  std::string family;
  int id = -1;
  std::string group;  // relative-protocol group; "" none
  uint64_t seed = 0;
  SweepValues sweep;
  bool detected = false;  // matched with the right id
  bool wrong_id = false;
  bool has_pose = false;
  int false_positives = 0;
  bool flip = false;  // rotation error above the flip threshold
  Rigid3d truth;      // cam_from_marker (identity when marker = -1)
  Rigid3d estimate;   // valid when has_pose
  bool has_arm = false;
  Rigid3d arm;        // arm-reported cam_from_marker, when has_arm
  PoseError error;    // estimate vs truth, when has_pose
  double keypoint_error_px = NAN;
  double reprojection_px = NAN;
  double visible_fraction = 1;
  double time_ms = NAN;  // the detector's wall time on the frame (on the lowest-marker row)
  // The matched ring detection's ring shapes (MarkerDetection::ring_shapes, paper 5.1), by
  // ring A..E; NaN when not detected, not a ring, or the detector did not measure them.
  std::array<double, 5> ring_h{NAN, NAN, NAN, NAN, NAN};
  std::array<double, 5> ring_delta_phi_deg{NAN, NAN, NAN, NAN, NAN};
  std::array<double, 5> ring_u_over_v{NAN, NAN, NAN, NAN, NAN};
  // The id of the detection on this truth marker: `id` when detected, the other id when
  // wrong_id, -1 when missed (the confusion matrix's column).
  int decoded_id = -1;
  // Ring detections on this truth marker (right or wrong id): the t that the detection's own
  // keypoints give, t = RingTForCrossRatio(R(A, E, F, C)) (core/marker_geometry.h), the value
  // the detector's id check compares with the code book. NaN otherwise.
  double ring_t = NAN;
  // How many rows the frame's record holds in all, the same on each of its rows, so a reader
  // can tell a whole record from one cut at a line boundary; 0: not known (rows
  // not written by a sweep), taken as whole.
  int frame_rows = 0;
  // The detector used up its time budget on this frame (Detector::LastOverBudget; the
  // checkerboard's time_budget_ms): its search stopped early, so a miss may be the budget's.
  // The same on every row of the (frame, detector); frames.csv's last column.
  bool over_budget = false;

  double distance_m() const { return truth.translation.norm(); }
};

struct RowOptions {
  MatchOptions match;
  double flip_threshold_deg = 30;  // rotation error above which a pose counts as flipped, (0, 180]
};

// Rows of one (frame, detector): matches `detections` to the label's markers of `family`.
std::vector<FrameRow> MakeFrameRows(int64_t frame, const std::string& detector,
                                    const std::string& family, const FrameTruth& label,
                                    const std::vector<MarkerDetection>& detections,
                                    double detect_time_ms, const SweepValues& sweep,
                                    const RowOptions& options);

// CSV. The header names every column; ParseRowLine throws Error(file, "line N", ...) on a
// malformed line (wrong column count, bad number).
std::string FramesCsvHeader();
std::string FormatRowLine(const FrameRow& row);  // with the trailing '\n'
FrameRow ParseRowLine(const std::string& line, const std::string& file, int line_number);

// Reads a frames.csv. A last line without '\n' (a write cut short by a kill) is dropped and
// reported through `partial_tail_bytes` (its length, 0 when the file ends cleanly).
// `row_lines`, when given, receives each returned row's line as it is in the file (with its
// newline), so a resume can rewrite the file keeping the bytes of the rows it keeps.
std::vector<FrameRow> ReadFramesCsv(const std::string& path, size_t* partial_tail_bytes = nullptr,
                                    std::vector<std::string>* row_lines = nullptr);

// Frames whose record in `rows` is whole: every frame whose number of rows equals their
// frame_rows (or whose frame_rows is 0).
std::set<int64_t> WholeFrames(const std::vector<FrameRow>& rows);

// Rows ordered by (frame, detector, marker): the canonical order summaries are computed in.
void SortRows(std::vector<FrameRow>* rows);

}  // namespace ringsim
