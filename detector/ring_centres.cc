// Step 5 (ring centres) and step 8's RefineCentres of the ring detector (ring_detector.h).
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "detector/ring_conic_centre.h"
#include "detector/ring_detector_stages.h"

namespace ringsim {
namespace {

// The points of `segment` refined to sub-pixel edge points on `blurred`, which covers the
// window at `origin` (refined in window coordinates, returned in image pixels).
std::vector<Eigen::Vector2d> SubpixelPoints(const ImageU8& blurred, const Eigen::Vector2i& origin,
                                            const EdgeSegment& segment, const SubpixelEdgeOptions& options) {
  std::vector<Eigen::Vector2i> local = segment.edge_pixels;
  for (auto& p : local) p -= origin;
  std::vector<Eigen::Vector2d> pts = RefineEdgePixels(blurred, local, options);
  for (auto& p : pts) p += origin.cast<double>();
  return pts;
}

// Image pixels to ideal pixels in place; points that cannot be undistorted are dropped.
void ToIdeal(const CameraIntrinsics& camera, double valid_radius, std::vector<Eigen::Vector2d>* pts) {
  size_t kept = 0;
  for (const auto& p : *pts) {
    const auto ideal = camera.IdealFromPixel(p, valid_radius);
    if (!ideal) continue;
    (*pts)[kept++] = *ideal;
  }
  pts->resize(kept);
}

// With undistortion: the image-domain fit finds its samples from the direct fits of the
// (distorted) image points, taken here before the points are undistorted; without a fit it is
// off for this ring.
void SetImageFitEllipses(const std::vector<Eigen::Vector2d>& outer_pts, const std::vector<Eigen::Vector2d>& inner_pts,
                         RingImageFitInput* input) {
  const auto co = FitConicDirect(outer_pts), ci = FitConicDirect(inner_pts);
  const auto eo = co ? EllipseFromConic(*co) : std::nullopt;
  const auto ei = ci ? EllipseFromConic(*ci) : std::nullopt;
  if (eo && ei) {
    input->outer_px = *eo;
    input->inner_px = *ei;
  } else {
    input->enabled = false;
  }
}

// The direct fits' RingMeans: inverse-variance weights (a centre from n points has variance
// ~ 1 / n) over the two ellipse centres.
RingMeans DirectFitMeans(const Eigen::Matrix3d& outer_conic, const Eigen::Matrix3d& inner_conic,
                         const Ellipse& outer, const Ellipse& inner, const std::vector<Eigen::Vector2d>& outer_pts,
                         const std::vector<Eigen::Vector2d>& inner_pts) {
  RingMeans means;
  const double w = static_cast<double>(outer_pts.size()) / (outer_pts.size() + inner_pts.size());
  means.mean_ideal_px_w = Eigen::Vector3d(w * outer.centre_px.x() + (1 - w) * inner.centre_px.x(),
                                          w * outer.centre_px.y() + (1 - w) * inner.centre_px.y(), w);
  means.outer_ideal = outer;
  means.inner_ideal = inner;
  means.outer_fit_rms_px = ConicRmsDistancePx(outer_conic, outer_pts);
  means.inner_fit_rms_px = ConicRmsDistancePx(inner_conic, inner_pts);
  return means;
}

// Step 5 for one ring (default preset): sub-pixel points of both curves, optionally
// undistorted, direct conic fits, pencil centre, mapped back to distorted pixels. `fit` gets
// the edge point count, the ring's shape from the two direct fits (the sub-pixel ellipses,
// undistorted), their RingMeans and what the image-domain fit needs.
std::optional<Eigen::Vector2d> PerspectiveRingCentre(const RingPreprocessResult& pre, const CameraIntrinsics& camera,
                                                     double valid_radius, const EdgeSegment& outer,
                                                     const EdgeSegment& inner, const RingDetectorOptions& options,
                                                     RingCentreFit* fit) {
  std::vector<Eigen::Vector2d> outer_pts = SubpixelPoints(pre.blurred, pre.origin, outer, options.subpixel);
  std::vector<Eigen::Vector2d> inner_pts = SubpixelPoints(pre.blurred, pre.origin, inner, options.subpixel);
  const bool undistort = options.undistort_edges && camera.HasDistortion();
  RingImageFitInput& input = fit->image_fit;
  input.enabled = options.subpixel.image_fit;
  input.undistort = undistort;
  input.valid_radius = valid_radius;
  input.band_px = options.subpixel.centroid_half_width_px + 1.0;
  input.iterations = options.subpixel.image_fit_iterations;
  if (undistort) {
    SetImageFitEllipses(outer_pts, inner_pts, &input);
    ToIdeal(camera, valid_radius, &outer_pts);
    ToIdeal(camera, valid_radius, &inner_pts);
  }
  const auto outer_conic = FitConicDirect(outer_pts);
  const auto inner_conic = FitConicDirect(inner_pts);
  fit->edge_points = static_cast<int>(outer_pts.size() + inner_pts.size());
  if (!outer_conic || !inner_conic) return std::nullopt;
  const auto outer_ellipse = EllipseFromConic(*outer_conic);
  const auto inner_ellipse = EllipseFromConic(*inner_conic);
  if (outer_ellipse && inner_ellipse) {
    fit->shape = ShapeOf(*outer_ellipse, *inner_ellipse);
    fit->means = DirectFitMeans(*outer_conic, *inner_conic, *outer_ellipse, *inner_ellipse, outer_pts, inner_pts);
    if (!undistort) {
      input.outer_px = *outer_ellipse;
      input.inner_px = *inner_ellipse;
    }
  }
  auto centre = ConcentricConicsCentre(*outer_conic, *inner_conic);
  if (!centre) return std::nullopt;
  if (undistort) centre = camera.PixelFromIdeal(*centre);
  return centre;
}

// `samples` undistorted to ideal pixels in place; samples that cannot be undistorted are
// dropped.
void SamplesToIdeal(const CameraIntrinsics& camera, double valid_radius, std::vector<EdgeSample>* samples) {
  size_t kept = 0;
  for (const auto& smp : *samples) {
    const auto ideal = camera.IdealFromPixel(smp.p, valid_radius);
    if (!ideal) continue;
    (*samples)[kept++] = {*ideal, smp.value};
  }
  samples->resize(kept);
}

// The image of the common centre of two concentric circles (radii r_outer, r_inner about the
// marker point `centre_m`), estimated as the weighted mean (x, y; outer weight w) of the two
// fitted ellipse centres (RingMeans, ideal pixels; noise 2 sigma / sqrt(N) like any centroid)
// plus the perspective offset between that mean and the true centre, predicted from a pose:
// the offset is second order in r / z, so the pose's own error barely moves it. The conic
// pencil gives the same point without a pose, but from the conics' shapes, which carries ~2.4x
// the noise (tests/ring_noise_test.cc). Returns distorted pixels; nullopt when a projected
// circle is not an ellipse.
std::optional<Eigen::Vector2d> PoseCorrectedCentre(const RingMeans& means, const Rigid3d& cam_from_marker,
                                                   const Eigen::Vector3d& centre_m, double r_outer_m,
                                                   double r_inner_m, const CameraIntrinsics& camera) {
  const Eigen::Vector3d& mean_ideal_px_w = means.mean_ideal_px_w;
  Eigen::Matrix3d k;
  k << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  const Eigen::Matrix3d r = cam_from_marker.rotation.toRotationMatrix();
  Eigen::Matrix3d rt;
  rt.col(0) = r.col(0);
  rt.col(1) = r.col(1);
  rt.col(2) = cam_from_marker.translation;
  const Eigen::Matrix3d h = k * rt;
  const Eigen::Matrix3d hi = h.inverse();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  const double w_outer = mean_ideal_px_w.z();
  for (double radius : {r_outer_m, r_inner_m}) {
    Ellipse circle;
    circle.centre_px = centre_m.head<2>();
    circle.u_px = circle.v_px = radius;
    const auto e = EllipseFromConic(hi.transpose() * ConicFromEllipse(circle) * hi);
    if (!e) return std::nullopt;
    mean += (radius == r_outer_m ? w_outer : 1 - w_outer) * e->centre_px;
  }
  const Eigen::Vector2d mean_ideal_px = mean_ideal_px_w.head<2>();
  const Eigen::Vector3d c = h * Eigen::Vector3d(centre_m.x(), centre_m.y(), 1.0);
  if (!(c.z() > 0)) return std::nullopt;
  const Eigen::Vector2d ideal = mean_ideal_px + (c.head<2>() / c.z() - mean);
  if (!camera.HasDistortion()) return ideal;
  return camera.PixelFromIdeal(ideal);
}

}  // namespace

RingShape ShapeOf(const Ellipse& outer, const Ellipse& inner) {
  RingShape shape;
  shape.h = outer.u_px / inner.u_px;
  double dphi = std::abs(outer.phi_rad - inner.phi_rad);  // both in [0, pi)
  dphi = std::min(dphi, M_PI - dphi);
  shape.delta_phi_deg = dphi * (180.0 / M_PI);
  shape.u_over_v = outer.u_px / outer.v_px;
  return shape;
}

std::optional<Eigen::Vector2d> LineIntersection(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                                const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  const Eigen::Vector3d l1 = Eigen::Vector3d(a.x(), a.y(), 1).cross(Eigen::Vector3d(b.x(), b.y(), 1));
  const Eigen::Vector3d l2 = Eigen::Vector3d(c.x(), c.y(), 1).cross(Eigen::Vector3d(d.x(), d.y(), 1));
  const Eigen::Vector3d p = l1.cross(l2);
  if (std::abs(p.z()) < 1e-12) return std::nullopt;
  return Eigen::Vector2d(p.head<2>() / p.z());
}

std::vector<RingCentreFit> ComputeRingCentres(const std::vector<RingCandidate>& rings,
                                              const std::vector<FittedEdge>& fitted,
                                              const std::vector<EdgeSegment>& segments,
                                              const RingPreprocessResult& pre, const CameraIntrinsics& camera,
                                              const RingDetectorOptions& options, RingPassCounters& st,
                                              std::vector<RingCentre>* rings_out) {
  std::vector<RingCentreFit> out;
  out.reserve(rings.size());
  const double valid_radius = camera.ValidRadius();
  for (const RingCandidate& ring : rings) {
    const Ellipse& outer = fitted[ring.outer].ellipse;
    const Ellipse& inner = fitted[ring.inner].ellipse;
    RingCentreFit fit;
    RingCentre& c = fit.centre;
    c.centre_px = ring.centre_px;
    c.outer_u_px = outer.u_px;
    c.outer_v_px = outer.v_px;
    c.quality = (outer.centre_px - inner.centre_px).norm() / c.outer_u_px;
    if (rings_out) rings_out->push_back(c);
    // paper: the two ellipses the ring was paired from (eq. 6 on pixel-level points, as the
    // paper measures h); default: replaced by the sub-pixel direct fits.
    fit.shape = ShapeOf(outer, inner);
    fit.outer_px = outer;
    const EdgeSegment& outer_segment = segments[fitted[ring.outer].segment];
    const EdgeSegment& inner_segment = segments[fitted[ring.inner].segment];
    if (options.perspective_centres) {
      const auto centre =
          PerspectiveRingCentre(pre, camera, valid_radius, outer_segment, inner_segment, options, &fit);
      if (!centre) {
        ++st.centre_failed;
        continue;
      }
      c.centre_px = *centre;
    } else {
      fit.edge_points = static_cast<int>(outer_segment.doubled_points.size() + inner_segment.doubled_points.size());
    }
    out.push_back(std::move(fit));
  }
  return out;
}

// The image-domain fit refits both ellipses to the grey values of the pixels around each
// curve in the unblurred input: the blur spreads each pixel's noise over its neighbours, and a
// least-squares fit that treats them as independent loses the edge information (measured in
// tests/ring_noise_test.cc).
void FitRingToImage(const ImageU8& image, const CameraIntrinsics& camera, RingCentreFit* fit) {
  const RingImageFitInput& input = fit->image_fit;
  if (!input.enabled || !fit->means) return;
  RingMeans& means = *fit->means;
  std::vector<EdgeSample> outer_samples, inner_samples;
  CollectRingSamples(image, Eigen::Vector2i::Zero(), input.outer_px, input.inner_px, input.band_px, &outer_samples,
                     &inner_samples);
  if (input.undistort) {
    SamplesToIdeal(camera, input.valid_radius, &outer_samples);
    SamplesToIdeal(camera, input.valid_radius, &inner_samples);
  }
  // Pixels from ideal pixels near the ring (distortion is smooth over one ring).
  Eigen::Matrix2d pixel_from_ideal = Eigen::Matrix2d::Identity();
  if (input.undistort) {
    const Eigen::Vector2d n = camera.NormalisedFromIdeal(means.outer_ideal.centre_px);
    const Eigen::Matrix2d f = Eigen::Vector2d(camera.fx, camera.fy).asDiagonal();
    const Eigen::Matrix2d f_inv = Eigen::Vector2d(1 / camera.fx, 1 / camera.fy).asDiagonal();
    pixel_from_ideal = f * camera.DistortJacobian(n) * f_inv;
  }
  const auto fo = FitEllipseToImage(outer_samples, means.outer_ideal, input.iterations, pixel_from_ideal);
  const auto fi = FitEllipseToImage(inner_samples, means.inner_ideal, input.iterations, pixel_from_ideal);
  if (!fo || !fi) return;
  const double vo = fo->centre_covariance.trace(), vi = fi->centre_covariance.trace();
  if (!(vo > 0) || !(vi > 0)) return;
  const double w = vi / (vo + vi);
  const Eigen::Vector2d m = w * fo->ellipse.centre_px + (1 - w) * fi->ellipse.centre_px;
  means.mean_ideal_px_w = Eigen::Vector3d(m.x(), m.y(), w);
}

void RefineCentres(const DecodedRingMarker& marker, const CameraIntrinsics& camera, const PoseOptions& pose_options,
                   RingPose* pose, MarkerDetection* det) {
  const RingLayout& layout = *pose->layout;
  for (int k = 0; k < 5; ++k) {
    if (!marker.means[k]) return;
  }
  std::vector<Eigen::Vector2d> corrected(5);
  for (int k = 0; k < 5; ++k) {
    const auto c = PoseCorrectedCentre(*marker.means[k], pose->pose->best.cam_from_marker, layout.RingCentres()[k],
                                       layout.outer_radius_m, layout.inner_radius_m, camera);
    if (!c) return;
    corrected[k] = *c;
  }
  auto again = EstimatePlanarPose(corrected, layout.RingCentres(), camera, pose_options);
  if (!again) return;
  pose->pose = std::move(again);
  pose->image_px = corrected;
  for (int k = 0; k < 5; ++k) det->keypoints[k].image_px = corrected[k];
  const auto f = LineIntersection(corrected[0], corrected[2], corrected[1], corrected[3]);
  if (f) det->centre_px = det->keypoints[5].image_px = *f;
}

}  // namespace ringsim
