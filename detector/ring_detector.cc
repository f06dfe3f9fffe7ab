// The ring detector's top level: the attempts, steps 1-8 in the order of ring_detector.h, and
// the registry's detector.
#include "detector/ring_detector.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "detector/ring_detector_stages.h"

namespace ringsim {
namespace {

// The decoded markers with their rings' step-5 fits, after step 5's image-domain fit of
// those rings (each ring once; only step 8's RefineCentres reads its mean).
std::vector<DecodedRingMarker> DecodedMarkersOf(const std::vector<DecodedMarker>& decoded, const ImageU8& image,
                                                const CameraIntrinsics& camera, const RingDetectorOptions& options,
                                                std::vector<RingCentreFit>* centres, RingPassCounters& st) {
  if (options.pose_corrected_centres) {
    StageTimer timer(&st.centre_ms);
    std::vector<char> fitted_to_image(centres->size(), 0);
    for (const DecodedMarker& m : decoded) {
      for (int ring : m.rings) {
        if (fitted_to_image[ring]) continue;
        fitted_to_image[ring] = 1;
        FitRingToImage(image, camera, &(*centres)[ring]);
      }
    }
  }
  std::vector<DecodedRingMarker> out;
  for (const DecodedMarker& m : decoded) {
    DecodedRingMarker r;
    r.decoded = m;
    for (int k = 0; k < 5; ++k) {
      const RingCentreFit& c = (*centres)[m.rings[k]];
      r.centres_px[k] = c.centre.centre_px;
      r.means[k] = c.means;
      r.shapes[k] = c.shape;
      r.edge_points[k] = c.edge_points;
      r.outer_px[k] = c.outer_px;
    }
    out.push_back(std::move(r));
  }
  return out;
}

// Steps 1-6 over one image, with step 5's image-domain fit for the rings of the decoded
// markers. `small_seeds` (may be null) gets the small-marker pass's seeds (SmallSeeds);
// `rings_out` (may be null) gets step 4's rings, which place the retries' windows. `pre` is
// step 1's result, which step 8's gates read.
std::vector<DecodedRingMarker> FindRingMarkers(const ImageU8& image, const CameraIntrinsics& camera,
                                               const RingDetectorOptions& options, RingPassCounters& st,
                                               std::vector<SmallSeed>* small_seeds,
                                               std::vector<RingCentre>* rings_out, RingPreprocessResult& pre,
                                               RingBuffers* buffers) {
  if (image.width() < 3 || image.height() < 3) return {};

  // Step 1. Gaussian blur, Canny, flood fill.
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
    const std::vector<SmallSeed> seeds = SmallSeeds(fitted, rings, options.small);
    small_seeds->insert(small_seeds->end(), seeds.begin(), seeds.end());
  }

  // Step 5. Ring centres.
  std::vector<RingCentreFit> centres;
  {
    StageTimer timer(&st.centre_ms);
    centres = ComputeRingCentres(rings, fitted, segments, pre, camera, options, st, rings_out);
  }

  // Step 6. Decode A..E, F and the id.
  std::vector<RingCentre> centre_list;
  centre_list.reserve(centres.size());
  for (const RingCentreFit& c : centres) centre_list.push_back(c.centre);
  const std::vector<double> code_book(RingCodeBookT().begin(),
                                      RingCodeBookT().begin() + options.decode.code_book_size);
  const std::vector<DecodedMarker> decoded = DecodeRingMarkers(centre_list, code_book, options.decode, &st.decode);

  return DecodedMarkersOf(decoded, image, camera, options, &centres, st);
}

// The detection of a decoded marker before steps 7-8: keypoints A..F at step 5's centres.
RingDetection DetectionOf(const DecodedRingMarker& marker) {
  static const char* kNames[5] = {"A", "B", "C", "D", "E"};
  RingDetection out;
  MarkerDetection& det = out.detection;
  det.family = "ring";
  det.id = marker.decoded.id;
  det.centre_px = marker.decoded.f_px;
  for (int k = 0; k < 5; ++k) {
    det.keypoints.push_back({kNames[k], marker.centres_px[k]});
    det.ring_shapes.push_back(marker.shapes[k]);
    det.ring_shapes.back().name = kNames[k];
  }
  det.keypoints.push_back({"F", marker.decoded.f_px});
  out.debug.edge_points = marker.edge_points;
  return out;
}

// A detection that gets no step 8 (no pose): a candidate read with candidate_t_error must
// still pass max_t_error on the decoder's own t.
std::optional<RingDetection> WithoutRefinement(RingDetection out, const DecodedRingMarker& marker,
                                               const RingDetectorOptions& options, RingPassCounters& st) {
  if (options.decode.use_t_tolerance && IdWithinTolerance(marker.decoded.t, options.decode) != out.detection.id) {
    ++st.ids_dropped;
    return std::nullopt;
  }
  return out;
}

// Step 8 on the pose of step 7: RefineCentres, RecheckId, ApplyGates, and the final pose into
// the detection; false when it is dropped (counted in `st`).
bool RefineWithPose(const DecodedRingMarker& marker, const CameraIntrinsics& pose_camera, bool report_pose,
                    const RingPreprocessResult& pre, const RingDetectorOptions& options,
                    const PoseOptions& pose_options, RingPose* pose, RingDetection* out, RingPassCounters& st) {
  StageTimer timer(&st.refine_ms);
  MarkerDetection& det = out->detection;
  if (options.pose_corrected_centres) RefineCentres(marker, pose_camera, pose_options, pose, &det);
  if (options.pose_corrected_centres && options.decode.use_t_tolerance) {
    const IdRecheck recheck = RecheckId(options, pose_camera, pose_options, pose, &det);
    if (recheck == IdRecheck::kDropped) {
      ++st.ids_dropped;
      return false;
    }
    if (recheck != IdRecheck::kKept) ++st.ids_changed;
    if (recheck == IdRecheck::kPoseFailed) {
      ++st.pose_failed;
      return false;
    }
  }
  if (options.verify.enabled &&
      !ApplyGates(marker, pose->pose->best, *pose->layout, pose_camera, pre, options.verify, &det, &out->debug.gates,
                  st)) {
    return false;
  }
  if (report_pose) {
    det.cam_from_marker = pose->pose->best.cam_from_marker;
    det.reprojection_error_px = pose->pose->best.rms_reprojection_px;
    if (pose->pose->alternative) {
      det.alternative_cam_from_marker = pose->pose->alternative->cam_from_marker;
      det.alternative_reprojection_error_px = pose->pose->alternative->rms_reprojection_px;
    }
  }
  return true;
}

// Steps 7-8 for one decoded marker; nullopt when step 8 drops it (id check or gates), counted.
std::optional<RingDetection> PoseAndRefine(const DecodedRingMarker& marker, const ImageU8& image,
                                           const CameraIntrinsics& camera, const RingPreprocessResult& pre,
                                           const RingDetectorOptions& options, RingPassCounters& st) {
  RingDetection out = DetectionOf(marker);
  const bool has_camera = camera.width > 0 && camera.fx > 0;
  const bool gates = options.verify.enabled;
  if (!(options.estimate_pose && has_camera) && !gates) return WithoutRefinement(std::move(out), marker, options, st);
  const CameraIntrinsics& pose_camera = has_camera ? camera : NominalCamera(image.width(), image.height());

  // Step 7. Pose from the five centres.
  PoseOptions pose_options;
  pose_options.method = options.pose_method;
  RingPose pose;
  {
    StageTimer timer(&st.pose_ms);
    pose.layout = MakeRingLayout(out.detection.id, options.size_m);
    RINGSIM_CHECK(pose.layout.has_value());
    pose.image_px.assign(marker.centres_px.begin(), marker.centres_px.end());
    pose.pose = EstimatePlanarPose(pose.image_px, pose.layout->RingCentres(), pose_camera, pose_options);
  }
  if (!pose.pose) {
    ++st.pose_failed;
    if (gates) {  // nothing to verify against: not reported
      ++st.rejected_by_gates;
      st.verified.push_back({out.detection.id, out.detection.centre_px, RingGates(), 0, "pose"});
      return std::nullopt;
    }
    return WithoutRefinement(std::move(out), marker, options, st);
  }

  // Step 8. Refine with the pose.
  const bool report_pose = has_camera && options.estimate_pose;
  if (!RefineWithPose(marker, pose_camera, report_pose, pre, options, pose_options, &pose, &out, st)) {
    return std::nullopt;
  }
  return out;
}

// Steps 1-8 over one image.
std::vector<RingDetection> DetectInImage(const ImageU8& image, const CameraIntrinsics& camera,
                                         const RingDetectorOptions& options, RingPassCounters& st,
                                         std::vector<SmallSeed>* small_seeds, std::vector<RingCentre>* rings,
                                         RingBuffers* buffers) {
  RingPreprocessResult local_pre;
  RingPreprocessResult& pre = buffers ? buffers->pre : local_pre;
  const std::vector<DecodedRingMarker> decoded =
      FindRingMarkers(image, camera, options, st, small_seeds, rings, pre, buffers);
  std::vector<RingDetection> out;
  for (const DecodedRingMarker& m : decoded) {
    auto d = PoseAndRefine(m, image, camera, pre, options, st);
    if (d) out.push_back(std::move(*d));
  }
  return out;
}

// Where an attempt runs: over the whole image; in windows around the first attempt's rings
// (a retry, while no marker is found); in upsampled windows around the small-marker pass's
// seeds (each window goes through the small attempts in order until one finds a marker or
// shows fewer than two rings).
enum class AttemptKind { kImage, kRetry, kSmall };

// One attempt (see the header comment): an image transform plus the options it runs with.
struct RingAttempt {
  std::string name;
  AttemptKind kind = AttemptKind::kImage;
  ImageTransform transform = ImageTransform::kNone;
  RingDetectorOptions options;
  // A retry's windows are around the rings seen at least this steeply (see RetryWindows).
  double min_tilt_deg = 0;
};

// The attempts the options ask for, in order:
//  - first: the whole image;
//  - gap_retry: gaps closed towards curve sides too (RingPreprocessOptions::close_gaps_to_sides);
//  - median3, median5 (median_retry): the 3 x 3 and 5 x 5 medians (tests/ring_steep_tilt_test);
//  - small, small_retry (small.enabled): the upsampled windows with the scaled blur, then,
//    where that finds nothing, with the first pass's blur (UpsampledPassOptions).
// The retries run only while no marker is found and the first attempt found at least two
// rings, and only in windows around those rings (a marker's reach of them, merged) that are
// seen steeply enough for the retry to help (gap_retry_min_tilt_deg,
// median_retry_min_tilt_deg), so their cost follows the rings, not the image.
std::vector<RingAttempt> PlanAttempts(const RingDetectorOptions& options) {
  std::vector<RingAttempt> attempts = {{"first", AttemptKind::kImage, ImageTransform::kNone, options}};
  if (options.gap_retry && options.preprocess.close_gaps && !options.preprocess.close_gaps_to_sides) {
    RingDetectorOptions gaps = options;
    gaps.preprocess.close_gaps_to_sides = true;
    attempts.push_back({"gap_retry", AttemptKind::kRetry, ImageTransform::kNone, gaps, options.gap_retry_min_tilt_deg});
  }
  if (options.median_retry) {
    attempts.push_back(
        {"median3", AttemptKind::kRetry, ImageTransform::kMedian3, options, options.median_retry_min_tilt_deg});
    attempts.push_back(
        {"median5", AttemptKind::kRetry, ImageTransform::kMedian5, options, options.median_retry_min_tilt_deg});
  }
  if (options.small.enabled) {
    attempts.push_back(
        {"small", AttemptKind::kSmall, ImageTransform::kNone, UpsampledPassOptions(options, /*retry=*/false)});
    attempts.push_back(
        {"small_retry", AttemptKind::kSmall, ImageTransform::kNone, UpsampledPassOptions(options, /*retry=*/true)});
  }
  return attempts;
}

// What the attempts hand on: the small-marker pass's seeds, the first attempt's rings and the
// detections adopted so far.
struct AttemptState {
  std::vector<SmallSeed> seeds;
  std::vector<RingCentre> rings;
  std::vector<RingDetection> detections;
};

// A retry over `windows` of the image (steps 1-8 in each); `pass` gets the stats of the
// window that found a marker (else of the last window with rings), `seeds` the windows' seeds.
std::vector<RingDetection> DetectInRetryWindows(const RingAttempt& attempt, const std::vector<Window>& windows,
                                                const ImageU8& image, const CameraIntrinsics& camera,
                                                RingPassCounters* pass_out, std::vector<SmallSeed>* seeds,
                                                RingBuffers* buffers) {
  std::vector<RingDetection> found;
  for (const Window& b : windows) {
    RingPassCounters pass;
    std::vector<SmallSeed> window_seeds;
    std::vector<RingDetection> in_window =
        DetectInImage(WindowImage(image, b, attempt.transform, 1), WindowCamera(camera, b, 1), attempt.options,
                      pass, attempt.options.small.enabled ? &window_seeds : nullptr, nullptr, buffers);
    for (RingDetection& d : in_window) {
      MapFromWindow(b, 1, &d);
      d.debug.attempt = attempt.name;
      found.push_back(std::move(d));
    }
    for (SmallSeed s : window_seeds) {
      s.centre_px += Eigen::Vector2d(b.x0, b.y0);
      seeds->push_back(s);
    }
    if (!in_window.empty() || pass_out->pairing.rings == 0) *pass_out = pass;
  }
  return found;
}

// Runs one whole-image attempt or retry and adopts its detections (and stats) when it is the
// first or finds markers; false when the retries stop here (their windows are empty or too
// large, the latter counted).
bool RunAttempt(const RingAttempt& attempt, const ImageU8& image, const CameraIntrinsics& camera,
                AttemptState& state, RingDetectorCounters& st, RingBuffers* buffers) {
  const bool first = attempt.kind == AttemptKind::kImage;
  const bool seeded = attempt.options.small.enabled;
  RingAttemptCounters a;
  a.name = attempt.name;
  std::vector<SmallSeed> attempt_seeds;
  std::vector<RingDetection> found;
  {
    StageTimer timer(&a.ms);
    if (first) {
      found = DetectInImage(image, camera, attempt.options, a.pass, seeded ? &state.seeds : nullptr, &state.rings,
                            buffers);
    } else {
      const double max_axis_ratio = std::cos(attempt.min_tilt_deg * M_PI / 180);
      const auto windows = RetryWindows(state.rings, attempt.options, max_axis_ratio, image.width(), image.height());
      if (!windows) ++st.retries_skipped;
      if (!windows || windows->empty()) return false;
      found = DetectInRetryWindows(attempt, *windows, image, camera, &a.pass, &attempt_seeds, buffers);
    }
  }
  a.markers = static_cast<int>(found.size());
  st.attempts.push_back(a);
  if (attempt.name == "gap_retry") ++st.gap_retries;
  if (attempt.transform != ImageTransform::kNone) ++st.median_retries;
  if (first || !found.empty()) {
    static_cast<RingPassCounters&>(st) = a.pass;
    state.detections = std::move(found);
    if (!first) state.seeds = std::move(attempt_seeds);
  }
  return true;
}

// One upsampled window through the small attempts in order: the next runs only where the
// previous found no marker but at least two rings. `st` gets the window's counts.
std::vector<RingDetection> DetectInSmallWindow(const ImageU8& up, const CameraIntrinsics& window_camera,
                                               const std::vector<const RingAttempt*>& attempts,
                                               RingDetectorCounters& st, RingBuffers* buffers) {
  RingPassCounters sub_stats;
  std::vector<RingDetection> found;
  for (size_t i = 0; i < attempts.size(); ++i) {
    if (i > 0) {
      if (!found.empty() || sub_stats.pairing.rings < 2) break;
      ++st.small_retries;
      sub_stats = RingPassCounters();
    }
    found = DetectInImage(up, window_camera, attempts[i]->options, sub_stats, nullptr, nullptr, buffers);
  }
  st.centre_failed += sub_stats.centre_failed;
  st.pose_failed += sub_stats.pose_failed;
  st.ids_changed += sub_stats.ids_changed;
  st.ids_dropped += sub_stats.ids_dropped;
  st.rejected_by_gates += sub_stats.rejected_by_gates;
  return found;
}

// The small-marker pass: the small attempts on each upsampled window (SmallMarkerWindows),
// its markers added unless one found before lies within its half size. At 2x, the 0.9-1.8 px
// white gap between rings A and E of a 5 px marker becomes 1.8-3.6 px, and Canny keeps the
// two outer curves apart.
void SmallMarkerPass(const ImageU8& image, const CameraIntrinsics& camera, const SmallMarkerOptions& options,
                     const std::vector<const RingAttempt*>& attempts, const std::vector<SmallSeed>& seeds,
                     std::vector<RingDetection>& detections, RingDetectorCounters& st, RingBuffers* buffers) {
  StageTimer timer(&st.small_ms);
  const auto windows = SmallMarkerWindows(seeds, detections, options, image.width(), image.height());
  if (!windows) {
    ++st.small_skipped;
    return;
  }
  for (const Window& b : *windows) {
    ++st.small_windows;
    const ImageU8 up = WindowImage(image, b, ImageTransform::kNone, options.scale);
    std::vector<RingDetection> found =
        DetectInSmallWindow(up, WindowCamera(camera, b, options.scale), attempts, st, buffers);
    for (RingDetection& d : found) {
      MapFromWindow(b, options.scale, &d);
      bool duplicate = false;
      for (const RingDetection& e : detections) {
        const MarkerDetection& x = e.detection;
        if ((x.centre_px - d.detection.centre_px).norm() < (x.keypoints[0].image_px - x.centre_px).norm()) {
          duplicate = true;
        }
      }
      if (duplicate) continue;
      ++st.small_markers;
      d.debug.attempt = "small";
      detections.push_back(std::move(d));
    }
  }
}

// The attempts in order: whole image and retries while none finds a marker, then the
// small-marker pass.
std::vector<RingDetection> RunAttempts(const ImageU8& image, const CameraIntrinsics& camera,
                                       const RingDetectorOptions& options, RingDetectorCounters& st,
                                       RingBuffers* buffers) {
  AttemptState state;
  std::vector<const RingAttempt*> small;
  const std::vector<RingAttempt> attempts = PlanAttempts(options);
  bool running = true;
  for (const RingAttempt& attempt : attempts) {
    if (attempt.kind == AttemptKind::kSmall) {
      small.push_back(&attempt);
      continue;
    }
    if (attempt.kind == AttemptKind::kRetry && (!state.detections.empty() || state.rings.size() < 2)) running = false;
    if (running) running = RunAttempt(attempt, image, camera, state, st, buffers);
  }
  if (!state.detections.empty()) {
    // Lone outer-sized ellipses are what other families' squares fit too: they seed only
    // frames where the first pass found nothing, the case they were added for (every inner
    // curve of a small marker lost).
    state.seeds.erase(std::remove_if(state.seeds.begin(), state.seeds.end(),
                                     [](const SmallSeed& s) { return s.lone_outer; }),
                      state.seeds.end());
  }
  if (!small.empty() && !state.seeds.empty()) {
    SmallMarkerPass(image, camera, options.small, small, state.seeds, state.detections, st, buffers);
  }
  return std::move(state.detections);
}

}  // namespace

std::vector<RingDetection> DetectRingsWithDebug(const ImageU8& image, const CameraIntrinsics& camera,
                                                const RingDetectorOptions& options, RingDetectorCounters* stats,
                                                RingBuffers* buffers) {
  RINGSIM_CHECK_OPTIONS(options);  // user values are checked by the factory (CheckInto)
  RingDetectorCounters local;
  RingDetectorCounters& st = stats ? *stats : local;
  st = RingDetectorCounters();
  std::vector<RingDetection> detections;
  {
    StageTimer timer(&st.total_ms);
    detections = RunAttempts(image, camera, options, st, buffers);
  }
  st.markers = static_cast<int>(detections.size());
  for (auto& d : detections) d.detection.time_ms = st.total_ms;
  return detections;
}

std::vector<MarkerDetection> DetectRings(const ImageU8& image, const CameraIntrinsics& camera,
                                         const RingDetectorOptions& options, RingDetectorCounters* stats,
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
  RingDetectorCounters stats_;
  RingBuffers buffers_;  // reused by every call
};

}  // namespace

std::unique_ptr<Detector> CreateRingDetector(const DetectorRequest& request) {
  return std::make_unique<RingDetector>(RingOptionsFromRequest(request));
}

}  // namespace ringsim
