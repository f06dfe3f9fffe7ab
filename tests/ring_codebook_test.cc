// The ring code book (core/marker_geometry.h RingCodeBookT) against the measured decode
// noise: every id rendered over distance, tilt, roll and sensor noise must decode to itself,
// with |t - t_id| well inside the decoder's tolerance. Prints the measured t errors, which
// are the figures the code book's spacing was chosen from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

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
    if (k > 0) {
      EXPECT_GT(book[k], book[k - 1]);
    }
  }
}

TEST(RingCodeBook, NoIdMistakenUnderMeasuredNoise) {
  const auto& book = RingCodeBookT();
  const RingDetectorOptions options = RingDetectorOptions::Default();
  Rng rng(1234);
  std::vector<double> t_errors;
  int frames = 0, found = 0, wrong = 0;
  testing::SynthOptions synth;
  synth.samples_per_side = 2;
  for (int id = 0; id < static_cast<int>(book.size()); ++id) {
    for (double distance : {0.7, 1.5, 3.0, 6.0}) {
      for (double tilt_deg : {0.0, 30.0, 55.0}) {
        for (double noise_dn : {0.0, 3.0}) {
          const Rigid3d pose = FacingPose(distance, tilt_deg * M_PI / 180, rng.Uniform(0, 6.28),
                                          rng.Uniform(0, 6.28));
          const auto sheet = testing::RingMarkerSheet(id, 0.09, pose);
          const int half = static_cast<int>(0.06 * 4545.45 / distance) + 12;
          const CameraIntrinsics camera = PaperCameraCrop(1024 - half, 1024 - half, 2 * half, 2 * half);
          synth.noise_sigma_dn = noise_dn;
          synth.seed = rng.Next();
          const ImageU8 image = testing::RenderSheets(camera, {sheet}, synth);
          const auto dets = DetectRings(image, camera, options);
          ++frames;
          for (const auto& d : dets) {
            if (d.id != id) {
              ++wrong;
              ADD_FAILURE() << "id " << id << " read as " << d.id << " at " << distance << " m, tilt "
                            << tilt_deg << ", noise " << noise_dn;
              continue;
            }
            ++found;
            const Eigen::Vector2d a = d.keypoints[0].image_px, c = d.keypoints[2].image_px,
                                  e = d.keypoints[4].image_px, f = d.keypoints[5].image_px;
            t_errors.push_back(std::abs(RingTForCrossRatio(CrossRatioAEFC(a, e, f, c)) - book[id]));
          }
        }
      }
    }
  }
  ASSERT_FALSE(t_errors.empty());
  std::sort(t_errors.begin(), t_errors.end());
  double sum2 = 0;
  for (double e : t_errors) sum2 += e * e;
  std::printf("[ring code book] %zu ids, %d frames, found %d, wrong %d; |t error| rms %.4f, "
              "p95 %.4f, max %.4f (decoder accepts %.3f; nearest ids %.3f apart)\n",
              book.size(), frames, found, wrong, std::sqrt(sum2 / t_errors.size()),
              t_errors[t_errors.size() * 95 / 100], t_errors.back(), options.decode.max_t_error,
              book[1] - book[0]);
  EXPECT_EQ(wrong, 0);
  // Margin: the largest error must be well inside the tolerance, and the tolerance inside
  // half the spacing, so an id would need several times the worst error to flip.
  EXPECT_LT(t_errors.back(), 0.5 * options.decode.max_t_error);
  for (size_t k = 1; k < book.size(); ++k) {
    EXPECT_GT(book[k] - book[k - 1], 2 * options.decode.max_t_error);
  }
  EXPECT_GE(found, frames * 8 / 10);
}

}  // namespace
}  // namespace ringsim
