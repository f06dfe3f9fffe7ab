// The Circular-ring marker detector (Yu, Jiang, Luo & Yang, Sensors 2021, section 4), as
// numbered, timed steps (DetectInImage in ring_detector.cc calls them in this order):
//   Step 1. PreprocessForRingsInto: Gaussian blur, Canny, flood fill (4.1)    ring_edges.h
//   Step 2. SegmentEdgesInto: union-find segmentation, G, continuity (4.2)   ring_edges.h
//   Step 3. FitAndScreenEllipses: ellipse fit (eqs. 6-7), rules (1)-(3)      ring_ellipse.h
//   Step 4. PairRings: rules (4)-(7) and the delta-phi rule (5.1)            ring_ellipse.h
//   Step 5. ComputeRingCentres: paper = mean of the two ellipse centres; default = sub-pixel
//           edges, direct conic fits, the perspective-correct centre from the conic pencil
//           (ring_conic_centre.h); and FitRingToImage, the image-domain fit that gives the
//           RingMeans step 8 starts from, run for the rings of step 6's markers only (on
//           photographs most rings belong to no marker)                      ring_centres.cc
//   Step 6. DecodeRingMarkers: the paper's decoding, steps 6.1-6.6 (4.4), cross ratio,
//           code book                                                        ring_decode.h
//   Step 7. EstimatePlanarPose from A..E (paper: EPnP + LM; default: IPPE, both solutions,
//           LM, the rejected one reported)                                   pose.h
//   Step 8. Default preset: RefineCentres (pose-corrected centres, the pose again),
//           RecheckId (the id read again from the final keypoints), ApplyGates (the pose
//           must explain every ring; each detection's score)   ring_centres.cc, ring_verification.cc
//
// Around the steps: attempts (a list, each an image transform plus options, PlanAttempts in
// ring_detector.cc): the first pass over the image; the retries, run in windows around its
// rings while the image shows rings but no marker (the gap retry, the 3 x 3 and 5 x 5
// medians); and the small-marker pass with its retry, run on upsampled windows around small
// ellipses no detection covers. Every whole-image attempt and retry keeps its own timed stats.
//
// Presets: the in-class defaults of every options struct are the recommended preset
// (Default()); each field whose value the paper's pipeline sets otherwise says so
// ("paper preset: ..."), and RingDetectorOptions::Paper() lists those overrides: section 4
// with Table 1's parameters. The default departs from the paper only where it was measured
// to be better (see each field and tests/ring_*_test.cc).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "detector/detection.h"
#include "detector/detector.h"
#include "detector/pose.h"
#include "detector/ring_decode.h"
#include "detector/ring_edges.h"
#include "detector/ring_ellipse.h"
#include "core/option_check.h"

namespace ringsim {

// The second pass for small markers (default preset): where the first pass left small ellipses
// that no detection covers, the windows around them are upsampled 2x and detected again.
struct SmallMarkerOptions {
  bool enabled = true;  // paper preset: false
  int scale = 2;                     // upsampling factor, [2, 4]
  // Seeds: rings with an outer u <= this and lone ellipses with u <= half of it (their inner
  // curves), px, (0, inf). The first pass finds r_o >= 7 px at every tilt measured.
  double seed_max_r_o_px = 9;
  // Also lone ellipses with seed_max_r_o_px / 2 < u <= seed_max_r_o_px, as outer curves (r_o = u)
  // whose inner curve was lost: at r_o 5-6 px and 60 deg under noise the white disc inside a ring
  // (~1.5 px across its minor axis) can vanish, and with it every inner curve of the marker.
  // Only when the first pass found no marker: other families' squares fit such ellipses too.
  bool seed_lone_outer = true;  // paper preset: false
  double window_radius_per_r_o = 10.5;  // window half side = this * r_o + 4 px, (0, inf)
  int max_windows = 16;              // more (merged) windows: the pass is skipped, [1, inf)
  // Total window area above max(max_area_fraction * image area, always_allowed_area_px2):
  // the pass is skipped (texture-rich images would otherwise be re-detected whole at 4x cost).
  double max_area_fraction = 0.25;   // (0, 1]
  // 256 x 256 holds the window of an r_o = 9 px marker (2 x (10.5 x 9 + 4) px a side); at
  // 512 x 512 text images under 0.26 MP were detected whole at 4x their cost.
  int always_allowed_area_px2 = 256 * 256;  // [0, inf)
  // A window is detected only when it holds at least this many seeds: a small marker shows
  // several of its five rings, a letter 'o' one. [1, inf)
  int min_seeds_per_window = 2;
  void CheckInto(OptionCheck* check) const;
};

// Step 8's gates: a decoded marker is reported only when the pose explains its rings. All are
// ratios over the rings' outer semi-major axis u, so they hold at any scale (the small-marker
// pass works on upsampled windows). Thresholds are set from the distributions measured on
// rendered frames (ideal and physical camera, noise, blur, tilt to 76 deg) and on photographs
// without markers: docs/decisions.md "Ring verification gates", tests/ring_verify_test.cc.
struct RingVerifyOptions {
  bool enabled = true;  // paper preset: false
  // RMS reprojection error of the five final centres / mean u, (0, inf)
  double max_centre_rms_to_radius = 0.05;
  // Worst ring: RMS distance of points on its two fitted ellipses from the pose's images of
  // its two circles / u, (0, inf)
  double max_circle_residual_to_radius = 0.25;
  // Worst conic fit: RMS geometric (Sampson) distance of its edge points / u, (0, inf)
  double max_fit_residual_to_radius = 0.4;
  // Worst ring: |h_fitted / h_pose - 1|, h = u_outer / u_inner (2 on the sheet), (0, inf)
  double max_width_ratio_error = 0.6;
  // Worst ring: |fitted outer - inner centre offset - the offset the pose predicts| / u, (0, inf)
  double max_concentricity_to_radius = 0.3;
  // The blank sheet: step 1's edge pixels inside the quadrilateral of the four corner centres
  // that no ring of the marker explains (more than 2 px outside every outer ellipse), per px^2
  // of the quadrilateral. A marker is five rings on white paper; digits, letters and lattices
  // have strokes between them. (0, inf)
  double max_foreign_edge_density = 0.01;
  // An edge pixel this close to an outer ellipse (added to both its axes) counts as the
  // ring's own, px, [0, inf): the outer fit is a pixel-level fit of the ring's outer curve.
  double foreign_edge_margin_px = 2;
  void CheckInto(OptionCheck* check) const;
};

// The measured gate values of one candidate, named as RingVerifyOptions without "max_".
struct RingGates {
  double centre_rms_to_radius = 0;
  double circle_residual_to_radius = 0;
  double fit_residual_to_radius = 0;
  double width_ratio_error = 0;
  double concentricity_to_radius = 0;
  double foreign_edge_density = 0;
  // (name, value, threshold) in the order above.
  std::vector<std::tuple<const char*, double, double>> Named(const RingVerifyOptions& o) const;
};

struct RingDetectorOptions {
  double size_m = 0.09;  // marker side S (DESIGN §3), m, (0, inf)
  RingPreprocessOptions preprocess;
  EdgeSegmentationOptions segmentation;
  EllipseScreenOptions screen;
  RingPairOptions pairing;
  // Step 5. false: the paper's mean of the two ellipse centres (pixel-level edge points);
  // true: sub-pixel edge points, direct fits, the conic-pencil centre.
  bool perspective_centres = true;  // paper preset: false
  SubpixelEdgeOptions subpixel;
  // With perspective_centres and a distorted camera: undistort edge points before fitting, so
  // the conics are images of circles (distortion bends them otherwise).
  bool undistort_edges = true;
  RingDecodeOptions decode;
  bool estimate_pose = true;
  PoseMethod pose_method = PoseMethod::kIppeLm;
  SmallMarkerOptions small;  // off in the paper preset
  // With perspective_centres and a pose: replace each conic-pencil centre by the mean of its
  // two ellipse centres plus the perspective offset the first pose predicts, then solve the
  // pose again (same point, ~2.4x less noise; see ring_centres.cc PoseCorrectedCentre).
  bool pose_corrected_centres = true;  // paper preset: false
  // With preprocess.close_gaps: when the image gives rings (>= 2) but no marker, detect again
  // with preprocess.close_gaps_to_sides (physical-camera 5.1 frames at 64 deg and 1300 us).
  bool gap_retry = true;  // paper preset: false
  // It runs only around rings seen at least this steeply (outer minor / major axis <= cos of
  // it): the frames it was added for are 56-68 deg, and on rounder rings the 2-3x wider ink band
  // keeps its curves apart, so the first attempt's gap closing suffices there. On photographs
  // (text, blobs: round "rings" everywhere) this saves a pass over most of the image.
  // [0, 90) deg; 0: around every ring.
  double gap_retry_min_tilt_deg = 45;
  // When the image (after gap_retry) still gives rings (>= 2) but no marker, detect again on its
  // 3 x 3 median, then its 5 x 5 median: on the physical camera at 72-76 deg tilt the sensor's
  // dark outliers on the ink (the band is ~2-3 px wide along the minor axis there) break one
  // ring's inner curve or join it to the outer one.
  bool median_retry = true;  // paper preset: false
  // The medians run only around rings seen at least this steeply (outer minor / major axis <=
  // cos of it), the case they were measured on (72-76 deg above); below ~60 deg the ink band is
  // 2x wider than there and a dark outlier no longer cuts it. Rounder rings (text, blobs on
  // photographs) then cost one retry, not three. [0, 90) deg; 0: around every ring.
  double median_retry_min_tilt_deg = 60;
  // The retries run in windows around the first attempt's rings that have another ring of a
  // compatible size (retry_max_ring_size_ratio) within a marker's reach (small.window_radius_per_r_o r_o):
  // a lone ring is no part of a marker that lost one ring. When the windows exceed
  // max(retry_max_area_fraction x the image, retry_always_allowed_area_px2) the retries are
  // skipped and counted (RingDetectorCounters::retries_skipped): text and dense clutter are
  // rings everywhere, and three more passes over them cost 3x the image for nothing.
  double retry_max_area_fraction = 0.25;          // (0, 1]
  // Two rings are of a compatible size for the retries' windows when neither outer u exceeds
  // this times the other's: the default preset's decode.max_ring_size_ratio. (1, inf)
  double retry_max_ring_size_ratio = 2.5;
  int retry_always_allowed_area_px2 = 512 * 512;  // [0, inf)
  RingVerifyOptions verify;  // step 8's gates; off in the paper preset

  static RingDetectorOptions Paper();    // the in-class defaults with the paper's overrides
  static RingDetectorOptions Default();  // the in-class defaults
  // Preset by name ("paper" | "default"); throws Error for anything else.
  static RingDetectorOptions Preset(const std::string& name);
  // The first out-of-range value as (key, reason): keys are the field names (as the factory's
  // option keys), e.g. ("k", "must be < 1, got 1").
  void CheckInto(OptionCheck* check) const;
};

// The stats of one pass of steps 1-8 over one image.
struct RingPassCounters {
  RingPreprocessCounters preprocess;        // Step 1
  EdgeSegmentationCounters segmentation;    // Step 2
  EllipseFitCounters fit;                   // Step 3
  RingPairCounters pairing;                 // Step 4
  double centre_ms = 0;                  // Step 5
  int centre_failed = 0;                 //   rings whose conic centre could not be computed
  RingDecodeCounters decode;                // Step 6
  double pose_ms = 0;                    // Step 7
  int pose_failed = 0;
  double refine_ms = 0;                  // Step 8
  // Step 8's id check (pose_corrected_centres): detections whose final keypoints read another
  // id (relabelled, pose solved again) or none within max_t_error (dropped).
  int ids_changed = 0;
  int ids_dropped = 0;
  // Step 8's gates: every candidate that reached them (passed or not), in decode order.
  struct Verified {
    int id = -1;
    Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
    RingGates gates;
    double score = 0;
    const char* failed = "";  // the first gate over its threshold, "" when passed
  };
  std::vector<Verified> verified;
  int rejected_by_gates = 0;
};

// One attempt (see the header comment): its name, the image it ran on, its own stats.
struct RingAttemptCounters {
  std::string name;  // "first", "gap_retry", "median3", "median5"
  double ms = 0;
  int markers = 0;
  RingPassCounters pass;
};

struct RingDetectorCounters : RingPassCounters {  // the adopted attempt's stats (the first's if none found)
  std::vector<RingAttemptCounters> attempts;  // every attempt run, in order
  // The small-marker pass (its steps are not added to the per-step figures above).
  int small_windows = 0;   // upsampled windows detected
  int small_retries = 0;   // windows detected again with the unscaled blur
  int small_skipped = 0;   // 1 when too many / too large windows skipped the pass
  int small_markers = 0;   // markers only the pass found
  int gap_retries = 0;     // 1 when gap_retry ran (the stats above are the retry's if it found)
  int median_retries = 0;  // medians median_retry tried, 0-2 (same)
  int retries_skipped = 0; // 1 when the retries' windows were too large (see the options)
  double small_ms = 0;
  double total_ms = 0;
  int markers = 0;
};

// What the ring detector knows of each detection beyond MarkerDetection.
struct RingDetectionDebug {
  // Per ring A..E: the edge points its centre came from (outer + inner; sub-pixel points with
  // perspective_centres, else pixels; for a marker of the small-marker pass, points of its 2x
  // upsampled window).
  std::array<int, 5> edge_points{};
  RingGates gates;  // step 8 (zero when the gates are off)
  std::string attempt = "first";  // the attempt that found it ("small" for the small pass)
};

struct RingDetection {
  MarkerDetection detection;
  RingDetectionDebug debug;
};

// Buffers one call leaves for the next (see RingScratch): a caller that detects frame after
// frame passes the same one each time. Not for two threads at once.
struct RingBuffers {
  RingPreprocessResult pre;
  RingScratch scratch;
  SegmentScratch segment;
  std::vector<EdgeSegment> segments;
};

// Grey image in, ring markers out (keypoints A..F, id, pose when the camera allows it).
// `buffers` (may be null) is reused storage only: results do not depend on it.
std::vector<MarkerDetection> DetectRings(const ImageU8& image, const CameraIntrinsics& camera,
                                         const RingDetectorOptions& options,
                                         RingDetectorCounters* stats = nullptr, RingBuffers* buffers = nullptr);
// The same, each detection with its debug data.
std::vector<RingDetection> DetectRingsWithDebug(const ImageU8& image, const CameraIntrinsics& camera,
                                                const RingDetectorOptions& options,
                                                RingDetectorCounters* stats = nullptr,
                                                RingBuffers* buffers = nullptr);

// The options the small-marker pass runs on its upsampled windows (no nested pass): pixel
// lengths (blur, centroid span) scaled with the window; `retry` (for windows where that
// finds nothing) keeps the first pass's blur.
RingDetectorOptions UpsampledPassOptions(const RingDetectorOptions& options, bool retry);

// A window [x0, x1) x [y0, y1) of image pixels.
struct RingWindow {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double Area() const { return static_cast<double>(x1 - x0) * (y1 - y0); }
  bool Holds(const Eigen::Vector2d& p) const;
};

// A seed of the small-marker pass: its centre and its window (the marker's reach from it,
// SmallMarkerOptions::window_radius_per_r_o r_o + 4 px, clipped to the image), px.
struct RingSeedWindow {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  RingWindow window;
};

// The windows the small-marker pass upsamples, before merging, from its seeds' windows. A
// seed's window holds every marker the seed can belong to, so a marker with two seeds lies in
// the intersection of their windows. With min_seeds >= 2 (SmallMarkerOptions::
// min_seeds_per_window) each seed's window is cut to the bounding box of its partners' windows
// (partners: the seeds its window holds and whose windows hold it), which holds all those
// intersections, and a seed without a partner gives none; with min_seeds <= 1 the seeds'
// windows are returned as they are. The large window of a lone curve (r_o = 2 u, a possible
// inner curve) shrinks to the small rings next to it: the pass upsamples the markers'
// surroundings instead of every seed's whole reach.
std::vector<RingWindow> SmallPassWindows(const std::vector<RingSeedWindow>& seeds, int min_seeds);

// The registry's factory: preset from request.preset, size from request.size_m, and options
// overrides from request.options (keys: blur_kernel_px, blur_sigma_px, canny_low, canny_high,
// h_min, h_max, k, max_line_distance_px, max_cross_ratio_error, max_t_error, code_book_size,
// candidate_t_error). Throws Error
// (`file:key: reason`, the ranges of RingDetectorOptions::CheckInto) on an unknown preset, key
// or out-of-range value.
std::unique_ptr<Detector> CreateRingDetector(const DetectorRequest& request);

}  // namespace ringsim
