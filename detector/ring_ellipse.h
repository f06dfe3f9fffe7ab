// Steps 3-4 of the Circular-ring detector (Yu et al. 2021, section 4.3): ellipse fitting
// (eqs. 6-7), single-ellipse screening (rules 1-3), ring pairing (rules 4-7 plus the
// section 5.1 rule "u/v > 1.2 requires delta-phi < 3 deg"), and sub-pixel edge points.
//
// Conics are 3x3 symmetric matrices C with x^T C x = 0 for x = (px, py, 1) in pixels.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "detector/ring_edges.h"

namespace ringsim {

class OptionCheck;

struct Ellipse {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double u_px = 0;     // semi-major axis
  double v_px = 0;     // semi-minor axis, <= u_px
  double phi_rad = 0;  // inclination of the major axis from +x, in [0, pi)
};

// The paper's ordinary least squares (eq. 6): x^2 + l1 xy + l2 y^2 + l3 x + l4 y + l5 = 0,
// minimising the algebraic residual (coordinates centred and scaled first, which leaves the
// minimiser unchanged). nullopt for fewer than 5 points, a singular system or a non-ellipse
// (l1^2 - 4 l2 >= 0).
std::optional<Eigen::Matrix3d> FitConicPaper(const std::vector<Eigen::Vector2d>& points_px);

// Direct least-squares ellipse fit (Fitzgibbon, Pilu & Fisher 1999, in the numerically
// stable form of Halir & Flusser 1998) on Hartley-normalised points: invariant to rotation and
// translation, unlike eq. 6 whose normalisation fixes the x^2 coefficient. nullopt when
// degenerate.
std::optional<Eigen::Matrix3d> FitConicDirect(const std::vector<Eigen::Vector2d>& points_px);

// Centre, semi-axes and inclination of an ellipse conic (eq. 7 in closed form; the paper's
// printed y0 and u/v formulas have typos, these are the standard ones). nullopt when C is not
// a real ellipse.
std::optional<Ellipse> EllipseFromConic(const Eigen::Matrix3d& conic);

// Points sampled on a conic-free description, for tests and distractors.
Eigen::Matrix3d ConicFromEllipse(const Ellipse& ellipse);

// RMS Sampson distance |x^T C x| / (2 |(C x)_xy|) of the points from the conic, px: the
// first-order geometric distance, exact enough for points within a fraction of the radius.
// Infinity for no points.
double ConicRmsDistancePx(const Eigen::Matrix3d& conic, const std::vector<Eigen::Vector2d>& points_px);

// `count` points evenly spaced in the parameter of the ellipse.
std::vector<Eigen::Vector2d> SampleEllipse(const Ellipse& ellipse, int count);

struct EllipseScreenOptions {
  double max_axis_image_ratio = 1.0 / 3.0;  // rule (1): 2u <= ratio * min(W, H), (0, 1]
  // Rule (3): u, v >= min_semi_axis_px, px, [0, inf), and pi u v > min_area_px2, px^2,
  // [0, inf). Below the paper's: at 5 px outer radius and 60 deg the inner edge's semi-minor
  // axis is ~1.7 px.
  double min_semi_axis_px = 1.0;  // paper preset: 2
  double min_area_px2 = 5;        // paper preset: 12
  void CheckInto(OptionCheck* check) const;  // first out-of-range field, by name
};

struct FittedEdge {
  int segment = -1;        // index into the segments
  Eigen::Matrix3d conic;   // pixel conic
  Ellipse ellipse;
  double g = 0;            // characteristic value G of the segment
};

struct EllipseFitCounters {
  double fit_ms = 0;
  int fit_failed = 0;
  int rejected_too_large = 0;   // rule (1)
  int rejected_outside = 0;     // rule (2)
  int rejected_too_small = 0;   // rule (3)
  int accepted = 0;
};

// Fits every segment with eq. 6 on its pixel points (X/2, Y/2) and screens rules (1)-(3).
std::vector<FittedEdge> FitAndScreenEllipses(const std::vector<EdgeSegment>& segments,
                                             int image_width, int image_height,
                                             const EllipseScreenOptions& options,
                                             EllipseFitCounters* stats = nullptr);

struct RingPairOptions {
  // Rule (4): h_min <= u_outer / u_inner <= h_max, h_min in (1, h_max]. Wider than the
  // paper's: at r_o = 5 px the pixel-level edge points sit at r_o - 0.5 and r_i + 0.5, so h
  // drops to 1.5; blur and exposure move it further. The polarity rules keep the pairs honest.
  double h_min = 1.3;  // paper preset: 1.55
  double h_max = 2.3;  // paper preset: 2.0
  double k = 0.1;      // rule (7): |centre difference| < k max(u), per axis, (0, 1); paper: 0.06
  double uv_ratio_for_phi = 1.2;  // section 5.1: when the outer u/v exceeds this, ...
  double max_delta_phi_deg = 3;   // ... the inclinations must agree within this, deg, (0, 90]
  // Extra delta-phi tolerance atan(allowance / (u - v)) of the inner ellipse: the
  // inclination of a nearly round ellipse of a few pixels is noise (a 0.3 px error on a
  // 5 x 4 px ellipse turns it by 15 deg). px, [0, inf); 0 is the paper's fixed rule.
  double delta_phi_allowance_px = 0.5;  // paper preset: 0
  void CheckInto(OptionCheck* check) const;  // first out-of-range field, by name
};

struct RingCandidate {
  int outer = -1;  // index into the fitted edges
  int inner = -1;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // the paper's mean of the two centres
};

struct RingPairCounters {
  double pair_ms = 0;
  int pairs_tested = 0;
  int rejected_ratio = 0;     // rule (4)
  int rejected_polarity = 0;  // rules (5), (6)
  int rejected_centre = 0;    // rule (7)
  int rejected_phi = 0;       // section 5.1
  int rings = 0;
};

// Pairs outer/inner ellipses into rings; each fitted edge is used at most once (the pair
// with the smallest centre distance relative to u wins).
std::vector<RingCandidate> PairRings(const std::vector<FittedEdge>& edges,
                                     const RingPairOptions& options,
                                     RingPairCounters* stats = nullptr);

struct SubpixelEdgeOptions {
  // Largest accepted shift of an edge pixel along its gradient, px, (0, 1]. Larger means the
  // parabola through the gradient magnitudes did not peak near the pixel.
  double max_shift_px = 0.75;
  double min_gradient = 4;  // central-difference gradient magnitude, grey levels / px, >= 0
  // > 0: after the parabola, this many passes of the centroid of the gradient along the
  // normal, sampled every 0.25 px within +-centroid_half_width_px (uses ~17 samples instead
  // of 3, so less noise per point). [0, 5]; 0: the parabola alone.
  int centroid_passes = 0;
  double centroid_half_width_px = 1.5;  // (0, 4]
  // true: the ring centre's ellipses come from FitEllipseToImage on the pixels within
  // centroid_half_width_px + 1 px of each curve (the span scales with the small-marker pass's
  // upsampling like the centroid's), started from the direct fit of the sub-pixel points.
  // Its centre noise is near the bound 2 sigma_edge / sqrt(L) (tests/ring_noise_test.cc), so
  // the sub-pixel points only start the fit, decode and give the first pose, and the default
  // has no centroid pass (docs/decisions.md, "Ring detector front half").
  bool image_fit = true;          // paper preset: false
  int image_fit_iterations = 3;   // Levenberg-Marquardt steps, [1, 20]; paper preset: 4
  void CheckInto(OptionCheck* check) const;  // first out-of-range field, by name
};

// Sub-pixel edge points: for each edge pixel, the peak of a parabola through the gradient
// magnitude sampled at -1, 0, +1 px along the gradient direction (bilinear gradients of
// `image`). Duplicated pixels are refined once. Pixels whose fit fails are dropped.
std::vector<Eigen::Vector2d> RefineEdgePixels(const ImageU8& image,
                                              const std::vector<Eigen::Vector2i>& edge_pixels,
                                              const SubpixelEdgeOptions& options);

// One pixel for the image-domain ellipse fit: its centre in the fit's frame (pixels, or ideal
// pixels for a distorted camera) and its grey value.
struct EdgeSample {
  Eigen::Vector2d p;
  float value;
};

// The pixels of an image window (`image` covers [origin, origin + size) of the full image)
// near a ring's two curves (ellipses in full-image pixels): each pixel within band_px of the
// nearer curve goes to that curve's list. Pixel positions are full-image pixel centres.
void CollectRingSamples(const ImageU8& image, const Eigen::Vector2i& origin, const Ellipse& outer,
                        const Ellipse& inner, double band_px, std::vector<EdgeSample>* outer_samples,
                        std::vector<EdgeSample>* inner_samples);

struct ImageEllipseFit {
  Ellipse ellipse;
  Eigen::Matrix3d conic;
  // Covariance of the centre: residual variance x the centre block of (J^T J)^-1 at the fit.
  Eigen::Matrix2d centre_covariance = Eigen::Matrix2d::Zero();
  double width_px = 0;       // sigma of the fitted edge profile
  double inside_level = 0;   // grey level inside the curve
  double outside_level = 0;  // grey level outside
  double rms_residual = 0;   // grey levels
};

// Maximum-likelihood fit (Levenberg-Marquardt, Gaussian pixel noise) of one ellipse edge to the grey
// values of the pixels around it: value = m + (delta / 2) erf(d / (sqrt(2) s)), d the signed
// distance of the pixel centre from the ellipse (first order: (|S(x - c)| - 1) / |grad|,
// S^2 the ellipse's shape matrix, exact for circles), with centre, S (3), the two levels and
// the profile width s all free. Every pixel near the edge is used once at its own position,
// so the estimate carries the image's information on the edge (a box-filtered step changes
// only the pixels it crosses) instead of per-point estimates from interpolated, overlapping
// neighbourhoods. nullopt when degenerate or when it does not converge to an ellipse.
// `pixel_from_fit`: the Jacobian of image pixels with respect to the fit's frame near the
// ellipse (identity when the samples are in pixels; the distortion's when they are ideal
// pixels): the pixel box's profile is taken along the edge normal in image pixels.
// The Levenberg-Marquardt loop is written here, not Ceres's: the detector runs a fixed,
// small number of steps (image_fit_iterations), so the result depends on the damping
// schedule, and Ceres's trust-region schedule would move the detections; and the samples on
// the flat part of the profile enter the normal equations as closed-form sums, which a Ceres
// problem would evaluate one residual at a time (docs/decisions.md, "Ring detector front half").
std::optional<ImageEllipseFit> FitEllipseToImage(
    const std::vector<EdgeSample>& samples, const Ellipse& initial, int iterations,
    const Eigen::Matrix2d& pixel_from_fit = Eigen::Matrix2d::Identity());

}  // namespace ringsim
