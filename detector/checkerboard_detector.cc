#include "detector/checkerboard_detector.h"
#include "core/option_check.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/timing.h"

namespace ringsim {
namespace {

// Mean grey level in a small disc around p (bilinear samples), for the colour test.
double MeanGrey(const cv::Mat& grey, const Eigen::Vector2d& p, double radius_px) {
  double sum = 0;
  int n = 0;
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const double x = p.x() + dx * radius_px / 2, y = p.y() + dy * radius_px / 2;
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      if (x0 < 0 || y0 < 0 || x0 + 1 >= grey.cols || y0 + 1 >= grey.rows) continue;
      const double fx = x - x0, fy = y - y0;
      const auto at = [&](int xx, int yy) { return static_cast<double>(grey.at<uint8_t>(yy, xx)); };
      sum += (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
             fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
      ++n;
    }
  }
  return n > 0 ? sum / n : 0;
}

// OpenCV 4.6's findChessboardCorners sizes its adaptive-threshold block from the image's
// short side (calibinit.cpp: cvRound(min side * 0.1) | 1) and asserts when that rounds to 1,
// i.e. below 15 px (found by fuzz_detectors_image on an 8 x 8 image; a shrunk copy of a long
// thin image gets there too). A board of 3 x 3 inner corners needs 4 squares of at least 2 px
// on each side plus a border, so an image that small holds no board for either method, and
// no OpenCV search is given one.
constexpr int kMinSearchSidePx = 15;
bool Searchable(const cv::Mat& grey) { return std::min(grey.cols, grey.rows) >= kMinSearchSidePx; }

class CheckerboardDetector : public Detector {
 public:
  explicit CheckerboardDetector(const CheckerboardDetectorOptions& options)
      : options_(options), corners_m_(options.layout.InnerCorners()) {}

  std::string name() const override { return "checkerboard"; }

  std::vector<MarkerDetection> Detect(const ImageU8& image,
                                      const CameraIntrinsics& camera) override {
    // The library's edge: Check keeps the options in OpenCV's ranges, so an exception here
    // is an image OpenCV refuses; one line naming the detector, not an uncaught exception.
    try {
      return DetectOpenCv(image, camera);
    } catch (const cv::Exception& e) {
      std::string what = e.what();
      std::replace(what.begin(), what.end(), '\n', ' ');
      throw Error("", "checkerboard", "OpenCV refused the image: " + what);
    }
  }

 private:
  std::vector<MarkerDetection> DetectOpenCv(const ImageU8& image, const CameraIntrinsics& camera) {
    const auto start = std::chrono::steady_clock::now();
    const int64_t pixels = static_cast<int64_t>(image.width()) * image.height();
    if (pixels > options_.max_image_pixels) {
      throw Error("", "checkerboard.max_image_pixels",
                  "the image has " + std::to_string(pixels) + " pixels, above the limit of " +
                      std::to_string(options_.max_image_pixels) + "; raise it to search such images");
    }
    const cv::Mat input(image.height(), image.width(), CV_8UC1, const_cast<uint8_t*>(image.data()));
    // OpenCV finds one board per call. For several boards, each found board is painted over
    // (its outline, one square beyond the outer inner corners, filled with its mean grey) in a
    // copy of the image and the search repeats; the corners of board k are refined and checked
    // on the image with boards 0..k-1 painted out, which leaves board k's own pixels untouched.
    cv::Mat grey = input;
    std::vector<MarkerDetection> detections;
    over_budget_ = false;
    start_ = start;
    for (int board = 0; board < options_.max_boards; ++board) {
      std::vector<Eigen::Vector2d> grid;
      std::optional<MarkerDetection> det = DetectOne(grey, camera, &grid);
      if (BudgetUsed()) over_budget_ = true;
      if (!det) break;
      det->time_ms = MsSince(start);
      detections.push_back(std::move(*det));
      if (over_budget_) break;  // no further board
      if (board + 1 < options_.max_boards) {
        if (grey.data == input.data) grey = input.clone();
        PaintOver(grid, &grey);
      }
    }
    return detections;
  }

  bool LastOverBudget() const override { return over_budget_; }

 private:
  bool BudgetUsed() const {
    return options_.time_budget_ms > 0 &&
           MsSince(start_) >=
               options_.time_budget_ms;
  }

  int ClassicFlags() const {
    int flags = 0;
    if (options_.adaptive_thresh) flags |= cv::CALIB_CB_ADAPTIVE_THRESH;
    if (options_.normalize_image) flags |= cv::CALIB_CB_NORMALIZE_IMAGE;
    if (options_.filter_quads) flags |= cv::CALIB_CB_FILTER_QUADS;
    if (options_.fast_check) flags |= cv::CALIB_CB_FAST_CHECK;
    return flags;
  }

  // The classic search, bounded by search_max_side_px (see the option): on a shrunk copy
  // first, corners mapped back to full-image pixels (OpenCV's pixel centres are integers at
  // both scales); the full image when that finds nothing and the budget allows.
  bool FindClassic(const cv::Mat& grey, const cv::Size& pattern, std::vector<cv::Point2f>* found) {
    const int side = std::max(grey.cols, grey.rows);
    if (options_.search_max_side_px > 0 && side > options_.search_max_side_px) {
      const double f = static_cast<double>(options_.search_max_side_px) / side;
      cv::Mat small;
      cv::resize(grey, small, cv::Size(), f, f, cv::INTER_AREA);
      const double sx = static_cast<double>(grey.cols) / small.cols, sy = static_cast<double>(grey.rows) / small.rows;
      if (Searchable(small) && cv::findChessboardCorners(small, pattern, *found, ClassicFlags())) {
        for (cv::Point2f& p : *found) {
          p = cv::Point2f(static_cast<float>((p.x + 0.5) * sx - 0.5), static_cast<float>((p.y + 0.5) * sy - 0.5));
        }
        return true;
      }
      if (BudgetUsed()) return false;
    }
    return Searchable(grey) && cv::findChessboardCorners(grey, pattern, *found, ClassicFlags());
  }

  std::optional<MarkerDetection> DetectOne(const cv::Mat& grey, const CameraIntrinsics& camera,
                                           std::vector<Eigen::Vector2d>* grid_out) {
    const int cols = options_.layout.squares_x - 1, rows = options_.layout.squares_y - 1;
    const cv::Size pattern(cols, rows);
    std::vector<cv::Point2f> found;
    bool ok = false;
    // Step 1. Find the inner corners.
    if (options_.method == "sb") {
      int flags = 0;
      if (options_.normalize_image) flags |= cv::CALIB_CB_NORMALIZE_IMAGE;
      if (options_.sb_exhaustive) flags |= cv::CALIB_CB_EXHAUSTIVE;
      if (options_.sb_accuracy) flags |= cv::CALIB_CB_ACCURACY;
      ok = Searchable(grey) && cv::findChessboardCornersSB(grey, pattern, found, flags);
    } else {
      ok = FindClassic(grey, pattern, &found);
      // Step 2. Sub-pixel refinement (the paper's cornerSubPix).
      if (ok) {
        int half = options_.subpix_half_window_px;
        if (half == 0) half = AutomaticHalfWindow(found, cols, rows);
        cv::cornerSubPix(grey, found, cv::Size(half, half), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT,
                                          options_.subpix_max_iterations,
                                          options_.subpix_epsilon_px));
      }
    }
    if (!ok || static_cast<int>(found.size()) != cols * rows) return std::nullopt;

    // Step 3. Map OpenCV's order onto corner_<row>_<col>.
    std::vector<Eigen::Vector2d>& grid = *grid_out;
    grid.assign(found.size(), Eigen::Vector2d::Zero());
    if (!Reorder(grey, found, cols, rows, &grid)) return std::nullopt;

    MarkerDetection det;
    det.family = "checkerboard";
    det.id = 0;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (size_t i = 0; i < grid.size(); ++i) {
      det.keypoints.push_back({corners_m_[i].name, grid[i]});
      sum += grid[i];
    }
    det.centre_px = sum / static_cast<double>(grid.size());
    // Step 4. Pose (the board centre is the marker origin).
    if (options_.estimate_pose && camera.fx > 0) {
      std::vector<Eigen::Vector3d> marker_m;
      for (const auto& c : corners_m_) marker_m.push_back(c.marker_m);
      PoseOptions pose_options;
      pose_options.method = options_.pose_method;
      if (SetDetectionPose(grid, marker_m, camera, pose_options, &det)) {
        if (const auto centre = camera.Project(*det.cam_from_marker * Eigen::Vector3d::Zero())) {
          det.centre_px = *centre;
        }
      }
    }
    return det;
  }

  // Fills the board's outline with its mean grey: the four outer inner corners (row-major
  // grid of (squares_y - 1) x (squares_x - 1)), each pushed one square outward along the
  // grid's diagonal (c + (c - diagonal neighbour)), plus a 2 px margin for the blur.
  void PaintOver(const std::vector<Eigen::Vector2d>& grid, cv::Mat* grey) const {
    const int cols = options_.layout.squares_x - 1, rows = options_.layout.squares_y - 1;
    const auto at = [&](int r, int c) { return grid[r * cols + c]; };
    const std::array<std::array<int, 4>, 4> corners = {{{0, 0, 1, 1},
                                                        {0, cols - 1, 1, cols - 2},
                                                        {rows - 1, cols - 1, rows - 2, cols - 2},
                                                        {rows - 1, 0, rows - 2, 1}}};
    const Eigen::Vector2d centre = (at(0, 0) + at(rows - 1, cols - 1)) / 2;
    std::vector<cv::Point> outline;
    for (const auto& k : corners) {
      Eigen::Vector2d p = 2 * at(k[0], k[1]) - at(k[2], k[3]);
      p += 2.0 * (p - centre).normalized();
      outline.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
    }
    cv::Mat mask = cv::Mat::zeros(grey->size(), CV_8UC1);
    cv::fillConvexPoly(mask, outline, cv::Scalar(255));
    grey->setTo(cv::mean(*grey, mask), mask);
  }

  static int AutomaticHalfWindow(const std::vector<cv::Point2f>& p, int cols, int rows) {
    double min_d = std::numeric_limits<double>::infinity();
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const cv::Point2f q = p[r * cols + c];
        if (c + 1 < cols) min_d = std::min(min_d, cv::norm(q - p[r * cols + c + 1]));
        if (r + 1 < rows) min_d = std::min(min_d, cv::norm(q - p[(r + 1) * cols + c]));
      }
    }
    return std::clamp(static_cast<int>(std::floor(0.4 * min_d)), 2, 11);
  }

  // OpenCV grid (rows x cols, index i * cols + j) -> ours. Candidates: (i, j) -> (r, c) with
  // r in {i, rows-1-i}, c in {j, cols-1-j}, and the transposes when cols == rows.
  bool Reorder(const cv::Mat& grey, const std::vector<cv::Point2f>& found, int cols, int rows,
               std::vector<Eigen::Vector2d>* grid) const {
    auto at = [&](int i, int j) {
      return Eigen::Vector2d(found[i * cols + j].x, found[i * cols + j].y);
    };
    struct Map {
      bool transpose, flip_r, flip_c;
    };
    std::vector<Map> maps;
    for (int t = 0; t < (cols == rows ? 2 : 1); ++t) {
      for (int fr = 0; fr < 2; ++fr) {
        for (int fc = 0; fc < 2; ++fc) maps.push_back({t == 1, fr == 1, fc == 1});
      }
    }
    // ours(r, c) for a map.
    auto ours = [&](const Map& m, int r, int c) {
      if (m.flip_r) r = rows - 1 - r;
      if (m.flip_c) c = cols - 1 - c;
      return m.transpose ? at(c, r) : at(r, c);
    };
    std::vector<Map> right_handed;
    for (const Map& m : maps) {
      // Column direction (marker +x) and row direction (marker -y) at the grid's middle.
      const Eigen::Vector2d dc = ours(m, rows - 1, cols - 1) - ours(m, rows - 1, 0) +
                                 ours(m, 0, cols - 1) - ours(m, 0, 0);
      const Eigen::Vector2d dr = ours(m, rows - 1, 0) - ours(m, 0, 0) +
                                 ours(m, rows - 1, cols - 1) - ours(m, 0, cols - 1);
      // Front view: marker x -> image right, marker y -> image up (= -image y), so the image
      // of (x, -y) has cross(dc, dr) > 0 in image coordinates (y down).
      if (dc.x() * dr.y() - dc.y() * dr.x() > 0) right_handed.push_back(m);
    }
    if (right_handed.empty()) return false;
    // Colour of square (0, 0) (black, scene/marker_model.h): centre = corner_0_0 - (half a column step) - (half a row step).
    double best_score = -std::numeric_limits<double>::infinity();
    const Map* best = nullptr;
    for (const Map& m : right_handed) {
      const Eigen::Vector2d c00 = ours(m, 0, 0);
      const Eigen::Vector2d step_c = ours(m, 0, 1) - c00;
      const Eigen::Vector2d step_r = ours(m, 1, 0) - c00;
      const double radius = 0.15 * std::min(step_c.norm(), step_r.norm());
      const double black = MeanGrey(grey, c00 - 0.5 * step_c - 0.5 * step_r, radius);
      const double white = MeanGrey(grey, c00 + 0.5 * step_c - 0.5 * step_r, radius);
      const double score = white - black;  // square (0, 0) black, (0, 1) white
      if (score > best_score) {
        best_score = score;
        best = &m;
      }
    }
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) (*grid)[r * cols + c] = ours(*best, r, c);
    }
    return true;
  }

  CheckerboardDetectorOptions options_;
  std::vector<NamedPoint3d> corners_m_;
  std::chrono::steady_clock::time_point start_;
  bool over_budget_ = false;
};

}  // namespace

void CheckerboardDetectorOptions::CheckInto(OptionCheck* c) const {
  // OpenCV 4.6's findChessboardCorners and findChessboardCornersSB both need more than 2 inner
  // corners in each direction (calibinit.cpp, chessboard.cpp: "Both width and height of the
  // pattern should have bigger than 2").
  if (layout.squares_x < 4 || layout.squares_y < 4 || layout.squares_x > 1000 || layout.squares_y > 1000) {
    c->Fail("squares", "need at least 4 x 4 squares (3 x 3 inner corners, OpenCV's minimum) and at most 1000, got " +
                           std::to_string(layout.squares_x) + " x " + std::to_string(layout.squares_y));
  }
  if (!(layout.square_m > 0) || !(layout.square_m <= 1e3)) {
    c->Fail("square_mm", "must be in (0, 10^6] mm, got " + std::to_string(layout.square_m * 1e3));
  }
  if (method != "classic" && method != "sb") {
    c->Fail("method", "unknown method '" + method + "' (expected classic or sb)");
  }
  c->Within("subpix_half_window_px", subpix_half_window_px, 0, 100);  // 0: automatic
  c->Within("subpix_max_iterations", subpix_max_iterations, 1, 10000);
  c->AtLeast("max_image_pixels", max_image_pixels, int64_t{1});
  c->Above("subpix_epsilon_px", subpix_epsilon_px, 0.0);
  c->AtMost("subpix_epsilon_px", subpix_epsilon_px, 10.0);
  c->Within("max_boards", max_boards, 1, 64);
  c->Within("time_budget_ms", time_budget_ms, 0.0, 1e9);  // 0: none
  if (search_max_side_px != 0 && (search_max_side_px < 64 || search_max_side_px > 65536)) {
    c->Fail("search_max_side_px", "must be 0 (off) or in [64, 65536], got " + std::to_string(search_max_side_px));
  }
}

CheckerboardDetectorOptions ParseCheckerboardOptions(const ConfigNode& node,
                                                     CheckerboardDetectorOptions o) {
  node.CheckKeys({"squares", "inner_corners", "square_mm", "method", "adaptive_thresh",
                  "normalize_image", "filter_quads", "fast_check", "subpix_half_window_px",
                  "subpix_max_iterations", "subpix_epsilon_px", "sb_exhaustive", "sb_accuracy",
                  "estimate_pose", "pose_method", "max_boards", "max_image_pixels",
                  "time_budget_ms", "search_max_side_px"});
  if (node.Has("squares") && node.Has("inner_corners")) {
    throw node.MakeError("inner_corners", "give either squares or inner_corners, not both");
  }
  // Keep the board's physical size (DESIGN §3 size rule) unless square_mm is given.
  const double size_m = o.layout.square_m * o.layout.squares_x;
  auto read_pair = [&](const std::string& key, int offset) {
    const std::vector<double> v = node.Numbers(key, 2);
    for (double x : v) {
      if (x != std::floor(x) || x < 1 || x > 999) {
        throw node.MakeError(key, "expected two positive integers");
      }
    }
    const int x = static_cast<int>(v[0]) + offset, y = static_cast<int>(v[1]) + offset;
    if (x < 4 || y < 4) {
      throw node.MakeError(key, "pattern too small: " + std::to_string(static_cast<int>(v[0])) +
                                    " x " + std::to_string(static_cast<int>(v[1])) +
                                    (offset ? " inner corners" : " squares") +
                                    " (OpenCV needs at least 3 x 3 inner corners, 4 x 4 squares)");
    }
    o.layout.squares_x = x;
    o.layout.squares_y = y;
  };
  if (node.Has("squares")) read_pair("squares", 0);
  if (node.Has("inner_corners")) read_pair("inner_corners", 1);
  o.layout.square_m = size_m / o.layout.squares_x;
  if (node.Has("square_mm")) {
    o.layout.square_m = node.Number("square_mm") * 1e-3;
  }
  o.method = node.Choice("method", {"classic", "sb"}, o.method);
  o.adaptive_thresh = node.Boolean("adaptive_thresh", o.adaptive_thresh);
  o.normalize_image = node.Boolean("normalize_image", o.normalize_image);
  o.filter_quads = node.Boolean("filter_quads", o.filter_quads);
  o.fast_check = node.Boolean("fast_check", o.fast_check);
  // Values are read without ranges here: CheckInto holds them, and its first violation
  // becomes the error, with the key the user wrote.
  o.subpix_half_window_px = node.Integer("subpix_half_window_px", o.subpix_half_window_px);
  o.subpix_max_iterations = node.Integer("subpix_max_iterations", o.subpix_max_iterations);
  o.max_image_pixels = node.Integer64("max_image_pixels", o.max_image_pixels);
  o.subpix_epsilon_px = node.Number("subpix_epsilon_px", o.subpix_epsilon_px);
  o.sb_exhaustive = node.Boolean("sb_exhaustive", o.sb_exhaustive);
  o.sb_accuracy = node.Boolean("sb_accuracy", o.sb_accuracy);
  o.estimate_pose = node.Boolean("estimate_pose", o.estimate_pose);
  o.max_boards = node.Integer("max_boards", o.max_boards);
  o.time_budget_ms = node.Number("time_budget_ms", o.time_budget_ms);
  o.search_max_side_px = node.Integer("search_max_side_px", o.search_max_side_px);
  if (node.Has("pose_method")) {
    o.pose_method = ParsePoseMethod(node.String("pose_method"), node.file(),
                                    node.KeyPath("pose_method"));
  }
  CheckInSection(node.key_path(), [&] { ThrowIfInvalid(o, node.file()); });
  return o;
}

std::unique_ptr<Detector> MakeCheckerboardDetector(const CheckerboardDetectorOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  return std::make_unique<CheckerboardDetector>(options);
}

std::unique_ptr<Detector> CreateCheckerboardDetector(const DetectorRequest& request) {
  CheckerboardDetectorOptions options;
  if (!(request.size_m > 0) || !std::isfinite(request.size_m)) throw Error("", "size_m", "must be finite and > 0");
  options.layout.square_m = request.size_m / options.layout.squares_x;
  if (request.options) options = ParseCheckerboardOptions(*request.options, options);
  ThrowIfInvalid(options);
  return MakeCheckerboardDetector(options);
}

}  // namespace ringsim
