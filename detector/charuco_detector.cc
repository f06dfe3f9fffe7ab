#include "detector/charuco_detector.h"
#include "core/option_check.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/marker_geometry.h"
#include "core/tag_families.h"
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

CheckerboardLayout LayoutOf(const CharucoDetectorOptions& o) {
  CheckerboardLayout layout;
  layout.squares_x = o.squares_x;
  layout.squares_y = o.squares_y;
  layout.square_m = o.size_m / o.squares_x;
  return layout;
}

class CharucoDetector : public Detector {
 public:
  explicit CharucoDetector(const CharucoDetectorOptions& o)
      : options_(o), corners_m_(LayoutOf(o).InnerCorners()) {
    dictionary_ = cv::aruco::getPredefinedDictionary(FindDictionary(o.dictionary)->id);
    const double square_m = o.size_m / o.squares_x;
    board_ = cv::aruco::CharucoBoard::create(o.squares_x, o.squares_y, static_cast<float>(square_m),
                                             static_cast<float>(square_m * o.marker_ratio),
                                             dictionary_);
    params_ = cv::aruco::DetectorParameters::create();
  }

  std::string name() const override { return "charuco"; }

  std::vector<MarkerDetection> Detect(const ImageU8& image, const CameraIntrinsics& camera) override {
    const auto start = std::chrono::steady_clock::now();
    if (image.width() < 8 || image.height() < 8) return {};
    const cv::Mat grey(image.height(), image.width(), CV_8UC1, const_cast<uint8_t*>(image.data()));
    // Step 1. The board's ArUco markers.
    std::vector<std::vector<cv::Point2f>> marker_corners, rejected;
    std::vector<int> marker_ids;
    cv::aruco::detectMarkers(grey, dictionary_, marker_corners, marker_ids, params_, rejected);
    if (marker_ids.empty()) return {};
    // Step 2. The chessboard corners between them (local homographies, then cornerSubPix).
    std::vector<cv::Point2f> corners;
    std::vector<int> ids;
    cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, board_, corners, ids,
                                         cv::noArray(), cv::noArray(), options_.min_markers);
    if (static_cast<int>(ids.size()) < options_.min_corners) return {};
    // Step 3. Refine the corners to subpix_epsilon_px.
    RefineCorners(grey, ids, &corners);
    // Step 4. The detection: every corner a keypoint.
    std::vector<Eigen::Vector2d> image_px;
    std::vector<Eigen::Vector3d> marker_m;
    MarkerDetection det = DetectionOfCorners(corners, ids, &image_px, &marker_m);
    // Step 5. Pose from the corners (the board centre is the marker origin).
    if (options_.estimate_pose && camera.fx > 0) {
      PoseOptions pose_options;
      pose_options.method = options_.pose_method;
      if (SetDetectionPose(image_px, marker_m, camera, pose_options, &det)) {
        if (const auto centre = camera.Project(*det.cam_from_marker * Eigen::Vector3d::Zero())) {
          det.centre_px = *centre;
        }
      }
    }
    det.time_ms =
        MsSince(start);
    return {det};
  }

 private:
  // The square's side in pixels: the shortest distance from a corner to its neighbour on the
  // grid (the board's most foreshortened square); infinity without two neighbours.
  double SmallestSquarePx(const std::vector<cv::Point2f>& corners, const std::vector<int>& ids) const {
    const int cols = options_.squares_x - 1;
    std::vector<int> index_of(corners_m_.size(), -1);
    for (size_t i = 0; i < ids.size(); ++i) index_of[static_cast<size_t>(ids[i])] = static_cast<int>(i);
    double square_px = HUGE_VAL;
    for (size_t i = 0; i < ids.size(); ++i) {
      const int right = ids[i] % cols + 1 < cols ? index_of[static_cast<size_t>(ids[i] + 1)] : -1;
      const int below = ids[i] + cols < static_cast<int>(index_of.size())
                            ? index_of[static_cast<size_t>(ids[i] + cols)] : -1;
      for (const int j : {right, below}) {
        if (j >= 0) square_px = std::min(square_px, static_cast<double>(cv::norm(corners[i] - corners[j])));
      }
    }
    return square_px;
  }

  // cornerSubPix to subpix_epsilon_px. The window stays inside the white margin between the
  // corner and the markers of its two white squares ((1 - marker_ratio) / 2 squares along each
  // axis) of the smallest square.
  void RefineCorners(const cv::Mat& grey, const std::vector<int>& ids, std::vector<cv::Point2f>* corners) const {
    const double square_px = SmallestSquarePx(*corners, ids);
    const int half = std::isfinite(square_px)
                         ? static_cast<int>(std::floor(0.9 * 0.5 * (1.0 - options_.marker_ratio) * square_px))
                         : 0;
    if (std::isfinite(square_px) && half >= 2) {
      cv::cornerSubPix(grey, *corners, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT,
                                        options_.subpix_max_iterations, options_.subpix_epsilon_px));
    }
  }

  // OpenCV's corner ids are corner_<row>_<col>, row-major (scene/marker_model.h); the centre
  // is the corners' mean until a pose gives the board's.
  MarkerDetection DetectionOfCorners(const std::vector<cv::Point2f>& corners, const std::vector<int>& ids,
                                     std::vector<Eigen::Vector2d>* image_px,
                                     std::vector<Eigen::Vector3d>* marker_m) const {
    MarkerDetection det;
    det.family = "charuco";
    det.id = 0;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (size_t i = 0; i < ids.size(); ++i) {
      RINGSIM_CHECK(ids[i] >= 0 && ids[i] < static_cast<int>(corners_m_.size()));
      const NamedPoint3d& corner = corners_m_[static_cast<size_t>(ids[i])];
      const Eigen::Vector2d p(corners[i].x, corners[i].y);
      det.keypoints.push_back({corner.name, p});
      image_px->push_back(p);
      marker_m->push_back(corner.marker_m);
      sum += p;
    }
    det.centre_px = sum / static_cast<double>(image_px->size());
    return det;
  }

  CharucoDetectorOptions options_;
  std::vector<NamedPoint3d> corners_m_;  // indexed by OpenCV's charuco corner id
  cv::Ptr<cv::aruco::Dictionary> dictionary_;
  cv::Ptr<cv::aruco::CharucoBoard> board_;
  cv::Ptr<cv::aruco::DetectorParameters> params_;
};

std::string DictionaryList() {
  std::string list;
  for (const auto& e : kDictionaries) list += (list.empty() ? "" : ", ") + std::string(e.name);
  return list;
}

}  // namespace

void CharucoDetectorOptions::CheckInto(OptionCheck* c) const {
  if (squares_x < 2 || squares_y < 2 || squares_x > 1000 || squares_y > 1000) {
    c->Fail("squares", "expected [squares_x, squares_y], each in [2, 1000], got [" + std::to_string(squares_x) +
                           ", " + std::to_string(squares_y) + "]");
  }
  c->Above("size_m", size_m, 0.0);
  c->Below("size_m", size_m, HUGE_VAL);
  c->Above("marker_ratio", marker_ratio, 0.0);
  c->Below("marker_ratio", marker_ratio, 1.0);
  const DictionaryEntry* entry = FindDictionary(dictionary);
  if (!entry) {
    c->Fail("dictionary",
            "unknown ArUco dictionary '" + dictionary + "' (expected one of: " + DictionaryList() + ")");
  } else if (c->ok()) {
    const int markers = squares_x * squares_y / 2;
    const int codes = cv::aruco::getPredefinedDictionary(entry->id)->bytesList.rows;
    if (markers > codes) {
      c->Fail("squares", std::to_string(squares_x) + " x " + std::to_string(squares_y) + " squares need " +
                             std::to_string(markers) + " markers; " + dictionary + " has " + std::to_string(codes));
    }
  }
  c->Within("min_markers", min_markers, 1, 2);
  c->Within("min_corners", min_corners, 4, 1000000);
  c->Above("subpix_epsilon_px", subpix_epsilon_px, 0.0);
  c->AtMost("subpix_epsilon_px", subpix_epsilon_px, 1.0);
  c->Within("subpix_max_iterations", subpix_max_iterations, 1, 10000);
  if (pose_method == PoseMethod::kIppeSquare) {
    c->Fail("pose_method", "ippe_square needs a marker's four corners; use ippe_lm or epnp_lm");
  }
}

CharucoDetectorOptions ParseCharucoOptions(const ConfigNode& node, CharucoDetectorOptions o) {
  node.CheckKeys({"squares", "marker_ratio", "dictionary", "min_markers", "min_corners",
                  "subpix_epsilon_px", "subpix_max_iterations", "estimate_pose", "pose_method"});
  if (node.Has("squares")) {
    const std::vector<double> squares = node.Numbers("squares", 2);
    for (double v : squares) {
      // Integers only; the range is CheckInto's (the bound here keeps the cast defined).
      if (v != std::floor(v) || !(std::abs(v) <= 1e9)) throw node.MakeError("squares", "expected two integers");
    }
    // size_m stays the request's: the board's width, whatever its squares.
    o.squares_x = static_cast<int>(squares[0]);
    o.squares_y = static_cast<int>(squares[1]);
  }
  // Values are read without ranges here: CheckInto holds them, and its first violation
  // becomes the error, with the key the user wrote.
  o.marker_ratio = node.Number("marker_ratio", o.marker_ratio);
  o.dictionary = node.String("dictionary", o.dictionary);
  o.min_markers = node.Integer("min_markers", o.min_markers);
  o.min_corners = node.Integer("min_corners", o.min_corners);
  o.subpix_epsilon_px = node.Number("subpix_epsilon_px", o.subpix_epsilon_px);
  o.subpix_max_iterations = node.Integer("subpix_max_iterations", o.subpix_max_iterations);
  o.estimate_pose = node.Boolean("estimate_pose", o.estimate_pose);
  if (node.Has("pose_method")) {
    o.pose_method = ParsePoseMethod(node.String("pose_method"), node.file(), node.KeyPath("pose_method"));
  }
  CheckInSection(node.key_path(), [&] { ThrowIfInvalid(o, node.file()); });
  return o;
}

std::unique_ptr<Detector> MakeCharucoDetector(const CharucoDetectorOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  return std::make_unique<CharucoDetector>(options);
}

std::unique_ptr<Detector> CreateCharucoDetector(const DetectorRequest& request) {
  CharucoDetectorOptions options;
  options.size_m = request.size_m;
  if (request.options) options = ParseCharucoOptions(*request.options, options);
  ThrowIfInvalid(options);
  return MakeCharucoDetector(options);
}

}  // namespace ringsim
