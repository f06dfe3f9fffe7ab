// `ringsim marker`: SVG at exact millimetres, PNG at the right pixel size and dpi, both
// showing the model's ink, and bad input exiting non-zero with one line and no file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "core/marker_geometry.h"
#include "scene/marker_model.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class MarkerCliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("marker_cli"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

struct CliCase {
  std::string args;  // family flags
  MarkerSpec spec;
};

std::vector<CliCase> Cases() {
  std::vector<CliCase> cases;
  MarkerSpec s;
  s.family = "ring";
  s.size_m = 0.09;
  cases.push_back({"--family ring --id 0 --size-mm 90", s});
  s = MarkerSpec();
  s.family = "apriltag";
  s.id = 5;
  s.size_m = 0.08;
  s.tag_family = "tagStandard41h12";
  cases.push_back({"--family apriltag --id 5 --size-mm 80 --tag-family tagStandard41h12", s});
  s = MarkerSpec();
  s.family = "aruco";
  s.id = 42;
  s.size_m = 0.0675;
  s.dictionary = "DICT_5X5_100";
  cases.push_back({"--family aruco --id 42 --size-mm 67.5 --dictionary DICT_5X5_100", s});
  s = MarkerSpec();
  s.family = "checkerboard";
  s.size_m = 0.126;
  s.squares_x = 9;
  s.squares_y = 6;
  cases.push_back({"--family checkerboard --size-mm 126 --squares 9,6", s});
  return cases;
}

double Attribute(const std::string& svg, const std::string& name, const std::string& unit) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(svg, m, std::regex(name + "=\"([0-9.]+)" + unit + "\""))) << name;
  return m.empty() ? -1 : std::stod(m[1]);
}

TEST_F(MarkerCliTest, SvgHasTheExactMillimetreSize) {
  for (const CliCase& c : Cases()) {
    SCOPED_TRACE(c.args);
    const std::string out = dir_ + "/m.svg";
    const auto result = testing::RunRingsim("marker " + c.args + " --out " + out);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const std::string svg = ReadFile(out);
    const auto model = CreateMarkerModel(c.spec, "test");
    const Eigen::Vector2d sheet_mm = 2e3 * model->HalfExtent_m();
    EXPECT_NEAR(Attribute(svg, "width", "mm"), sheet_mm.x(), 1e-6);
    EXPECT_NEAR(Attribute(svg, "height", "mm"), sheet_mm.y(), 1e-6);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(svg, m, std::regex("viewBox=\"0 0 ([0-9.]+) ([0-9.]+)\"")));
    EXPECT_NEAR(std::stod(m[1]), sheet_mm.x(), 1e-6);
    EXPECT_NEAR(std::stod(m[2]), sheet_mm.y(), 1e-6);
    EXPECT_THAT(svg, HasSubstr(model->SvgInk_mm()));
    if (c.spec.family == "ring") {  // the ring's sheet is its white square
      EXPECT_NEAR(Attribute(svg, "width", "mm"), 90.0, 1e-9);
    }
    if (c.spec.family == "checkerboard") {  // 9 x 6 squares of 14 mm plus one each side
      EXPECT_NEAR(Attribute(svg, "width", "mm"), 11 * 14.0, 1e-9);
      EXPECT_NEAR(Attribute(svg, "height", "mm"), 8 * 14.0, 1e-9);
    }
  }
}

// pHYs chunk: pixels per metre, unit 1 (metre).
std::optional<std::pair<uint32_t, uint32_t>> PngPixelsPerMetre(const std::string& png) {
  const auto at = png.find("pHYs");
  if (at == std::string::npos || at + 13 > png.size()) return std::nullopt;
  auto be32 = [&](size_t i) {
    return (uint32_t(uint8_t(png[i])) << 24) | (uint32_t(uint8_t(png[i + 1])) << 16) |
           (uint32_t(uint8_t(png[i + 2])) << 8) | uint32_t(uint8_t(png[i + 3]));
  };
  if (png[at + 12] != 1) return std::nullopt;
  return std::make_pair(be32(at + 4), be32(at + 8));
}

TEST_F(MarkerCliTest, PngHasThePixelSizeForTheDpiAndShowsTheInk) {
  const std::vector<CliCase> cases = Cases();
  for (size_t k = 0; k < cases.size(); ++k) {
    const CliCase& c = cases[k];
    for (double dpi : {k % 2 == 0 ? 150.0 : 300.0}) {
      SCOPED_TRACE(c.args + " dpi " + std::to_string(dpi));
      const std::string out = dir_ + "/m.png";
      std::ostringstream args;
      args << "marker " << c.args << " --dpi " << dpi << " --out " << out;
      const auto result = testing::RunRingsim(args.str());
      ASSERT_EQ(result.exit_code, 0) << result.err;
      const cv::Mat image = cv::imread(out, cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(image.empty());
      ASSERT_EQ(image.type(), CV_8UC1);
      const auto model = CreateMarkerModel(c.spec, "test");
      const Eigen::Vector2d sheet_mm = 2e3 * model->HalfExtent_m();
      EXPECT_EQ(image.cols, std::lround(sheet_mm.x() / 25.4 * dpi));
      EXPECT_EQ(image.rows, std::lround(sheet_mm.y() / 25.4 * dpi));
      const auto ppm = PngPixelsPerMetre(ReadFile(out));
      ASSERT_TRUE(ppm.has_value());
      EXPECT_NEAR(ppm->first, dpi / 0.0254, 1.0);
      EXPECT_NEAR(ppm->second, dpi / 0.0254, 1.0);
      // Pixel centres, pitch 25.4 mm / dpi, sheet centred: wherever IsInk is constant over
      // the whole pixel (checked at its corners and centre) the PNG is pure black / white.
      const double pitch_m = 25.4e-3 / dpi;
      int checked = 0, wrong = 0;
      for (int v = 0; v < image.rows; v += 3) {
        for (int u = 0; u < image.cols; u += 3) {
          const double x = (u + 0.5 - 0.5 * image.cols) * pitch_m;
          const double y = (0.5 * image.rows - v - 0.5) * pitch_m;
          const bool ink = model->IsInk({x, y});
          bool uniform = true;
          for (double dx : {-0.5, 0.5}) {
            for (double dy : {-0.5, 0.5})
              uniform &= model->IsInk({x + dx * pitch_m, y + dy * pitch_m}) == ink;
          }
          if (!uniform) continue;
          ++checked;
          wrong += image.at<uint8_t>(v, u) != (ink ? 0 : 255);
        }
      }
      EXPECT_GT(checked, image.rows * image.cols / 20);
      EXPECT_EQ(wrong, 0);
    }
  }
}

// Every id of the ring code book is printable, and the line and the SVG say its t.
TEST_F(MarkerCliTest, EveryRingIdPrintsItsT) {
  const auto& book = RingCodeBookT();
  ASSERT_GE(book.size(), 16u);
  for (size_t id = 0; id < book.size(); ++id) {
    const std::string out = dir_ + "/ring_" + std::to_string(id) + ".svg";
    const auto result = testing::RunRingsim("marker --family ring --id " + std::to_string(id) + " --size-mm 90 --out " + out);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    char t[16];
    std::snprintf(t, sizeof(t), "%.2f", book[id]);
    EXPECT_THAT(result.out, HasSubstr("ring id " + std::to_string(id) + " (t " + t + ")"));
    EXPECT_THAT(ReadFile(out), HasSubstr("id " + std::to_string(id) + ", size 90 mm, t " + std::string(t)));
  }
}

// ... and `ringsim render` accepts every id: one scene holding all of them, labelled by id.
TEST_F(MarkerCliTest, RenderAcceptsEveryRingId) {
  const int n = static_cast<int>(RingCodeBookT().size());
  std::ostringstream scene;
  scene << "camera: {width: 320, height: 320, fx: 800, fy: 800, cx: 159.5, cy: 159.5, distortion: [0, 0, 0, 0, 0]}\n"
        << "render: {samples_per_pixel: 1}\nmarkers:\n";
  for (int id = 0; id < n; ++id) {
    const double x = -0.25 + 0.5 * (id % 6) / 5, y = -0.25 + 0.5 * (id / 6) / 5;
    scene << "  - {family: ring, id: " << id << ", size_mm: 60, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], "
          << "translation_m: [" << x << ", " << y << ", 1.2]}}\n";
  }
  scene << "seed: 3\n";
  const std::string path = dir_ + "/all_ids.yaml";
  std::ofstream(path) << scene.str();
  const auto result = testing::RunRingsim("render --scene " + path + " --out " + dir_ + "/out --frames 1");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string label = ReadFile(dir_ + "/out/000000.json");
  for (int id = 0; id < n; ++id) {
    EXPECT_THAT(label, HasSubstr("\"id\": " + std::to_string(id) + ",")) << "id " << id;
  }
}

TEST_F(MarkerCliTest, BadInputExitsNonZeroWithOneLineAndNoFile) {
  const struct {
    std::string args, flag;
  } cases[] = {
      {"--family hexagon --size-mm 90 --out " + dir_ + "/a.svg", "--family"},
      {"--family ring --id " + std::to_string(RingCodeBookT().size()) + " --size-mm 90 --out " +
           dir_ + "/a.svg",
       "--id"},
      {"--family apriltag --id 587 --size-mm 90 --out " + dir_ + "/a.png", "--id"},
      {"--family apriltag --tag-family tag99h9 --size-mm 90 --out " + dir_ + "/a.svg",
       "--tag-family"},
      {"--family aruco --id 50 --size-mm 90 --out " + dir_ + "/a.svg", "--id"},
      {"--family aruco --dictionary DICT_3X3_1 --size-mm 90 --out " + dir_ + "/a.svg",
       "--dictionary"},
      {"--family ring --dictionary DICT_4X4_50 --size-mm 90 --out " + dir_ + "/a.svg",
       "--dictionary"},
      {"--family checkerboard --squares 7x6 --size-mm 90 --out " + dir_ + "/a.svg", "--squares"},
      {"--family checkerboard --squares 1,6 --size-mm 90 --out " + dir_ + "/a.svg", "--squares"},
      {"--family ring --size-mm -90 --out " + dir_ + "/a.svg", "--size-mm"},
      {"--family ring --size-mm 0 --out " + dir_ + "/a.svg", "--size-mm"},
      {"--family ring --size-mm 90 --out " + dir_ + "/a.pdf", "--out"},
      {"--family ring --size-mm 90 --dpi 0 --out " + dir_ + "/a.png", "--dpi"},
      {"--family ring --size-mm 90000 --dpi 600 --out " + dir_ + "/a.png", "--dpi"},
      {"--family ring --size-mm 90 --out " + dir_ + "/no/such/folder/a.svg",
       "no/such/folder/a.svg"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const auto result = testing::RunRingsim("marker " + c.args);
    EXPECT_NE(result.exit_code, 0);
    EXPECT_THAT(result.err, HasSubstr(c.flag));
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
    EXPECT_EQ(testing::CountFiles(dir_), 0);
  }
}

}  // namespace
}  // namespace ringsim
