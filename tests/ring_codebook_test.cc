// The ring code book (core/marker_geometry.h RingCodeBookT) against the measured decode
// noise: every id rendered over distance, tilt, roll and sensor noise must decode to itself,
// with |t - t_id| well inside the decoder's tolerance, and a marker printed with t between two
// ids must be rejected, never rounded to either. Prints the measured t errors. The
// figures the default code book's size was chosen from are the physical-camera study
// configs/experiments/ring_code_book.yaml (docs/results/ring_code_book/report.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "core/marker_geometry.h"
#include "core/rng.h"
#include "detector/ring_decode.h"
#include "detector/ring_detector.h"
#include "tests/ring_synth.h"

namespace ringsim {
namespace {

using testing::FacingPose;
using testing::PaperCameraCrop;

TEST(RingCodeBook, AtLeastFourIdsInsideTheMarker) {
  const auto& book = RingCodeBookT();
  ASSERT_GE(book.size(), 4u);
  EXPECT_DOUBLE_EQ(book[0], 0.5);  // the paper's marker
  const RingLayout layout = *MakeRingLayout(0, 0.09);
  const double af = std::sqrt(2.0) * layout.half_spacing_m();
  for (size_t k = 0; k < book.size(); ++k) {
    // E's ring clear of A's ring, and E strictly between A and F.
    EXPECT_GT(book[k] * af, 2 * layout.outer_radius_m) << "id " << k;
    EXPECT_LT(book[k], 1.0);
  }
}

// Ids 0-4 keep the first code book's t exactly; the book is nested, each of its prefixes of
// 5, 17 and 33 ids equally spaced (0.08, 0.02, 0.01), every t distinct.
TEST(RingCodeBook, NestedBooksKeepTheFirstFiveIds) {
  const auto& book = RingCodeBookT();
  ASSERT_EQ(book.size(), 33u);
  const double first[5] = {0.50, 0.58, 0.66, 0.74, 0.82};
  for (int k = 0; k < 5; ++k) EXPECT_EQ(book[k], first[k]) << "id " << k;  // bit for bit
  for (const auto& [size, spacing] : {std::pair<int, double>{5, 0.08}, {17, 0.02}, {33, 0.01}}) {
    std::vector<double> t(book.begin(), book.begin() + size);
    std::sort(t.begin(), t.end());
    EXPECT_NEAR(t.front(), 0.50, 1e-12);
    EXPECT_NEAR(t.back(), 0.82, 1e-12);
    for (size_t k = 1; k < t.size(); ++k) {
      EXPECT_NEAR(t[k] - t[k - 1], spacing, 1e-9) << size << " ids, between " << t[k - 1] << " and " << t[k];
    }
    EXPECT_NEAR(RingCodeBookSpacing(size), spacing, 1e-9);
  }
  EXPECT_EQ(std::set<double>(book.begin(), book.end()).size(), book.size());
}

// The default preset decodes at least 16 ids, and its tolerance is below half their spacing.
TEST(RingCodeBook, DefaultDecodesAtLeastSixteenIdsWithoutRounding) {
  const RingDetectorOptions options = RingDetectorOptions::Default();
  EXPECT_GE(options.decode.code_book_size, 16);
  EXPECT_LT(2 * options.decode.max_t_error, RingCodeBookSpacing(options.decode.code_book_size));
  EXPECT_NO_THROW(ThrowIfInvalid(options));
}

struct Condition {
  double distance_m, tilt_deg, noise_dn;
};

// Renders ring centres `centres_m` (marker plane) at a random pose of `condition` and detects.
std::vector<MarkerDetection> RenderAndDetect(const RingLayout& layout, const Condition& condition,
                                             const RingDetectorOptions& options, Rng& rng,
                                             RingDetectorCounters* stats = nullptr) {
  const Rigid3d pose = FacingPose(condition.distance_m, condition.tilt_deg * M_PI / 180, rng.Uniform(0, 6.28),
                                  rng.Uniform(0, 6.28));
  std::vector<Eigen::Vector2d> centres;
  for (const auto& c : layout.RingCentres()) centres.push_back(c.head<2>());
  const auto sheet = testing::RingsSheet(centres, layout.inner_radius_m, layout.outer_radius_m,
                                         0.5 * layout.size_m, pose);
  const int half = static_cast<int>(0.06 * 4545.45 / condition.distance_m) + 12;
  const CameraIntrinsics camera = PaperCameraCrop(1024 - half, 1024 - half, 2 * half, 2 * half);
  testing::SynthOptions synth;
  synth.samples_per_side = 2;
  synth.noise_sigma_dn = condition.noise_dn;
  synth.seed = rng.Next();
  const ImageU8 image = testing::RenderSheets(camera, {sheet}, synth);
  return DetectRings(image, camera, options, stats);
}

// Every id of the book the options decode (the default's, and all 33 with the default's rule,
// max_t_error = 0.3 x the spacing), seeded over distance 0.7-6 m, tilt 0-55 deg, noise 0-3 DN: each found marker reads
// its own id, none another.
void ExpectEveryIdDecodesToItself(const RingDetectorOptions& options, uint64_t seed) {
  const auto& book = RingCodeBookT();
  const std::vector<Condition> conditions = {{0.7, 0, 0}, {1.5, 55, 3}, {3.0, 30, 3}, {6.0, 0, 0}, {6.0, 30, 3}};
  Rng rng(seed);
  std::vector<double> t_errors;
  int frames = 0, found = 0, wrong = 0;
  for (int id = 0; id < options.decode.code_book_size; ++id) {
    for (const Condition& condition : conditions) {
      const auto dets = RenderAndDetect(*MakeRingLayout(id, 0.09), condition, options, rng);
      ++frames;
      for (const auto& d : dets) {
        if (d.id != id) {
          ++wrong;
          ADD_FAILURE() << "id " << id << " read as " << d.id << " at " << condition.distance_m << " m, tilt "
                        << condition.tilt_deg << ", noise " << condition.noise_dn;
          continue;
        }
        ++found;
        const Eigen::Vector2d a = d.keypoints[0].image_px, c = d.keypoints[2].image_px,
                              e = d.keypoints[4].image_px, f = d.keypoints[5].image_px;
        t_errors.push_back(std::abs(RingTForCrossRatio(CrossRatioAEFC(a, e, f, c)) - book[id]));
      }
    }
  }
  ASSERT_FALSE(t_errors.empty());
  std::sort(t_errors.begin(), t_errors.end());
  double sum2 = 0;
  for (double e : t_errors) sum2 += e * e;
  std::printf("[ring code book] %d ids, %d frames, found %d, wrong %d; |t error| rms %.4f, "
              "p95 %.4f, max %.4f (id check accepts %.4f; nearest ids %.3f apart)\n",
              options.decode.code_book_size, frames, found, wrong, std::sqrt(sum2 / t_errors.size()),
              t_errors[t_errors.size() * 95 / 100], t_errors.back(), options.decode.max_t_error,
              RingCodeBookSpacing(options.decode.code_book_size));
  EXPECT_EQ(wrong, 0);
  // Every reading inside the id check's tolerance (else it would have been dropped) and the
  // tolerance inside half the spacing.
  EXPECT_LE(t_errors.back(), options.decode.max_t_error);
  EXPECT_LT(2 * options.decode.max_t_error, RingCodeBookSpacing(options.decode.code_book_size));
  EXPECT_GE(found, frames * 8 / 10);
}

TEST(RingCodeBook, EveryDefaultIdDecodesToItself) {
  ExpectEveryIdDecodesToItself(RingDetectorOptions::Default(), /*seed=*/1234);
}

TEST(RingCodeBook, EveryIdOfTheFullBookDecodesToItself) {
  RingDetectorOptions options = RingDetectorOptions::Default();
  options.decode.code_book_size = static_cast<int>(RingCodeBookT().size());
  options.decode.max_t_error = 0.3 * RingCodeBookSpacing(options.decode.code_book_size);  // the default's rule
  ASSERT_NO_THROW(ThrowIfInvalid(options));
  ExpectEveryIdDecodesToItself(options, /*seed=*/4321);
}

// A marker printed with E exactly between two ids of the decoded book reads t half a spacing
// from both: the id check drops it (counted), it is never rounded to either neighbour. The
// same markers at the ids' own t are found (so the rejection is the id check's, not a miss).
TEST(RingCodeBook, ReadingBetweenTwoIdsIsRejected) {
  const RingDetectorOptions options = RingDetectorOptions::Default();
  const auto& book = RingCodeBookT();
  std::vector<double> t(book.begin(), book.begin() + options.decode.code_book_size);
  std::sort(t.begin(), t.end());
  Rng rng(77);
  int between_found = 0, between_dropped = 0, own_found = 0, cases = 0;
  for (size_t k = 0; k + 1 < t.size(); k += 3) {
    for (const Condition& condition : {Condition{1.0, 0, 0}, Condition{2.5, 40, 2}}) {
      RingLayout layout = *MakeRingLayout(0, 0.09);
      layout.t = 0.5 * (t[k] + t[k + 1]);
      RingDetectorCounters stats;
      const auto dets = RenderAndDetect(layout, condition, options, rng, &stats);
      ++cases;
      between_found += static_cast<int>(dets.size());
      for (const auto& d : dets) {
        ADD_FAILURE() << "t " << layout.t << " (between " << t[k] << " and " << t[k + 1] << ") read as id "
                      << d.id << " (t " << book[d.id] << ")";
      }
      int dropped = 0;  // by any attempt (the first pass and its retries)
      for (const RingAttemptCounters& attempt : stats.attempts) dropped += attempt.pass.ids_dropped;
      between_dropped += dropped > 0;
      layout.t = t[k];
      own_found += static_cast<int>(RenderAndDetect(layout, condition, options, rng).size());
    }
  }
  EXPECT_EQ(between_found, 0);
  EXPECT_GE(between_dropped, cases * 8 / 10);  // dropped by the id check, not lost earlier
  EXPECT_GE(own_found, cases * 8 / 10);
}

// The decoder alone (exact centres, no image): t between two ids is rejected by step 5 when
// the candidate tolerance is the id check's, and a t within max_t_error of an id is accepted.
TEST(RingCodeBook, DecoderRejectsExactCentresBetweenIds) {
  RingDecodeOptions options = RingDetectorOptions::Default().decode;
  options.candidate_t_error = 0;
  const auto& book = RingCodeBookT();
  const std::vector<double> code_book(book.begin(), book.begin() + options.code_book_size);
  std::vector<double> t = code_book;
  std::sort(t.begin(), t.end());
  const double scale_px_per_m = 10000;  // a 90 mm marker 900 px across
  for (size_t k = 0; k + 1 < t.size(); ++k) {
    for (const auto& [t_print, expect_id] :
         {std::pair<double, bool>{0.5 * (t[k] + t[k + 1]), false}, {t[k] + 0.9 * options.max_t_error, true}}) {
      RingLayout layout = *MakeRingLayout(0, 0.09);
      layout.t = t_print;
      std::vector<RingCentre> centres;
      for (const auto& c : layout.RingCentres()) {
        RingCentre rc;
        rc.centre_px = Eigen::Vector2d(500 + scale_px_per_m * c.x(), 500 - scale_px_per_m * c.y());
        rc.outer_u_px = scale_px_per_m * layout.outer_radius_m;
        centres.push_back(rc);
      }
      const auto decoded = DecodeRingMarkers(centres, code_book, options);
      if (!expect_id) {
        EXPECT_TRUE(decoded.empty()) << "t " << t_print << " read as id " << decoded[0].id;
      } else {
        ASSERT_EQ(decoded.size(), 1u) << "t " << t_print;
        EXPECT_EQ(code_book[decoded[0].id], t[k]);
      }
    }
  }
}

}  // namespace
}  // namespace ringsim
