// The error budget of a sweep run with `error_budget: true` (validate/experiment.h): how much
// each lab source (scene/lab.h) adds to the pose error, from the rows of frames.csv alone
// (each row's group starts "budget=<condition>/").
//
// The error of a row is the estimate against what the lab can measure it against: the
// arm-reported pose when the row has one (so the hand-eye error counts), else the truth. Rows
// without a pose and flips (rotation error above the flip threshold) are left out; they are
// counted. Per detector and condition: n, detection_rate, flips and {mean, rms} of the
// translation (mm) and rotation (deg) error. Per source s and error e:
//   alone    = mean_e(only_s) - mean_e(ideal)   what s adds to an ideal lab
//   marginal = mean_e(lab) - mean_e(without_s)  what fixing s alone would remove from the lab
//   share    = (rms_e(only_s)^2 - rms_e(ideal)^2) / (rms_e(lab)^2 - rms_e(ideal)^2)
//              s's part of the lab's excess variance (independent sources' variances add, so
//              the shares sum to 1 but for interactions; `interaction` is 1 - their sum)
// and for `alone` its 95 % percentile bootstrap interval over frames [alone_lo, alone_hi]
// (BootstrapMeanDifference): paired when the two conditions hold the same frames (the same
// frame seeds and markers, as an error budget's conditions do: validate/experiment.h), else
// the two conditions resampled apart. An interval that holds 0 is "not resolved": these
// frames cannot tell the source's added error from none.
// summary.json's "error_budget" holds these under the same names (validate/summary.h writes
// and reads it).
#pragma once

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "validate/frame_rows.h"

namespace ringsim {

struct ErrorBudgetMeanRms {
  double mean = NAN, rms = NAN;
};

// One condition's rows ("ideal", "lab", "only_<source>", "without_<source>").
struct ErrorBudgetCondition {
  int truths = 0, detected = 0;
  double detection_rate = NAN;
  int posed = 0, flips = 0;
  ErrorBudgetMeanRms translation_mm, rotation_deg;  // over posed rows that are not flips
};

// One source's figures for one error kind (mm or deg).
struct ErrorBudgetShare {
  double only_mean = NAN, without_mean = NAN;
  double alone = NAN, marginal = NAN, share = NAN;  // see above; share NaN when the lab adds no variance
  double alone_lo = NAN, alone_hi = NAN;  // 95 % bootstrap interval of `alone`; NaN with < 2 frames a side
  int alone_pairs = 0;                    // frames paired for the interval; 0: unpaired

  // The interval excludes 0.
  bool Resolved() const { return alone_lo > 0 || alone_hi < 0; }
};

struct BootstrapOptions {
  int resamples = 2000;  // bootstrap resamples, [100, 10^6]
  double level = 0.95;   // two-sided coverage of the interval, (0, 1)
  uint64_t seed = 1;     // the resampling's stream
};

struct DifferenceInterval {
  double lo = NAN, hi = NAN;
};

// Percentile bootstrap interval of mean(a) - mean(b) (Efron & Tibshirani, "An Introduction to
// the Bootstrap", 1993, ch. 13). paired: a[i] and b[i] are one frame under two conditions
// (sizes equal) and the differences are resampled; else a and b are resampled apart. NaN
// bounds when a side has fewer than 2 values.
DifferenceInterval BootstrapMeanDifference(const std::vector<double>& a, const std::vector<double>& b, bool paired,
                                          const BootstrapOptions& options = BootstrapOptions());

struct ErrorBudgetSource {
  std::string source;
  ErrorBudgetShare translation_mm, rotation_deg;
};

struct ErrorBudgetTotal {
  double ideal_mean = NAN, lab_mean = NAN, excess = NAN;
  double interaction = NAN;  // 1 - the sum of the sources' finite shares
};

struct ErrorBudgetDetector {
  std::map<std::string, ErrorBudgetCondition> conditions;  // the conditions the rows hold
  std::vector<ErrorBudgetSource> sources;                  // in ErrorBudget::sources' order
  ErrorBudgetTotal total_translation_mm, total_rotation_deg;
};

struct ErrorBudget {
  std::string reference;             // "arm" (some row has the arm-reported pose) or "truth"
  std::vector<std::string> sources;  // in the order their only_ conditions first appear
  std::map<std::string, ErrorBudgetDetector> detectors;
};

// The condition of a row's group ("budget=lab/p3/m0" -> "lab"), "" when it has none.
std::string BudgetCondition(const std::string& group);

// The budget; nullopt when no row carries a condition.
std::optional<ErrorBudget> ComputeErrorBudget(const std::vector<FrameRow>& rows);

}  // namespace ringsim
