// Step 8's RecheckId and ApplyGates of the ring detector (ring_detector.h).
#include <algorithm>
#include <cmath>

#include "detector/ring_detector_stages.h"

namespace ringsim {
namespace {

// RingVerifyOptions::max_foreign_edge_density on step 1's edge image: edge pixels inside the
// quadrilateral of the corner centres A..D, more than margin_px outside every outer ellipse
// (pixel fits), per px^2 of the quadrilateral. Costs the quadrilateral's bounding box once per
// decoded marker.
double ForeignEdgeDensity(const RingPreprocessResult& pre, const std::array<Eigen::Vector2d, 5>& centres,
                          const std::array<Ellipse, 5>& outer, double margin_px) {
  double quad_area = 0;
  double x_lo = HUGE_VAL, x_hi = -HUGE_VAL, y_lo = HUGE_VAL, y_hi = -HUGE_VAL;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& a = centres[k];
    const Eigen::Vector2d& b = centres[(k + 1) % 4];
    quad_area += 0.5 * (a.x() * b.y() - b.x() * a.y());
    x_lo = std::min(x_lo, a.x()), x_hi = std::max(x_hi, a.x());
    y_lo = std::min(y_lo, a.y()), y_hi = std::max(y_hi, a.y());
  }
  const double sign = quad_area < 0 ? -1 : 1;
  quad_area = std::abs(quad_area);
  if (!(quad_area > 1) || pre.floodfill.empty()) return 0;
  const int w = pre.floodfill.width(), h = pre.floodfill.height();
  const int x0 = std::max(0, static_cast<int>(std::ceil(x_lo)) - pre.origin.x());
  const int x1 = std::min(w - 1, static_cast<int>(std::floor(x_hi)) - pre.origin.x());
  const int y0 = std::max(0, static_cast<int>(std::ceil(y_lo)) - pre.origin.y());
  const int y1 = std::min(h - 1, static_cast<int>(std::floor(y_hi)) - pre.origin.y());
  auto inside_quad = [&](const Eigen::Vector2d& p) {
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d e = centres[(k + 1) % 4] - centres[k];
      const Eigen::Vector2d d = p - centres[k];
      if (!(sign * (e.x() * d.y() - e.y() * d.x()) >= 0)) return false;
    }
    return true;
  };
  auto explained = [&](const Eigen::Vector2d& p) {
    for (const Ellipse& o : outer) {
      const Eigen::Vector2d d = p - o.centre_px;
      const double c = std::cos(o.phi_rad), s = std::sin(o.phi_rad);
      const double u = (c * d.x() + s * d.y()) / (o.u_px + margin_px);
      const double v = (-s * d.x() + c * d.y()) / (o.v_px + margin_px);
      if (u * u + v * v <= 1) return true;
    }
    return false;
  };
  int foreign = 0;
  for (int y = y0; y <= y1; ++y) {
    const uint8_t* row = pre.floodfill.row(y);
    for (int x = x0; x <= x1; ++x) {
      if (row[x] != 255) continue;
      const Eigen::Vector2d p(x + pre.origin.x(), y + pre.origin.y());
      if (inside_quad(p) && !explained(p)) ++foreign;
    }
  }
  return foreign / quad_area;
}

// The gates of one ring k that compare its fits with the pose's images of its circles, each
// the worst over the rings so far (`g` holds the earlier rings'); false when a circle does not
// project to an ellipse.
bool MeasureRingGates(const RingMeans& m, const Eigen::Matrix3d& marker_from_ideal, const RingLayout& layout, int k,
                      RingGates* g) {
  std::optional<Ellipse> projected[2];
  const Ellipse* fitted[2] = {&m.outer_ideal, &m.inner_ideal};
  const double radii[2] = {layout.outer_radius_m, layout.inner_radius_m};
  const double u = m.outer_ideal.u_px;
  double residual = 0;
  for (int j = 0; j < 2; ++j) {
    Ellipse circle;
    circle.centre_px = layout.RingCentres()[k].head<2>();
    circle.u_px = circle.v_px = radii[j];
    const Eigen::Matrix3d conic = marker_from_ideal.transpose() * ConicFromEllipse(circle) * marker_from_ideal;
    projected[j] = EllipseFromConic(conic);
    if (!projected[j]) return false;
    const double d = ConicRmsDistancePx(conic, SampleEllipse(*fitted[j], 32));
    residual += d * d;
  }
  g->circle_residual_to_radius = std::max(g->circle_residual_to_radius, std::sqrt(residual / 2) / u);
  g->fit_residual_to_radius = std::max(g->fit_residual_to_radius, std::max(m.outer_fit_rms_px, m.inner_fit_rms_px) / u);
  const double h_fit = m.outer_ideal.u_px / m.inner_ideal.u_px;
  const double h_pose = projected[0]->u_px / projected[1]->u_px;
  g->width_ratio_error = std::max(g->width_ratio_error, std::abs(h_fit / h_pose - 1));
  const Eigen::Vector2d offset_fit = m.outer_ideal.centre_px - m.inner_ideal.centre_px;
  const Eigen::Vector2d offset_pose = projected[0]->centre_px - projected[1]->centre_px;
  g->concentricity_to_radius = std::max(g->concentricity_to_radius, (offset_fit - offset_pose).norm() / u);
  return true;
}

// Every gate of one marker: how well the pose explains its rings (RingVerifyOptions).
// Ellipses are compared in ideal pixels, where a circle's image is a conic.
RingGates MeasureGates(const DecodedRingMarker& marker, const PoseSolution& pose, const RingLayout& layout,
                       const CameraIntrinsics& camera, const RingPreprocessResult& pre,
                       const RingVerifyOptions& options) {
  RingGates g;
  double u_sum = 0;
  for (const auto& m : marker.means) {
    if (!m) {
      g.circle_residual_to_radius = g.fit_residual_to_radius = HUGE_VAL;
      return g;
    }
    u_sum += m->outer_ideal.u_px;
  }
  g.centre_rms_to_radius = pose.rms_reprojection_px / (u_sum / 5);
  g.foreign_edge_density =
      ForeignEdgeDensity(pre, marker.centres_px, marker.outer_px, options.foreign_edge_margin_px);
  const Eigen::Matrix3d r = pose.cam_from_marker.rotation.toRotationMatrix();
  Eigen::Matrix3d rt;
  rt << r.col(0), r.col(1), pose.cam_from_marker.translation;
  const Eigen::Matrix3d h = camera.K() * rt;  // marker plane (m) -> ideal pixels
  const Eigen::Matrix3d hi = h.inverse();
  for (int k = 0; k < 5; ++k) {
    if (!MeasureRingGates(*marker.means[k], hi, layout, k, &g)) {
      g.circle_residual_to_radius = HUGE_VAL;
      return g;
    }
  }
  return g;
}

}  // namespace

CameraIntrinsics NominalCamera(int width, int height) {
  CameraIntrinsics c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = std::max(width, height);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

// At most one id is within max_t_error (RingDecodeOptions::CheckInto keeps it below half the
// spacing); the nearest is returned all the same.
int IdWithinTolerance(double t, const RingDecodeOptions& decode) {
  const std::vector<double>& book = RingCodeBookT();
  int best = -1;
  for (int id = 0; id < decode.code_book_size; ++id) {
    if (std::abs(t - book[id]) <= decode.max_t_error &&
        (best < 0 || std::abs(t - book[id]) < std::abs(t - book[best]))) {
      best = id;
    }
  }
  return best;
}

// The decoder ran on the conic-pencil centres, ~2.4x noisier than the corrected ones: on small
// rings under noise they can put E's t past the half gap to the next code word, where the
// corrected centres read the right one (tests/ring_detector_test
// SmallNoisyFramesNeverGetAWrongId). max_t_error is below half the spacing
// (RingDecodeOptions::CheckInto), so a reading between two ids is dropped, never rounded to
// either (tests/ring_codebook_test.cc).
IdRecheck RecheckId(const RingDetectorOptions& options, const CameraIntrinsics& camera,
                    const PoseOptions& pose_options, RingPose* pose, MarkerDetection* det) {
  const auto& k = det->keypoints;  // A, B, C, D, E, F
  const double t = RingTForCrossRatio(CrossRatioAEFC(k[0].image_px, k[4].image_px, k[5].image_px, k[2].image_px));
  const int best = IdWithinTolerance(t, options.decode);
  if (best < 0) return IdRecheck::kDropped;
  if (best == det->id) return IdRecheck::kKept;
  det->id = best;
  pose->layout = MakeRingLayout(best, options.size_m);
  auto again = EstimatePlanarPose(pose->image_px, pose->layout->RingCentres(), camera, pose_options);
  if (!again) return IdRecheck::kPoseFailed;
  pose->pose = std::move(again);
  return IdRecheck::kChanged;
}

bool ApplyGates(const DecodedRingMarker& marker, const PoseSolution& pose, const RingLayout& layout,
                const CameraIntrinsics& camera, const RingPreprocessResult& pre,
                const RingVerifyOptions& options, MarkerDetection* det, RingGates* gates, RingPassCounters& st) {
  const RingGates g = MeasureGates(marker, pose, layout, camera, pre, options);
  double worst = 0;
  const char* failed = "";
  for (const auto& [name, value, threshold] : g.Named(options)) {
    const double ratio = value / threshold;
    if (!(ratio <= 1) && !*failed) failed = name;
    worst = std::max(worst, std::isnan(ratio) ? HUGE_VAL : ratio);
    det->checks.emplace_back(name, value);
  }
  det->score = std::max(0.0, 1 - worst);
  *gates = g;
  st.verified.push_back({det->id, det->centre_px, g, det->score, failed});
  if (*failed) {
    ++st.rejected_by_gates;
    return false;
  }
  return true;
}

}  // namespace ringsim
