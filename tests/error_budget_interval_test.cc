// The error budget's bootstrap intervals (validate/error_budget.h): on seeded synthetic data
// with a known difference the 95 % interval covers it in about 95 % of replicates, paired and
// unpaired; with no difference a source is "not resolved" but in about 5 % of replicates; the
// budget pairs the frames two conditions share and resamples them apart when they share none.
#include <gtest/gtest.h>

#include <vector>

#include "core/rng.h"
#include "validate/error_budget.h"
#include "validate/error_budget_report.h"
#include "validate/frame_rows.h"

namespace ringsim {
namespace {

constexpr int kReplicates = 200;
constexpr int kFrames = 30;

// Frames of two conditions: a shared frame effect (sd frame_sd, what the pose does to the
// error), the difference `truth` and independent noise (sd noise_sd) on each.
struct TwoConditions {
  std::vector<double> only, ideal;
};

TwoConditions Draw(double truth, double frame_sd, double noise_sd, Rng* rng) {
  TwoConditions c;
  for (int i = 0; i < kFrames; ++i) {
    const double frame = 3 + rng->Normal(0, frame_sd);
    c.ideal.push_back(frame + rng->Normal(0, noise_sd));
    c.only.push_back(frame + truth + rng->Normal(0, noise_sd));
  }
  return c;
}

// Share of replicates whose interval covers `truth`, and share that excludes 0.
std::pair<double, double> CoverageAndResolved(double truth, bool paired, uint64_t seed) {
  Rng rng(seed);
  int covered = 0, resolved = 0;
  for (int r = 0; r < kReplicates; ++r) {
    const TwoConditions c = Draw(truth, /*frame_sd=*/paired ? 2.0 : 0.0, /*noise_sd=*/0.5, &rng);
    BootstrapOptions options;
    options.seed = DeriveSeed(seed, static_cast<uint64_t>(r));
    const DifferenceInterval ci = BootstrapMeanDifference(c.only, c.ideal, paired, options);
    covered += ci.lo <= truth && truth <= ci.hi;
    resolved += ci.lo > 0 || ci.hi < 0;
  }
  return {static_cast<double>(covered) / kReplicates, static_cast<double>(resolved) / kReplicates};
}

TEST(ErrorBudgetInterval, PairedIntervalCoversTheTrueDifferenceAbout95PercentOfTheTime) {
  // 200 replicates: the binomial sd of a 95 % coverage is 1.5 %; the percentile bootstrap at
  // 30 frames runs about 1 % short of its level.
  const auto [coverage, resolved] = CoverageAndResolved(/*truth=*/0.3, /*paired=*/true, 11);
  EXPECT_GE(coverage, 0.89);
  EXPECT_LE(coverage, 0.99);
  // 0.3 against a paired sd of 0.5 * sqrt(2) / sqrt(30) = 0.13: resolved nearly always.
  EXPECT_GE(resolved, 0.5);
}

TEST(ErrorBudgetInterval, UnpairedIntervalCoversTheTrueDifferenceAbout95PercentOfTheTime) {
  const auto [coverage, resolved] = CoverageAndResolved(/*truth=*/0.3, /*paired=*/false, 12);
  EXPECT_GE(coverage, 0.89);
  EXPECT_LE(coverage, 0.99);
}

TEST(ErrorBudgetInterval, NoDifferenceIsNotResolvedButInAboutFivePercent) {
  for (bool paired : {true, false}) {
    const auto [coverage, resolved] = CoverageAndResolved(/*truth=*/0, paired, 13);
    EXPECT_LE(resolved, 0.11) << "paired " << paired;
    EXPECT_GE(coverage, 0.89) << "paired " << paired;
  }
}

TEST(ErrorBudgetInterval, PairingResolvesWhatTheFrameScatterHides) {
  // A frame effect of sd 2 hides a difference of 0.3 from unpaired resampling; pairs do not
  // see it.
  Rng rng(5);
  const TwoConditions c = Draw(/*truth=*/0.3, /*frame_sd=*/2.0, /*noise_sd=*/0.1, &rng);
  const DifferenceInterval paired = BootstrapMeanDifference(c.only, c.ideal, true);
  const DifferenceInterval apart = BootstrapMeanDifference(c.only, c.ideal, false);
  EXPECT_GT(paired.lo, 0);
  EXPECT_LT(apart.lo, 0);
  EXPECT_LT(paired.hi - paired.lo, 0.2 * (apart.hi - apart.lo));
  // Too few values: no interval.
  EXPECT_TRUE(std::isnan(BootstrapMeanDifference({1.0}, {2.0, 3.0}, false).lo));
}

FrameRow Row(const std::string& condition, uint64_t seed, double t_mm) {
  FrameRow r;
  r.detector = "ring";
  r.family = "ring";
  r.marker = 0;
  r.seed = seed;
  r.group = "budget=" + condition + "/p0";
  r.detected = true;
  r.has_pose = true;
  r.error.translation_norm_mm = t_mm;
  r.error.rotation_geodesic_deg = 0.1;
  return r;
}

TEST(ErrorBudgetInterval, TheBudgetPairsTheFramesConditionsShare) {
  Rng rng(7);
  std::vector<FrameRow> shared, apart;
  for (int i = 0; i < kFrames; ++i) {
    const double frame = 3 + rng.Normal(0, 2.0);
    for (std::vector<FrameRow>* rows : {&shared, &apart}) {
      const uint64_t other_seed = rows == &shared ? i : 1000 + i;
      rows->push_back(Row("ideal", i, frame));
      rows->push_back(Row("lab", i, frame + 0.5));
      rows->push_back(Row("only_a", other_seed, frame + 0.5 + rng.Normal(0, 0.05)));
      rows->push_back(Row("only_b", other_seed, frame + rng.Normal(0, 0.05)));
    }
  }
  const ErrorBudgetDetector paired = ComputeErrorBudget(shared)->detectors.at("ring");
  ASSERT_EQ(paired.sources.size(), 2u);
  EXPECT_EQ(paired.sources[0].translation_mm.alone_pairs, kFrames);
  EXPECT_EQ(ResolvedWord(paired.sources[0].translation_mm), "resolved");
  // Paired sd 0.05 over 30 frames: the interval lies within 0.05 (5.5 se) of the true 0.5.
  EXPECT_GT(paired.sources[0].translation_mm.alone_lo, 0.45);
  EXPECT_LT(paired.sources[0].translation_mm.alone_hi, 0.55);
  // Rotation is the same in every frame: a zero-width interval at 0 holds 0.
  EXPECT_EQ(ResolvedWord(paired.sources[0].rotation_deg), "not resolved");
  const ErrorBudgetDetector unpaired = ComputeErrorBudget(apart)->detectors.at("ring");
  EXPECT_EQ(unpaired.sources[0].translation_mm.alone_pairs, 0);
  EXPECT_EQ(ResolvedWord(unpaired.sources[0].translation_mm), "not resolved");
}

}  // namespace
}  // namespace ringsim
