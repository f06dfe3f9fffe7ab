// `ringsim twin`: the digital twin of a board photograph (the same camera, pose and board,
// rendered through a fitted camera model) and the statistics of photo and twin side by side.
//
// The corner reprojection RMS is measured the same way on both: the checkerboard detector
// finds the corners, the pose is solved from them with the calibration on the nominal flat
// board, and the RMS is over the 54 (or however many) corners at that pose. The twin is
// rendered with that calibration exactly and with the board shape the fit estimated
// (scene/board_shape.h; flat when the model file has none), at the photo's pose solved on
// that shape, so its RMS is the detector's noise plus what the shape leaves at a flat-board
// pose; the photo's also holds whatever else the nominal board and the calibration miss.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calib/board_shape_fit.h"
#include "calib/board_stats.h"
#include "calib/camera_fit.h"
#include "detector/detector.h"
#include "scene/camera_model.h"

namespace ringsim {

struct TwinResult {
  std::string photo_path;
  bool in_fit = false;                 // the model was fitted on this photo
  double relative_exposure = 1;        // the twin's light (MatchExposure, calib/camera_fit.h)
  ImageU8 twin;                        // the twin image
  Scene scene;                         // the twin's scene (board view + camera model)
  BoardImageStats photo_stats, twin_stats;
  double photo_corner_rms_px = 0;
  std::optional<double> twin_corner_rms_px;  // nullopt: the detector found no board in the twin
  bool shaped = false;                       // the twin's board has a (non-flat) shape
  // The photo's corner RMS at its pose on the fitted shape (= photo_corner_rms_px up to the
  // solver when flat): how much of the photo's RMS the shape explains.
  double photo_corner_rms_on_shape_px = 0;
};

// The twin of `photo`: its ideal view, printed with `shape` at the photo's pose solved on that
// shape (the photo's own view when flat), through `model` at the photo's exposure
// (MatchExposure), noise from `noise_seed`; photo and twin measured over that view.
TwinResult MakeTwin(const BoardPhoto& photo, const CameraModel& model, const BoardShape& shape,
                    const CheckerboardLayout& layout, Detector& detector, uint64_t noise_seed,
                    const BoardStatsOptions& options = {});

// The done-when figures over the photos that were not in the fit (all photos when every one
// was): medians of twin/photo ratios and of |twin - photo| level differences.
struct TwinJudgement {
  int photos = 0;                      // photos judged
  double noise_paper_ratio = 0, noise_ink_ratio = 0;   // median twin / photo
  double edge_width_ratio = 0;                         // median twin / photo
  double paper_level_diff_dn = 0, ink_level_diff_dn = 0;  // median |twin - photo|
  double corner_rms_ratio = 0;                         // median twin / photo
  // Median twin / photo noise per band and per level bin (calib/noise_spectrum.h), over the
  // judged photos that have the bin in both images; NaN when none has.
  std::array<NoiseBands, kNoiseLevelBins> band_ratio{};  // [bin][band]
  std::array<double, kNoiseLevelBins> level_ratio{};
  std::array<int, kNoiseLevelBins> level_photos{};  // photos behind each level_ratio
  bool held_out = false;               // true: judged on photos the fit did not see
  // The twins' targets: ratios in [0.8, 1.25] for noise and width, levels within 10 DN, RMS within 2x.
  bool noise_ok = false, width_ok = false, levels_ok = false, rms_ok = false;
  // Every band and noise of every level bin some photo has within 15 % (ratio in [0.85, 1.15]).
  bool spectrum_ok = false;
};
TwinJudgement JudgeTwins(const std::vector<TwinResult>& results);

// report.md: the model, one row per photo (photo | twin for each statistic), the judgement.
std::string TwinReportMarkdown(const std::vector<TwinResult>& results, const CameraModel& model,
                               const BoardShape& shape, const std::string& model_path,
                               const TwinJudgement& judgement);
// twin_stats.json: the same numbers.
nlohmann::json TwinReportJson(const std::vector<TwinResult>& results, const TwinJudgement& judgement);

}  // namespace ringsim
