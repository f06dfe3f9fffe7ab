#include "detector/ring_detector.h"

#include <algorithm>
#include <chrono>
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
        const auto n = camera.Unproject(smp.p, means.valid_radius);
        if (!n) continue;
        (*samples)[kept++] = {Eigen::Vector2d(camera.fx * n->x() + camera.cx, camera.fy * n->y() + camera.cy),
                              smp.value};
      }
      samples->resize(kept);
    }
  }
  // Pixels from ideal pixels near the ring (distortion is smooth over one ring).
  Eigen::Matrix2d pixel_from_ideal = Eigen::Matrix2d::Identity();
  if (means.undistort) {
    const Eigen::Vector2d n((means.outer_ideal.centre_px.x() - camera.cx) / camera.fx,
                            (means.outer_ideal.centre_px.y() - camera.cy) / camera.fy);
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
  const Eigen::Vector2d n((ideal.x() - camera.cx) / camera.fx, (ideal.y() - camera.cy) / camera.fy);
  const Eigen::Vector2d d = camera.Distort(n);
  return Eigen::Vector2d(camera.fx * d.x() + camera.cx, camera.fy * d.y() + camera.cy);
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
        const auto n = camera.Unproject(p, valid_radius);
        if (!n) continue;
        pts[kept++] = Eigen::Vector2d(camera.fx * n->x() + camera.cx, camera.fy * n->y() + camera.cy);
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
    if (!undistort) {
      means.outer_px = *outer_ellipse;
      means.inner_px = *inner_ellipse;
    }
    *mean_ideal = means;
  }
  auto centre = ConcentricConicsCentre(*outer_conic, *inner_conic);
  if (!centre) return std::nullopt;
  if (undistort) {
    const Eigen::Vector2d n((centre->x() - camera.cx) / camera.fx,
                            (centre->y() - camera.cy) / camera.fy);
    const Eigen::Vector2d d = camera.Distort(n);
    centre = Eigen::Vector2d(camera.fx * d.x() + camera.cx, camera.fy * d.y() + camera.cy);
  }
  return centre;
}

class RingDetector final : public Detector {
 public:
  explicit RingDetector(RingDetectorOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "ring"; }
  std::vector<MarkerDetection> Detect(const ImageU8& image,
                                      const CameraIntrinsics& camera) override {
    return DetectRings(image, camera, options_, &stats_);
  }
  std::vector<std::pair<std::string, double>> LastStepMs() const override {
    return {{"blur", stats_.preprocess.blur_ms},         {"canny", stats_.preprocess.canny_ms},
            {"flood", stats_.preprocess.flood_ms},       {"union_find", stats_.segmentation.union_find_ms},
            {"clusters", stats_.segmentation.cluster_ms}, {"ellipse_fit", stats_.fit.fit_ms},
            {"pairing", stats_.pairing.pair_ms},         {"centres", stats_.centre_ms},
            {"decode", stats_.decode.decode_ms},         {"pose", stats_.pose_ms},
            {"small", stats_.small_ms}};
  }

 private:
  RingDetectorOptions options_;
  RingDetectorStats stats_;
};

}  // namespace

RingDetectorOptions RingDetectorOptions::Paper() {
  RingDetectorOptions o;  // the in-class defaults are the paper's values
  o.perspective_centres = false;
  o.pose_method = PoseMethod::kEpnpLm;
  return o;
}

RingDetectorOptions RingDetectorOptions::Default() {
  RingDetectorOptions o;
  // Flood from the whole border: a closed edge through (0, 0) must not enclose the image.
  o.preprocess.flood_from_origin_only = false;
  o.preprocess.skip_flat_regions = true;
  o.preprocess.skip_flat_gradient = true;  // sensor-noise frames: only the markers' box is processed
  // Eight 45-degree sectors (full coverage, no gap wider than 45 deg): at the 5 px outer
  // radius we must find, the inner curve has ~20 edge points and 10-degree sectors (0.5 px of
  // arc) are often empty.
  o.segmentation.sector_width_deg = 45;
  o.segmentation.clamp_negative_gradient = false;
  // Same segments as the union-find over pixels; union-finds over runs and edge pixels only
  // (EdgeSegmentationOptions::run_labelling).
  o.segmentation.run_labelling = true;
  // Split segments holding both sides of a Canny curve with a gap: noisy edges of the
  // physical-camera frames (section 5.1 sweeps: missed at 8, 12, 76 deg without it).
  o.segmentation.split_two_sided = true;
  // Close one-pixel gaps between facing curve ends (same frames: 56, 64, 68 deg, 1300 us,
  // where a gap let the flood fill into ring C's annulus).
  o.preprocess.close_gaps = true;
  o.gap_retry = true;
  o.median_retry = true;
  // At r_o = 5 px the pixel-level edge points sit at r_o - 0.5 and r_i + 0.5, so h drops to
  // 1.5; blur and exposure move it further. The polarity rules keep the pairs honest.
  // Rule (3) in pixels: at 5 px and 60 deg the inner edge's semi-minor axis is ~1.7 px.
  o.screen.min_semi_axis_px = 1.0;
  o.screen.min_area_px2 = 5;
  o.pairing.h_min = 1.3;
  o.pairing.h_max = 2.3;
  o.pairing.k = 0.1;
  o.pairing.delta_phi_allowance_px = 0.5;
  // Less blur: at 5 px outer radius and 60 deg tilt the white disc inside a ring is 2.5 px
  // across its minor axis, which a 5x5 sigma-1 blur all but erases.
  o.preprocess.blur_kernel_px = 3;
  o.preprocess.blur_sigma_px = 0.8;
  o.perspective_centres = true;
  // The keypoints' ellipses from the image-domain fit (FitEllipseToImage on the unblurred
  // pixels, tests/ring_noise_test.cc): centre noise 0.89-1.13x the bound 2 sigma_edge / sqrt(L)
  // (was 1.20-1.59x with one centroid pass and no image fit), noise-free median 0.0021 /
  // 0.0023 px on real renders with 1 / 0 centroid passes (was 0.0041 px). The sub-pixel points
  // now only start the fit, decode and give the first pose, so no centroid pass: it saves
  // ~1.4 ms of the "centres" step on the 2048 x 2048 bench frames, which the five rings' image
  // fits (in the "pose" step) spend again. 3 Gauss-Newton steps: 1.02 / 1.01 / 1.01x the bound
  // with 2 / 3 / 4.
  o.subpixel.centroid_passes = 0;
  o.subpixel.image_fit = true;
  o.subpixel.image_fit_iterations = 3;
  o.decode.max_line_distance_ratio = 0.01;
  o.decode.use_t_tolerance = true;
  o.decode.max_t_error = 0.03;
  o.decode.max_ring_size_ratio = 2.5;
  o.decode.min_diagonal_to_radius = 3;
  o.decode.max_diagonal_to_radius = 16;
  // Three centres squeezed together (one square tag's nested outlines taken for A and E)
  // decoded as a marker in the 5.7.4 frames (sec5_7_4_vertical, frame 14); tests/ring_stages_test.
  o.decode.min_centre_distance_to_radius = 0.5;
  o.pose_method = PoseMethod::kIppeLm;
  o.small.enabled = true;
  o.small.seed_lone_outer = true;
  o.pose_corrected_centres = true;
  return o;
}

RingDetectorOptions RingDetectorOptions::Preset(const std::string& name) {
  if (name == "paper") return Paper();
  if (name == "default") return Default();
  throw Error("", "preset", "unknown ring preset '" + name + "' (expected paper or default)");
}

bool RingDetectorOptions::Check() const {
  return size_m > 0 && small.Check() && preprocess.Check() && segmentation.Check() && screen.Check() &&
         pairing.Check() && subpixel.Check() && decode.Check();
}

namespace {

struct SmallSeed {
  Eigen::Vector2d centre_px;
  double r_o_px;  // largest outer ring radius it may belong to
  bool lone_outer = false;  // SmallMarkerOptions::seed_lone_outer
};

// Steps 1-7 once over the whole image. `small_seeds` gets the seeds of the upsampled pass as
// (centre, largest outer radius r_o of a ring it may belong to): the rings of step 4 with an
// outer u <= seed_max_r_o_px (r_o = u), and lone fitted ellipses of step 3 with u <=
// seed_max_r_o_px / 2 (the inner curve of such a ring: r_o = 2 u). Larger lone ellipses are no
// seeds: when two outer curves of a small marker merge, its inner curves and its other rings
// survive, and squares of other markers (checkerboards, ArUco cells) do not pair into rings.
std::vector<MarkerDetection> DetectRingsOnce(const ImageU8& image, const CameraIntrinsics& camera,
                                             const RingDetectorOptions& options,
                                             RingDetectorStats& st,
                                             std::vector<SmallSeed>* small_seeds) {
  if (image.width() < 3 || image.height() < 3) return {};

  // Step 1. Gaussian blur, Canny, flood fill.
  const RingPreprocessResult pre = PreprocessForRings(image, options.preprocess, &st.preprocess);

  // Step 2. Union-find segmentation, characteristic value G, continuity.
  const std::vector<EdgeSegment> segments =
      SegmentEdges(pre.floodfill, pre.origin, image.width(), image.height(),
                   options.segmentation, &st.segmentation);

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
      if (in_ring[i]) continue;
      if (e.u_px <= 0.5 * max_r) {
        small_seeds->push_back({e.centre_px, 2 * e.u_px});
      } else if (options.small.seed_lone_outer && e.u_px <= max_r) {
        small_seeds->push_back({e.centre_px, e.u_px, true});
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
  centres.reserve(rings.size());
  const double valid_radius = camera.ValidRadius();
  for (const RingCandidate& ring : rings) {
    RingCentre c;
    int edge_points = 0;
    c.centre_px = ring.centre_px;
    c.outer_u_px = fitted[ring.outer].ellipse.u_px;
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
  }
  st.centre_ms = MsSince(start);

  // Step 6. Decode A..E, F and the id.
  const std::vector<DecodedMarker> decoded =
      DecodeRingMarkers(centres, RingCodeBookT(), options.decode, &st.decode);

  // Step 7. Pose.
  start = Clock::now();
  std::vector<MarkerDetection> detections;
  static const char* kNames[5] = {"A", "B", "C", "D", "E"};
  for (const DecodedMarker& m : decoded) {
    MarkerDetection det;
    det.family = "ring";
    det.id = m.id;
    det.center_px = m.f_px;
    std::vector<Eigen::Vector2d> image_px;
    st.keypoint_edge_points.emplace_back();
    for (int k = 0; k < 5; ++k) {
      st.keypoint_edge_points.back()[k] = centre_edge_points[m.rings[k]];
      image_px.push_back(centres[m.rings[k]].centre_px);
      det.keypoints.push_back({kNames[k], image_px.back()});
      det.ring_shapes.push_back(centre_shapes[m.rings[k]]);
      det.ring_shapes.back().name = kNames[k];
    }
    det.keypoints.push_back({"F", m.f_px});
    if (options.estimate_pose && camera.width > 0 && camera.fx > 0) {
      const auto layout = MakeRingLayout(m.id, options.size_m);
      RINGSIM_CHECK(layout.has_value());
      PoseOptions pose_options;
      pose_options.method = options.pose_method;
      auto pose = EstimatePlanarPose(image_px, layout->RingCentres(), camera, pose_options);
      if (pose && options.pose_corrected_centres) {
        bool all = true;
        for (int k = 0; k < 5; ++k) all = all && centre_means[m.rings[k]].has_value();
        std::vector<Eigen::Vector2d> corrected(5);
        for (int k = 0; k < 5 && all; ++k) {
          const auto c = PoseCorrectedCentre(*centre_means[m.rings[k]], pose->best.cam_from_marker,
                                             layout->RingCentres()[k], layout->outer_radius_m,
                                             layout->inner_radius_m, camera, image);
          if (!c) all = false; else corrected[k] = *c;
        }
        if (all) {
          auto again = EstimatePlanarPose(corrected, layout->RingCentres(), camera, pose_options);
          if (again) {
            pose = std::move(again);
            image_px = corrected;
            for (int k = 0; k < 5; ++k) det.keypoints[k].image_px = corrected[k];
            const auto f = LineIntersection(corrected[0], corrected[2], corrected[1], corrected[3]);
            if (f) det.center_px = det.keypoints[5].image_px = *f;
          }
        }
      }
      if (pose) {
        det.cam_from_marker = pose->best.cam_from_marker;
        det.reprojection_error_px = pose->best.rms_reprojection_px;
        if (pose->alternative) {
          det.alternative_cam_from_marker = pose->alternative->cam_from_marker;
          det.alternative_reprojection_error_px = pose->alternative->rms_reprojection_px;
        }
      } else {
        ++st.pose_failed;
      }
    }
    detections.push_back(std::move(det));
  }
  st.pose_ms = MsSince(start);
  return detections;
}

// The camera of the window [x0, x0 + w) x [y0, y0 + h) of `camera`, upsampled by `scale`
// (pixel-centre convention: window pixel x' = scale (x - x0) + (scale - 1) / 2).
CameraIntrinsics UpsampledWindowCamera(const CameraIntrinsics& camera, int x0, int y0, int w,
                                       int h, int scale) {
  CameraIntrinsics c = camera;
  c.width = scale * w;
  c.height = scale * h;
  c.fx = scale * camera.fx;
  c.fy = scale * camera.fy;
  c.cx = scale * (camera.cx - x0) + 0.5 * (scale - 1);
  c.cy = scale * (camera.cy - y0) + 0.5 * (scale - 1);
  return c;
}

// Second pass for small markers: windows around the small ellipses of the first pass that no
// detection covers, merged where they overlap, upsampled 2x (bicubic) and run through steps 1-7
// again. At 2x, the 0.9-1.8 px white gap between rings A and E of a 5 px marker becomes
// 1.8-3.6 px, and Canny keeps the two outer curves apart.
void SmallMarkerPass(const ImageU8& image, const CameraIntrinsics& camera,
                     const RingDetectorOptions& options, const std::vector<SmallSeed>& seeds,
                     std::vector<MarkerDetection>& detections, RingDetectorStats& st) {
  const auto start = Clock::now();
  const SmallMarkerOptions& so = options.small;
  struct Box {
    int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
  };
  std::vector<Box> boxes;
  for (const SmallSeed& e : seeds) {
    bool covered = false;
    for (const MarkerDetection& d : detections) {
      double extent = 0;  // half size of the detection: largest keypoint distance from F
      for (const auto& k : d.keypoints) extent = std::max(extent, (k.image_px - d.center_px).norm());
      if ((e.centre_px - d.center_px).norm() < 1.5 * extent) covered = true;
    }
    if (covered) continue;
    // The marker reaches |AC| + r_o = 10.5 r_o from any of its ring centres.
    const double half = so.window_radius_per_r_o * e.r_o_px + 4;
    Box b{static_cast<int>(std::floor(e.centre_px.x() - half)),
          static_cast<int>(std::floor(e.centre_px.y() - half)),
          static_cast<int>(std::ceil(e.centre_px.x() + half)) + 1,
          static_cast<int>(std::ceil(e.centre_px.y() + half)) + 1};
    b.x0 = std::max(b.x0, 0);
    b.y0 = std::max(b.y0, 0);
    b.x1 = std::min(b.x1, image.width());
    b.y1 = std::min(b.y1, image.height());
    if (b.x1 - b.x0 >= 3 && b.y1 - b.y0 >= 3) boxes.push_back(b);
  }
  // Merge overlapping boxes until none overlap.
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < boxes.size() && !merged; ++i) {
      for (size_t j = i + 1; j < boxes.size() && !merged; ++j) {
        Box& a = boxes[i];
        const Box& b = boxes[j];
        if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) {
          a = {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
               std::max(a.y1, b.y1)};
          boxes.erase(boxes.begin() + static_cast<long>(j));
          merged = true;
        }
      }
    }
  }
  double area = 0;
  for (const Box& b : boxes) area += static_cast<double>(b.x1 - b.x0) * (b.y1 - b.y0);
  if (static_cast<int>(boxes.size()) > so.max_windows ||
      area > std::max(so.max_area_fraction * image.width() * image.height(),
                      static_cast<double>(so.always_allowed_area_px2))) {
    ++st.small_skipped;
    st.small_ms = MsSince(start);
    return;
  }
  const RingDetectorOptions sub = UpsampledPassOptions(options, false);
  const RingDetectorOptions retry = UpsampledPassOptions(options, true);
  const int kScale = so.scale;
  for (const Box& b : boxes) {
    ++st.small_windows;
    const int w = b.x1 - b.x0, h = b.y1 - b.y0;
    ImageU8 up(kScale * w, kScale * h);
    const cv::Mat in(image.height(), image.width(), CV_8UC1, const_cast<uint8_t*>(image.data()));
    cv::Mat out(up.height(), up.width(), CV_8UC1, up.data());
    cv::resize(in(cv::Rect(b.x0, b.y0, w, h)), out, out.size(), 0, 0, cv::INTER_CUBIC);
    const CameraIntrinsics window_camera = UpsampledWindowCamera(camera, b.x0, b.y0, w, h, kScale);
    RingDetectorStats sub_stats;
    std::vector<MarkerDetection> found = DetectRingsOnce(up, window_camera, sub, sub_stats, nullptr);
    if (found.empty()) {
      ++st.small_retries;
      sub_stats = RingDetectorStats();
      found = DetectRingsOnce(up, window_camera, retry, sub_stats, nullptr);
    }
    st.centre_failed += sub_stats.centre_failed;
    st.pose_failed += sub_stats.pose_failed;
    const Eigen::Vector2d offset(b.x0, b.y0);
    auto back = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
      return Eigen::Vector2d((p.x() - 0.5 * (kScale - 1)) / kScale, (p.y() - 0.5 * (kScale - 1)) / kScale) + offset;
    };
    for (size_t i = 0; i < found.size(); ++i) {
      MarkerDetection& d = found[i];
      d.center_px = back(d.center_px);
      for (auto& k : d.keypoints) k.image_px = back(k.image_px);
      d.reprojection_error_px /= kScale;
      d.alternative_reprojection_error_px /= kScale;
      bool duplicate = false;
      for (const MarkerDetection& e : detections) {
        if ((e.center_px - d.center_px).norm() < (e.keypoints[0].image_px - e.center_px).norm()) duplicate = true;
      }
      if (duplicate) continue;
      ++st.small_markers;
      st.keypoint_edge_points.push_back(sub_stats.keypoint_edge_points[i]);
      detections.push_back(std::move(d));
    }
  }
  st.small_ms = MsSince(start);
}

// The id again from each detection's final keypoints. With pose_corrected_centres the decoder
// ran on the conic-pencil centres, ~2.4x noisier than the corrected ones the detection reports;
// on 5-7 px rings under 2-4 DN noise they put E's t past the half gap (0.04) to the next code
// word in 2 of 1728 frames (FindsSmallMarkersUnderNoise's sample over six more seeds), where the
// corrected centres read t = 0.5035 and 0.5007 (tests/ring_detector_test
// SmallNoisyFramesNeverGetAWrongId). The id of the nearest code word within
// max_t_error replaces a different one (pose solved again with that layout); a detection whose
// corrected t is within no tolerance is dropped.
void ConfirmIdsFromKeypoints(const CameraIntrinsics& camera, const RingDetectorOptions& options,
                             std::vector<MarkerDetection>& detections, RingDetectorStats& st) {
  const std::vector<double>& book = RingCodeBookT();
  const bool parallel = st.keypoint_edge_points.size() == detections.size();
  size_t kept = 0;
  for (size_t i = 0; i < detections.size(); ++i) {
    MarkerDetection& d = detections[i];
    const auto& k = d.keypoints;  // A, B, C, D, E, F
    const double t = RingTForCrossRatio(CrossRatioAEFC(k[0].image_px, k[4].image_px, k[5].image_px, k[2].image_px));
    int best = -1;
    for (int id = 0; id < static_cast<int>(book.size()); ++id) {
      if (std::abs(t - book[id]) <= options.decode.max_t_error &&
          (best < 0 || std::abs(t - book[id]) < std::abs(t - book[best]))) {
        best = id;
      }
    }
    if (best < 0) {
      ++st.ids_dropped;
      continue;
    }
    if (best != d.id) {
      ++st.ids_changed;
      d.id = best;
      d.cam_from_marker.reset();
      d.alternative_cam_from_marker.reset();
      if (options.estimate_pose && camera.width > 0 && camera.fx > 0) {
        std::vector<Eigen::Vector2d> image_px;
        for (int j = 0; j < 5; ++j) image_px.push_back(k[j].image_px);
        PoseOptions pose_options;
        pose_options.method = options.pose_method;
        SetDetectionPose(image_px, MakeRingLayout(best, options.size_m)->RingCentres(), camera, pose_options, &d);
      }
    }
    if (kept != i) {
      detections[kept] = std::move(d);
      if (parallel) st.keypoint_edge_points[kept] = st.keypoint_edge_points[i];
    }
    ++kept;
  }
  detections.resize(kept);
  if (parallel) st.keypoint_edge_points.resize(kept);
}

}  // namespace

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

std::vector<MarkerDetection> DetectRings(const ImageU8& image, const CameraIntrinsics& camera,
                                         const RingDetectorOptions& options,
                                         RingDetectorStats* stats) {
  RINGSIM_CHECK(options.Check());
  RingDetectorStats local;
  RingDetectorStats& st = stats ? *stats : local;
  st = RingDetectorStats();
  const auto start_all = Clock::now();
  std::vector<SmallSeed> seeds;
  std::vector<MarkerDetection> detections =
      DetectRingsOnce(image, camera, options, st, options.small.enabled ? &seeds : nullptr);
  // Detects again (another image or other options); the result, stats and seeds replace the
  // first pass's when it finds a marker.
  auto retry = [&](const ImageU8& again_image, const RingDetectorOptions& again) {
    RingDetectorStats retry_stats;
    std::vector<SmallSeed> retry_seeds;
    std::vector<MarkerDetection> found = DetectRingsOnce(again_image, camera, again, retry_stats,
                                                         options.small.enabled ? &retry_seeds : nullptr);
    if (found.empty()) return;
    st = retry_stats;
    seeds = std::move(retry_seeds);
    detections = std::move(found);
  };
  if (options.gap_retry && detections.empty() && st.pairing.rings >= 2 &&
      options.preprocess.close_gaps && !options.preprocess.close_gaps_to_sides) {
    // Rings but no marker: again with gaps closed towards curve sides too (see
    // RingPreprocessOptions::close_gaps_to_sides).
    RingDetectorOptions again = options;
    again.preprocess.close_gaps_to_sides = true;
    retry(image, again);
    ++st.gap_retries;
  }
  // Rings but no marker: again on the 3 x 3 median, then on the 5 x 5 one. Physical-camera
  // frames of tests/ring_steep_tilt_test at 74 and 76 deg, 8 seeds each: 0 of 16 found without,
  // 3 with the 3 x 3, 8 with both (a 7 x 7 found none more); at 72 deg 6 of 8 -> 8 of 8.
  for (int median_px : {3, 5}) {
    if (!options.median_retry || !detections.empty() || st.pairing.rings < 2) break;
    ImageU8 median(image.width(), image.height());
    cv::medianBlur(cv::Mat(image.height(), image.width(), CV_8UC1, const_cast<uint8_t*>(image.data())),
                   cv::Mat(median.height(), median.width(), CV_8UC1, median.data()), median_px);
    const int gap_retries = st.gap_retries, median_retries = st.median_retries + 1;
    retry(median, options);
    st.gap_retries = gap_retries;
    st.median_retries = median_retries;
  }
  if (!detections.empty()) {
    // Lone outer-sized ellipses are what other families' squares fit too (the bench frames:
    // 2x windows on 9 of 20 sensor frames, +2-8 ms each): they seed only frames where the first
    // pass found nothing, the case they were added for (every inner curve of a small marker lost).
    seeds.erase(std::remove_if(seeds.begin(), seeds.end(), [](const SmallSeed& s) { return s.lone_outer; }),
                seeds.end());
  }
  if (options.small.enabled && !seeds.empty()) {
    SmallMarkerPass(image, camera, options, seeds, detections, st);
  }
  if (options.pose_corrected_centres && options.decode.use_t_tolerance) {
    ConfirmIdsFromKeypoints(camera, options, detections, st);
  }
  st.total_ms = MsSince(start_all);
  st.markers = static_cast<int>(detections.size());
  for (auto& d : detections) d.time_ms = st.total_ms;
  return detections;
}

std::unique_ptr<Detector> CreateRingDetector(const DetectorRequest& request) {
  RingDetectorOptions options = RingDetectorOptions::Preset(request.preset);
  if (!(request.size_m > 0)) throw Error("", "size_m", "must be > 0");
  options.size_m = request.size_m;
  if (request.options) {
    const ConfigNode& node = *request.options;
    node.CheckKeys({"blur_kernel_px", "blur_sigma_px", "canny_low", "canny_high", "h_min",
                    "h_max", "k", "max_line_distance_px", "max_cross_ratio_error",
                    "max_t_error"});
    auto& pre = options.preprocess;
    pre.blur_kernel_px = node.Integer("blur_kernel_px", pre.blur_kernel_px, 1, 31);
    if (pre.blur_kernel_px % 2 == 0) throw node.MakeError("blur_kernel_px", "must be odd");
    pre.blur_sigma_px = node.Number("blur_sigma_px", pre.blur_sigma_px, 0, 10, true);
    pre.canny_low = node.Number("canny_low", pre.canny_low, 0, 1000, true);
    pre.canny_high = node.Number("canny_high", pre.canny_high, pre.canny_low, 1000);
    auto& pair = options.pairing;
    pair.h_min = node.Number("h_min", pair.h_min, 1, 10, true);
    pair.h_max = node.Number("h_max", pair.h_max, pair.h_min, 10);
    pair.k = node.Number("k", pair.k, 0, 1, true);
    auto& dec = options.decode;
    dec.max_line_distance_px =
        node.Number("max_line_distance_px", dec.max_line_distance_px, 0, 100, true);
    dec.max_cross_ratio_error =
        node.Number("max_cross_ratio_error", dec.max_cross_ratio_error, 0, 10, true);
    dec.max_t_error = node.Number("max_t_error", dec.max_t_error, 0, 0.5, true);
  }
  RINGSIM_CHECK(options.Check());
  return std::make_unique<RingDetector>(std::move(options));
}

}  // namespace ringsim
