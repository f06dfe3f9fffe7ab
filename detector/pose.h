// One pose backend for every detector: planar targets from 2D-3D correspondences.
//
// Methods (PoseOptions::method):
//  - kEpnpLm:      EPnP then Levenberg-Marquardt (the paper's choice, section 5);
//  - kIppeLm:      IPPE (Collins & Bartoli 2014) giving both planar solutions, each refined by LM;
//  - kIppeSquare:  IPPE_SQUARE for the four corners of a square tag (points in OpenCV order);
// and, with refine_ceres, a Ceres refinement that also returns the 6x6 covariance of
// [rotation (axis-angle, rad), translation (m)] from the reprojection residuals.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/camera.h"
#include "core/rigid3d.h"

namespace ringsim {

enum class PoseMethod { kEpnpLm, kIppeLm, kIppeSquare };

struct PoseOptions {
  PoseMethod method = PoseMethod::kIppeLm;  // see above
  bool refine_ceres = false;                // also compute covariance with Ceres
  bool Check() const { return true; }
};

struct PoseSolution {
  Rigid3d cam_from_marker;
  double rms_reprojection_px = 0;
};

struct PoseEstimate {
  PoseSolution best;                        // lowest reprojection error
  std::optional<PoseSolution> alternative;  // the other planar solution (IPPE), if any
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;  // with refine_ceres
};

// Points: image_px in DESIGN §2's pixel convention, distorted (as observed); marker_m on the
// plane z = 0. Returns nullopt for fewer than 4 points or a degenerate configuration.
std::optional<PoseEstimate> EstimatePlanarPose(const std::vector<Eigen::Vector2d>& image_px,
                                               const std::vector<Eigen::Vector3d>& marker_m,
                                               const CameraIntrinsics& camera,
                                               const PoseOptions& options);

}  // namespace ringsim
