// MarkerDetection::ring_shapes (section 5.1's h, delta-phi, u/v) against ground truth from
// the tests/ring_synth.h rasteriser: the exact image conics of the printed circles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "core/marker_geometry.h"
#include "core/rng.h"
#include "detector/ring_detector.h"
#include "tests/ring_synth.h"

namespace ringsim {
namespace {

using testing::FacingPose;
using testing::PaperCameraCrop;
using testing::RenderSheets;
using testing::RingMarkerSheet;
using testing::SynthOptions;

constexpr double kSize = 0.09;

// The image ellipse of the circle of radius r about marker point c (pinhole, no
// distortion): C_img = H^-T C_plane H^-1 with H = K [r1 r2 t].
Ellipse ProjectedCircle(const CameraIntrinsics& camera, const Rigid3d& cam_from_marker,
                        const Eigen::Vector2d& c, double r) {
  Eigen::Matrix3d k;
  k << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  Eigen::Matrix3d rt;
  rt.col(0) = cam_from_marker.rotation.toRotationMatrix().col(0);
  rt.col(1) = cam_from_marker.rotation.toRotationMatrix().col(1);
  rt.col(2) = cam_from_marker.translation;
  const Eigen::Matrix3d h = k * rt;
  Ellipse e;
  e.centre_px = c;
  e.u_px = e.v_px = r;
  const Eigen::Matrix3d hi = h.inverse();
  const auto img = EllipseFromConic(hi.transpose() * ConicFromEllipse(e) * hi);
  RINGSIM_CHECK(img.has_value());
  return *img;
}

struct Frame {
  CameraIntrinsics camera;
  Rigid3d pose;
  ImageU8 image;
};

// A marker at `distance_m`, centred on the optical axis, in a crop of the paper's camera.
Frame Render(double distance_m, double tilt_rad, double axis_rad, double roll_rad) {
  Frame f;
  f.pose = FacingPose(distance_m, tilt_rad, axis_rad, roll_rad);
  const int half = static_cast<int>(std::ceil(0.6 * kSize * 4545.45 / distance_m)) + 16;
  f.camera = PaperCameraCrop(1024 - half, 1024 - half, 2 * half, 2 * half);
  SynthOptions synth;
  synth.samples_per_side = 4;
  f.image = RenderSheets(f.camera, {RingMarkerSheet(0, kSize, f.pose)}, synth);
  return f;
}

std::optional<MarkerDetection> Only(const std::vector<MarkerDetection>& d) {
  if (d.size() == 1 && d[0].ring_shapes.size() == 5) return d[0];
  return std::nullopt;
}

// Fronto-parallel at 1 m (r_o = 41 px): the printed ratio 2 within 0.01 for default (sub-
// pixel edges; the blur shift below is 0.002 here). The paper preset fits pixel-level points
// that sit half a pixel inside the dark annulus on both curves, so its h is (r_o - 0.5) /
// (r_i + 0.5) = 1.93 at this size, within 0.02.
TEST(RingShape, FrontalHIsThePrintedRatio) {
  const Frame f = Render(1.0, 0, 0, 0.3);
  const RingLayout layout = *MakeRingLayout(0, kSize);
  const double r_o = 4545.45 * layout.outer_radius_m / 1.0, r_i = 0.5 * r_o;
  for (const char* preset : {"default", "paper"}) {
    const auto d =
        Only(DetectRings(f.image, f.camera, RingDetectorOptions::Preset(preset)));
    ASSERT_TRUE(d.has_value()) << preset;
    const bool def = std::string(preset) == "default";
    const double expected = def ? 2.0 : (r_o - 0.5) / (r_i + 0.5);
    for (int k = 0; k < 5; ++k) {
      const RingShape& s = d->ring_shapes[k];
      EXPECT_EQ(s.name, std::string(1, "ABCDE"[k]));
      std::printf("[ring shape frontal] %s %s: h %.4f (expected %.4f), u/v %.4f, dphi %.2f deg\n",
                  preset, s.name.c_str(), s.h, expected, s.u_over_v, s.delta_phi_deg);
      EXPECT_NEAR(s.h, expected, def ? 0.01 : 0.02) << preset << " " << s.name;
      EXPECT_NEAR(s.u_over_v, 1.0, 0.01) << preset << " " << s.name;
      EXPECT_GE(s.delta_phi_deg, 0);
      EXPECT_LE(s.delta_phi_deg, 90);
    }
  }
}

// Blur moves each edge toward its centre of curvature by sigma^2 / (2 R) (heat flow: the
// level set moves with the curvature), on both curves of the annulus, so
//   h(sigma) ~= h (1 - s2 / (2 R^2)) / (1 - s2 / (2 r^2)) ~= h + 3 s2 / R^2  (r = R / 2).
// An extra Gaussian blur of sigma 2 px at R = 20.5 px (2 m) must raise default's h by
// 3 * 4 / 20.5^2 = 0.029, measured within +-40%.
TEST(RingShape, BlurRaisesHAsPredicted) {
  Frame f = Render(2.0, 0, 0, 0.1);
  const double r_o = 4545.45 * MakeRingLayout(0, kSize)->outer_radius_m / 2.0;
  const auto sharp =
      Only(DetectRings(f.image, f.camera, RingDetectorOptions::Default()));
  ASSERT_TRUE(sharp.has_value());
  const std::vector<RingShape> sharp_shapes = sharp->ring_shapes;
  ImageU8 blurred(f.image.width(), f.image.height());
  cv::Mat in(f.image.height(), f.image.width(), CV_8UC1, f.image.data());
  cv::Mat out(blurred.height(), blurred.width(), CV_8UC1, blurred.data());
  const double sigma = 2.0;
  cv::GaussianBlur(in, out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  const auto soft = Only(DetectRings(blurred, f.camera, RingDetectorOptions::Default()));
  ASSERT_TRUE(soft.has_value());
  const double predicted = 3 * sigma * sigma / (r_o * r_o);
  double mean_shift = 0;
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(sharp_shapes[k].h, 2.0, 0.01);
    mean_shift += (soft->ring_shapes[k].h - sharp_shapes[k].h) / 5;
  }
  std::printf("[ring shape blur] r_o %.1f px, extra blur sigma %.1f px: h shift %.4f, predicted %.4f\n",
              r_o, sigma, mean_shift, predicted);
  EXPECT_NEAR(mean_shift, predicted, 0.4 * predicted);
}

// Tilted markers (10-55 deg, random tilt axis and roll), both presets: u/v of the outer
// ellipse against the exact image conic of the outer circle (within 1.5%) and against the
// section 5.1 model 1/cos(tilt) (within 5%: the rings sit off the optical axis, which
// changes the viewing angle by up to ~2 deg); delta-phi < 1 deg whenever u/v > 1.2 (the paper's
// screening rule allows 3).
TEST(RingShape, TiltedUOverVAndDeltaPhi) {
  Rng rng(551);
  const RingLayout layout = *MakeRingLayout(0, kSize);
  const auto centres = layout.RingCentres();
  int checked_phi = 0;
  for (double tilt_deg : {10.0, 25.0, 40.0, 55.0}) {
    const double tilt = tilt_deg * M_PI / 180;
    const Frame f = Render(1.2, tilt, rng.Uniform(0, 2 * M_PI), rng.Uniform(0, 2 * M_PI));
    for (const char* preset : {"default", "paper"}) {
      const auto d =
          Only(DetectRings(f.image, f.camera, RingDetectorOptions::Preset(preset)));
      ASSERT_TRUE(d.has_value()) << preset << " tilt " << tilt_deg;
      for (int k = 0; k < 5; ++k) {
        const RingShape& s = d->ring_shapes[k];
        const Ellipse truth =
            ProjectedCircle(f.camera, f.pose, centres[k].head<2>(), layout.outer_radius_m);
        const double truth_uv = truth.u_px / truth.v_px;
        std::printf("[ring shape tilt] %s tilt %.0f %s: u/v %.4f (exact %.4f, 1/cos %.4f), h %.3f, "
                    "dphi %.2f deg\n",
                    preset, tilt_deg, s.name.c_str(), s.u_over_v, truth_uv, 1 / std::cos(tilt), s.h,
                    s.delta_phi_deg);
        EXPECT_NEAR(s.u_over_v / truth_uv, 1.0, 0.015) << preset << " tilt " << tilt_deg << " " << s.name;
        EXPECT_NEAR(s.u_over_v * std::cos(tilt), 1.0, 0.05) << preset << " tilt " << tilt_deg;
        if (s.u_over_v > 1.2) {
          ++checked_phi;
          EXPECT_LT(s.delta_phi_deg, 1.0) << preset << " tilt " << tilt_deg << " " << s.name;
        }
      }
    }
  }
  EXPECT_GE(checked_phi, 20);  // the 40 and 55 deg frames, both presets
}

}  // namespace
}  // namespace ringsim
