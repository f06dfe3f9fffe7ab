// How close can the square-tag libraries put their corners? Every ArUco corner refinement
// (with the window, iteration and accuracy settings of SUBPIX) and the libapriltag settings
// that move corners (quad_decimate, quad_sigma, refine_edges), on the same clean 16-spp
// renders, at four marker sizes in pixels, against the frame labels. Prints one row per
// setting and size: worst and median corner error, the mean error along the tag's diagonal
// ("radial", + outward: a refinement that shrinks or grows the quad) and the mean error in
// image x, y (a pixel-convention error moves every corner the same way; a wrong corner order
// gives errors of a side length).
//
// Measured (RINGSIM_REFINEMENT_FRAMES=24 build/tests/baseline_refinement_test: 24 poses per
// size, tilt <= 35 deg, 96 corners per cell; the default run uses 4 poses). Worst / median
// corner error in px at tag sides of 202, 142, 88 and 59 px, then the radial error range:
//
//   aruco    NONE                        1.36/0.631 1.18/0.684 1.34/0.657 1.55/0.692  -0.56..-0.52
//   aruco    SUBPIX w5 it30 acc0.1 (cv)  0.40/0.199 0.39/0.192 0.48/0.191 0.39/0.211  -0.11..-0.10
//   aruco    SUBPIX w5 it100 acc0.001    0.39/0.194 0.36/0.194 0.41/0.186 0.40/0.193  -0.11..-0.10
//   aruco    SUBPIX w3 it100 acc0.001    0.36/0.201 0.32/0.197 0.37/0.197 0.35/0.201  -0.13..-0.13
//   aruco    SUBPIX w8 it100 acc0.001    0.51/0.241 0.47/0.244 0.58/0.239 0.50/0.251  -0.10..-0.09
//   aruco    SUBPIX w12 it100 acc0.001   0.58/0.349 0.70/0.346 0.69/0.325 2.02/0.404  -0.31..-0.10
//   aruco    CONTOUR                     0.83/0.658 0.86/0.652 0.92/0.619 0.79/0.575  -0.65..-0.57
//   aruco    APRILTAG                    0.37/0.124 0.49/0.120 0.39/0.124 0.44/0.125  -0.00..+0.00
//   apriltag dec2 sigma0 refine (default)0.16/0.040 0.19/0.061 0.23/0.061 0.21/0.051  -0.00..+0.01
//   apriltag dec2 sigma0 no refine       1.05/0.244 0.53/0.254 0.64/0.264 0.71/0.278  -0.03..+0.01
//   apriltag dec1 sigma0 refine          0.17/0.039 0.18/0.052 0.24/0.062 0.25/0.060  +0.00..+0.01
//   apriltag dec1 sigma0 no refine       0.37/0.122 0.49/0.122 0.38/0.121 0.44/0.126  -0.00..+0.00
//   apriltag dec1 sigma0.8 refine        0.12/0.025 0.13/0.036 0.16/0.044 0.14/0.031  -0.00..+0.00
//   apriltag dec2 sigma0.8 refine        0.11/0.024 0.13/0.039 0.17/0.038 0.11/0.037  +0.00..+0.01
//   apriltag dec3 sigma0 refine          0.13/0.025 0.13/0.033 0.15/0.041 0.15/0.033  -0.00..+0.00
//
// Mean x, y offsets: below 0.02 px for every refined setting; (-0.08, -0.08) for both OpenCV's
// APRILTAG and libapriltag without refine_edges at decimate 1; (-0.15, -0.17) for libapriltag
// without refine_edges at decimate 2.
//
// So no setting of either library puts every corner within the 0.1 px:
//  - ArUco SUBPIX (cornerSubPix) shrinks the quad by 0.09-0.13 px along the diagonal whatever
//    the window, with a median of 0.19-0.25 px. At the marker's L-shaped outer corner the
//    window holds a single dark quadrant; with symmetric X-corners (the checkerboard) the
//    contributions of the blurred tip cancel, here they do not (that is our reading of the
//    measured inward bias, not something traced inside OpenCV). A window scaled to the module
//    size does not help: w3 to w12 all shrink the quad, larger windows are worse, and a window
//    wider than a module (w12 at 59 px: 10 px modules) sees the code bits (2.0 px). Tighter
//    stopping (acc 0.001, 100 iterations) changes the errors by < 0.07 px.
//  - CONTOUR fits lines to the thresholded pixel contour, which lies inside the edge (radial
//    -0.6 px).
//  - APRILTAG (OpenCV's port of libapriltag's quad fit, without edge refinement) has the same
//    mean offset as libapriltag itself without refine_edges at decimate 1, (-0.08, -0.08) in
//    both: the quad fit's own bias, not our +0.5 px conversion, which the two wrappers apply
//    the same way (asserted below).
//  - libapriltag with refine_edges is good to 0.04-0.06 px in the median, but its worst corner
//    is 0.16-0.25 px at every decimation; quad_sigma 0.8 lowers both (median 0.024-0.044,
//    worst 0.11-0.17) but reaches 0.1 px at no size.
// With refinement the mean offsets are below 0.02 px, and no error is near a side length: the
// pixel-centre conversions (libapriltag +0.5, OpenCV 0) and the corner orders are right.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/rng.h"
#include "detector/detector.h"
#include "render/label.h"
#include "render/renderer.h"
#include "scene/marker_model.h"
#include "scene/scene.h"

namespace ringsim {
namespace {

struct Frame {
  ImageU8 image;
  std::map<std::string, Eigen::Vector2d> label_px;
  double side_px = 0;  // mean projected side of the detection square
};

CameraIntrinsics Camera() {
  CameraIntrinsics camera;
  camera.width = 384;  // the tag stays near the centre: no need for more pixels
  camera.height = 384;
  camera.fx = camera.fy = 800;
  camera.cx = 191.5;
  camera.cy = 191.5;
  return camera;
}

std::vector<Frame> RenderFrames(const std::string& family, double distance_m, int count,
                                uint64_t seed) {
  MarkerSpec spec;
  spec.family = family;
  spec.id = 3;
  spec.size_m = 0.09;
  const auto model = CreateMarkerModel(spec, "test");
  Rng rng(seed);
  std::vector<Frame> frames;
  for (int i = 0; i < count; ++i) {
    const double d2r = M_PI / 180;
    const double axis = rng.Uniform(0, 2 * M_PI);
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(rng.Uniform(0, 35) * d2r, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0)) *
         Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(rng.Uniform(0, 360) * d2r, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    Scene scene;
    scene.camera = Camera();
    scene.markers.push_back(
        {model, Rigid3d(r, Eigen::Vector3d(rng.Uniform(-0.03, 0.03) * distance_m,
                                           rng.Uniform(-0.03, 0.03) * distance_m, distance_m))});
    scene.seed = seed + i;
    RenderOptions render;
    render.samples_per_pixel = 16;
    render.sample_seed = scene.seed;
    render.auxiliary = false;
    Frame f;
    f.image = IdealGrey8(RenderFrame(scene, render).radiance);
    FrameLabelInfo info;
    info.seed = scene.seed;
    info.render = render;
    info.visible_fraction = {1.0};
    const nlohmann::json label = MakeFrameLabel(scene, info);
    for (const auto& k : label.at("markers").at(0).at("keypoints")) {
      f.label_px[k.at("name").get<std::string>()] = {k.at("image_px")[0].get<double>(),
                                                     k.at("image_px")[1].get<double>()};
    }
    const char* corners[4] = {"top_left", "top_right", "bottom_right", "bottom_left"};
    for (int c = 0; c < 4; ++c) {
      f.side_px += 0.25 * (f.label_px[corners[c]] - f.label_px[corners[(c + 1) % 4]]).norm();
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

struct Result {
  int found = 0, frames = 0;
  double worst = 0, median = 0, radial = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
};

Result Measure(const std::string& detector_name, const std::string& yaml,
               const std::vector<Frame>& frames) {
  DetectorRequest request;
  request.name = detector_name;
  request.size_m = 0.09;
  if (!yaml.empty()) request.options = ConfigNode::FromString(yaml, "refinement");
  const auto detector = CreateDetector(request);
  Result r;
  std::vector<double> errors;
  for (const Frame& f : frames) {
    ++r.frames;
    const auto detections = detector->Detect(f.image, Camera());
    if (detections.size() != 1) continue;
    ++r.found;
    const Eigen::Vector2d centre = f.label_px.at("center");
    for (const auto& k : detections[0].keypoints) {
      if (k.name == "center") continue;
      const Eigen::Vector2d e = k.image_px - f.label_px.at(k.name);
      errors.push_back(e.norm());
      r.mean += e;
      r.radial += e.dot((f.label_px.at(k.name) - centre).normalized());
    }
  }
  if (errors.empty()) return r;
  r.mean /= errors.size();
  r.radial /= errors.size();
  std::sort(errors.begin(), errors.end());
  r.worst = errors.back();
  r.median = errors[errors.size() / 2];
  return r;
}

struct Setting {
  std::string detector, name, yaml;
};

TEST(BaselineRefinement, CornerAccuracyTable) {
  const std::vector<Setting> settings = {
      {"aruco", "NONE", "corner_refinement: NONE\n"},
      {"aruco", "SUBPIX w5 it30 acc0.1 (OpenCV)", "corner_refinement: SUBPIX\n"},
      {"aruco", "SUBPIX w5 it100 acc0.001",
       "corner_refinement: SUBPIX\ncorner_refinement_max_iterations: 100\n"
       "corner_refinement_min_accuracy: 0.001\n"},
      {"aruco", "SUBPIX w3 it100 acc0.001",
       "corner_refinement: SUBPIX\ncorner_refinement_win_size: 3\n"
       "corner_refinement_max_iterations: 100\ncorner_refinement_min_accuracy: 0.001\n"},
      {"aruco", "SUBPIX w8 it100 acc0.001",
       "corner_refinement: SUBPIX\ncorner_refinement_win_size: 8\n"
       "corner_refinement_max_iterations: 100\ncorner_refinement_min_accuracy: 0.001\n"},
      {"aruco", "SUBPIX w12 it100 acc0.001",
       "corner_refinement: SUBPIX\ncorner_refinement_win_size: 12\n"
       "corner_refinement_max_iterations: 100\ncorner_refinement_min_accuracy: 0.001\n"},
      {"aruco", "CONTOUR", "corner_refinement: CONTOUR\n"},
      {"aruco", "APRILTAG", "corner_refinement: APRILTAG\n"},
      {"apriltag", "dec2 sigma0 refine (default)", ""},
      {"apriltag", "dec2 sigma0 no refine", "refine_edges: false\n"},
      {"apriltag", "dec1 sigma0 refine", "quad_decimate: 1\n"},
      {"apriltag", "dec1 sigma0 no refine", "quad_decimate: 1\nrefine_edges: false\n"},
      {"apriltag", "dec1 sigma0.8 refine", "quad_decimate: 1\nquad_sigma: 0.8\n"},
      {"apriltag", "dec2 sigma0.8 refine", "quad_sigma: 0.8\n"},
      {"apriltag", "dec3 sigma0 refine", "quad_decimate: 3\n"},
  };
  std::printf("%-9s %-32s %8s %6s %8s %8s %9s %16s\n", "detector", "setting", "side_px", "found",
              "worst", "median", "radial", "mean_xy");
  const char* env_frames = std::getenv("RINGSIM_REFINEMENT_FRAMES");
  const int n = env_frames ? std::max(1, std::atoi(env_frames)) : 4;
  std::map<std::string, std::vector<Result>> results;  // by setting name, one per distance
  for (const double distance : {0.35, 0.5, 0.8, 1.2}) {
    std::map<std::string, std::vector<Frame>> frames;
    frames["aruco"] = RenderFrames("aruco", distance, n, 11);
    frames["apriltag"] = RenderFrames("apriltag", distance, n, 11);
    for (const auto& s : settings) {
      const auto& f = frames[s.detector];
      const Result r = Measure(s.detector, s.yaml, f);
      results[s.name].push_back(r);
      std::printf("%-9s %-32s %8.1f %3d/%-2d %8.3f %8.3f %+9.3f %+7.3f,%+7.3f\n",
                  s.detector.c_str(), s.name.c_str(), f[0].side_px, r.found, r.frames, r.worst,
                  r.median, r.radial, r.mean.x(), r.mean.y());
      EXPECT_EQ(r.found, r.frames) << s.detector << " " << s.name << " at " << distance << " m";
    }
  }
  for (const auto& s : settings) {
    const bool refined = s.name.find("SUBPIX") != std::string::npos ||
                         (s.detector == "apriltag" && s.name.find("no refine") == std::string::npos);
    for (size_t k = 0; k < results[s.name].size(); ++k) {
      const Result& r = results[s.name][k];
      // Conventions: with refinement the corners scatter around the label; a half-pixel
      // convention error would move them all by 0.5 px in x and y.
      if (refined) {
        EXPECT_LT(r.mean.norm(), 0.05) << s.name << " size " << k;
      }
    }
  }
  // OpenCV's APRILTAG refinement is libapriltag's quad fit: after the same +0.5 px conversion
  // both show the same offset (the fit's own), so the conversion is not what causes it.
  for (size_t k = 0; k < results["APRILTAG"].size(); ++k) {
    const Eigen::Vector2d a = results["APRILTAG"][k].mean;
    const Eigen::Vector2d b = results["dec1 sigma0 no refine"][k].mean;
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 0.05) << "size " << k << ": " << a.transpose()
                                                    << " vs " << b.transpose();
    EXPECT_LT(a.norm(), 0.2) << "size " << k;
  }
  // The shipped defaults: libapriltag meets the 0.1 px in the median (not in the
  // worst corner, see above); ArUco SUBPIX in neither.
  for (size_t k = 0; k < results["dec2 sigma0 refine (default)"].size(); ++k) {
    EXPECT_LT(results["dec2 sigma0 refine (default)"][k].median, 0.1) << "size " << k;
    EXPECT_LT(results["SUBPIX w5 it30 acc0.1 (OpenCV)"][k].median, 0.3) << "size " << k;
  }
}

}  // namespace
}  // namespace ringsim
