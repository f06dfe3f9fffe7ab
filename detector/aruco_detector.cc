#include "detector/aruco_detector.h"
#include "core/option_check.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/tag_families.h"
#include "core/marker_geometry.h"
#include "core/timing.h"

namespace ringsim {
namespace {

struct DictionaryEntry {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
};

#define RINGSIM_DICT_ENTRY(name) {#name, cv::aruco::name},
const DictionaryEntry kDictionaries[] = {RINGSIM_ARUCO_DICTIONARIES(RINGSIM_DICT_ENTRY)};
#undef RINGSIM_DICT_ENTRY

const DictionaryEntry* FindDictionary(const std::string& name) {
  for (const auto& e : kDictionaries) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

int RefinementMethod(const std::string& name) {
  if (name == "NONE") return cv::aruco::CORNER_REFINE_NONE;
  if (name == "SUBPIX") return cv::aruco::CORNER_REFINE_SUBPIX;
  if (name == "CONTOUR") return cv::aruco::CORNER_REFINE_CONTOUR;
  if (name == "APRILTAG") return cv::aruco::CORNER_REFINE_APRILTAG;
  return -1;
}

// Upper bounds of the adaptive threshold's windows (ArucoDetectorOptions::CheckInto).
constexpr int kMaxArucoWindowPx = 1001;
constexpr int kMaxArucoThresholdScales = 64;

class ArucoDetector : public Detector {
 public:
  explicit ArucoDetector(const ArucoDetectorOptions& o) : options_(o) {
    dictionary_ = cv::aruco::getPredefinedDictionary(FindDictionary(o.dictionary)->id);
    params_ = cv::aruco::DetectorParameters::create();
    cv::aruco::DetectorParameters& p = *params_;
    p.adaptiveThreshWinSizeMin = o.adaptive_thresh_win_size_min;
    p.adaptiveThreshWinSizeMax = o.adaptive_thresh_win_size_max;
    p.adaptiveThreshWinSizeStep = o.adaptive_thresh_win_size_step;
    p.adaptiveThreshConstant = o.adaptive_thresh_constant;
    p.minMarkerPerimeterRate = o.min_marker_perimeter_rate;
    p.maxMarkerPerimeterRate = o.max_marker_perimeter_rate;
    p.polygonalApproxAccuracyRate = o.polygonal_approx_accuracy_rate;
    p.minCornerDistanceRate = o.min_corner_distance_rate;
    p.minDistanceToBorder = o.min_distance_to_border;
    p.minMarkerDistanceRate = o.min_marker_distance_rate;
    p.cornerRefinementMethod = RefinementMethod(o.corner_refinement);
    if (p.cornerRefinementMethod == cv::aruco::CORNER_REFINE_APRILTAG) {
      pixel_offset_ = kArucoAprilTagRefinementPixelOffset;
    }
    p.cornerRefinementWinSize = o.corner_refinement_win_size;
    p.cornerRefinementMaxIterations = o.corner_refinement_max_iterations;
    p.cornerRefinementMinAccuracy = o.corner_refinement_min_accuracy;
    p.markerBorderBits = o.marker_border_bits;
    p.perspectiveRemovePixelPerCell = o.perspective_remove_pixel_per_cell;
    p.perspectiveRemoveIgnoredMarginPerCell = o.perspective_remove_ignored_margin_per_cell;
    p.maxErroneousBitsInBorderRate = o.max_erroneous_bits_in_border_rate;
    p.minOtsuStdDev = o.min_otsu_std_dev;
    p.errorCorrectionRate = o.error_correction_rate;
    p.aprilTagQuadDecimate = static_cast<float>(o.april_tag_quad_decimate);
    p.aprilTagQuadSigma = static_cast<float>(o.april_tag_quad_sigma);
    p.aprilTagMinClusterPixels = o.april_tag_min_cluster_pixels;
    p.aprilTagMaxNmaxima = o.april_tag_max_nmaxima;
    p.aprilTagCriticalRad = static_cast<float>(o.april_tag_critical_rad);
    p.aprilTagMaxLineFitMse = static_cast<float>(o.april_tag_max_line_fit_mse);
    p.aprilTagMinWhiteBlackDiff = o.april_tag_min_white_black_diff;
    p.aprilTagDeglitch = o.april_tag_deglitch;
    p.detectInvertedMarker = o.detect_inverted_marker;
    p.useAruco3Detection = o.use_aruco3_detection;
    p.minSideLengthCanonicalImg = o.min_side_length_canonical_img;
    p.minMarkerLengthRatioOriginalImg = static_cast<float>(o.min_marker_length_ratio_original_img);
  }

  std::string name() const override { return "aruco"; }

  std::vector<MarkerDetection> Detect(const ImageU8& image,
                                      const CameraIntrinsics& camera) override {
    const auto start = std::chrono::steady_clock::now();
    const cv::Mat grey(image.height(), image.width(), CV_8UC1,
                       const_cast<uint8_t*>(image.data()));
    std::vector<std::vector<cv::Point2f>> corners, rejected;
    std::vector<int> ids;
    // cornerSubPix asserts an image of at least 2 * win + 5 px a side: a smaller image gets
    // the largest window that fits (there is hardly a marker to refine in it anyway).
    cv::Ptr<cv::aruco::DetectorParameters> params = params_;
    const int fitting_win = (std::min(image.width(), image.height()) - 5) / 2;
    if (params_->cornerRefinementWinSize > fitting_win) {
      params = cv::makePtr<cv::aruco::DetectorParameters>(*params_);
      params->cornerRefinementWinSize = std::max(1, fitting_win);
    }
    try {
      cv::aruco::detectMarkers(grey, dictionary_, corners, ids, params, rejected);
    } catch (const cv::Exception& e) {
      // The library's edge: CheckInto keeps the options in OpenCV's ranges, so this is an image
      // OpenCV refuses; one line naming the detector instead of an uncaught exception.
      std::string what = e.what();
      std::replace(what.begin(), what.end(), '\n', ' ');
      throw Error("", "aruco", "OpenCV refused the image: " + what);
    }
    const auto keypoints = SquareTagKeypoints(options_.size_m);
    const std::vector<Eigen::Vector3d> corners_m = {keypoints[0].marker_m, keypoints[1].marker_m,
                                                    keypoints[2].marker_m, keypoints[3].marker_m};
    std::vector<MarkerDetection> detections;
    for (size_t i = 0; i < ids.size(); ++i) {
      MarkerDetection det;
      det.family = "aruco";
      det.id = ids[i];
      std::array<Eigen::Vector2d, 4> c;
      for (int k = 0; k < 4; ++k) {
        c[k] = Eigen::Vector2d(corners[i][k].x - pixel_offset_, corners[i][k].y - pixel_offset_);
        det.keypoints.push_back({keypoints[k].name, c[k]});
      }
      det.centre_px = SquareCentrePx(c, camera);
      det.keypoints.push_back({keypoints[4].name, det.centre_px});
      if (options_.estimate_pose && camera.fx > 0) {
        PoseOptions pose_options;
        pose_options.method = options_.pose_method;
        SetDetectionPose({c.begin(), c.end()}, corners_m, camera, pose_options, &det);
      }
      detections.push_back(std::move(det));
    }
    const double ms =
        MsSince(start);
    for (auto& d : detections) d.time_ms = ms;
    return detections;
  }

 private:
  ArucoDetectorOptions options_;
  cv::Ptr<cv::aruco::Dictionary> dictionary_;
  cv::Ptr<cv::aruco::DetectorParameters> params_;
  double pixel_offset_ = 0;  // subtracted from OpenCV's corners (see the header)
};

std::string DictionaryList() {
  std::string list;
  for (const auto& e : kDictionaries) list += (list.empty() ? "" : ", ") + std::string(e.name);
  return list;
}

// The ranges, from OpenCV 4.6's aruco module (modules/aruco/src/aruco.cpp and
// apriltag_quad_thresh.cpp): the lower bounds are its CV_Asserts; the upper bounds keep its
// integer arithmetic and its allocations finite: a marker_border_bits of 2^31-1 overflows
// markerSize + 2 * border (SIGSEGV), border * pixel_per_cell sizes a warpPerspective image
// per candidate, and the window range sets how many adaptive thresholds run (100000 px hung a
// 320 x 240 image).
void CheckThresholdWindows(const ArucoDetectorOptions& o, OptionCheck* c) {
  c->Within("adaptive_thresh_win_size_min", o.adaptive_thresh_win_size_min, 3, kMaxArucoWindowPx);
  c->Within("adaptive_thresh_win_size_max", o.adaptive_thresh_win_size_max, 3, kMaxArucoWindowPx);
  c->AtLeast("adaptive_thresh_win_size_max", o.adaptive_thresh_win_size_max, o.adaptive_thresh_win_size_min);
  c->Within("adaptive_thresh_win_size_step", o.adaptive_thresh_win_size_step, 1, kMaxArucoWindowPx);
  if (c->ok() && (o.adaptive_thresh_win_size_max - o.adaptive_thresh_win_size_min) / o.adaptive_thresh_win_size_step +
                         1 > kMaxArucoThresholdScales) {
    c->Fail("adaptive_thresh_win_size_step",
            "gives more than " + std::to_string(kMaxArucoThresholdScales) +
                " threshold windows from adaptive_thresh_win_size_min to _max; use a larger step");
  }
  c->Within("adaptive_thresh_constant", o.adaptive_thresh_constant, -255.0, 255.0);
}

void CheckCandidateFilters(const ArucoDetectorOptions& o, OptionCheck* c) {
  // minPerimeterPixels = rate * max(cols, rows) is cast to an unsigned int.
  c->Above("min_marker_perimeter_rate", o.min_marker_perimeter_rate, 0.0);
  c->AtMost("min_marker_perimeter_rate", o.min_marker_perimeter_rate, 16.0);
  c->Above("max_marker_perimeter_rate", o.max_marker_perimeter_rate, o.min_marker_perimeter_rate);
  c->AtMost("max_marker_perimeter_rate", o.max_marker_perimeter_rate, 16.0);
  // approxPolyDP refuses an epsilon (rate * perimeter) of 1e30 or more.
  c->Above("polygonal_approx_accuracy_rate", o.polygonal_approx_accuracy_rate, 0.0);
  c->AtMost("polygonal_approx_accuracy_rate", o.polygonal_approx_accuracy_rate, 1.0);
  c->Within("min_corner_distance_rate", o.min_corner_distance_rate, 0.0, 16.0);
  c->Within("min_distance_to_border", o.min_distance_to_border, 0, 65536);
  c->Within("min_marker_distance_rate", o.min_marker_distance_rate, 0.0, 16.0);
  // cornerSubPix needs an image of at least 2 * win + 5 px a side; Detect narrows the window
  // on a smaller image.
  c->Within("corner_refinement_win_size", o.corner_refinement_win_size, 1, 100);
  c->Within("corner_refinement_max_iterations", o.corner_refinement_max_iterations, 1, 10000);
  c->Above("corner_refinement_min_accuracy", o.corner_refinement_min_accuracy, 0.0);
  c->Below("corner_refinement_min_accuracy", o.corner_refinement_min_accuracy, HUGE_VAL);
}

void CheckBitExtraction(const ArucoDetectorOptions& o, OptionCheck* c) {
  c->Within("marker_border_bits", o.marker_border_bits, 1, 8);
  c->Within("perspective_remove_pixel_per_cell", o.perspective_remove_pixel_per_cell, 1, 64);
  // OpenCV asserts [0, 1], but reads each cell inside a margin of int(rate * cell) px on
  // both sides: from 0.5 on the cell is empty or of negative size (an OpenCV exception).
  c->AtLeast("perspective_remove_ignored_margin_per_cell", o.perspective_remove_ignored_margin_per_cell, 0.0);
  c->Below("perspective_remove_ignored_margin_per_cell", o.perspective_remove_ignored_margin_per_cell, 0.5);
  c->Within("max_erroneous_bits_in_border_rate", o.max_erroneous_bits_in_border_rate, 0.0, 1.0);
  c->Within("min_otsu_std_dev", o.min_otsu_std_dev, 0.0, 255.0);
  c->Within("error_correction_rate", o.error_correction_rate, 0.0, 1.0);
}

// The AprilTag refinement's decimation resizes the image by 1 / decimate, its sigma sizes a
// Gaussian kernel of 4 sigma, and its corner search loops four deep over the maxima kept.
void CheckAprilTagRefinement(const ArucoDetectorOptions& o, OptionCheck* c) {
  c->Within("april_tag_quad_decimate", o.april_tag_quad_decimate, 0.0, 16.0);
  c->Within("april_tag_quad_sigma", o.april_tag_quad_sigma, -100.0, 100.0);
  c->AtLeast("april_tag_min_cluster_pixels", o.april_tag_min_cluster_pixels, 0);
  c->Within("april_tag_max_nmaxima", o.april_tag_max_nmaxima, 1, 32);
  c->AtLeast("april_tag_critical_rad", o.april_tag_critical_rad, 0.0);
  c->Below("april_tag_critical_rad", o.april_tag_critical_rad, M_PI / 2);
  c->AtLeast("april_tag_max_line_fit_mse", o.april_tag_max_line_fit_mse, 0.0);
  c->Below("april_tag_max_line_fit_mse", o.april_tag_max_line_fit_mse, HUGE_VAL);
  c->Within("april_tag_min_white_black_diff", o.april_tag_min_white_black_diff, 0, 255);
  c->Within("april_tag_deglitch", o.april_tag_deglitch, 0, 1);
  // ArUco 3 resizes the image so that the smallest marker is this many pixels a side.
  c->Within("min_side_length_canonical_img", o.min_side_length_canonical_img, 1, 1024);
  c->Within("min_marker_length_ratio_original_img", o.min_marker_length_ratio_original_img, 0.0, 1.0);
}

}  // namespace

void ArucoDetectorOptions::CheckInto(OptionCheck* c) const {
  if (!FindDictionary(dictionary)) {
    c->Fail("dictionary",
            "unknown ArUco dictionary '" + dictionary + "' (expected one of: " + DictionaryList() + ")");
  }
  if (RefinementMethod(corner_refinement) < 0) {
    c->Fail("corner_refinement",
            "unknown method '" + corner_refinement + "' (expected NONE, SUBPIX, CONTOUR or APRILTAG)");
  }
  c->Above("size_m", size_m, 0.0);
  c->Below("size_m", size_m, HUGE_VAL);
  CheckThresholdWindows(*this, c);
  CheckCandidateFilters(*this, c);
  CheckBitExtraction(*this, c);
  CheckAprilTagRefinement(*this, c);
}

ArucoDetectorOptions ParseArucoOptions(const ConfigNode& node, ArucoDetectorOptions o) {
  const std::vector<std::pair<const char*, int*>> integers = {
      {"adaptive_thresh_win_size_min", &o.adaptive_thresh_win_size_min},
      {"adaptive_thresh_win_size_max", &o.adaptive_thresh_win_size_max},
      {"adaptive_thresh_win_size_step", &o.adaptive_thresh_win_size_step},
      {"min_distance_to_border", &o.min_distance_to_border},
      {"corner_refinement_win_size", &o.corner_refinement_win_size},
      {"corner_refinement_max_iterations", &o.corner_refinement_max_iterations},
      {"marker_border_bits", &o.marker_border_bits},
      {"perspective_remove_pixel_per_cell", &o.perspective_remove_pixel_per_cell},
      {"april_tag_min_cluster_pixels", &o.april_tag_min_cluster_pixels},
      {"april_tag_max_nmaxima", &o.april_tag_max_nmaxima},
      {"april_tag_min_white_black_diff", &o.april_tag_min_white_black_diff},
      {"april_tag_deglitch", &o.april_tag_deglitch},
      {"min_side_length_canonical_img", &o.min_side_length_canonical_img}};
  const std::vector<std::pair<const char*, double*>> numbers = {
      {"adaptive_thresh_constant", &o.adaptive_thresh_constant},
      {"min_marker_perimeter_rate", &o.min_marker_perimeter_rate},
      {"max_marker_perimeter_rate", &o.max_marker_perimeter_rate},
      {"polygonal_approx_accuracy_rate", &o.polygonal_approx_accuracy_rate},
      {"min_corner_distance_rate", &o.min_corner_distance_rate},
      {"min_marker_distance_rate", &o.min_marker_distance_rate},
      {"corner_refinement_min_accuracy", &o.corner_refinement_min_accuracy},
      {"perspective_remove_ignored_margin_per_cell", &o.perspective_remove_ignored_margin_per_cell},
      {"max_erroneous_bits_in_border_rate", &o.max_erroneous_bits_in_border_rate},
      {"min_otsu_std_dev", &o.min_otsu_std_dev},
      {"error_correction_rate", &o.error_correction_rate},
      {"april_tag_quad_decimate", &o.april_tag_quad_decimate},
      {"april_tag_quad_sigma", &o.april_tag_quad_sigma},
      {"april_tag_critical_rad", &o.april_tag_critical_rad},
      {"april_tag_max_line_fit_mse", &o.april_tag_max_line_fit_mse},
      {"min_marker_length_ratio_original_img", &o.min_marker_length_ratio_original_img}};
  const std::vector<std::pair<const char*, bool*>> booleans = {
      {"detect_inverted_marker", &o.detect_inverted_marker},
      {"use_aruco3_detection", &o.use_aruco3_detection},
      {"estimate_pose", &o.estimate_pose}};
  std::vector<std::string> keys = {"dictionary", "corner_refinement", "pose_method"};
  for (const auto& [key, value] : integers) keys.push_back(key);
  for (const auto& [key, value] : numbers) keys.push_back(key);
  for (const auto& [key, value] : booleans) keys.push_back(key);
  node.CheckKeys(keys);
  // Values are read without ranges here: CheckInto holds them, and its first violation
  // becomes the error, with the key the user wrote.
  o.dictionary = node.String("dictionary", o.dictionary);
  o.corner_refinement = node.String("corner_refinement", o.corner_refinement);
  for (const auto& [key, value] : integers) *value = node.Integer(key, *value);
  for (const auto& [key, value] : numbers) *value = node.Number(key, *value);
  for (const auto& [key, value] : booleans) *value = node.Boolean(key, *value);
  if (node.Has("pose_method")) {
    o.pose_method = ParsePoseMethod(node.String("pose_method"), node.file(), node.KeyPath("pose_method"));
  }
  CheckInSection(node.key_path(), [&] { ThrowIfInvalid(o, node.file()); });
  return o;
}

std::unique_ptr<Detector> MakeArucoDetector(const ArucoDetectorOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  return std::make_unique<ArucoDetector>(options);
}

std::unique_ptr<Detector> CreateArucoDetector(const DetectorRequest& request) {
  ArucoDetectorOptions options;
  options.size_m = request.size_m;
  if (request.options) options = ParseArucoOptions(*request.options, options);
  ThrowIfInvalid(options);
  return MakeArucoDetector(options);
}

const std::vector<std::string>& ArucoDictionaries() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const auto& e : kDictionaries) names.push_back(e.name);
    return names;
  }();
  return kNames;
}

}  // namespace ringsim
