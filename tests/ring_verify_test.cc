// Step 8's verification gates of the ring detector (RingVerifyOptions): measured on rendered
// markers, where every true detection must pass, and on clutter, where the decoder alone
// (its interior rule off) finds markers that the gates must reject.
//
// The distributions printed here are the measurement behind the thresholds (docs/decisions.md
// "Ring verification gates"): each gate's largest value over the true detections of
// GatesPassEveryRenderedMarker and its smallest over the false ones of
// GatesRejectLatticeMarkers. The tests assert only what must hold whatever the thresholds are
// tuned to: the gates never cost a true marker, and reject every lattice false marker.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/marker_geometry.h"
#include "core/rng.h"
#include "detector/ring_detector.h"
#include "tests/ring_synth.h"

namespace ringsim {
namespace {

using testing::FacingPose;
using testing::RenderSheets;
using testing::RingMarkerSheet;
using testing::SynthOptions;

// Gates with no thresholds (values measured, nothing rejected).
RingDetectorOptions MeasuringOptions() {
  RingDetectorOptions o = RingDetectorOptions::Default();
  o.verify.max_centre_rms_to_radius = o.verify.max_circle_residual_to_radius = 1e300;
  o.verify.max_fit_residual_to_radius = o.verify.max_width_ratio_error = 1e300;
  o.verify.max_concentricity_to_radius = o.verify.max_foreign_edge_density = 1e300;
  return o;
}

struct GateSamples {
  std::map<std::string, std::vector<double>> values;
  void Add(const MarkerDetection& d) {
    for (const auto& [name, value] : d.checks) values[name].push_back(value);
  }
  void Print(const char* what) const {
    for (const auto& [name, v] : values) {
      std::vector<double> s = v;
      std::sort(s.begin(), s.end());
      std::printf("%s %-26s n %4zu  min %.4f  median %.4f  p99 %.4f  max %.4f\n", what, name.c_str(), s.size(),
                  s.front(), s[s.size() / 2], s[std::min(s.size() - 1, s.size() * 99 / 100)], s.back());
    }
  }
};

// Distance 0.6-8 m on the paper's camera (outer radius ~5-70 px), tilt 0-76 deg, noise 0-4 DN,
// blur sigma 0-1.2 px, with and without lens distortion: every marker found with the gates
// measuring only is found with the default thresholds, with the same id.
TEST(RingVerify, GatesPassEveryRenderedMarker) {
  Rng rng(8080);
  GateSamples samples;
  int found_measuring = 0, found_default = 0, frames = 0;
  const RingDetectorOptions measuring = MeasuringOptions();
  const RingDetectorOptions defaults = RingDetectorOptions::Default();
  for (int trial = 0; trial < 144; ++trial) {
    // Half the frames small (outer radius 5-8 px), where noise moves the fits most; every id
    // the default decodes.
    const testing::MarkerTrial t = testing::RandomMarkerTrial(rng, trial, defaults.decode.code_book_size);
    const double distance = t.distance_m, tilt_deg = t.tilt_deg;
    const int id = t.id;
    const Rigid3d& pose = t.pose;
    const CameraIntrinsics& crop = t.camera;
    SynthOptions synth;
    synth.samples_per_side = 3;
    synth.noise_sigma_dn = rng.Uniform(0, 4);
    synth.seed = 500 + trial;
    ImageU8 image = RenderSheets(crop, {RingMarkerSheet(id, 0.09, pose)}, synth);
    testing::GaussianBlurInPlace(&image, trial % 4 == 3 ? rng.Uniform(0.5, 1.2) : 0);
    ++frames;
    const auto measured = DetectRings(image, crop, measuring);
    const auto kept = DetectRings(image, crop, defaults);
    for (const auto& d : measured) {
      if (d.id != id) continue;
      ++found_measuring;
      samples.Add(d);
    }
    int kept_right = 0;
    for (const auto& d : kept) {
      kept_right += d.id == id;
      EXPECT_GT(d.score, 0);
      EXPECT_LE(d.score, 1);
    }
    found_default += kept_right;
    EXPECT_EQ(kept_right, static_cast<int>(std::count_if(measured.begin(), measured.end(),
                                                         [&](const MarkerDetection& d) { return d.id == id; })))
        << "trial " << trial << ": distance " << distance << " m, tilt " << tilt_deg << " deg, noise "
        << synth.noise_sigma_dn;
  }
  std::printf("rendered markers: %d frames, found %d with the gates measuring, %d with the defaults\n", frames,
              found_measuring, found_default);
  samples.Print("true ");
  EXPECT_GE(found_measuring, frames * 9 / 10);  // the sample is not empty of steep or small markers
}

// A 20 x 16 lattice of annuli (inner : outer 1 : 2, the ring's own shape) at 1280 x 1024,
// frontal and tilted: with the decoder's interior rule off it finds markers (five lattice
// rings placed like A..E), and the gates must reject every one. With the default options
// nothing is reported either way.
TEST(RingVerify, GatesRejectLatticeMarkers) {
  CameraIntrinsics camera;
  camera.width = 1280;
  camera.height = 1024;
  camera.fx = camera.fy = 1400;
  camera.cx = 639.5;
  camera.cy = 511.5;
  GateSamples samples;
  int decoded = 0;
  for (const double tilt_deg : {0.0, 25.0, 45.0}) {
    for (const double pitch_m : {0.012, 0.0135, 0.015}) {
      std::vector<Eigen::Vector2d> centres;
      for (int i = 0; i < 20; ++i) {
        for (int j = 0; j < 16; ++j) centres.emplace_back((i - 9.5) * pitch_m, (j - 7.5) * pitch_m);
      }
      const double outer = 0.3 * pitch_m;
      const Rigid3d pose = FacingPose(0.45, tilt_deg * M_PI / 180, 0.3, 0.05);
      SynthOptions synth;
      synth.samples_per_side = 2;
      synth.noise_sigma_dn = 1.5;
      const ImageU8 image =
          RenderSheets(camera, {testing::RingsSheet(centres, outer / 2, outer, 0.2, pose)}, synth);
      RingDetectorOptions no_interior = MeasuringOptions();
      no_interior.decode.reject_interior_centres = false;
      no_interior.small.enabled = false;
      RingDetectorCounters stats;
      for (const auto& d : DetectRings(image, camera, no_interior, &stats)) {
        ++decoded;
        samples.Add(d);
      }
      RingDetectorOptions gates_only = RingDetectorOptions::Default();
      gates_only.decode.reject_interior_centres = false;
      gates_only.small.enabled = false;
      EXPECT_TRUE(DetectRings(image, camera, gates_only).empty()) << "tilt " << tilt_deg << " pitch " << pitch_m;
      EXPECT_TRUE(DetectRings(image, camera, RingDetectorOptions::Default()).empty())
          << "tilt " << tilt_deg << " pitch " << pitch_m;
      std::printf("lattice tilt %2.0f deg pitch %.4f m: %d rings, %d decoded without the interior rule\n",
                  tilt_deg, pitch_m, stats.pairing.rings, stats.decode.markers);
    }
  }
  std::printf("lattice false markers decoded without the interior rule: %d\n", decoded);
  if (decoded > 0) samples.Print("false");
}

}  // namespace
}  // namespace ringsim
