// `ringsim camera fit` and `ringsim twin` end to end on real photographs: OpenCV's
// left01-14.jpg (opencv-doc) with their own calibration (left_intrinsics.yml). The model is
// fitted on five photos and judged on the eight it did not see (bright and dark ones), against the twins' targets:
// median twin/photo ratios of noise and edge width in [0.8, 1.25], levels within 10 DN, corner
// reprojection RMS within 2x (the board shape of step 9 fitted on the five, rendered in the
// twins). Bad input gives one error line and writes nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/test_util.h"

namespace ringsim {
namespace {

using testing::RunRingsim;

const std::string kData = "/usr/share/doc/opencv-doc/examples/data";

std::string Photos(const std::vector<int>& numbers) {
  std::string out;
  for (int n : numbers) {
    char name[32];
    std::snprintf(name, sizeof(name), "/left%02d.jpg", n);
    out += " " + kData + name;
  }
  return out;
}

class TwinPhotoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kData + "/left14.jpg")) {
      GTEST_SKIP() << "opencv-doc's sample photographs are not installed";
    }
    dir_ = testing::MakeTempDir("twin_photo");
    common_ = " --camera " + kData + "/left_intrinsics.yml --detector-config " +
              testing::SourcePath("configs/detectors/checkerboard_9x6.yaml");
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  std::string dir_, common_;
};

TEST_F(TwinPhotoTest, TwinsOfPhotosTheFitDidNotSeeMatchThem) {
  const std::string model = dir_ + "/model.yaml";
  const auto fit = RunRingsim("camera fit" + common_ + " --out " + model + Photos({1, 2, 3, 6, 9}));
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  EXPECT_NE(fit.out.find("JPEG              quality"), std::string::npos) << fit.out;

  const std::string out = dir_ + "/twins";
  const auto twin = RunRingsim("twin" + common_ + " --camera-model " + model + " --out " + out +
                               Photos({1, 4, 5, 7, 8, 11, 12, 13, 14}));
  ASSERT_EQ(twin.exit_code, 0) << twin.err;
  for (const char* stem : {"left01", "left11", "left14"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + stem + ".png")) << stem;
    EXPECT_TRUE(std::filesystem::exists(out + "/" + stem + ".json")) << stem;
  }
  EXPECT_TRUE(std::filesystem::exists(out + "/report.md"));
  std::ifstream in(out + "/twin_stats.json");
  const nlohmann::json stats = nlohmann::json::parse(in);
  const nlohmann::json& j = stats["judgement"];
  EXPECT_EQ(j["photos"], 8);  // left01 was in the fit and is not judged
  EXPECT_TRUE(j["held_out"].get<bool>());
  EXPECT_TRUE(j["noise_ok"].get<bool>()) << j.dump();
  EXPECT_TRUE(j["width_ok"].get<bool>()) << j.dump();
  EXPECT_TRUE(j["levels_ok"].get<bool>()) << j.dump();
  EXPECT_TRUE(j["rms_ok"].get<bool>()) << j.dump();
  // The shape fitted on five photos explains part of the other photos' corner RMS: their
  // corners sit closer to the fitted board than to the nominal flat one.
  std::vector<double> flat, shaped;
  for (const auto& photo : stats["photos"]) {
    if (photo["in_fit"].get<bool>()) continue;
    EXPECT_TRUE(photo["shaped"].get<bool>()) << photo["photo"];
    flat.push_back(photo["photo_corner_rms_px"].get<double>());
    shaped.push_back(photo["photo_corner_rms_on_shape_px"].get<double>());
  }
  std::sort(flat.begin(), flat.end());
  std::sort(shaped.begin(), shaped.end());
  ASSERT_EQ(flat.size(), 8u);
  EXPECT_LT(shaped[4], /*explained_share=*/0.9 * flat[4]);
  EXPECT_GE(stats["board_shape"]["height_degree"].get<int>() + stats["board_shape"]["inplane_degree"].get<int>(), 1);
  for (const auto& photo : stats["photos"]) {
    EXPECT_FALSE(photo["twin_corner_rms_px"].is_null()) << photo["photo"] << ": no board in the twin";
  }
}

TEST_F(TwinPhotoTest, BadInputIsOneLineAndWritesNothing) {
  const std::string model = dir_ + "/model.yaml";
  const auto ring = RunRingsim("camera fit --camera " + kData + "/left_intrinsics.yml --detector-config " +
                               testing::SourcePath("configs/detectors/ring.yaml") + " --out " + model +
                               Photos({1}));
  EXPECT_EQ(ring.exit_code, 2);
  EXPECT_NE(ring.err.find("ring.yaml:detector: must be checkerboard"), std::string::npos) << ring.err;
  EXPECT_FALSE(std::filesystem::exists(model));

  // An image of another size than the calibration's.
  const auto no_board = RunRingsim("camera fit" + common_ + " --out " + model + " " + kData + "/left.jpg");
  EXPECT_NE(no_board.exit_code, 0);
  EXPECT_EQ(std::count(no_board.err.begin(), no_board.err.end(), '\n'), 1) << no_board.err;
  EXPECT_FALSE(std::filesystem::exists(model));

  const auto no_model = RunRingsim("twin" + common_ + " --camera-model " + dir_ + "/none.yaml --out " +
                                   dir_ + "/twins" + Photos({1}));
  EXPECT_EQ(no_model.exit_code, 2);
  EXPECT_NE(no_model.err.find("none.yaml"), std::string::npos) << no_model.err;
}

}  // namespace
}  // namespace ringsim
