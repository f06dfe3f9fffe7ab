// The ring detector on images with no ring marker: real photographs of the photo
// set (tests/photos/manifest.yaml, from Debian packages; tests/photos/README.md) and two
// synthetic clutter images made here, a grid of annuli and uniform noise. Both presets must
// report no ring marker on any photograph, the default preset none on the synthetic images
// either, with its decoder's work within budget. One test case per image and preset, so ctest names the image that fails or runs
// long; each prints its size, count and CPU time (printed, never asserted: the machines are
// shared; speed is `ringsim bench --manifest tests/photos/manifest.yaml`).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "core/rng.h"
#include "detector/detector.h"
#include "detector/ring_detector.h"
#include "tests/test_util.h"
#include "validate/photo_set.h"

namespace ringsim {
namespace {

struct PhotoCase {
  std::string name;     // gtest parameter name
  std::string path;     // image file, or "synthetic:annuli" / "synthetic:noise"
  std::string package;  // Debian package of a photograph
  std::string preset;   // ring detector preset: default | paper
  bool installed = true;
};

void PrintTo(const PhotoCase& c, std::ostream* os) { *os << c.path << " (" << c.preset << " preset)"; }

// 1280 x 1024, a 20 x 16 grid of dark annuli (inner radius 12 px, outer 24 px: 1:2, as in
// the issue) on white paper, one per 64 px cell, area-sampled 4 x 4 per pixel. Rings
// everywhere, none in the marker's 5-ring layout.
ImageU8 AnnuliGrid() {
  constexpr int kWidth = 1280, kHeight = 1024, kCell = 64, kSub = 4;
  constexpr double kInnerPx = 12, kOuterPx = 24;
  constexpr double kPaper = 230, kInk = 13;  // the renderer's 0.9 and 0.05 reflectance
  ImageU8 image(kWidth, kHeight);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const double cx = (x / kCell) * kCell + 0.5 * (kCell - 1);
      const double cy = (y / kCell) * kCell + 0.5 * (kCell - 1);
      int ink = 0;
      for (int sy = 0; sy < kSub; ++sy) {
        for (int sx = 0; sx < kSub; ++sx) {
          const double r = std::hypot(x - 0.5 + (sx + 0.5) / kSub - cx, y - 0.5 + (sy + 0.5) / kSub - cy);
          ink += r >= kInnerPx && r <= kOuterPx;
        }
      }
      const double f = static_cast<double>(ink) / (kSub * kSub);
      image(x, y) = static_cast<uint8_t>(std::lround(kPaper + f * (kInk - kPaper)));
    }
  }
  return image;
}

// 4000 x 3000 of uniform random grey levels, seeded.
ImageU8 UniformNoise() {
  ImageU8 image(4000, 3000);
  Rng rng(12);
  for (uint8_t& v : image.pixels()) v = static_cast<uint8_t>(rng.UniformInt(0, 255));
  return image;
}

std::string ParamName(const std::string& text) {
  std::string out;
  for (char c : text) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

std::vector<PhotoCase> Cases() {
  std::vector<PhotoCase> images;
  const PhotoManifest manifest = LoadPhotoManifest(testing::SourcePath("tests/photos/manifest.yaml"));
  const PhotoSet set = BuildPhotoSet({}, manifest, /*no_markers=*/false);
  for (const PhotoImage& image : set.images) {
    images.push_back({std::filesystem::path(image.path).filename().string(), image.path,
                      image.package, "", true});
  }
  for (const PhotoEntry& entry : set.missing) {
    images.push_back({"missing_" + std::filesystem::path(entry.path).filename().string(), entry.path,
                      entry.package, "", false});
  }
  images.push_back({"annuli_grid_1280x1024", "synthetic:annuli", "", "", true});
  images.push_back({"noise_4000x3000", "synthetic:noise", "", "", true});
  std::vector<PhotoCase> cases;
  std::set<std::string> names;
  for (const char* preset : {"default", "paper"}) {
    for (PhotoCase c : images) {
      c.preset = preset;
      std::string name = ParamName(c.name) + "_" + preset;
      while (!names.insert(name).second) name += "_";
      c.name = name;
      cases.push_back(c);
    }
  }
  return cases;
}

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

class RingPhotoTest : public ::testing::TestWithParam<PhotoCase> {};

TEST_P(RingPhotoTest, NoRingMarker) {
  const PhotoCase& c = GetParam();
  if (!c.installed) {
    GTEST_SKIP() << c.path << " is not installed: apt-get install " << c.package
                 << " (scripts/install_deps.sh installs it)";
  }
  const ImageU8 image = c.path == "synthetic:annuli" ? AnnuliGrid()
                        : c.path == "synthetic:noise" ? UniformNoise()
                                                      : ReadImageAsGrey(c.path);
  // The preset as the registry makes it (`ringsim detect --preset`), run with its stats.
  const RingDetectorOptions options = RingDetectorOptions::Preset(c.preset);
  // A photograph has no calibration: the camera `ringsim bench --images` uses without one.
  const CameraIntrinsics camera = UncalibratedPinhole(image.width(), image.height());
  RingDetectorCounters stats;
  const double start_ms = ThreadCpuMs();
  const std::vector<MarkerDetection> detections = DetectRings(image, camera, options, &stats);
  const double cpu_ms = ThreadCpuMs() - start_ms;
  // Work, not time: the decoder's tests stay within its budget and keep every candidate (the
  // default preset; the paper's decoder has no size rules and may use its budget on dense
  // clutter, which is printed).
  std::printf("  decode: %d ring centres, %ld group tests of %ld, %d centres over the cap, budget %s; "
              "retries %zu (skipped %d), small windows %d (skipped %d)\n",
              stats.pairing.rings, stats.decode.group_tests, options.decode.max_group_tests,
              stats.decode.centres_dropped, stats.decode.budget_exhausted ? "exhausted" : "kept",
              stats.attempts.size() - 1, stats.retries_skipped, stats.small_windows, stats.small_skipped);
  // The 20 x 16 lattice uses the whole budget (every lattice point is a candidate E with
  // dozens of collinear pairs): that is the case the budget exists for, and it is reported.
  if (c.preset == "default" && c.path != "synthetic:annuli") {
    EXPECT_EQ(stats.decode.budget_exhausted, 0) << c.path;
    EXPECT_EQ(stats.decode.centres_dropped, 0) << c.path;
  }
  const double megapixels = 1e-6 * image.width() * image.height();
  int rings = 0;
  std::string found;
  for (const MarkerDetection& d : detections) {
    if (d.family != "ring") continue;
    ++rings;
    char text[160];
    std::snprintf(text, sizeof text, "\n  id %d at (%.1f, %.1f) px, reprojection error %.2f px", d.id,
                  d.centre_px.x(), d.centre_px.y(), d.reprojection_error_px);
    found += text;
  }
  std::printf("%s (%s preset): %dx%d, %.2f MP, %d ring markers, %.0f ms CPU (%.0f ms/MP)\n",
              c.path.c_str(), c.preset.c_str(), image.width(), image.height(), megapixels, rings,
              cpu_ms, cpu_ms / megapixels);
  if (c.preset == "paper" && c.path.rfind("synthetic:", 0) == 0) {
    // The paper's pipeline as written has no rule against a lattice of its own rings (five
    // lattice annuli can sit like A..E): its count there is printed, not asserted; the
    // default preset's interior rule and gates are what reject it (tests/ring_verify_test).
    if (rings > 0) std::printf("  paper preset on %s: %d markers (expected of the paper's rules)%s\n", c.path.c_str(), rings, found.c_str());
    return;
  }
  EXPECT_EQ(rings, 0) << c.path << " shows no ring marker; found:" << found;
}

INSTANTIATE_TEST_SUITE_P(PhotoSet, RingPhotoTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<PhotoCase>& info) { return info.param.name; });

}  // namespace
}  // namespace ringsim
