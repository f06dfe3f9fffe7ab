// The windows of the ring detector's retries and of its small-marker pass (ring_detector.h).
#include <algorithm>
#include <climits>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "detector/ring_detector_stages.h"

namespace ringsim {
namespace {

// Merged, and only those holding min_seeds_per_window seeds.
std::vector<Window> MergedWithSeeds(std::vector<Window> windows, const std::vector<SmallSeed>& seeds,
                                    int min_seeds_per_window) {
  windows = MergeWindows(std::move(windows));
  windows.erase(std::remove_if(windows.begin(), windows.end(),
                               [&](const Window& b) {
                                 int inside = 0;
                                 for (const SmallSeed& e : seeds) inside += b.Holds(e.centre_px);
                                 return inside < min_seeds_per_window;
                               }),
                windows.end());
  return windows;
}

// Whether a detection covers `p`: within 1.5 times its half size (its largest keypoint
// distance from F) of its centre.
bool CoveredByDetection(const Eigen::Vector2d& p, const std::vector<RingDetection>& detections) {
  bool covered = false;
  for (const RingDetection& r : detections) {
    const MarkerDetection& d = r.detection;
    double extent = 0;
    for (const auto& k : d.keypoints) extent = std::max(extent, (k.image_px - d.centre_px).norm());
    if ((p - d.centre_px).norm() < 1.5 * extent) covered = true;
  }
  return covered;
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

// Rings of step 4 with an outer u <= seed_max_r_o_px (r_o = u), and lone fitted ellipses of
// step 3 with u <= seed_max_r_o_px / 2 (the inner curve of such a ring: r_o = 2 u). Larger lone
// ellipses are no seeds (unless seed_lone_outer): when two outer curves of a small marker
// merge, its inner curves and its other rings survive, and squares of other markers
// (checkerboards, ArUco cells) do not pair into rings.
std::vector<SmallSeed> SmallSeeds(const std::vector<FittedEdge>& fitted, const std::vector<RingCandidate>& rings,
                                  const SmallMarkerOptions& options) {
  std::vector<SmallSeed> seeds;
  const double max_r = options.seed_max_r_o_px;
  std::vector<char> in_ring(fitted.size(), 0);
  for (const RingCandidate& ring : rings) {
    in_ring[ring.outer] = in_ring[ring.inner] = 1;
    const Ellipse& outer = fitted[ring.outer].ellipse;
    if (outer.u_px <= max_r) seeds.push_back({outer.centre_px, outer.u_px});
  }
  for (size_t i = 0; i < fitted.size(); ++i) {
    const Ellipse& e = fitted[i].ellipse;
    if (in_ring[i] || e.u_px > max_r || (e.u_px > 0.5 * max_r && !options.seed_lone_outer)) continue;
    // A lone ellipse centred inside a ring's outer curve is another curve of that ring (a
    // second edge of its ink band), not a ring of its own: the ring says its size already,
    // and r_o = 2 u would give it a window up to 3x too large.
    bool inside_ring = false;
    for (const RingCandidate& ring : rings) {
      const Ellipse& outer = fitted[ring.outer].ellipse;
      if ((e.centre_px - outer.centre_px).squaredNorm() < outer.v_px * outer.v_px) inside_ring = true;
    }
    if (e.u_px <= 0.5 * max_r) {
      seeds.push_back({e.centre_px, 2 * e.u_px, false, inside_ring});
    } else {
      seeds.push_back({e.centre_px, e.u_px, true, inside_ring});
    }
  }
  return seeds;
}

Window WindowAround(const Eigen::Vector2d& centre, double half, int width, int height) {
  Window b{static_cast<int>(std::floor(centre.x() - half)), static_cast<int>(std::floor(centre.y() - half)),
           static_cast<int>(std::ceil(centre.x() + half)) + 1, static_cast<int>(std::ceil(centre.y() + half)) + 1};
  b.x0 = std::max(b.x0, 0);
  b.y0 = std::max(b.y0, 0);
  b.x1 = std::min(b.x1, width);
  b.y1 = std::min(b.y1, height);
  return b;
}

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

void MapFromWindow(const Window& b, int scale, RingDetection* d) {
  const Eigen::Vector2d offset(b.x0, b.y0);
  auto back = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    return Eigen::Vector2d((p.x() - 0.5 * (scale - 1)) / scale, (p.y() - 0.5 * (scale - 1)) / scale) + offset;
  };
  d->detection.centre_px = back(d->detection.centre_px);
  for (auto& k : d->detection.keypoints) k.image_px = back(k.image_px);
  d->detection.reprojection_error_px /= scale;
  d->detection.alternative_reprojection_error_px /= scale;
}

std::optional<std::vector<Window>> RetryWindows(const std::vector<RingCentre>& rings,
                                                const RingDetectorOptions& options, double max_axis_ratio,
                                                int width, int height) {
  std::vector<RingCentre> by_x;
  for (const RingCentre& r : rings) {
    if (r.outer_v_px <= max_axis_ratio * r.outer_u_px) by_x.push_back(r);
  }
  std::sort(by_x.begin(), by_x.end(),
            [](const RingCentre& a, const RingCentre& b) { return a.centre_px.x() < b.centre_px.x(); });
  const double size_ratio = options.retry_max_ring_size_ratio;
  const double reach_per_r_o = options.small.window_radius_per_r_o;
  double max_u = 0;
  for (const RingCentre& r : by_x) max_u = std::max(max_u, r.outer_u_px);
  std::vector<char> paired(by_x.size(), 0);
  for (size_t i = 0; i < by_x.size(); ++i) {  // sweep in x: O(n + pairs within reach)
    for (size_t j = i + 1; j < by_x.size(); ++j) {
      const double dx = by_x[j].centre_px.x() - by_x[i].centre_px.x();
      if (dx > reach_per_r_o * max_u) break;
      const double u_i = by_x[i].outer_u_px, u_j = by_x[j].outer_u_px;
      if (u_i > size_ratio * u_j || u_j > size_ratio * u_i) continue;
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

// The skip test uses the seeds' whole reaches, not the cut windows: cut windows are smaller,
// and on text (digits.png) they then passed the test and the pass upsampled hundreds of
// letters.
std::optional<std::vector<Window>> SmallMarkerWindows(const std::vector<SmallSeed>& seeds,
                                                      const std::vector<RingDetection>& detections,
                                                      const SmallMarkerOptions& options, int width, int height) {
  // Every seed no detection covers (all: each seed's whole reach) and those that open windows
  // (open: cut to where two reaches meet).
  std::vector<Window> all;
  std::vector<RingSeedWindow> open;
  for (const SmallSeed& e : seeds) {
    if (CoveredByDetection(e.centre_px, detections)) continue;
    // The marker reaches |AC| + r_o = 10.5 r_o from any of its ring centres.
    const Window reach = WindowAround(e.centre_px, options.window_radius_per_r_o * e.r_o_px + 4, width, height);
    all.push_back(reach);
    if (!e.ring_curve) open.push_back({e.centre_px, reach});
  }
  const std::vector<Window> reaches = MergedWithSeeds(std::move(all), seeds, options.min_seeds_per_window);
  double area = 0;
  for (const Window& b : reaches) area += b.Area();
  if (static_cast<int>(reaches.size()) > options.max_windows ||
      area > std::max(options.max_area_fraction * width * height,
                      static_cast<double>(options.always_allowed_area_px2))) {
    return std::nullopt;
  }
  return MergedWithSeeds(SmallPassWindows(open, options.min_seeds_per_window), seeds, options.min_seeds_per_window);
}

}  // namespace ringsim
