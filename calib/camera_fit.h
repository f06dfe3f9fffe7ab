// `ringsim camera fit`: the camera model (scene/camera_model.h) that makes twins of a user's
// checkerboard photographs look like the photographs.
//
// Step 1. Measure every photo (calib/board_stats.h) over the ideal view at its solved pose.
// Step 2. JPEG quality: from the files' luminance tables (calib/jpeg_quality.h), the most
//         common over the photos; 0 for lossless files.
// Step 3. Saturation (before the tone curve and fall-off, which leave clipped squares out): a
//         paper square is saturated when its level is within 6 DN of the brightest paper square's
//         (saturation is a ceiling) and its noise below 0.35 x the median noise of the paper
//         squares below that band (the full well leaves no noise); with >= 3 such squares
//         and >= 3 below, saturation_dn is their median level, else 255. Strong JPEG on
//         photos of different exposures can pass for saturation (docs/camera_model.md).
// Step 4. Tone curve and black level. With the board's two reflectances known (paper 0.9,
//         ink 0.05, the render's; ratio q), a photo whose paper squares sit at P has its ink
//         at I = black + (P - black) q^(1/gamma), whatever its exposure. When the photos'
//         unclipped paper levels (<= 240 DN) span >= 15 DN, (black, gamma) come from that
//         line over the photos (black 0 and a line through the origin when the intercept
//         would make it negative). Otherwise gamma comes from the shape of the pooled edge
//         profile: with E(d) = E_ink + (E_paper - E_ink) Phi((d - d0) / s),
//         p(d) = (E(d)^(1/gamma) - E_ink^(1/gamma)) / (E_paper^(1/gamma) - E_ink^(1/gamma)),
//         (gamma, s, d0) by grid search on the binned profile (reported either way).
// Step 5. Light fall-off: the unclipped paper squares' levels, made linear with the tone
//         curve, fitted by c_photo (1 + k2 r^2) (c_photo: each photo's light); k4 = 0, as
//         photos rarely reach the corners. White: the median photo's paper level at the
//         squares' median fall-off is exposure 1.
// Step 6. Noise: photon transfer through two points, the median (over photos) ink level and
//         variance and the same for unclipped paper: noise^2 = read^2 + gain (level - black),
//         both terms >= 0.
// Step 7. Blur: the edges' 10-90 widths w = A + B r^2 (B = 0 unless the edges span r^2 by at
//         least 0.2); sigma from w^2 = (2.563 sigma)^2 + 0.8^2 (a Gaussian's 10-90 width is
//         2.563 sigma; the pixel's box alone rises over 0.8 px).
// Step 8. Refinement by simulation: render each fit photo's twin at its own exposure
//         (MatchExposure), measure it like the photo, and correct black so that the ink
//         levels follow (and gamma, for what black cannot take below 0), noise (the
//         variance at each of the two levels scaled by the square root of the photo/twin
//         ratio: half steps) and blur (sigma solved again from step 7's relation with the
//         twin's own excess over the Gaussian in place of 0.8 px). JPEG and noise change what
//         the measurements see; this puts their effect into the model instead of guessing
//         it. `iterations` rounds.
// Step 9. Board shape (calib/board_shape_fit.h): the photographed board's height and in-plane
//         departure from the nominal flat grid, from the photos' detected corners through the
//         (fixed) calibration, degrees by leave-one-photo-out cross-validation. Written to the
//         model file as `board_shape:` (scene/board_shape.h); the twins render it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "calib/board_photo.h"
#include "calib/board_shape_fit.h"
#include "calib/board_stats.h"
#include "calib/board_view.h"
#include "calib/jpeg_quality.h"
#include "scene/camera_model.h"

namespace ringsim {

struct CameraFitOptions {
  static constexpr int kMaxIterations = 50;
  int iterations = 8;        // refinement rounds (step 8), [0, kMaxIterations]
  uint64_t noise_seed = 1;   // noise of the fit's twins (photo i: DeriveSeed(seed, i))
  bool fit_board_shape = true;  // step 9; false: the nominal flat board
  BoardStatsOptions stats;
  BoardShapeFitOptions board_shape;

  void CheckInto(OptionCheck* c) const;
  // The options a user sets (`ringsim camera fit`): throws Error("", key, ...) naming the
  // command-line key when one is out of range.
  void CheckUserOptions() const;
};

// Medians over photos of what BoardImageStats reports (the numbers twins are judged by).
struct BoardStatsSummary {
  double paper_dn = 0, ink_dn = 0;
  double noise_paper_dn = 0, noise_ink_dn = 0;
  double edge_width_px = 0;
};
BoardStatsSummary Summarise(const std::vector<BoardImageStats>& stats);

struct CameraFitSummary {
  CameraModel model;
  int photos = 0;
  double jpeg_table_error = 0;     // of the chosen quality (mean |difference| per entry)
  double tone_rms = 0;             // rms of the profile fit of step 4, in p
  double profile_gamma = 1;        // gamma of the profile fit (the model's when not from levels)
  bool levels_from_exposures = false;  // gamma and black from the photos' (paper, ink) pairs
  int saturated_squares = 0;       // paper squares step 3 found saturated
  std::vector<double> exposures;   // per photo, of its twin (MatchExposure) in the last round
  double vignetting_rms = 0;       // rms relative residual of step 5
  double noise_rms_dn2 = 0;        // rms of the photos' own noise^2 about step 6's line, DN^2
                                   // (before refinement, which works on the twins)
  double width_slope_px = 0;       // B of step 7
  BoardStatsSummary photo;         // measured on the photographs
  BoardStatsSummary twin;          // on the fit's own twins after the last round
  BoardShapeFitSummary board;      // step 9 (flat, no candidates, when not fitted)
};

// The light of a photo relative to the model's reference: the exposure at which its twin's
// paper squares come out at `photo_paper_dn` (the tone curve and fall-off inverted, then
// `rounds` corrections by rendering the twin). Light is the scene's, not the camera's: each
// twin takes its photo's, and is then judged on everything else (ink level, noise, edges).
double MatchExposure(const BoardPhoto& photo, double photo_paper_dn, const CheckerboardLayout& layout,
                     const CameraModel& model, uint64_t noise_seed, const BoardStatsOptions& options,
                     int rounds);

CameraFitSummary FitCameraModel(const std::vector<BoardPhoto>& photos,
                                const CheckerboardLayout& layout, const CameraFitOptions& options);

}  // namespace ringsim
