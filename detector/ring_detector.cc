#include "detector/ring_detector.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>

#include "core/error.h"
#include "core/marker_geometry.h"
#include "detector/ring_conic_centre.h"

#include <opencv2/imgproc.hpp>

namespace ringsim {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// What PerspectiveRingCentre keeps of one ring for PoseCorrectedCentre: the weighted mean
// (x, y; outer weight w) of the two direct-fit ellipse centres in ideal pixels, and, with
// subpixel.image_fit, what the image-domain fit of the two curves needs (it runs only for the
// rings of decoded markers).
struct RingMeans {
  Eigen::Vector3d mean_ideal_px_w = Eigen::Vector3d::Zero();
  bool image_fit = false;
  Ellipse outer_px, inner_px;        // direct fits in image pixels: where the samples are
  Ellipse outer_ideal, inner_ideal;  // direct fits in ideal pixels: where the fits start
  bool undistort = false;
  double valid_radius = 0;
  double band_px = 0;
  int iterations = 0;
  // RMS Sampson distances of the sub-pixel points from their direct fits (step 8's gate), px.
  double outer_fit_rms_px = 0, inner_fit_rms_px = 0;
};

// The mean (x, y; outer weight w) of the two ellipse centres of FitEllipseToImage on the
// unblurred `image` (ideal pixels; samples undistorted when `means.undistort`), the curves
// weighted by the inverse of the fits' centre variances; nullopt when a fit fails.
std::optional<Eigen::Vector3d> ImageFitMean(const RingMeans& means, const ImageU8& image,
                                            const CameraIntrinsics& camera) {
  std::vector<EdgeSample> outer_samples, inner_samples;
  CollectRingSamples(image, Eigen::Vector2i::Zero(), means.outer_px, means.inner_px, means.band_px,
                     &outer_samples, &inner_samples);
  if (means.undistort) {
    for (auto* samples : {&outer_samples, &inner_samples}) {
      size_t kept = 0;
      for (const auto& smp : *samples) {
        const auto ideal = camera.IdealFromPixel(smp.p, means.valid_radius);
        if (!ideal) continue;
        (*samples)[kept++] = {*ideal, smp.value};
      }
      samples->resize(kept);
    }
  }
  // Pixels from ideal pixels near the ring (distortion is smooth over one ring).
  Eigen::Matrix2d pixel_from_ideal = Eigen::Matrix2d::Identity();
  if (means.undistort) {
    const Eigen::Vector2d n = camera.NormalisedFromIdeal(means.outer_ideal.centre_px);
    const Eigen::Matrix2d f = Eigen::Vector2d(camera.fx, camera.fy).asDiagonal();
    const Eigen::Matrix2d f_inv = Eigen::Vector2d(1 / camera.fx, 1 / camera.fy).asDiagonal();
    pixel_from_ideal = f * camera.DistortJacobian(n) * f_inv;
  }
  const auto fo = FitEllipseToImage(outer_samples, means.outer_ideal, means.iterations, pixel_from_ideal);
  const auto fi = FitEllipseToImage(inner_samples, means.inner_ideal, means.iterations, pixel_from_ideal);
  if (!fo || !fi) return std::nullopt;
  const double vo = fo->centre_covariance.trace(), vi = fi->centre_covariance.trace();
  if (!(vo > 0) || !(vi > 0)) return std::nullopt;
  const double w = vi / (vo + vi);
  const Eigen::Vector2d m = w * fo->ellipse.centre_px + (1 - w) * fi->ellipse.centre_px;
  return Eigen::Vector3d(m.x(), m.y(), w);
}

// The image of the common centre of two concentric circles (radii r_outer, r_inner about the
// marker point `centre_m`), estimated as the weighted mean (x, y; outer weight w) of the two
// fitted ellipse centres (ideal pixels: with subpixel.image_fit from ImageFitMean, else the
// direct fits'; noise 2 sigma / sqrt(N) like any centroid) plus the perspective offset between that
// mean and the true centre, predicted from a pose: the offset is second order in r / z, so the
// pose's own error barely moves it. The conic pencil gives the same point without a pose, but
// from the conics' shapes, which carries ~2.4x the noise (tests/ring_noise_test.cc).
// Returns distorted pixels; nullopt when a projected circle is not an ellipse.
std::optional<Eigen::Vector2d> PoseCorrectedCentre(const RingMeans& means,
                                                   const Rigid3d& cam_from_marker,
                                                   const Eigen::Vector3d& centre_m,
                                                   double r_outer_m, double r_inner_m,
                                                   const CameraIntrinsics& camera,
                                                   const ImageU8& image) {
  std::optional<Eigen::Vector3d> fitted;
  if (means.image_fit) fitted = ImageFitMean(means, image, camera);

  const Eigen::Vector3d& mean_ideal_px_w = fitted ? *fitted : means.mean_ideal_px_w;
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

// Intersection of lines ab and cd; nullopt when parallel.
std::optional<Eigen::Vector2d> LineIntersection(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                                const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  const Eigen::Vector3d l1 = Eigen::Vector3d(a.x(), a.y(), 1).cross(Eigen::Vector3d(b.x(), b.y(), 1));
  const Eigen::Vector3d l2 = Eigen::Vector3d(c.x(), c.y(), 1).cross(Eigen::Vector3d(d.x(), d.y(), 1));
  const Eigen::Vector3d p = l1.cross(l2);
  if (std::abs(p.z()) < 1e-12) return std::nullopt;
  return Eigen::Vector2d(p.head<2>() / p.z());
}

// Section 5.1's shape figures of one ring from its outer and inner ellipse.
RingShape ShapeOf(const Ellipse& outer, const Ellipse& inner) {
  RingShape shape;
  shape.h = outer.u_px / inner.u_px;
  double dphi = std::abs(outer.phi_rad - inner.phi_rad);  // both in [0, pi)
  dphi = std::min(dphi, M_PI - dphi);
  shape.delta_phi_deg = dphi * (180.0 / M_PI);
  shape.u_over_v = outer.u_px / outer.v_px;
  return shape;
}

// Step 5 for one ring (default preset): sub-pixel points of both curves, optionally
// undistorted, direct conic fits, pencil centre, mapped back to distorted pixels. `shape`
// gets the ring's shape from the two direct fits (the sub-pixel ellipses, undistorted).
// `mean_ideal` gets the direct fits' weighted mean and what PoseCorrectedCentre needs for the
// image-domain fit (subpixel.image_fit): it fits the two ellipses again to the grey values of
// the pixels around each curve in the unblurred input (the blur spreads each pixel's noise
// over its neighbours, and a least-squares fit that treats them as independent loses the
// edge information; measured in tests/ring_noise_test.cc).
std::optional<Eigen::Vector2d> PerspectiveRingCentre(const ImageU8& blurred,
                                                     const Eigen::Vector2i& origin,
                                                     const CameraIntrinsics& camera,
                                                     double valid_radius,
                                                     const EdgeSegment& outer,
                                                     const EdgeSegment& inner,
                                                     const RingDetectorOptions& options,
                                                     int* edge_points, RingShape* shape,
                                                     std::optional<RingMeans>* mean_ideal) {
  // `blurred` covers the window at `origin`: refine in window coordinates.
  auto refine = [&](const EdgeSegment& segment) {
    std::vector<Eigen::Vector2i> local = segment.edge_pixels;
    for (auto& p : local) p -= origin;
    std::vector<Eigen::Vector2d> pts = RefineEdgePixels(blurred, local, options.subpixel);
    for (auto& p : pts) p += origin.cast<double>();
    return pts;
  };
  std::vector<Eigen::Vector2d> outer_pts = refine(outer);
  std::vector<Eigen::Vector2d> inner_pts = refine(inner);
  const bool undistort = options.undistort_edges && camera.HasDistortion();
  RingMeans means;
  means.image_fit = options.subpixel.image_fit;
  means.undistort = undistort;
  means.valid_radius = valid_radius;
  means.band_px = options.subpixel.centroid_half_width_px + 1.0;
  means.iterations = options.subpixel.image_fit_iterations;
  if (undistort) {
    // The image fit's samples are found from the ellipses in (distorted) image pixels.
    const auto co = FitConicDirect(outer_pts), ci = FitConicDirect(inner_pts);
    const auto eo = co ? EllipseFromConic(*co) : std::nullopt;
    const auto ei = ci ? EllipseFromConic(*ci) : std::nullopt;
    if (eo && ei) {
      means.outer_px = *eo;
      means.inner_px = *ei;
    } else {
      means.image_fit = false;
    }
    auto to_ideal = [&](std::vector<Eigen::Vector2d>& pts) {
      size_t kept = 0;
      for (const auto& p : pts) {
        const auto ideal = camera.IdealFromPixel(p, valid_radius);
        if (!ideal) continue;
        pts[kept++] = *ideal;
      }
      pts.resize(kept);
    };
    to_ideal(outer_pts);
    to_ideal(inner_pts);
  }
  const auto outer_conic = FitConicDirect(outer_pts);
  const auto inner_conic = FitConicDirect(inner_pts);
  *edge_points = static_cast<int>(outer_pts.size() + inner_pts.size());
  if (!outer_conic || !inner_conic) return std::nullopt;
  const auto outer_ellipse = EllipseFromConic(*outer_conic);
  const auto inner_ellipse = EllipseFromConic(*inner_conic);
  if (outer_ellipse && inner_ellipse) {
    *shape = ShapeOf(*outer_ellipse, *inner_ellipse);
    // Inverse-variance weights: a centre from n points has variance ~ 1 / n.
    const double w = static_cast<double>(outer_pts.size()) / (outer_pts.size() + inner_pts.size());
    means.mean_ideal_px_w = Eigen::Vector3d(w * outer_ellipse->centre_px.x() + (1 - w) * inner_ellipse->centre_px.x(),
                                            w * outer_ellipse->centre_px.y() + (1 - w) * inner_ellipse->centre_px.y(), w);
    means.outer_ideal = *outer_ellipse;
    means.inner_ideal = *inner_ellipse;
    means.outer_fit_rms_px = ConicRmsDistancePx(*outer_conic, outer_pts);
    means.inner_fit_rms_px = ConicRmsDistancePx(*inner_conic, inner_pts);
    if (!undistort) {
      means.outer_px = *outer_ellipse;
      means.inner_px = *inner_ellipse;
    }
    *mean_ideal = means;
  }
  auto centre = ConcentricConicsCentre(*outer_conic, *inner_conic);
  if (!centre) return std::nullopt;
  if (undistort) {
    centre = camera.PixelFromIdeal(*centre);
  }
  return centre;
}


}  // namespace

RingDetectorOptions RingDetectorOptions::Paper() {
  // Section 4 as written, Table 1's parameters: the recommended options (the in-class
  // defaults) with every value the paper's pipeline does differently set back.
  RingDetectorOptions o;
  o.preprocess.flood_from_origin_only = true;
  o.preprocess.skip_flat_regions = false;
  o.preprocess.skip_flat_gradient = false;
  o.preprocess.max_tile_edge_density = 1.0;
  o.segmentation.sector_width_deg = 10;
  o.segmentation.clamp_negative_gradient = true;
  o.segmentation.run_labelling = false;
  o.segmentation.split_two_sided = false;
  o.preprocess.close_gaps = false;
  o.gap_retry = false;
  o.median_retry = false;
  o.screen.min_semi_axis_px = 2;
  o.screen.min_area_px2 = 12;
  o.pairing.h_min = 1.55;
  o.pairing.h_max = 2.0;
  o.pairing.k = 0.06;
  o.pairing.delta_phi_allowance_px = 0;
  o.preprocess.blur_kernel_px = 5;
  o.preprocess.blur_sigma_px = 1.0;
  o.perspective_centres = false;
  o.subpixel.image_fit = false;
  o.subpixel.image_fit_iterations = 4;
  o.decode.max_line_distance_ratio = 0;
  o.decode.use_t_tolerance = false;
  o.decode.code_book_size = 1;
  o.decode.max_t_error = 0.03;
  o.decode.candidate_t_error = 0;
  o.decode.max_ring_size_ratio = 0;
  o.decode.min_diagonal_to_radius = 0;
  o.decode.max_diagonal_to_radius = 0;
  o.decode.min_centre_distance_to_radius = 0;
  o.decode.max_partner_distance_to_radius = 0;
  o.decode.max_diagonal_split_ratio = 0;
  o.decode.max_diagonal_ratio = 0;
  o.decode.reject_interior_centres = false;
  o.small.enabled = false;
  o.small.seed_lone_outer = false;
  o.pose_corrected_centres = false;
  o.verify.enabled = false;
  o.pose_method = PoseMethod::kEpnpLm;
  return o;
}

RingDetectorOptions RingDetectorOptions::Default() {
  return RingDetectorOptions();  // the in-class defaults (detector/ring_*.h say why each)
}

RingDetectorOptions RingDetectorOptions::Preset(const std::string& name) {
  if (name == "paper") return Paper();
  if (name == "default") return Default();
  throw Error("", "preset", "unknown ring preset '" + name + "' (expected paper or default)");
}


void SmallMarkerOptions::CheckInto(OptionCheck* c) const {
  c->Within("small.scale", scale, 2, 4);
  c->Above("small.seed_max_r_o_px", seed_max_r_o_px, 0.0);
  c->Above("small.window_radius_per_r_o", window_radius_per_r_o, 0.0);
  c->AtLeast("small.max_windows", max_windows, 1);
  c->Above("small.max_area_fraction", max_area_fraction, 0.0);
  c->AtMost("small.max_area_fraction", max_area_fraction, 1.0);
  c->AtLeast("small.always_allowed_area_px2", always_allowed_area_px2, 0);
  c->AtLeast("small.min_seeds_per_window", min_seeds_per_window, 1);
}

void RingVerifyOptions::CheckInto(OptionCheck* c) const {
  c->Above("max_centre_rms_to_radius", max_centre_rms_to_radius, 0.0);
  c->Above("max_circle_residual_to_radius", max_circle_residual_to_radius, 0.0);
  c->Above("max_fit_residual_to_radius", max_fit_residual_to_radius, 0.0);
  c->Above("max_width_ratio_error", max_width_ratio_error, 0.0);
  c->Above("max_concentricity_to_radius", max_concentricity_to_radius, 0.0);
  c->Above("max_foreign_edge_density", max_foreign_edge_density, 0.0);
}

std::vector<std::tuple<const char*, double, double>> RingGates::Named(const RingVerifyOptions& o) const {
  return {{"centre_rms_to_radius", centre_rms_to_radius, o.max_centre_rms_to_radius},
          {"circle_residual_to_radius", circle_residual_to_radius, o.max_circle_residual_to_radius},
          {"fit_residual_to_radius", fit_residual_to_radius, o.max_fit_residual_to_radius},
          {"width_ratio_error", width_ratio_error, o.max_width_ratio_error},
          {"concentricity_to_radius", concentricity_to_radius, o.max_concentricity_to_radius},
          {"foreign_edge_density", foreign_edge_density, o.max_foreign_edge_density}};
}

void RingDetectorOptions::CheckInto(OptionCheck* c) const {
  c->Above("size_m", size_m, 0.0);
  c->Above("retry_max_area_fraction", retry_max_area_fraction, 0.0);
  c->AtMost("retry_max_area_fraction", retry_max_area_fraction, 1.0);
  c->AtLeast("retry_always_allowed_area_px2", retry_always_allowed_area_px2, 0);
  c->AtLeast("gap_retry_min_tilt_deg", gap_retry_min_tilt_deg, 0.0);
  c->Below("gap_retry_min_tilt_deg", gap_retry_min_tilt_deg, 90.0);
  c->AtLeast("median_retry_min_tilt_deg", median_retry_min_tilt_deg, 0.0);
  c->Below("median_retry_min_tilt_deg", median_retry_min_tilt_deg, 90.0);
  // A candidate tolerance wider than max_t_error needs the id check that applies max_t_error
  // (step 8 on the pose-corrected centres); without it, step 5 would round.
  if (decode.use_t_tolerance && decode.candidate_t_error > decode.max_t_error &&
      !(pose_corrected_centres && perspective_centres && estimate_pose)) {
    c->Fail("candidate_t_error", "must be <= max_t_error without pose_corrected_centres, got " +
                                     std::to_string(decode.candidate_t_error));
  }
  preprocess.CheckInto(c);
  segmentation.CheckInto(c);
  screen.CheckInto(c);
  pairing.CheckInto(c);
  subpixel.CheckInto(c);
  decode.CheckInto(c);
  small.CheckInto(c);
  verify.CheckInto(c);
}

bool RingDetectorOptions::Check() const {
  OptionCheck check;
  CheckInto(&check);
  return check.ok();
}

namespace {

struct SmallSeed {
  Eigen::Vector2d centre_px;
  double r_o_px;  // largest outer ring radius it may belong to
  bool lone_outer = false;  // SmallMarkerOptions::seed_lone_outer
  // A lone curve centred inside a paired ring's outer curve: another curve of that ring, so it
  // opens no window; it still counts in the pass's skip test (SmallMarkerPass).
  bool ring_curve = false;
};

// What steps 1-6 leave of one decoded marker for steps 7-8.
struct DecodedRingMarker {
  DecodedMarker decoded;
  std::array<Eigen::Vector2d, 5> centres_px;       // step 5's centres of A..E
  std::array<std::optional<RingMeans>, 5> means;   // default preset: the rings' fits
  std::array<RingShape, 5> shapes;
  std::array<int, 5> edge_points{};
  double foreign_edge_density = 0;  // step 8's blank-sheet gate, measured on step 1's edges
};

// RingVerifyOptions::max_foreign_edge_density on step 1's edge image: edge pixels inside the
// quadrilateral of the corner centres A..D, more than 2 px outside every outer ellipse (pixel
// fits), per px^2 of the quadrilateral. Costs the quadrilateral's bounding box once per
// decoded marker.
double ForeignEdgeDensity(const RingPreprocessResult& pre, const std::array<Eigen::Vector2d, 5>& centres,
                          const std::array<Ellipse, 5>& outer) {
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
  constexpr double kMarginPx = 2;
  const int w = pre.floodfill.width(), h = pre.floodfill.height();
  const int x0 = std::max(0, static_cast<int>(std::ceil(x_lo)) - pre.origin.x());
  const int x1 = std::min(w - 1, static_cast<int>(std::floor(x_hi)) - pre.origin.x());
  const int y0 = std::max(0, static_cast<int>(std::ceil(y_lo)) - pre.origin.y());
  const int y1 = std::min(h - 1, static_cast<int>(std::floor(y_hi)) - pre.origin.y());
  int foreign = 0;
  for (int y = y0; y <= y1; ++y) {
    const uint8_t* row = pre.floodfill.row(y);
    for (int x = x0; x <= x1; ++x) {
      if (row[x] != 255) continue;
      const Eigen::Vector2d p(x + pre.origin.x(), y + pre.origin.y());
      bool inside = true;
      for (int k = 0; k < 4 && inside; ++k) {
        const Eigen::Vector2d e = centres[(k + 1) % 4] - centres[k];
        const Eigen::Vector2d d = p - centres[k];
        inside = sign * (e.x() * d.y() - e.y() * d.x()) >= 0;
      }
      if (!inside) continue;
      bool explained = false;
      for (const Ellipse& o : outer) {
        const Eigen::Vector2d d = p - o.centre_px;
        const double c = std::cos(o.phi_rad), s = std::sin(o.phi_rad);
        const double u = (c * d.x() + s * d.y()) / (o.u_px + kMarginPx);
        const double v = (-s * d.x() + c * d.y()) / (o.v_px + kMarginPx);
        if (u * u + v * v <= 1) {
          explained = true;
          break;
        }
      }
      foreign += !explained;
    }
  }
  return foreign / quad_area;
}

// Steps 1-6 over one image. `small_seeds` gets the seeds of the upsampled pass as (centre,
// largest outer radius r_o of a ring it may belong to): the rings of step 4 with an outer
// u <= seed_max_r_o_px (r_o = u), and lone fitted ellipses of step 3 with u <= seed_max_r_o_px
// / 2 (the inner curve of such a ring: r_o = 2 u). Larger lone ellipses are no seeds: when two
// outer curves of a small marker merge, its inner curves and its other rings survive, and
// squares of other markers (checkerboards, ArUco cells) do not pair into rings. `rings_out`
// gets step 4's rings (centre, outer u), which place the retries' windows.
std::vector<DecodedRingMarker> FindRingMarkers(const ImageU8& image, const CameraIntrinsics& camera,
                                               const RingDetectorOptions& options, RingPassStats& st,
                                               std::vector<SmallSeed>* small_seeds,
                                               std::vector<RingCentre>* rings_out, RingBuffers* buffers) {
  if (image.width() < 3 || image.height() < 3) return {};

  // Step 1. Gaussian blur, Canny, flood fill.
  RingPreprocessResult local_pre;
  RingPreprocessResult& pre = buffers ? buffers->pre : local_pre;
  PreprocessForRingsInto(image, options.preprocess, pre, &st.preprocess, buffers ? &buffers->scratch : nullptr);

  // Step 2. Union-find segmentation, characteristic value G, continuity.
  std::vector<EdgeSegment> local_segments;
  std::vector<EdgeSegment>& segments = buffers ? buffers->segments : local_segments;
  SegmentEdgesInto(pre.floodfill, pre.origin, image.width(), image.height(), options.segmentation,
                   &st.segmentation, pre.has_enclosed_runs ? &pre.enclosed_runs : nullptr,
                   buffers ? &buffers->segment : nullptr, segments);

  // Step 3. Ellipse fit and rules (1)-(3).
  const std::vector<FittedEdge> fitted =
      FitAndScreenEllipses(segments, image.width(), image.height(), options.screen, &st.fit);

  // Step 4. Pair concentric ellipses into rings.
  const std::vector<RingCandidate> rings = PairRings(fitted, options.pairing, &st.pairing);
  if (small_seeds) {
    const double max_r = options.small.seed_max_r_o_px;
    std::vector<char> in_ring(fitted.size(), 0);
    for (const RingCandidate& ring : rings) {
      in_ring[ring.outer] = in_ring[ring.inner] = 1;
      const Ellipse& outer = fitted[ring.outer].ellipse;
      if (outer.u_px <= max_r) small_seeds->push_back({outer.centre_px, outer.u_px});
    }
    for (size_t i = 0; i < fitted.size(); ++i) {
      const Ellipse& e = fitted[i].ellipse;
      if (in_ring[i] || e.u_px > max_r || (e.u_px > 0.5 * max_r && !options.small.seed_lone_outer)) continue;
      // A lone ellipse centred inside a ring's outer curve is another curve of that ring (a
      // second edge of its ink band), not a ring of its own: the ring says its size already,
      // and r_o = 2 u would give it a window up to 3x too large.
      bool inside_ring = false;
      for (const RingCandidate& ring : rings) {
        const Ellipse& outer = fitted[ring.outer].ellipse;
        if ((e.centre_px - outer.centre_px).squaredNorm() < outer.v_px * outer.v_px) inside_ring = true;
      }
      if (e.u_px <= 0.5 * max_r) {
        small_seeds->push_back({e.centre_px, 2 * e.u_px, false, inside_ring});
      } else {
        small_seeds->push_back({e.centre_px, e.u_px, true, inside_ring});
      }
    }
  }

  // Step 5. Ring centres.
  auto start = Clock::now();
  std::vector<RingCentre> centres;
  std::vector<int> centre_edge_points;  // parallel to centres
  std::vector<RingShape> centre_shapes;  // parallel to centres
  // Parallel to centres: the two sub-pixel ellipses, their weighted mean centre and what the
  // image-domain fit needs (RingMeans); empty for the paper preset.
  std::vector<std::optional<RingMeans>> centre_means;
  std::vector<Ellipse> centre_outer;  // parallel to centres: the outer pixel fit
  centres.reserve(rings.size());
  const double valid_radius = camera.ValidRadius();
  for (const RingCandidate& ring : rings) {
    RingCentre c;
    int edge_points = 0;
    c.centre_px = ring.centre_px;
    c.outer_u_px = fitted[ring.outer].ellipse.u_px;
    c.outer_v_px = fitted[ring.outer].ellipse.v_px;
    c.quality = (fitted[ring.outer].ellipse.centre_px - fitted[ring.inner].ellipse.centre_px).norm() /
                c.outer_u_px;
    if (rings_out) rings_out->push_back(c);
    // paper: the two ellipses the ring was paired from (eq. 6 on pixel-level points, as the
    // paper measures h); default: replaced below by the sub-pixel direct fits.
    RingShape shape = ShapeOf(fitted[ring.outer].ellipse, fitted[ring.inner].ellipse);
    std::optional<RingMeans> mean_ideal;
    if (options.perspective_centres) {
      const auto centre = PerspectiveRingCentre(pre.blurred, pre.origin, camera, valid_radius,
                                                segments[fitted[ring.outer].segment],
                                                segments[fitted[ring.inner].segment], options,
                                                &edge_points, &shape, &mean_ideal);
      if (!centre) {
        ++st.centre_failed;
        continue;
      }
      c.centre_px = *centre;
    } else {
      edge_points = static_cast<int>(segments[fitted[ring.outer].segment].doubled_points.size() +
                                     segments[fitted[ring.inner].segment].doubled_points.size());
    }
    centres.push_back(c);
    centre_edge_points.push_back(edge_points);
    centre_shapes.push_back(shape);
    centre_means.push_back(mean_ideal);
    centre_outer.push_back(fitted[ring.outer].ellipse);
  }
  st.centre_ms = MsSince(start);

  // Step 6. Decode A..E, F and the id.
  const std::vector<double> code_book(RingCodeBookT().begin(),
                                      RingCodeBookT().begin() + options.decode.code_book_size);
  const std::vector<DecodedMarker> decoded = DecodeRingMarkers(centres, code_book, options.decode, &st.decode);
  std::vector<DecodedRingMarker> out;
  for (const DecodedMarker& m : decoded) {
    DecodedRingMarker r;
    r.decoded = m;
    for (int k = 0; k < 5; ++k) {
      r.centres_px[k] = centres[m.rings[k]].centre_px;
      r.means[k] = centre_means[m.rings[k]];
      r.shapes[k] = centre_shapes[m.rings[k]];
      r.edge_points[k] = centre_edge_points[m.rings[k]];
    }
    if (options.verify.enabled) {
      std::array<Ellipse, 5> outer;
      for (int k = 0; k < 5; ++k) outer[k] = centre_outer[m.rings[k]];
      r.foreign_edge_density = ForeignEdgeDensity(pre, r.centres_px, outer);
    }
    out.push_back(std::move(r));
  }
  return out;
}

// The camera whose pixels are image pixels where the intrinsics are unknown (a photograph
// given without calibration): f = the larger image side (a ~53 deg field of view), the centre
// at the image centre. Only step 8's gates use it; the detection then carries no pose.
CameraIntrinsics NominalCamera(int width, int height) {
  CameraIntrinsics c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = std::max(width, height);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

// Step 8's gates of one marker: how well the pose explains its rings (RingVerifyOptions).
// Ellipses are compared in ideal pixels, where a circle's image is a conic.
RingGates MeasureGates(const DecodedRingMarker& marker, const PoseSolution& pose, const RingLayout& layout,
                       const CameraIntrinsics& camera) {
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
  g.foreign_edge_density = marker.foreign_edge_density;
  const Eigen::Matrix3d r = pose.cam_from_marker.rotation.toRotationMatrix();
  Eigen::Matrix3d rt;
  rt << r.col(0), r.col(1), pose.cam_from_marker.translation;
  const Eigen::Matrix3d h = camera.K() * rt;  // marker plane (m) -> ideal pixels
  const Eigen::Matrix3d hi = h.inverse();
  for (int k = 0; k < 5; ++k) {
    const RingMeans& m = *marker.means[k];
    std::optional<Ellipse> projected[2];
    const Ellipse* fitted[2] = {&m.outer_ideal, &m.inner_ideal};
    const double radii[2] = {layout.outer_radius_m, layout.inner_radius_m};
    const double u = m.outer_ideal.u_px;
    double residual = 0;
    for (int j = 0; j < 2; ++j) {
      Ellipse circle;
      circle.centre_px = layout.RingCentres()[k].head<2>();
      circle.u_px = circle.v_px = radii[j];
      const Eigen::Matrix3d conic = hi.transpose() * ConicFromEllipse(circle) * hi;
      projected[j] = EllipseFromConic(conic);
      if (!projected[j]) {
        g.circle_residual_to_radius = HUGE_VAL;
        return g;
      }
      const double d = ConicRmsDistancePx(conic, SampleEllipse(*fitted[j], 32));
      residual += d * d;
    }
    g.circle_residual_to_radius = std::max(g.circle_residual_to_radius, std::sqrt(residual / 2) / u);
    g.fit_residual_to_radius = std::max(g.fit_residual_to_radius, std::max(m.outer_fit_rms_px, m.inner_fit_rms_px) / u);
    const double h_fit = m.outer_ideal.u_px / m.inner_ideal.u_px;
    const double h_pose = projected[0]->u_px / projected[1]->u_px;
    g.width_ratio_error = std::max(g.width_ratio_error, std::abs(h_fit / h_pose - 1));
    const Eigen::Vector2d offset_fit = m.outer_ideal.centre_px - m.inner_ideal.centre_px;
    const Eigen::Vector2d offset_pose = projected[0]->centre_px - projected[1]->centre_px;
    g.concentricity_to_radius = std::max(g.concentricity_to_radius, (offset_fit - offset_pose).norm() / u);
  }
  return g;
}

// The id whose t is within max_t_error of `t` among the decoded ids, -1: none. At most one
// is (RingDecodeOptions::CheckInto keeps max_t_error below half the spacing).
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

// Steps 7-8 for one decoded marker; nullopt when step 8 drops it (id check or gates), counted.
std::optional<RingDetection> PoseAndRefine(const DecodedRingMarker& marker, const ImageU8& image,
                                           const CameraIntrinsics& camera, const RingDetectorOptions& options,
                                           RingPassStats& st) {
  static const char* kNames[5] = {"A", "B", "C", "D", "E"};
  RingDetection out;
  MarkerDetection& det = out.detection;
  det.family = "ring";
  det.id = marker.decoded.id;
  det.center_px = marker.decoded.f_px;
  std::vector<Eigen::Vector2d> image_px(marker.centres_px.begin(), marker.centres_px.end());
  for (int k = 0; k < 5; ++k) {
    det.keypoints.push_back({kNames[k], image_px[k]});
    det.ring_shapes.push_back(marker.shapes[k]);
    det.ring_shapes.back().name = kNames[k];
  }
  det.keypoints.push_back({"F", marker.decoded.f_px});
  out.debug.edge_points = marker.edge_points;
  const bool has_camera = camera.width > 0 && camera.fx > 0;
  const bool gates = options.verify.enabled;
  // Without step 8's id check (no pose), a candidate read with candidate_t_error must still
  // pass max_t_error on the decoder's own t.
  auto unchecked = [&]() -> std::optional<RingDetection> {
    if (options.decode.use_t_tolerance && IdWithinTolerance(marker.decoded.t, options.decode) != det.id) {
      ++st.ids_dropped;
      return std::nullopt;
    }
    return out;
  };
  if (!(options.estimate_pose && has_camera) && !gates) return unchecked();
  const CameraIntrinsics& pose_camera = has_camera ? camera : NominalCamera(image.width(), image.height());

  // Step 7. Pose from the five centres.
  auto start = Clock::now();
  PoseOptions pose_options;
  pose_options.method = options.pose_method;
  auto layout = MakeRingLayout(det.id, options.size_m);
  RINGSIM_CHECK(layout.has_value());
  auto pose = EstimatePlanarPose(image_px, layout->RingCentres(), pose_camera, pose_options);
  st.pose_ms += MsSince(start);
  if (!pose) {
    ++st.pose_failed;
    if (gates) {  // nothing to verify against: not reported
      ++st.rejected_by_gates;
      st.verified.push_back({det.id, det.center_px, RingGates(), 0, "pose"});
      return std::nullopt;
    }
    return unchecked();
  }

  // Step 8. Refine with the pose: corrected centres, the pose again, the id again, the gates.
  start = Clock::now();
  if (options.pose_corrected_centres) {
    bool all = true;
    for (int k = 0; k < 5; ++k) all = all && marker.means[k].has_value();
    std::vector<Eigen::Vector2d> corrected(5);
    for (int k = 0; k < 5 && all; ++k) {
      const auto c = PoseCorrectedCentre(*marker.means[k], pose->best.cam_from_marker, layout->RingCentres()[k],
                                         layout->outer_radius_m, layout->inner_radius_m, pose_camera, image);
      if (!c) all = false; else corrected[k] = *c;
    }
    if (all) {
      auto again = EstimatePlanarPose(corrected, layout->RingCentres(), pose_camera, pose_options);
      if (again) {
        pose = std::move(again);
        image_px = corrected;
        for (int k = 0; k < 5; ++k) det.keypoints[k].image_px = corrected[k];
        const auto f = LineIntersection(corrected[0], corrected[2], corrected[1], corrected[3]);
        if (f) det.center_px = det.keypoints[5].image_px = *f;
      }
    }
  }
  // The id again from the final keypoints. The decoder ran on the conic-pencil centres, ~2.4x
  // noisier than the corrected ones: on 5-7 px rings under 2-4 DN noise they put E's t past
  // the half gap (0.04) to the next code word in 2 of 1728 frames, where the corrected centres
  // read t = 0.5035 and 0.5007 (tests/ring_detector_test SmallNoisyFramesNeverGetAWrongId).
  // The code word within max_t_error replaces a different id (pose solved again with that
  // layout); a detection within no tolerance is dropped. max_t_error is below half the
  // spacing (RingDecodeOptions::CheckInto), so a reading between two ids is dropped, never
  // rounded to either (tests/ring_codebook_test.cc).
  if (options.pose_corrected_centres && options.decode.use_t_tolerance) {
    const auto& k = det.keypoints;  // A, B, C, D, E, F
    const double t = RingTForCrossRatio(CrossRatioAEFC(k[0].image_px, k[4].image_px, k[5].image_px, k[2].image_px));
    const int best = IdWithinTolerance(t, options.decode);
    if (best < 0) {
      ++st.ids_dropped;
      st.refine_ms += MsSince(start);
      return std::nullopt;
    }
    if (best != det.id) {
      ++st.ids_changed;
      det.id = best;
      layout = MakeRingLayout(best, options.size_m);
      auto again = EstimatePlanarPose(image_px, layout->RingCentres(), pose_camera, pose_options);
      if (!again) {
        ++st.pose_failed;
        st.refine_ms += MsSince(start);
        return std::nullopt;
      }
      pose = std::move(again);
    }
  }
  if (gates) {
    const RingGates g = MeasureGates(marker, pose->best, *layout, pose_camera);
    double worst = 0;
    const char* failed = "";
    for (const auto& [name, value, threshold] : g.Named(options.verify)) {
      const double ratio = value / threshold;
      if (!(ratio <= 1) && !*failed) failed = name;
      worst = std::max(worst, std::isnan(ratio) ? HUGE_VAL : ratio);
      det.checks.emplace_back(name, value);
    }
    det.score = std::max(0.0, 1 - worst);
    out.debug.gates = g;
    st.verified.push_back({det.id, det.center_px, g, det.score, failed});
    if (*failed) {
      ++st.rejected_by_gates;
      st.refine_ms += MsSince(start);
      return std::nullopt;
    }
  }
  if (has_camera && options.estimate_pose) {
    det.cam_from_marker = pose->best.cam_from_marker;
    det.reprojection_error_px = pose->best.rms_reprojection_px;
    if (pose->alternative) {
      det.alternative_cam_from_marker = pose->alternative->cam_from_marker;
      det.alternative_reprojection_error_px = pose->alternative->rms_reprojection_px;
    }
  }
  st.refine_ms += MsSince(start);
  return out;
}

// Steps 1-8 over one image.
std::vector<RingDetection> DetectInImage(const ImageU8& image, const CameraIntrinsics& camera,
                                         const RingDetectorOptions& options, RingPassStats& st,
                                         std::vector<SmallSeed>* small_seeds, std::vector<RingCentre>* rings,
                                         RingBuffers* buffers) {
  const std::vector<DecodedRingMarker> decoded =
      FindRingMarkers(image, camera, options, st, small_seeds, rings, buffers);
  std::vector<RingDetection> out;
  for (const DecodedRingMarker& m : decoded) {
    auto d = PoseAndRefine(m, image, camera, options, st);
    if (d) out.push_back(std::move(*d));
  }
  return out;
}

using Window = RingWindow;

// The square window of half side `half` px around `centre`, clipped to the image.
Window WindowAround(const Eigen::Vector2d& centre, double half, int width, int height) {
  Window b{static_cast<int>(std::floor(centre.x() - half)), static_cast<int>(std::floor(centre.y() - half)),
           static_cast<int>(std::ceil(centre.x() + half)) + 1, static_cast<int>(std::ceil(centre.y() + half)) + 1};
  b.x0 = std::max(b.x0, 0);
  b.y0 = std::max(b.y0, 0);
  b.x1 = std::min(b.x1, width);
  b.y1 = std::min(b.y1, height);
  return b;
}

// Merges overlapping windows until none overlap; drops windows under 3 x 3 px.
std::vector<Window> MergeWindows(std::vector<Window> boxes) {
  boxes.erase(std::remove_if(boxes.begin(), boxes.end(),
                             [](const Window& b) { return b.x1 - b.x0 < 3 || b.y1 - b.y0 < 3; }),
              boxes.end());
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < boxes.size() && !merged; ++i) {
      for (size_t j = i + 1; j < boxes.size() && !merged; ++j) {
        Window& a = boxes[i];
        const Window& b = boxes[j];
        if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) {
          a = {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
          boxes.erase(boxes.begin() + static_cast<long>(j));
          merged = true;
        }
      }
    }
  }
  return boxes;
}

// The camera of the window of `camera`, upsampled by `scale` (pixel-centre convention: window
// pixel x' = scale (x - x0) + (scale - 1) / 2).
CameraIntrinsics WindowCamera(const CameraIntrinsics& camera, const Window& b, int scale) {
  CameraIntrinsics c = camera;
  c.width = scale * (b.x1 - b.x0);
  c.height = scale * (b.y1 - b.y0);
  if (camera.width <= 0 || camera.fx <= 0) return c;  // no intrinsics: the window has none either
  c.fx = scale * camera.fx;
  c.fy = scale * camera.fy;
  c.cx = scale * (camera.cx - b.x0) + 0.5 * (scale - 1);
  c.cy = scale * (camera.cy - b.y0) + 0.5 * (scale - 1);
  return c;
}

// How an image is changed before an attempt (ImageTransform::kNone: as it is).
enum class ImageTransform { kNone, kMedian3, kMedian5 };

// Crops `image` to the window, applies `transform` and upsamples by `scale` (bicubic).
ImageU8 WindowImage(const ImageU8& image, const Window& b, ImageTransform transform, int scale) {
  const int w = b.x1 - b.x0, h = b.y1 - b.y0;
  const cv::Mat in(image.height(), image.width(), CV_8UC1, const_cast<uint8_t*>(image.data()));
  cv::Mat crop = in(cv::Rect(b.x0, b.y0, w, h));
  cv::Mat filtered;
  if (transform == ImageTransform::kNone) {
    filtered = crop;
  } else {
    cv::medianBlur(crop, filtered, transform == ImageTransform::kMedian3 ? 3 : 5);
  }
  ImageU8 out(scale * w, scale * h);
  cv::Mat dst(out.height(), out.width(), CV_8UC1, out.data());
  if (scale == 1) {
    filtered.copyTo(dst);
  } else {
    cv::resize(filtered, dst, dst.size(), 0, 0, cv::INTER_CUBIC);
  }
  return out;
}

// Window detections back to image pixels.
void MapFromWindow(const Window& b, int scale, RingDetection* d) {
  const Eigen::Vector2d offset(b.x0, b.y0);
  auto back = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    return Eigen::Vector2d((p.x() - 0.5 * (scale - 1)) / scale, (p.y() - 0.5 * (scale - 1)) / scale) + offset;
  };
  d->detection.center_px = back(d->detection.center_px);
  for (auto& k : d->detection.keypoints) k.image_px = back(k.image_px);
  d->detection.reprojection_error_px /= scale;
  d->detection.alternative_reprojection_error_px /= scale;
}

// Second pass for small markers: windows around the small ellipses of the first pass that no
// detection covers, cut to where two seeds' reaches meet (SmallPassWindows), merged where they
// overlap, upsampled 2x (bicubic) and run through steps 1-8 again. At 2x, the 0.9-1.8 px white
// gap between rings A and E of a 5 px marker becomes 1.8-3.6 px, and Canny keeps the two outer
// curves apart.
void SmallMarkerPass(const ImageU8& image, const CameraIntrinsics& camera, const RingDetectorOptions& options,
                     const std::vector<SmallSeed>& seeds, std::vector<RingDetection>& detections,
                     RingDetectorStats& st, RingBuffers* buffers) {
  const auto start = Clock::now();
  const SmallMarkerOptions& so = options.small;
  // Every seed no detection covers (all: the skip test's windows, each seed's whole reach) and
  // those that open windows (open: cut to where two reaches meet, SmallPassWindows).
  std::vector<Window> all;
  std::vector<RingSeedWindow> open;
  for (const SmallSeed& e : seeds) {
    bool covered = false;
    for (const RingDetection& r : detections) {
      const MarkerDetection& d = r.detection;
      double extent = 0;  // half size of the detection: largest keypoint distance from F
      for (const auto& k : d.keypoints) extent = std::max(extent, (k.image_px - d.center_px).norm());
      if ((e.centre_px - d.center_px).norm() < 1.5 * extent) covered = true;
    }
    if (covered) continue;
    // The marker reaches |AC| + r_o = 10.5 r_o from any of its ring centres.
    const Window reach =
        WindowAround(e.centre_px, so.window_radius_per_r_o * e.r_o_px + 4, image.width(), image.height());
    all.push_back(reach);
    if (!e.ring_curve) open.push_back({e.centre_px, reach});
  }
  // Merged, and only those holding min_seeds_per_window seeds.
  auto merged = [&](std::vector<Window> windows) {
    windows = MergeWindows(std::move(windows));
    windows.erase(std::remove_if(windows.begin(), windows.end(),
                                 [&](const Window& b) {
                                   int inside = 0;
                                   for (const SmallSeed& e : seeds) inside += b.Holds(e.centre_px);
                                   return inside < so.min_seeds_per_window;
                                 }),
                  windows.end());
    return windows;
  };
  // The pass is skipped where the seeds' whole reaches are too many or too large (text and
  // texture: seeds everywhere), as before the windows were cut: cut windows are smaller, and
  // on text (digits.png) they then passed the test and the pass upsampled hundreds of letters.
  const std::vector<Window> reaches = merged(std::move(all));
  double area = 0;
  for (const Window& b : reaches) area += b.Area();
  if (static_cast<int>(reaches.size()) > so.max_windows ||
      area > std::max(so.max_area_fraction * image.width() * image.height(),
                      static_cast<double>(so.always_allowed_area_px2))) {
    ++st.small_skipped;
    st.small_ms = MsSince(start);
    return;
  }
  const std::vector<Window> boxes = merged(SmallPassWindows(open, so.min_seeds_per_window));
  const RingDetectorOptions sub = UpsampledPassOptions(options, false);
  const RingDetectorOptions retry = UpsampledPassOptions(options, true);
  const int scale = so.scale;
  for (const Window& b : boxes) {
    ++st.small_windows;
    const ImageU8 up = WindowImage(image, b, ImageTransform::kNone, scale);
    const CameraIntrinsics window_camera = WindowCamera(camera, b, scale);
    RingPassStats sub_stats;
    std::vector<RingDetection> found = DetectInImage(up, window_camera, sub, sub_stats, nullptr, nullptr, buffers);
    // Again with the first pass's blur only where the window shows rings but no marker.
    if (found.empty() && sub_stats.pairing.rings >= 2) {
      ++st.small_retries;
      sub_stats = RingPassStats();
      found = DetectInImage(up, window_camera, retry, sub_stats, nullptr, nullptr, buffers);
    }
    st.centre_failed += sub_stats.centre_failed;
    st.pose_failed += sub_stats.pose_failed;
    st.ids_changed += sub_stats.ids_changed;
    st.ids_dropped += sub_stats.ids_dropped;
    st.rejected_by_gates += sub_stats.rejected_by_gates;
    for (RingDetection& d : found) {
      MapFromWindow(b, scale, &d);
      bool duplicate = false;
      for (const RingDetection& e : detections) {
        const MarkerDetection& x = e.detection;
        if ((x.center_px - d.detection.center_px).norm() < (x.keypoints[0].image_px - x.center_px).norm()) {
          duplicate = true;
        }
      }
      if (duplicate) continue;
      ++st.small_markers;
      d.debug.attempt = "small";
      detections.push_back(std::move(d));
    }
  }
  st.small_ms = MsSince(start);
}

// The retries' windows (RingDetectorOptions::retry_max_area_fraction): around each ring with
// an outer axis ratio v / u <= max_axis_ratio that has another such ring of a compatible size
// within a marker's reach, merged (empty when there is no such ring); nullopt when the windows
// are too large.
std::optional<std::vector<Window>> RetryWindows(const std::vector<RingCentre>& rings, const RingDetectorOptions& options,
                                                double max_axis_ratio, int width, int height) {
  std::vector<RingCentre> by_x;
  for (const RingCentre& r : rings) {
    if (r.outer_v_px <= max_axis_ratio * r.outer_u_px) by_x.push_back(r);
  }
  std::sort(by_x.begin(), by_x.end(),
            [](const RingCentre& a, const RingCentre& b) { return a.centre_px.x() < b.centre_px.x(); });
  constexpr double kSizeRatio = 2.5;  // RingDecodeOptions::max_ring_size_ratio of the default preset
  const double reach_per_r_o = options.small.window_radius_per_r_o;
  double max_u = 0;
  for (const RingCentre& r : by_x) max_u = std::max(max_u, r.outer_u_px);
  std::vector<char> paired(by_x.size(), 0);
  for (size_t i = 0; i < by_x.size(); ++i) {  // sweep in x: O(n + pairs within reach)
    for (size_t j = i + 1; j < by_x.size(); ++j) {
      const double dx = by_x[j].centre_px.x() - by_x[i].centre_px.x();
      if (dx > reach_per_r_o * max_u) break;
      const double u_i = by_x[i].outer_u_px, u_j = by_x[j].outer_u_px;
      if (u_i > kSizeRatio * u_j || u_j > kSizeRatio * u_i) continue;
      if ((by_x[j].centre_px - by_x[i].centre_px).norm() <= reach_per_r_o * std::max(u_i, u_j)) {
        paired[i] = paired[j] = 1;
      }
    }
  }
  std::vector<Window> boxes;
  for (size_t i = 0; i < by_x.size(); ++i) {
    if (!paired[i]) continue;
    boxes.push_back(WindowAround(by_x[i].centre_px, reach_per_r_o * by_x[i].outer_u_px + 4, width, height));
  }
  boxes = MergeWindows(std::move(boxes));
  double area = 0;
  for (const Window& b : boxes) area += b.Area();
  if (area > std::max(options.retry_max_area_fraction * width * height,
                      static_cast<double>(options.retry_always_allowed_area_px2))) {
    return std::nullopt;
  }
  return boxes;
}

// One attempt: an image transform plus option changes (see the header comment).
struct RingAttempt {
  std::string name;
  ImageTransform transform = ImageTransform::kNone;
  bool close_gaps_to_sides = false;
  // A retry's windows are around the rings seen at least this steeply (see RetryWindows).
  double min_tilt_deg = 0;
};

// The attempts the options ask for, in order. Retries run only while no marker is found and
// the first attempt found at least two rings, and only in windows around those rings (a
// marker's reach of them, merged) that are seen steeply enough for the retry to help
// (gap_retry_min_tilt_deg, median_retry_min_tilt_deg), so their cost follows the rings, not the
// image:
//  - gap_retry: gaps closed towards curve sides too (RingPreprocessOptions::close_gaps_to_sides);
//  - median3, median5 (median_retry): physical-camera frames of tests/ring_steep_tilt_test at
//    74 and 76 deg, 8 seeds each: 0 of 16 found without, 3 with the 3 x 3, 8 with both (a 7 x 7
//    found none more); at 72 deg 6 of 8 -> 8 of 8.
std::vector<RingAttempt> PlanAttempts(const RingDetectorOptions& options) {
  std::vector<RingAttempt> attempts = {{"first"}};
  if (options.gap_retry && options.preprocess.close_gaps && !options.preprocess.close_gaps_to_sides) {
    attempts.push_back({"gap_retry", ImageTransform::kNone, true, options.gap_retry_min_tilt_deg});
  }
  if (options.median_retry) {
    attempts.push_back({"median3", ImageTransform::kMedian3, false, options.median_retry_min_tilt_deg});
    attempts.push_back({"median5", ImageTransform::kMedian5, false, options.median_retry_min_tilt_deg});
  }
  return attempts;
}

}  // namespace

bool RingWindow::Holds(const Eigen::Vector2d& p) const {
  return p.x() >= x0 && p.x() < x1 && p.y() >= y0 && p.y() < y1;
}

std::vector<RingWindow> SmallPassWindows(const std::vector<RingSeedWindow>& seeds, int min_seeds) {
  std::vector<RingWindow> out;
  for (size_t i = 0; i < seeds.size(); ++i) {
    const RingWindow& a = seeds[i].window;
    if (min_seeds <= 1) {
      out.push_back(a);
      continue;
    }
    RingWindow partners{INT_MAX, INT_MAX, INT_MIN, INT_MIN};
    for (size_t j = 0; j < seeds.size(); ++j) {
      const RingWindow& b = seeds[j].window;
      if (j == i || !a.Holds(seeds[j].centre_px) || !b.Holds(seeds[i].centre_px)) continue;
      partners = {std::min(partners.x0, b.x0), std::min(partners.y0, b.y0), std::max(partners.x1, b.x1),
                  std::max(partners.y1, b.y1)};
    }
    if (partners.x0 == INT_MAX) continue;
    out.push_back({std::max(a.x0, partners.x0), std::max(a.y0, partners.y0), std::min(a.x1, partners.x1),
                   std::min(a.y1, partners.y1)});
  }
  return out;
}

RingDetectorOptions UpsampledPassOptions(const RingDetectorOptions& options, bool retry) {
  RingDetectorOptions sub = options;
  sub.small.enabled = false;
  // Lengths in pixels scale with the window: the same physical blur (sigma x scale, kernel
  // 2 k - 1: 3 -> 5 at 2x, measured better than 7) and centroid span along the normal.
  // Measured on the first pass's frames of tests/ring_detector_test FindsSmallMarkersUnderNoise,
  // 2x upsampled: centre median 0.0355 px unscaled, 0.0222 px scaled (first pass 0.0200 px).
  const int scale = options.small.scale;
  // The retry keeps the 1x blur (in window pixels, half the physical blur): it finds the
  // 60 deg markers whose white gaps the scaled blur closes, at 0.0249 px instead of 0.0222.
  if (sub.preprocess.blur_kernel_px > 1 && !retry) {
    sub.preprocess.blur_kernel_px = std::min(31, 2 * sub.preprocess.blur_kernel_px - 1);
    sub.preprocess.blur_sigma_px = std::min(10.0, scale * sub.preprocess.blur_sigma_px);
  }
  sub.subpixel.centroid_half_width_px = std::min(4.0, scale * sub.subpixel.centroid_half_width_px);
  // The image fit treats pixels as independent and models the edge as a box pixel's; upsampled
  // pixels are neither (2x median of FindsSmallMarkersUnderNoise 0.0137 px with it, 0.0138 px
  // with the box widened to the sensor pixel, 0.0125 px without).
  sub.subpixel.image_fit = false;
  return sub;
}

std::vector<RingDetection> DetectRingsWithDebug(const ImageU8& image, const CameraIntrinsics& camera,
                                                const RingDetectorOptions& options, RingDetectorStats* stats,
                                                RingBuffers* buffers) {
  RINGSIM_CHECK(options.Check());  // user values are checked by the factory (CheckInto)
  RingDetectorStats local;
  RingDetectorStats& st = stats ? *stats : local;
  st = RingDetectorStats();
  const auto start_all = Clock::now();
  std::vector<SmallSeed> seeds;
  std::vector<RingCentre> rings;
  std::vector<RingDetection> detections;
  for (const RingAttempt& attempt : PlanAttempts(options)) {
    const bool first = st.attempts.empty();
    if (!first && (!detections.empty() || static_cast<int>(rings.size()) < 2)) break;
    const auto start = Clock::now();
    RingDetectorOptions again = options;
    if (attempt.close_gaps_to_sides) again.preprocess.close_gaps_to_sides = true;
    RingAttemptStats a;
    a.name = attempt.name;
    std::vector<SmallSeed> attempt_seeds;
    std::vector<RingDetection> found;
    if (first) {
      found = DetectInImage(image, camera, again, a.pass, options.small.enabled ? &seeds : nullptr, &rings,
                            buffers);
    } else {
      const double max_axis_ratio = std::cos(attempt.min_tilt_deg * M_PI / 180);
      const auto boxes = RetryWindows(rings, options, max_axis_ratio, image.width(), image.height());
      if (!boxes) {
        ++st.retries_skipped;
        break;
      }
      if (boxes->empty()) break;
      for (const Window& b : *boxes) {
        RingPassStats pass;
        std::vector<SmallSeed> window_seeds;
        std::vector<RingDetection> in_window =
            DetectInImage(WindowImage(image, b, attempt.transform, 1), WindowCamera(camera, b, 1), again, pass,
                          options.small.enabled ? &window_seeds : nullptr, nullptr, buffers);
        for (RingDetection& d : in_window) {
          MapFromWindow(b, 1, &d);
          d.debug.attempt = attempt.name;
          found.push_back(std::move(d));
        }
        for (SmallSeed s : window_seeds) {
          s.centre_px += Eigen::Vector2d(b.x0, b.y0);
          attempt_seeds.push_back(s);
        }
        if (!in_window.empty() || a.pass.pairing.rings == 0) a.pass = pass;
      }
    }
    a.ms = MsSince(start);
    a.markers = static_cast<int>(found.size());
    st.attempts.push_back(a);
    if (attempt.close_gaps_to_sides) ++st.gap_retries;
    if (attempt.transform != ImageTransform::kNone) ++st.median_retries;
    if (first || !found.empty()) {
      static_cast<RingPassStats&>(st) = a.pass;
      detections = std::move(found);
      if (!first) seeds = std::move(attempt_seeds);
    }
  }
  if (!detections.empty()) {
    // Lone outer-sized ellipses are what other families' squares fit too (the bench frames:
    // 2x windows on 9 of 20 sensor frames, +2-8 ms each): they seed only frames where the first
    // pass found nothing, the case they were added for (every inner curve of a small marker lost).
    seeds.erase(std::remove_if(seeds.begin(), seeds.end(), [](const SmallSeed& s) { return s.lone_outer; }),
                seeds.end());
  }
  if (options.small.enabled && !seeds.empty()) SmallMarkerPass(image, camera, options, seeds, detections, st, buffers);
  st.total_ms = MsSince(start_all);
  st.markers = static_cast<int>(detections.size());
  for (auto& d : detections) d.detection.time_ms = st.total_ms;
  return detections;
}

std::vector<MarkerDetection> DetectRings(const ImageU8& image, const CameraIntrinsics& camera,
                                         const RingDetectorOptions& options, RingDetectorStats* stats,
                                         RingBuffers* buffers) {
  std::vector<MarkerDetection> out;
  for (RingDetection& d : DetectRingsWithDebug(image, camera, options, stats, buffers)) {
    out.push_back(std::move(d.detection));
  }
  return out;
}

namespace {

class RingDetector final : public Detector {
 public:
  explicit RingDetector(RingDetectorOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "ring"; }
  std::vector<MarkerDetection> Detect(const ImageU8& image, const CameraIntrinsics& camera) override {
    return DetectRings(image, camera, options_, &stats_, &buffers_);
  }
  std::vector<std::pair<std::string, double>> LastStepMs() const override {
    double retries_ms = 0;
    for (size_t i = 1; i < stats_.attempts.size(); ++i) retries_ms += stats_.attempts[i].ms;
    return {{"blur", stats_.preprocess.blur_ms},         {"canny", stats_.preprocess.canny_ms},
            {"flood", stats_.preprocess.flood_ms},       {"union_find", stats_.segmentation.union_find_ms},
            {"clusters", stats_.segmentation.cluster_ms}, {"ellipse_fit", stats_.fit.fit_ms},
            {"pairing", stats_.pairing.pair_ms},         {"centres", stats_.centre_ms},
            {"decode", stats_.decode.decode_ms},         {"pose", stats_.pose_ms},
            {"refine", stats_.refine_ms},                {"retries", retries_ms},
            {"small", stats_.small_ms}};
  }

 private:
  RingDetectorOptions options_;
  RingDetectorStats stats_;
  RingBuffers buffers_;  // reused by every call
};

}  // namespace

std::unique_ptr<Detector> CreateRingDetector(const DetectorRequest& request) {
  RingDetectorOptions options = RingDetectorOptions::Preset(request.preset);
  if (!(request.size_m > 0 && std::isfinite(request.size_m))) {
    throw Error("", "size_m", "must be a finite number > 0");
  }
  options.size_m = request.size_m;
  if (request.options) {
    const ConfigNode& node = *request.options;
    node.CheckKeys({"blur_kernel_px", "blur_sigma_px", "canny_low", "canny_high", "h_min", "h_max", "k",
                    "max_line_distance_px", "max_cross_ratio_error", "max_t_error", "code_book_size",
                    "candidate_t_error"});
    // Values are read without ranges here: RingDetectorOptions::CheckInto holds them, and its
    // first violation becomes the error below, with the key the user wrote.
    auto& pre = options.preprocess;
    pre.blur_kernel_px = node.Integer("blur_kernel_px", pre.blur_kernel_px);
    pre.blur_sigma_px = node.Number("blur_sigma_px", pre.blur_sigma_px);
    pre.canny_low = node.Number("canny_low", pre.canny_low);
    pre.canny_high = node.Number("canny_high", pre.canny_high);
    auto& pair = options.pairing;
    pair.h_min = node.Number("h_min", pair.h_min);
    pair.h_max = node.Number("h_max", pair.h_max);
    pair.k = node.Number("k", pair.k);
    auto& dec = options.decode;
    dec.max_line_distance_px = node.Number("max_line_distance_px", dec.max_line_distance_px);
    dec.max_cross_ratio_error = node.Number("max_cross_ratio_error", dec.max_cross_ratio_error);
    dec.max_t_error = node.Number("max_t_error", dec.max_t_error);
    dec.code_book_size = node.Integer("code_book_size", dec.code_book_size);
    dec.candidate_t_error = node.Number("candidate_t_error", dec.candidate_t_error);
    OptionCheck check;
    options.CheckInto(&check);
    if (!check.ok()) throw node.MakeError(check.key(), check.reason());
  }
  OptionCheck check;
  options.CheckInto(&check);
  if (!check.ok()) throw Error("", check.key(), check.reason());
  return std::make_unique<RingDetector>(std::move(options));
}

}  // namespace ringsim
