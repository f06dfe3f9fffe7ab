// Ring detector options from a config file: every value either configures a working
// detector or gives one line `file:key: reason`; none reaches a CHECK (an abort would end this
// test's process, so passing at all is the check).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/error.h"
#include "core/image.h"
#include "core/marker_geometry.h"
#include "detector/detector.h"
#include "core/option_check.h"
#include "detector/ring_detector.h"

namespace ringsim {
namespace {

// The Error message for `yaml` as the ring detector's options under `preset` ("" if none).
std::string ErrorFor(const std::string& preset, const std::string& yaml) {
  DetectorRequest request;
  request.name = "ring";
  request.preset = preset;
  request.options = ConfigNode::FromString(yaml, "ring.yaml");
  try {
    auto detector = CreateDetector(request);
    // A configured detector runs on an image without aborting either.
    ImageU8 image(64, 48, 200);
    for (int y = 10; y < 30; ++y) {
      for (int x = 10; x < 30; ++x) image(x, y) = 20;
    }
    CameraIntrinsics camera;
    detector->Detect(image, camera);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(RingOptions, TheIssuesExamplesNameTheKey) {
  for (const std::string preset : {"paper", "default"}) {
    EXPECT_EQ(ErrorFor(preset, "k: 1\n"), "ring.yaml:k: must be < 1, got 1");
    EXPECT_EQ(ErrorFor(preset, "max_t_error: 0.5\n"), "ring.yaml:max_t_error: must be < 0.5, got 0.5");
    EXPECT_EQ(ErrorFor(preset, "blur_kernel_px: 4\n"), "ring.yaml:blur_kernel_px: must be odd, got 4");
    EXPECT_EQ(ErrorFor(preset, "h_min: 1\n"), "ring.yaml:h_min: must be > 1, got 1");
  }
}

// Every key with values at, inside and outside its range, alone and in pairs that contradict
// each other (canny_high below canny_low, h_max below h_min).
TEST(RingOptions, NoValueAborts) {
  const std::vector<std::string> keys = {"blur_kernel_px", "blur_sigma_px", "canny_low", "canny_high",
                                         "h_min", "h_max", "k", "max_line_distance_px",
                                         "max_cross_ratio_error", "max_t_error", "code_book_size",
                                         "candidate_t_error"};
  const std::vector<std::string> values = {"0", "1", "-1", "0.5", "2", "3", "31", "33", "1000", "1001",
                                           "1e9", "-1e9", "0.0001", "10", "11", "1e308", ".nan", "abc", "[1]"};
  int errors = 0, accepted = 0;
  for (const std::string preset : {"paper", "default"}) {
    for (const std::string& key : keys) {
      for (const std::string& value : values) {
        const std::string message = ErrorFor(preset, key + ": " + value + "\n");
        if (message.empty()) {
          ++accepted;
          continue;
        }
        ++errors;
        // The key named is the one given, or the one it contradicts (canny_low above canny_high).
        EXPECT_EQ(message.rfind("ring.yaml:", 0), 0u) << key << " = " << value << ": " << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      }
    }
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(errors, 0);
  EXPECT_NE(ErrorFor("default", "canny_low: 200\ncanny_high: 100\n"), "");
  EXPECT_NE(ErrorFor("default", "h_min: 2.5\nh_max: 2\n"), "");
  EXPECT_NE(ErrorFor("default", "no_such_key: 1\n"), "");
}

// A reading between two ids is rejected, never rounded: the tolerance must stay below half
// the spacing of the ids decoded, in t (default) and in R (paper), and a wide candidate
// tolerance needs the id check that applies max_t_error (step 8's RecheckId).
TEST(RingOptions, ToleranceBelowHalfTheCodeBookSpacing) {
  const int n = RingDetectorOptions::Default().decode.code_book_size;
  const double half = 0.5 * RingCodeBookSpacing(n);
  char yaml[64];
  std::snprintf(yaml, sizeof(yaml), "max_t_error: %.17g\n", half);
  EXPECT_EQ(ErrorFor("default", yaml).rfind("ring.yaml:max_t_error: must be < ", 0), 0u) << ErrorFor("default", yaml);
  std::snprintf(yaml, sizeof(yaml), "max_t_error: %.17g\n", 0.95 * half);
  EXPECT_EQ(ErrorFor("default", yaml), "");
  // Five ids 0.08 apart take 0.039, 33 ids 0.01 apart do not.
  EXPECT_EQ(ErrorFor("default", "code_book_size: 5\nmax_t_error: 0.039\n"), "");
  EXPECT_EQ(ErrorFor("default", "code_book_size: 5\nmax_t_error: 0.04\n"),
            "ring.yaml:max_t_error: must be < 0.04, got 0.04");
  EXPECT_NE(ErrorFor("default", "code_book_size: 33\nmax_t_error: 0.005\n"), "");
  EXPECT_EQ(ErrorFor("default", "code_book_size: 33\nmax_t_error: 0.0045\n"), "");
  EXPECT_EQ(ErrorFor("default", "code_book_size: 34\n"), "ring.yaml:code_book_size: must be in [1, 33], got 34");
  EXPECT_EQ(ErrorFor("default", "code_book_size: 0\n"), "ring.yaml:code_book_size: must be in [1, 33], got 0");
  // The paper's R tolerance (Table 1: 0.33) is wider than half the R spacing of ids 0 and 1
  // (R = 1.5 and 1.69): the paper preset decodes the paper's one marker, and refuses more.
  EXPECT_EQ(RingDetectorOptions::Paper().decode.code_book_size, 1);
  EXPECT_EQ(ErrorFor("paper", "code_book_size: 2\n").rfind("ring.yaml:max_cross_ratio_error: must be < ", 0), 0u);
  EXPECT_EQ(ErrorFor("paper", "code_book_size: 2\nmax_cross_ratio_error: 0.09\n"), "");
  RingDetectorOptions o = RingDetectorOptions::Default();
  o.pose_corrected_centres = false;  // nothing would apply max_t_error after step 5
  OptionCheck check;
  o.CheckInto(&check);
  EXPECT_EQ(check.key(), "candidate_t_error");
  o.decode.candidate_t_error = 0;
  check = OptionCheck();
  o.CheckInto(&check);
  EXPECT_TRUE(check.ok()) << check.key() << ": " << check.reason();
}

// The presets themselves pass their own checks, and CheckInto names the first bad field.
TEST(RingOptions, PresetsPassAndChecksNameTheField) {
  for (const RingDetectorOptions& preset : {RingDetectorOptions::Paper(), RingDetectorOptions::Default()}) {
    OptionCheck preset_check;
    preset.CheckInto(&preset_check);
    EXPECT_TRUE(preset_check.ok()) << preset_check.key() << ": " << preset_check.reason();
  }
  RingDetectorOptions o = RingDetectorOptions::Default();
  o.decode.max_group_tests = 0;
  OptionCheck check;
  o.CheckInto(&check);
  EXPECT_EQ(check.key(), "max_group_tests");
  o = RingDetectorOptions::Default();
  o.verify.max_circle_residual_to_radius = -1;
  check = OptionCheck();
  o.CheckInto(&check);
  EXPECT_EQ(check.key(), "max_circle_residual_to_radius");
}

// The constants of the retries' windows and of the blank-sheet gate are options with ranges.
TEST(RingOptions, RetryAndGateConstantsAreCheckedOptions) {
  RingDetectorOptions o;
  o.retry_max_ring_size_ratio = 1.0;
  OptionCheck check;
  o.CheckInto(&check);
  EXPECT_EQ(check.key(), "retry_max_ring_size_ratio");
  EXPECT_EQ(check.reason(), "must be > 1, got 1");
  o = RingDetectorOptions();
  o.verify.foreign_edge_margin_px = -0.5;
  check = OptionCheck();
  o.CheckInto(&check);
  EXPECT_EQ(check.key(), "foreign_edge_margin_px");
}

// Options from code out of range are a bug: RINGSIM_CHECK_OPTIONS aborts naming the key and
// the reason (the detector's entry point uses it).
TEST(RingOptionsDeathTest, CheckOptionsNamesKeyAndReason) {
  RingDetectorOptions o;
  o.small.scale = 5;
  EXPECT_DEATH(RINGSIM_CHECK_OPTIONS(o), "small.scale: must be in \\[2, 4\\], got 5");
  EXPECT_DEATH(DetectRings(ImageU8(8, 8), CameraIntrinsics(), o), "small.scale");
}

}  // namespace
}  // namespace ringsim
