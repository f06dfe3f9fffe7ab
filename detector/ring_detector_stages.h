// The ring detector's stages and the plain data between them, shared by its source files
// (ring_detector.cc calls them in the order of ring_detector.h's steps). Not for callers
// outside detector/ring_*.cc: DetectRings is the interface.
//   ring_centres.cc       step 5 (ComputeRingCentres) and step 8's RefineCentres
//   ring_verification.cc  step 8's RecheckId and ApplyGates
//   ring_windows.cc       the windows of the retries and of the small-marker pass
//   ring_detector_options.cc  the presets, the ranges and the factory's option keys
#pragma once

#include <array>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/marker_geometry.h"
#include "core/timing.h"
#include "detector/pose.h"
#include "detector/ring_detector.h"

namespace ringsim {

// Adds the time from its construction to its destruction to `*ms` (a stage's field of the
// stats), so that every exit path of a stage is timed.
class StageTimer {
 public:
  explicit StageTimer(double* ms) : ms_(ms), start_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    *ms_ += MsSince(start_);
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double* ms_;
  std::chrono::steady_clock::time_point start_;
};

// Step 5's fits of one ring (default preset), for step 8: the weighted mean (x, y; outer
// weight w) of its two ellipse centres in ideal pixels (with subpixel.image_fit from the
// image-domain fit, else from the direct fits), and the direct fits themselves.
struct RingMeans {
  Eigen::Vector3d mean_ideal_px_w = Eigen::Vector3d::Zero();
  Ellipse outer_ideal, inner_ideal;  // direct fits in ideal pixels
  // RMS Sampson distances of the sub-pixel points from their direct fits (a gate), px.
  double outer_fit_rms_px = 0, inner_fit_rms_px = 0;
};

// What the image-domain fit of one ring needs (subpixel.image_fit): it runs only for the rings
// of decoded markers (FitRingToImage).
struct RingImageFitInput {
  bool enabled = false;
  Ellipse outer_px, inner_px;  // direct fits in image pixels: where the samples are
  bool undistort = false;
  double valid_radius = 0;
  double band_px = 0;
  int iterations = 0;
};

// Step 5's result for one ring of step 4.
struct RingCentreFit {
  RingCentre centre;                // the centre step 6 decodes from
  int edge_points = 0;              // RingDetectionDebug::edge_points
  RingShape shape;                  // section 5.1's figures
  std::optional<RingMeans> means;   // default preset (perspective_centres)
  RingImageFitInput image_fit;
  Ellipse outer_px;                 // step 3's outer pixel fit (the blank-sheet gate)
};

// Step 5 over step 4's rings: one entry per ring whose centre was found (the others counted
// in st.centre_failed); `rings_out` (may be null) gets every ring's RingCentre from step 4's
// pairing, which places the retries' windows.
std::vector<RingCentreFit> ComputeRingCentres(const std::vector<RingCandidate>& rings,
                                              const std::vector<FittedEdge>& fitted,
                                              const std::vector<EdgeSegment>& segments,
                                              const RingPreprocessResult& pre, const CameraIntrinsics& camera,
                                              const RingDetectorOptions& options, RingPassCounters& st,
                                              std::vector<RingCentre>* rings_out);

// Step 5's image-domain fit of one ring (subpixel.image_fit): replaces the mean of `fit` by
// the inverse-variance weighted mean of FitEllipseToImage's two centres on the unblurred
// `image`; keeps the direct fits' mean when a fit fails.
void FitRingToImage(const ImageU8& image, const CameraIntrinsics& camera, RingCentreFit* fit);

// What steps 1-6 leave of one decoded marker for steps 7-8.
struct DecodedRingMarker {
  DecodedMarker decoded;
  std::array<Eigen::Vector2d, 5> centres_px;       // step 5's centres of A..E
  std::array<std::optional<RingMeans>, 5> means;   // default preset: the rings' fits
  std::array<RingShape, 5> shapes;
  std::array<int, 5> edge_points{};
  std::array<Ellipse, 5> outer_px;                 // step 3's outer pixel fits
};

// Section 5.1's shape figures of one ring from its outer and inner ellipse.
RingShape ShapeOf(const Ellipse& outer, const Ellipse& inner);

// Intersection of lines ab and cd; nullopt when parallel.
std::optional<Eigen::Vector2d> LineIntersection(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                                const Eigen::Vector2d& c, const Eigen::Vector2d& d);

// The pose of step 7 and step 8 with what it was solved for.
struct RingPose {
  std::optional<RingLayout> layout;
  std::optional<PoseEstimate> pose;
  std::vector<Eigen::Vector2d> image_px;  // the centres of A..E the pose was solved from
};

// Step 8, RefineCentres (pose_corrected_centres): each ring's centre as the mean of its two
// ellipse centres plus the perspective offset the pose predicts (PoseCorrectedCentre), and the
// pose solved again from those centres; the keypoints A..F of `det` follow. Unchanged when a
// corrected centre or the new pose cannot be computed.
void RefineCentres(const DecodedRingMarker& marker, const CameraIntrinsics& camera,
                   const PoseOptions& pose_options, RingPose* pose, MarkerDetection* det);

// The outcome of RecheckId.
enum class IdRecheck { kKept, kChanged, kDropped, kPoseFailed };

// Step 8, RecheckId (pose_corrected_centres with use_t_tolerance): the id read again from the
// final keypoints of `det`; another id within max_t_error relabels it and solves the pose again
// with that layout; no id within it drops it.
IdRecheck RecheckId(const RingDetectorOptions& options, const CameraIntrinsics& camera,
                    const PoseOptions& pose_options, RingPose* pose, MarkerDetection* det);

// The id whose t is within max_t_error of `t` among the decoded ids, -1: none.
int IdWithinTolerance(double t, const RingDecodeOptions& decode);

// Step 8, ApplyGates (verify.enabled): measures every gate of RingVerifyOptions for the marker
// and its final pose (the blank-sheet gate on step 1's edges `pre`), records them in `det`
// (checks, score), `gates` and st.verified; false when a gate fails.
bool ApplyGates(const DecodedRingMarker& marker, const PoseSolution& pose, const RingLayout& layout,
                const CameraIntrinsics& camera, const RingPreprocessResult& pre,
                const RingVerifyOptions& options, MarkerDetection* det, RingGates* gates, RingPassCounters& st);

// The camera whose pixels are image pixels where the intrinsics are unknown (a photograph
// given without calibration): f = the larger image side (a ~53 deg field of view), the centre
// at the image centre. Only step 8's gates use it; the detection then carries no pose.
CameraIntrinsics NominalCamera(int width, int height);

// A seed of the small-marker pass (see FindRingMarkers).
struct SmallSeed {
  Eigen::Vector2d centre_px;
  double r_o_px;  // largest outer ring radius it may belong to
  bool lone_outer = false;  // SmallMarkerOptions::seed_lone_outer
  // A lone curve centred inside a paired ring's outer curve: another curve of that ring, so it
  // opens no window; it still counts in the pass's skip test (SmallMarkerWindows).
  bool ring_curve = false;
};

// The small-marker pass's seeds from steps 3 and 4 (see SmallMarkerOptions).
std::vector<SmallSeed> SmallSeeds(const std::vector<FittedEdge>& fitted, const std::vector<RingCandidate>& rings,
                                  const SmallMarkerOptions& options);

using Window = RingWindow;

// The square window of half side `half` px around `centre`, clipped to the image.
Window WindowAround(const Eigen::Vector2d& centre, double half, int width, int height);

// Merges overlapping windows until none overlap; drops windows under 3 x 3 px.
std::vector<Window> MergeWindows(std::vector<Window> boxes);

// The camera of the window of `camera`, upsampled by `scale` (pixel-centre convention: window
// pixel x' = scale (x - x0) + (scale - 1) / 2).
CameraIntrinsics WindowCamera(const CameraIntrinsics& camera, const Window& b, int scale);

// How an image is changed before an attempt (ImageTransform::kNone: as it is).
enum class ImageTransform { kNone, kMedian3, kMedian5 };

// Crops `image` to the window, applies `transform` and upsamples by `scale` (bicubic).
ImageU8 WindowImage(const ImageU8& image, const Window& b, ImageTransform transform, int scale);

// Window detections back to image pixels.
void MapFromWindow(const Window& b, int scale, RingDetection* d);

// The retries' windows (RingDetectorOptions::retry_max_area_fraction): around each ring with
// an outer axis ratio v / u <= max_axis_ratio that has another such ring of a compatible size
// (retry_max_ring_size_ratio) within a marker's reach, merged (empty when there is no such
// ring); nullopt when the windows are too large.
std::optional<std::vector<Window>> RetryWindows(const std::vector<RingCentre>& rings,
                                                const RingDetectorOptions& options, double max_axis_ratio,
                                                int width, int height);

// The small-marker pass's windows: around the seeds no detection covers, cut to where two
// seeds' reaches meet (SmallPassWindows), merged; nullopt when the seeds' whole reaches are
// too many or too large (SmallMarkerOptions::max_windows, max_area_fraction).
std::optional<std::vector<Window>> SmallMarkerWindows(const std::vector<SmallSeed>& seeds,
                                                      const std::vector<RingDetection>& detections,
                                                      const SmallMarkerOptions& options, int width, int height);

// The registry factory's options: the preset and size of `request` with its option overrides
// (CreateRingDetector's keys); throws Error naming the key on an unknown preset or key or a
// value out of RingDetectorOptions::CheckInto's ranges.
RingDetectorOptions RingOptionsFromRequest(const DetectorRequest& request);

}  // namespace ringsim
