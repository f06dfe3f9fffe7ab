// A small supersampling rasteriser for the ring detector's tests and benchmark: planar
// printed sheets (any ink function) under a pinhole camera with exact distortion, box-
// filtered over a regular n x n grid of samples per pixel, optional Gaussian noise.
//
// Independent of render/ (the Embree renderer) on purpose: it is a second implementation of
// the same image formation, so the detector's ground truth does not rest on one code path.
// Pixel convention (DESIGN §2): pixel (x, y) covers [x - 0.5, x + 0.5] x [y - 0.5, y + 0.5].
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>

#include "core/camera.h"
#include "core/image.h"
#include "core/marker_geometry.h"
#include "core/rigid3d.h"
#include "core/rng.h"
#include "scene/marker_model.h"

namespace ringsim::testing {

struct SynthSheet {
  std::function<bool(const Eigen::Vector2d&)> is_ink;  // marker-plane point (m) -> ink
  Eigen::Vector2d half_extent_m{0.05, 0.05};           // the white sheet
  Rigid3d cam_from_marker;
};

inline SynthSheet SheetFromModel(std::shared_ptr<const MarkerModel> model,
                                 const Rigid3d& cam_from_marker) {
  SynthSheet sheet;
  sheet.half_extent_m = model->HalfExtent_m();
  sheet.is_ink = [model](const Eigen::Vector2d& p) { return model->IsInk(p); };
  sheet.cam_from_marker = cam_from_marker;
  return sheet;
}

// Rings at `centres_m` (marker plane), radii of a layout, on a sheet of half side `half_m`.
inline SynthSheet RingsSheet(const std::vector<Eigen::Vector2d>& centres_m, double inner_m,
                             double outer_m, double half_m, const Rigid3d& cam_from_marker) {
  SynthSheet sheet;
  sheet.half_extent_m = Eigen::Vector2d(half_m, half_m);
  sheet.is_ink = [=](const Eigen::Vector2d& p) {
    for (const auto& c : centres_m) {
      const double r2 = (p - c).squaredNorm();
      if (r2 >= inner_m * inner_m && r2 <= outer_m * outer_m) return true;
    }
    return false;
  };
  sheet.cam_from_marker = cam_from_marker;
  return sheet;
}

// The ring marker of (id, size) from core/marker_geometry.h, with a quiet zone of 0.1 S.
inline SynthSheet RingMarkerSheet(int id, double size_m, const Rigid3d& cam_from_marker) {
  const RingLayout layout = *MakeRingLayout(id, size_m);
  std::vector<Eigen::Vector2d> centres;
  for (const auto& c : layout.RingCentres()) centres.push_back(c.head<2>());
  return RingsSheet(centres, layout.inner_radius_m, layout.outer_radius_m, 0.5 * size_m,
                    cam_from_marker);
}

struct SynthOptions {
  int samples_per_side = 4;      // n: n x n samples per pixel
  double background = 0.5;       // reflectance where no sheet is hit
  double paper = 0.9;
  double ink = 0.05;
  double noise_sigma_dn = 0;     // Gaussian noise, grey levels
  uint64_t seed = 1;
};

inline ImageU8 RenderSheets(const CameraIntrinsics& camera, const std::vector<SynthSheet>& sheets,
                            const SynthOptions& options) {
  const int n = options.samples_per_side;
  const double valid_radius = camera.ValidRadius();
  // Pixel boxes of each sheet (projected corners, padded) to skip empty pixels.
  struct Box { int x0, y0, x1, y1; };
  std::vector<Box> boxes;
  for (const auto& s : sheets) {
    double xmin = 1e18, ymin = 1e18, xmax = -1e18, ymax = -1e18;
    bool ok = true;
    for (int k = 0; k < 64 && ok; ++k) {  // sheet border sampled (distortion bends it)
      const double a = (k % 16) / 15.0 * 2 - 1;
      const int side = k / 16;
      Eigen::Vector2d p = side == 0 ? Eigen::Vector2d(a, -1) : side == 1 ? Eigen::Vector2d(a, 1)
                        : side == 2 ? Eigen::Vector2d(-1, a) : Eigen::Vector2d(1, a);
      const Eigen::Vector3d pc =
          s.cam_from_marker * Eigen::Vector3d(p.x() * s.half_extent_m.x(), p.y() * s.half_extent_m.y(), 0);
      const auto px = camera.Project(pc, valid_radius);
      if (!px) { ok = false; break; }
      xmin = std::min(xmin, px->x()); xmax = std::max(xmax, px->x());
      ymin = std::min(ymin, px->y()); ymax = std::max(ymax, px->y());
    }
    if (!ok) { boxes.push_back({0, 0, camera.width - 1, camera.height - 1}); continue; }
    boxes.push_back({std::max(0, static_cast<int>(std::floor(xmin)) - 2),
                     std::max(0, static_cast<int>(std::floor(ymin)) - 2),
                     std::min(camera.width - 1, static_cast<int>(std::ceil(xmax)) + 2),
                     std::min(camera.height - 1, static_cast<int>(std::ceil(ymax)) + 2)});
  }
  std::vector<Rigid3d> marker_from_cam;
  for (const auto& s : sheets) marker_from_cam.push_back(s.cam_from_marker.Inverse());
  ImageF radiance(camera.width, camera.height, static_cast<float>(options.background));
  for (size_t si = 0; si < sheets.size(); ++si) {
    const Box& b = boxes[si];
    for (int y = b.y0; y <= b.y1; ++y) {
      for (int x = b.x0; x <= b.x1; ++x) {
        double sum = 0;
        int hits = 0;
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            const Eigen::Vector2d pixel(x - 0.5 + (sx + 0.5) / n, y - 0.5 + (sy + 0.5) / n);
            Eigen::Vector3d ray;
            if (camera.HasDistortion()) {
              const auto r = camera.UnprojectRay(pixel, valid_radius);
              if (!r) continue;
              ray = *r;
            } else {
              ray = Eigen::Vector3d((pixel.x() - camera.cx) / camera.fx,
                                    (pixel.y() - camera.cy) / camera.fy, 1.0);
            }
            // Nearest sheet along the ray.
            double best_depth = std::numeric_limits<double>::infinity();
            double value = options.background;
            for (size_t k = 0; k < sheets.size(); ++k) {
              const Eigen::Vector3d o = marker_from_cam[k].translation;
              const Eigen::Vector3d d = marker_from_cam[k].rotation * ray;
              if (std::abs(d.z()) < 1e-15) continue;
              const double s = -o.z() / d.z();
              if (!(s > 0) || s >= best_depth) continue;
              const Eigen::Vector2d p = (o + s * d).head<2>();
              if (std::abs(p.x()) > sheets[k].half_extent_m.x() ||
                  std::abs(p.y()) > sheets[k].half_extent_m.y()) continue;
              best_depth = s;
              value = sheets[k].is_ink(p) ? options.ink : options.paper;
            }
            sum += value;
            ++hits;
          }
        }
        if (hits > 0) radiance(x, y) = static_cast<float>(sum / hits);
      }
    }
  }
  ImageU8 out(camera.width, camera.height);
  Rng rng(options.seed);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      double v = 255.0 * radiance(x, y);
      if (options.noise_sigma_dn > 0) v += rng.Normal(0, options.noise_sigma_dn);
      out(x, y) = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return out;
}

// A random floodfill-style image (DESIGN of ring_edges.h: 255 edge, 127 flooded, 0 enclosed):
// each pixel an edge with probability p_edge, flooded with p_flood, else enclosed.
inline ImageU8 RandomFloodfill(Rng& rng, int width, int height, double p_edge, double p_flood) {
  ImageU8 f(width, height);
  for (auto& v : f.pixels()) {
    const double u = rng.Uniform();
    v = u < p_edge ? 255 : (u < p_edge + p_flood ? 127 : 0);
  }
  return f;
}

// The paper's camera (2048 x 2048, fx = fy = 4545.45 px) or a crop of it: a window of
// width x height whose top-left pixel is (x0, y0) of the full sensor.
inline CameraIntrinsics PaperCameraCrop(int x0, int y0, int width, int height) {
  CameraIntrinsics c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 4545.45;
  c.cx = 1023.5 - x0;
  c.cy = 1023.5 - y0;
  return c;
}

// `camera` cropped to the box of the ring marker's 0.12 m square (its quiet zone) at `pose`,
// grown by margin_px and clipped to the sensor: the image is the marker plus a quiet margin.
inline CameraIntrinsics MarkerCrop(const CameraIntrinsics& camera, const Rigid3d& pose, int margin_px = 12) {
  double xmin = 1e9, ymin = 1e9, xmax = -1e9, ymax = -1e9;
  for (double sx : {-0.06, 0.06}) {
    for (double sy : {-0.06, 0.06}) {
      const auto p = camera.Project(pose * Eigen::Vector3d(sx, sy, 0));
      if (!p) continue;
      xmin = std::min(xmin, p->x()), xmax = std::max(xmax, p->x());
      ymin = std::min(ymin, p->y()), ymax = std::max(ymax, p->y());
    }
  }
  const int x0 = std::max(0, static_cast<int>(xmin) - margin_px), y0 = std::max(0, static_cast<int>(ymin) - margin_px);
  const int x1 = std::min(camera.width, static_cast<int>(xmax) + margin_px);
  const int y1 = std::min(camera.height, static_cast<int>(ymax) + margin_px);
  CameraIntrinsics crop = camera;
  crop.width = x1 - x0;
  crop.height = y1 - y0;
  crop.cx -= x0;
  crop.cy -= y0;
  return crop;
}

// Defocus-like blur of a rendered image (OpenCV's Gaussian, sigma in px; 0 leaves it as it is).
inline void GaussianBlurInPlace(ImageU8* image, double sigma_px) {
  if (sigma_px <= 0) return;
  cv::Mat m(image->height(), image->width(), CV_8UC1, image->data());
  cv::GaussianBlur(m, m, cv::Size(0, 0), sigma_px);
}

// A pose facing the camera at distance `distance_m`, tilted by `tilt_rad` about an axis in
// the marker plane at angle `tilt_axis_rad`, rolled by `roll_rad` about the marker normal,
// the marker centre at camera-frame offset (x_m, y_m, distance_m).
inline Rigid3d FacingPose(double distance_m, double tilt_rad, double tilt_axis_rad, double roll_rad,
                          double x_m = 0, double y_m = 0) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  // Marker z toward the camera: rotate by pi about x (DESIGN §6's example pose).
  const Eigen::Matrix3d facing = AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix();
  const Vector3d axis(std::cos(tilt_axis_rad), std::sin(tilt_axis_rad), 0);
  const Eigen::Matrix3d r = facing * AngleAxisd(tilt_rad, axis).toRotationMatrix() *
                            AngleAxisd(roll_rad, Vector3d::UnitZ()).toRotationMatrix();
  return Rigid3d(r, Vector3d(x_m, y_m, distance_m));
}

// One trial of the seeded marker sample that the detector's measurement tests share
// (ring_verify_test, ring_texture_test), on the paper's camera: odd trials at 0.6-5 m
// (log-uniform), even ones at 5-8 m (outer radius 5-8 px), every sixth tilted 66-76 deg (the
// others 0-60), every third with lens distortion; id trial % ids; the camera cropped to the
// marker. Draws four numbers from rng.
struct MarkerTrial {
  double distance_m;
  double tilt_deg;
  int id;
  Rigid3d pose;
  CameraIntrinsics camera;
};
inline MarkerTrial RandomMarkerTrial(Rng& rng, int trial, int ids) {
  const double distance = trial % 2 ? std::exp(rng.Uniform(std::log(0.6), std::log(5.0))) : rng.Uniform(5.0, 8.0);
  const double tilt_deg = trial % 6 == 5 ? rng.Uniform(66, 76) : rng.Uniform(0, 60);
  const Rigid3d pose = FacingPose(distance, tilt_deg * M_PI / 180, rng.Uniform(0, 2 * M_PI),
                                  rng.Uniform(0, 2 * M_PI));
  CameraIntrinsics camera = PaperCameraCrop(0, 0, 2048, 2048);
  if (trial % 3 == 2) camera.distortion = {-0.12, 0.05, 0.0004, -0.0003, 0};
  return {distance, tilt_deg, trial % ids, pose, MarkerCrop(camera, pose)};
}

}  // namespace ringsim::testing
