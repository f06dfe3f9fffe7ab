// The code-book study's report section (validate/report.h RingCodeBookMarkdown) and
// the frames.csv columns it reads (decoded_id, ring_t): the confusion matrix counts what the
// rows say, and the capacity follows the measured noise.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/marker_geometry.h"
#include "validate/frame_rows.h"
#include "validate/report.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// Rows of ids 0-16 at two sweep points, t read off by +sigma (even ids) or -sigma (odd ids):
// bias sigma / 17, sample std 1.03 sigma, std95 (17 readings) 1.46 sigma. The row of (id 3,
// point 1) reads id 4 instead when `one_wrong`.
std::vector<FrameRow> StudyRows(double sigma, bool one_wrong) {
  std::vector<FrameRow> rows;
  int64_t frame = 0;
  for (int point = 0; point < 2; ++point) {
    for (int id = 0; id < 17; ++id) {
      FrameRow r;
      r.frame = frame++;
      r.detector = "ring";
      r.marker = 0;
      r.family = "ring";
      r.id = id;
      r.sweep.point = point;
      r.sweep.distance_m = 2.0 + point;
      r.detected = true;
      r.decoded_id = id;
      r.ring_t = RingCodeBookT()[id] + (id % 2 ? -sigma : sigma);
      if (one_wrong && point == 1 && id == 3) {
        r.detected = false;
        r.wrong_id = true;
        r.decoded_id = 4;
        r.ring_t = RingCodeBookT()[4];
      }
      rows.push_back(r);
    }
  }
  return rows;
}

TEST(RingCodeBookReport, CapacityFollowsTheMeasuredNoise) {
  // sigma 1.2e-3 (std95 1.75e-3): the 17-id book (0.02 apart, confusion margin
  // (0.014 - bias) / std95 = 8) holds 6 sigma, the 33-id book ((0.007 - bias) / std95 = 4)
  // does not.
  const std::string quiet = RingCodeBookMarkdown(StudyRows(1.2e-3, false));
  EXPECT_THAT(quiet, HasSubstr("## Ring code book"));
  EXPECT_THAT(quiet, HasSubstr("**0 as another id**"));
  EXPECT_THAT(quiet, HasSubstr("6-sigma margin in the worst condition: **17 ids**"));
  // sigma 3e-3 (std95 4.4e-3): only the 5-id book (0.08 apart, 0.056 / 4.4e-3 = 13) holds.
  EXPECT_THAT(RingCodeBookMarkdown(StudyRows(3e-3, false)), HasSubstr("worst condition: **5 ids**"));
}

TEST(RingCodeBookReport, ConfusionMatrixShowsAWrongId) {
  const std::string md = RingCodeBookMarkdown(StudyRows(1e-3, true));
  EXPECT_THAT(md, HasSubstr("**1 as another id**"));
  // Row of true id 3 (t 0.74): one frame in the column of id 4, in bold.
  EXPECT_THAT(md, HasSubstr("| 3 (0.74) |"));
  EXPECT_THAT(md, HasSubstr("**1**"));
  EXPECT_THAT(md, HasSubstr("(but 1 wrong ids were seen)"));
}

TEST(RingCodeBookReport, NoSectionForOneId) {
  std::vector<FrameRow> rows = StudyRows(1e-3, false);
  for (FrameRow& r : rows) r.id = r.decoded_id = 0;
  EXPECT_EQ(RingCodeBookMarkdown(rows), "");
}

// The two columns survive the CSV round trip (17 significant digits, -1 and nan kept).
TEST(RingCodeBookReport, DecodedIdAndRingTRoundTrip) {
  FrameRow r = StudyRows(1e-3, true)[20];  // the wrong-id row
  ASSERT_EQ(r.decoded_id, 4);
  const FrameRow back = ParseRowLine(FormatRowLine(r), "frames.csv", 2);
  EXPECT_EQ(back.decoded_id, 4);
  EXPECT_EQ(back.ring_t, r.ring_t);
  EXPECT_THAT(FramesCsvHeader(), HasSubstr(",decoded_id,ring_t,"));
  FrameRow missed;
  const FrameRow missed_back = ParseRowLine(FormatRowLine(missed), "frames.csv", 3);
  EXPECT_EQ(missed_back.decoded_id, -1);
  EXPECT_TRUE(std::isnan(missed_back.ring_t));
}

}  // namespace
}  // namespace ringsim
