// The ring detector's retries (RingDetectorOptions::gap_retry and median_retry) run only where
// they can help: around paired rings seen at least gap_retry_min_tilt_deg /
// median_retry_min_tilt_deg steeply. Two lone rings (a pair, but no marker) are rendered at
// several tilts and the attempts the detector ran are read from its stats.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "detector/ring_detector.h"
#include "tests/ring_synth.h"

namespace ringsim {
namespace {

// The attempts DetectRings ran on two lone 90 mm-marker rings 4 cm apart at 1.2 m, tilted
// about the marker's x axis (the axis joining them) by tilt_deg.
std::vector<std::string> AttemptsOnTwoRings(double tilt_deg, const RingDetectorOptions& options,
                                            int* first_pass_rings) {
  const CameraIntrinsics camera = testing::PaperCameraCrop(824, 874, 400, 300);
  const Rigid3d pose = testing::FacingPose(1.2, tilt_deg * M_PI / 180, 0, 0);
  const testing::SynthSheet sheet =
      testing::RingsSheet({Eigen::Vector2d(-0.02, 0), Eigen::Vector2d(0.02, 0)}, 0.0045, 0.009, 0.04, pose);
  const ImageU8 image = testing::RenderSheets(camera, {sheet}, testing::SynthOptions());
  RingDetectorCounters stats;
  EXPECT_TRUE(DetectRings(image, camera, options, &stats).empty());
  std::vector<std::string> names;
  for (const RingAttemptCounters& a : stats.attempts) names.push_back(a.name);
  *first_pass_rings = stats.attempts.empty() ? 0 : stats.attempts[0].pass.pairing.rings;
  return names;
}

TEST(RingRetry, RetriesRunOnlyAroundSteeplySeenRings) {
  const std::vector<std::string> first = {"first"};
  const std::vector<std::string> gap = {"first", "gap_retry"};
  const std::vector<std::string> all = {"first", "gap_retry", "median3", "median5"};
  RingDetectorOptions gated;  // the default: gap retry from 45 deg, medians from 60 deg
  ASSERT_EQ(gated.gap_retry_min_tilt_deg, 45);
  ASSERT_EQ(gated.median_retry_min_tilt_deg, 60);
  RingDetectorOptions ungated;
  ungated.gap_retry_min_tilt_deg = 0;
  ungated.median_retry_min_tilt_deg = 0;
  struct Case {
    double tilt_deg;
    const std::vector<std::string>& gated_attempts;
  };
  for (const Case& c : {Case{0, first}, Case{30, first}, Case{52, gap}, Case{70, all}}) {
    int rings = 0;
    EXPECT_EQ(AttemptsOnTwoRings(c.tilt_deg, gated, &rings), c.gated_attempts) << c.tilt_deg << " deg";
    ASSERT_EQ(rings, 2) << c.tilt_deg << " deg: the first pass must pair both rings";
    // Without the gates every retry runs: the gates, not the image, made the difference.
    EXPECT_EQ(AttemptsOnTwoRings(c.tilt_deg, ungated, &rings), all) << c.tilt_deg << " deg";
  }
}

TEST(RingRetry, TiltGatesAreCheckedOptions) {
  const auto ok = [](const RingDetectorOptions& o) {
    OptionCheck check;
    o.CheckInto(&check);
    return check.ok();
  };
  for (double bad : {-1.0, 90.0, 120.0}) {
    RingDetectorOptions o;
    o.gap_retry_min_tilt_deg = bad;
    EXPECT_FALSE(ok(o)) << bad;
    o = RingDetectorOptions();
    o.median_retry_min_tilt_deg = bad;
    EXPECT_FALSE(ok(o)) << bad;
  }
  RingDetectorOptions o;
  o.gap_retry_min_tilt_deg = 0;
  o.median_retry_min_tilt_deg = 89.9;
  EXPECT_TRUE(ok(o));
}

}  // namespace
}  // namespace ringsim
