// One pose backend for every detector: planar targets from 2D-3D correspondences.
//
// Methods (PoseOptions::method):
//  - kEpnpLm:      EPnP then Levenberg-Marquardt (the paper's choice, section 5). OpenCV 4.6's
//                  EPnP picks its control points by PCA and is degenerate for exactly planar
//                  points (opencv issues #4854, #22351): noise-free planar grids come back
//                  tenths of a radian off and LM stays in that basin. With epnp_planar_guard
//                  (default) LM is also started from both IPPE solutions and the lowest error
//                  wins, so the method returns the LM optimum the paper intends; turn it off
//                  to reproduce OpenCV's EPnP+LM as it is;
//  - kIppeLm:      IPPE (Collins & Bartoli 2014) giving both planar solutions, each refined by LM;
//  - kIppeSquare:  IPPE_SQUARE for the four corners of a square tag (points in OpenCV order:
//                  (-h, h), (h, h), (h, -h), (-h, -h), i.e. SquareTagKeypoints' first four);
//                  both solutions, each refined by LM.
// The alternative is the other local minimum. When LM from the second closed-form solution
// falls into the same minimum as the best (no second minimum: the pose is unambiguous), the
// alternative is the unrefined closed-form solution with its (larger) error, so the
// validator can still see how far from ambiguous the frame was;
// and, with refine_ceres, a Ceres refinement of the best solution that also returns the 6x6
// covariance of [omega (rad), translation (m)], where omega is a small rotation vector in the
// camera frame: cam_from_marker_true = (Exp(omega) * R_est, t_est + delta_t). This local
// parametrisation has no wrap-around at angle pi (a tag facing the camera sits there).
//
// Initial solutions are computed from exactly undistorted points (CameraIntrinsics::Unproject,
// Newton to 1e-10 px, rather than cv::undistortPoints' fixed 5 iterations); every LM refinement
// then minimises the reprojection error in the observed, distorted pixels, which is the
// maximum-likelihood pose under isotropic Gaussian pixel noise.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/rigid3d.h"
#include "detector/detection.h"

namespace ringsim {

class OptionCheck;

enum class PoseMethod { kEpnpLm, kIppeLm, kIppeSquare };

// "epnp_lm", "ippe_lm", "ippe_square"; ParsePoseMethod throws Error(file, key, ...) otherwise.
std::string PoseMethodName(PoseMethod method);
PoseMethod ParsePoseMethod(const std::string& name, const std::string& file = "",
                           const std::string& key = "pose_method");

struct PoseOptions {
  PoseMethod method = PoseMethod::kIppeLm;  // see above
  bool refine_lm = true;                    // LM (cv::solvePnPRefineLM) after the closed form
  bool epnp_planar_guard = true;            // kEpnpLm only: also start LM from IPPE (above)
  int lm_max_iterations = 100;              // [1, 10000]
  bool refine_ceres = false;                // also refine with Ceres and compute covariance
  // Pixel noise sigma used to scale the covariance, px (> 0); 0 estimates it from the
  // residuals as sqrt(sum r^2 / (2N - 6)), which is poor for few points (4 corners: 2 dof).
  double image_noise_sigma_px = 0;
  void CheckInto(OptionCheck* check) const;  // the first out-of-range field as (key, reason)
};

struct PoseSolution {
  Rigid3d cam_from_marker;
  double rms_reprojection_px = 0;  // sqrt(mean over points of |projected - observed|^2)
};

struct PoseEstimate {
  PoseSolution best;                        // lowest reprojection error
  std::optional<PoseSolution> alternative;  // the other planar solution (IPPE), if any
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;  // with refine_ceres
  double noise_sigma_px = 0;  // sigma that scaled the covariance (given or estimated)
};

// Points: image_px in DESIGN §2's pixel convention, distorted (as observed); marker_m on the
// plane z = 0. Returns nullopt for fewer than 4 points, a point that cannot be undistorted,
// or a degenerate configuration (collinear points, solver failure).
std::optional<PoseEstimate> EstimatePlanarPose(const std::vector<Eigen::Vector2d>& image_px,
                                               const std::vector<Eigen::Vector3d>& marker_m,
                                               const CameraIntrinsics& camera,
                                               const PoseOptions& options);

// RMS reprojection error of a pose, px (infinity if a point projects behind the camera).
double RmsReprojectionPx(const std::vector<Eigen::Vector2d>& image_px,
                         const std::vector<Eigen::Vector3d>& marker_m,
                         const CameraIntrinsics& camera, const Rigid3d& cam_from_marker);

// Runs EstimatePlanarPose and stores best / alternative and their errors in `detection`.
// Returns false (detection untouched) when no pose could be solved.
bool SetDetectionPose(const std::vector<Eigen::Vector2d>& image_px,
                      const std::vector<Eigen::Vector3d>& marker_m, const CameraIntrinsics& camera,
                      const PoseOptions& options, MarkerDetection* detection);

// Image of a square's centre from its four corners (any cyclic order): the diagonals are
// intersected in undistorted normalised coordinates and the point is distorted back, so it is
// the projection of the centre even with lens distortion. Without usable intrinsics
// (fx <= 0) or when a corner cannot be undistorted, the diagonals are intersected in pixels.
Eigen::Vector2d SquareCentrePx(const std::array<Eigen::Vector2d, 4>& corners_px,
                               const CameraIntrinsics& camera);

}  // namespace ringsim
