#include "detector/pose.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/option_check.h"

namespace ringsim {

std::string PoseMethodName(PoseMethod method) {
  switch (method) {
    case PoseMethod::kEpnpLm: return "epnp_lm";
    case PoseMethod::kIppeLm: return "ippe_lm";
    case PoseMethod::kIppeSquare: return "ippe_square";
  }
  return "?";
}

PoseMethod ParsePoseMethod(const std::string& name, const std::string& file,
                           const std::string& key) {
  if (name == "epnp_lm") return PoseMethod::kEpnpLm;
  if (name == "ippe_lm") return PoseMethod::kIppeLm;
  if (name == "ippe_square") return PoseMethod::kIppeSquare;
  throw Error(file, key, "unknown pose method '" + name + "' (epnp_lm | ippe_lm | ippe_square)");
}

double RmsReprojectionPx(const std::vector<Eigen::Vector2d>& image_px,
                         const std::vector<Eigen::Vector3d>& marker_m,
                         const CameraIntrinsics& camera, const Rigid3d& cam_from_marker) {
  RINGSIM_CHECK_EQ(image_px.size(), marker_m.size());
  if (image_px.empty()) return 0;
  const double valid_radius = camera.ValidRadius();
  double sum_sq = 0;
  for (size_t i = 0; i < image_px.size(); ++i) {
    const auto projected = camera.Project(cam_from_marker * marker_m[i], valid_radius);
    if (!projected) return std::numeric_limits<double>::infinity();
    sum_sq += (*projected - image_px[i]).squaredNorm();
  }
  return std::sqrt(sum_sq / static_cast<double>(image_px.size()));
}

namespace {

cv::Mat CameraMatrix(const CameraIntrinsics& camera) {
  return (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
}

cv::Mat DistortionVector(const CameraIntrinsics& camera) {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(0, i) = camera.distortion[i];
  return d;
}

Rigid3d FromCv(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r, t;
  rvec.convertTo(r, CV_64F);
  tvec.convertTo(t, CV_64F);
  return Rigid3d::FromRvecTvec(Eigen::Vector3d(r.at<double>(0), r.at<double>(1), r.at<double>(2)),
                               Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
}

void ToCv(const Rigid3d& pose, cv::Mat* rvec, cv::Mat* tvec) {
  const Eigen::Vector3d r = pose.Rvec();
  *rvec = (cv::Mat_<double>(3, 1) << r.x(), r.y(), r.z());
  *tvec = (cv::Mat_<double>(3, 1) << pose.translation.x(), pose.translation.y(),
           pose.translation.z());
}

// Points span a plane (not a line): the second singular value of the centred 2D marker
// coordinates must not vanish relative to the first.
bool IsNonDegenerate(const std::vector<Eigen::Vector3d>& marker_m) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : marker_m) mean += p.head<2>();
  mean /= static_cast<double>(marker_m.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : marker_m) {
    const Eigen::Vector2d d = p.head<2>() - mean;
    scatter += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  const double lo = eig.eigenvalues()(0), hi = eig.eigenvalues()(1);
  return hi > 0 && lo > 1e-10 * hi;
}

// Reprojection residual in distorted pixels for the local parametrisation
// R = Exp(omega) * R0, t = t0 + delta_t (see pose.h).
struct ReprojectionResidual {
  ReprojectionResidual(const Eigen::Vector2d& observed_px, const Eigen::Vector3d& point_cam0,
                       const Eigen::Vector3d& translation0, const CameraIntrinsics& camera)
      : observed_px(observed_px), rotated0(point_cam0), translation0(translation0),
        camera(camera) {}

  template <typename T>
  bool operator()(const T* const omega, const T* const delta_t, T* residual) const {
    const T p0[3] = {T(rotated0.x()), T(rotated0.y()), T(rotated0.z())};
    T p[3];
    ceres::AngleAxisRotatePoint(omega, p0, p);
    for (int k = 0; k < 3; ++k) p[k] += T(translation0[k]) + delta_t[k];
    const T x = p[0] / p[2], y = p[1] / p[2];
    const double k1 = camera.distortion[0], k2 = camera.distortion[1],
                 p1 = camera.distortion[2], p2 = camera.distortion[3], k3 = camera.distortion[4];
    const T r2 = x * x + y * y;
    const T radial = T(1) + r2 * (T(k1) + r2 * (T(k2) + r2 * T(k3)));
    const T xd = x * radial + T(2 * p1) * x * y + T(p2) * (r2 + T(2) * x * x);
    const T yd = y * radial + T(p1) * (r2 + T(2) * y * y) + T(2 * p2) * x * y;
    residual[0] = T(camera.fx) * xd + T(camera.cx) - T(observed_px.x());
    residual[1] = T(camera.fy) * yd + T(camera.cy) - T(observed_px.y());
    return true;
  }

  Eigen::Vector2d observed_px;
  Eigen::Vector3d rotated0;  // R0 * X (marker point rotated by the current estimate)
  Eigen::Vector3d translation0;
  const CameraIntrinsics& camera;
};

struct CeresResult {
  Rigid3d cam_from_marker;
  Eigen::Matrix<double, 6, 6> covariance;
  double sigma_px = 0;
};

// Refines `initial` with Ceres, then linearises at the optimum: covariance =
// sigma^2 (J^T J)^-1 (Gauss-Newton approximation; J is 2N x 6 in px per [rad, m]).
std::optional<CeresResult> RefineCeres(const std::vector<Eigen::Vector2d>& image_px,
                                       const std::vector<Eigen::Vector3d>& marker_m,
                                       const CameraIntrinsics& camera, const Rigid3d& initial,
                                       const PoseOptions& options) {
  Rigid3d current = initial;
  Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
  double sum_sq = 0;
  // Two rounds: solve, re-centre the local parametrisation at the optimum, then evaluate
  // the Jacobian there with omega = 0 (so the covariance is of the reported pose).
  for (int round = 0; round < 2; ++round) {
    double omega[3] = {0, 0, 0}, delta_t[3] = {0, 0, 0};
    ceres::Problem problem;
    const Eigen::Matrix3d r0 = current.RotationMatrix();
    for (size_t i = 0; i < image_px.size(); ++i) {
      auto* cost = new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, 3, 3>(
          new ReprojectionResidual(image_px[i], r0 * marker_m[i], current.translation, camera));
      problem.AddResidualBlock(cost, nullptr, omega, delta_t);
    }
    if (round == 0) {
      ceres::Solver::Options solver_options;
      solver_options.linear_solver_type = ceres::DENSE_QR;
      solver_options.max_num_iterations = options.lm_max_iterations;
      solver_options.function_tolerance = 1e-12;
      solver_options.parameter_tolerance = 1e-12;
      solver_options.gradient_tolerance = 1e-12;
      solver_options.num_threads = 1;
      solver_options.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(solver_options, &problem, &summary);
      // Started at the LM optimum, Ceres may find no valid step at all; then the start
      // stands and only the covariance is computed.
      if (!summary.IsSolutionUsable() || summary.final_cost > summary.initial_cost) continue;
      const Eigen::Vector3d w(omega[0], omega[1], omega[2]);
      const double angle = w.norm();
      Eigen::Matrix3d dr = Eigen::Matrix3d::Identity();
      if (angle > 0) dr = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
      current = Rigid3d(Eigen::Matrix3d(dr * r0),
                        current.translation + Eigen::Vector3d(delta_t[0], delta_t[1], delta_t[2]));
      continue;
    }
    double cost = 0;
    std::vector<double> residuals;
    ceres::CRSMatrix jacobian;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &residuals, nullptr, &jacobian);
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(jacobian.num_rows, jacobian.num_cols);
    for (int row = 0; row < jacobian.num_rows; ++row) {
      for (int k = jacobian.rows[row]; k < jacobian.rows[row + 1]; ++k) {
        j(row, jacobian.cols[k]) = jacobian.values[k];
      }
    }
    // Parameter blocks are ordered as added: omega then delta_t.
    jtj = j.transpose() * j;
    for (double r : residuals) sum_sq += r * r;
  }
  const int dof = 2 * static_cast<int>(image_px.size()) - 6;
  double sigma = options.image_noise_sigma_px;
  if (sigma <= 0) sigma = dof > 0 ? std::sqrt(sum_sq / dof) : 0;
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(jtj);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return std::nullopt;
  CeresResult result;
  result.cam_from_marker = current;
  result.covariance = sigma * sigma * ldlt.solve(Eigen::Matrix<double, 6, 6>::Identity());
  result.sigma_px = sigma;
  return result;
}

}  // namespace

void PoseOptions::CheckInto(OptionCheck* c) const {
  c->Within("lm_max_iterations", lm_max_iterations, 1, 10000);
  c->AtLeast("image_noise_sigma_px", image_noise_sigma_px, 0.0);
}

namespace {

// Step 1's correspondences in OpenCV's types: the marker points, the exactly undistorted image
// points with K applied again (OpenCV's EPnP on planar points is badly conditioned with K = I
// and returns wrong poses) and the observed, distorted ones.
struct PnpPoints {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> undistorted, observed;
};

// Step 1. nullopt when a point cannot be undistorted.
std::optional<PnpPoints> UndistortedPoints(const std::vector<Eigen::Vector2d>& image_px,
                                           const std::vector<Eigen::Vector3d>& marker_m,
                                           const CameraIntrinsics& camera) {
  const double valid_radius = camera.ValidRadius();
  PnpPoints points;
  for (size_t i = 0; i < image_px.size(); ++i) {
    const auto n = camera.Unproject(image_px[i], valid_radius);
    if (!n) return std::nullopt;
    points.undistorted.emplace_back(camera.fx * n->x() + camera.cx, camera.fy * n->y() + camera.cy);
    points.observed.emplace_back(image_px[i].x(), image_px[i].y());
    points.object.emplace_back(marker_m[i].x(), marker_m[i].y(), marker_m[i].z());
  }
  return points;
}

// Step 2. Closed form: one solution (EPnP) or the two planar ones (IPPE, IPPE_SQUARE); with
// the planar guard, EPnP's start and IPPE's.
std::vector<Rigid3d> ClosedFormStarts(const PnpPoints& points, const cv::Mat& k, const PoseOptions& options) {
  std::vector<Rigid3d> starts;
  auto closed_form = [&](int flag) {
    std::vector<cv::Mat> rvecs, tvecs;
    try {
      cv::solvePnPGeneric(points.object, points.undistorted, k, cv::noArray(), rvecs, tvecs, false,
                          static_cast<cv::SolvePnPMethod>(flag));
    } catch (const cv::Exception&) {
      return;  // OpenCV rejects some degenerate inputs by throwing
    }
    for (size_t s = 0; s < rvecs.size(); ++s) starts.push_back(FromCv(rvecs[s], tvecs[s]));
  };
  if (options.method == PoseMethod::kEpnpLm) {
    closed_form(cv::SOLVEPNP_EPNP);
    if (options.epnp_planar_guard) closed_form(cv::SOLVEPNP_IPPE);
  } else {
    closed_form(options.method == PoseMethod::kIppeSquare ? cv::SOLVEPNP_IPPE_SQUARE : cv::SOLVEPNP_IPPE);
  }
  return starts;
}

// One start of step 3: the closed-form solution and its LM refinement.
struct PoseCandidate {
  PoseSolution closed, refined;
};

// Step 3. LM refinement of each start in distorted pixels, sorted by the refined error;
// starts with a non-finite error (NaN rotation of fronto-parallel IPPE, or behind) are left
// out.
std::vector<PoseCandidate> RefinedCandidates(const std::vector<Rigid3d>& starts, const PnpPoints& points,
                                             const std::vector<Eigen::Vector2d>& image_px,
                                             const std::vector<Eigen::Vector3d>& marker_m,
                                             const CameraIntrinsics& camera, const cv::Mat& k,
                                             const PoseOptions& options) {
  const cv::Mat dist = DistortionVector(camera);
  std::vector<PoseCandidate> candidates;
  for (const Rigid3d& start : starts) {
    const double start_rms = RmsReprojectionPx(image_px, marker_m, camera, start);
    if (!std::isfinite(start_rms)) continue;
    PoseCandidate c{{start, start_rms}, {start, start_rms}};
    if (options.refine_lm) {
      cv::Mat rvec, tvec;
      ToCv(start, &rvec, &tvec);
      try {
        cv::solvePnPRefineLM(points.object, points.observed, k, dist, rvec, tvec,
                             cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT,
                                              options.lm_max_iterations, 1e-12));
        const Rigid3d refined = FromCv(rvec, tvec);
        const double rms = RmsReprojectionPx(image_px, marker_m, camera, refined);
        // LM never makes things worse in exact arithmetic; guard against a diverged step.
        if (rms <= start_rms) c.refined = {refined, rms};
      } catch (const cv::Exception&) {
      }
    }
    candidates.push_back(c);
  }
  std::sort(candidates.begin(), candidates.end(), [](const PoseCandidate& a, const PoseCandidate& b) {
    return a.refined.rms_reprojection_px < b.refined.rms_reprojection_px;
  });
  return candidates;
}

// The best candidate and the alternative: the first other candidate in a different minimum,
// else the unrefined second closed-form solution (see pose.h).
PoseEstimate BestAndAlternative(const std::vector<PoseCandidate>& candidates) {
  PoseEstimate estimate;
  estimate.best = candidates[0].refined;
  constexpr double kSameMinimumRad = 1e-6;
  for (size_t i = 1; i < candidates.size() && !estimate.alternative; ++i) {
    if (RotationAngleBetween(candidates[i].refined.cam_from_marker.rotation,
                             estimate.best.cam_from_marker.rotation) > kSameMinimumRad) {
      estimate.alternative = candidates[i].refined;
    }
  }
  for (size_t i = 0; i < candidates.size() && !estimate.alternative; ++i) {
    if (RotationAngleBetween(candidates[i].closed.cam_from_marker.rotation,
                             estimate.best.cam_from_marker.rotation) > kSameMinimumRad) {
      estimate.alternative = candidates[i].closed;
    }
  }
  return estimate;
}

}  // namespace

std::optional<PoseEstimate> EstimatePlanarPose(const std::vector<Eigen::Vector2d>& image_px,
                                               const std::vector<Eigen::Vector3d>& marker_m,
                                               const CameraIntrinsics& camera,
                                               const PoseOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  RINGSIM_CHECK_EQ(image_px.size(), marker_m.size());
  if (image_px.size() < 4) return std::nullopt;
  if (options.method == PoseMethod::kIppeSquare) RINGSIM_CHECK_EQ(image_px.size(), 4u);
  if (!IsNonDegenerate(marker_m)) return std::nullopt;

  // Step 1. Undistort exactly to normalised coordinates for the closed-form solvers.
  const auto points = UndistortedPoints(image_px, marker_m, camera);
  if (!points) return std::nullopt;
  // Step 2. Closed form.
  const cv::Mat k = CameraMatrix(camera);
  const std::vector<Rigid3d> starts = ClosedFormStarts(*points, k, options);
  // Step 3. LM refinement of each start in distorted pixels.
  const std::vector<PoseCandidate> candidates =
      RefinedCandidates(starts, *points, image_px, marker_m, camera, k, options);
  if (candidates.empty()) return std::nullopt;
  PoseEstimate estimate = BestAndAlternative(candidates);

  // Step 4 (optional). Ceres refinement and covariance of the best solution.
  if (options.refine_ceres) {
    const auto refined = RefineCeres(image_px, marker_m, camera, estimate.best.cam_from_marker, options);
    if (refined) {
      const double rms = RmsReprojectionPx(image_px, marker_m, camera, refined->cam_from_marker);
      if (rms <= estimate.best.rms_reprojection_px + 1e-9) estimate.best = {refined->cam_from_marker, rms};
      estimate.covariance = refined->covariance;
      estimate.noise_sigma_px = refined->sigma_px;
    }
  }
  return estimate;
}

bool SetDetectionPose(const std::vector<Eigen::Vector2d>& image_px,
                      const std::vector<Eigen::Vector3d>& marker_m, const CameraIntrinsics& camera,
                      const PoseOptions& options, MarkerDetection* detection) {
  const auto pose = EstimatePlanarPose(image_px, marker_m, camera, options);
  if (!pose) return false;
  detection->cam_from_marker = pose->best.cam_from_marker;
  detection->reprojection_error_px = pose->best.rms_reprojection_px;
  if (pose->alternative) {
    detection->alternative_cam_from_marker = pose->alternative->cam_from_marker;
    detection->alternative_reprojection_error_px = pose->alternative->rms_reprojection_px;
  }
  return true;
}

namespace {
// Intersection of lines p0-p2 and p1-p3 (homogeneous); nullopt when parallel.
std::optional<Eigen::Vector2d> DiagonalIntersection(const std::array<Eigen::Vector2d, 4>& q) {
  const Eigen::Vector3d l1 = q[0].homogeneous().cross(q[2].homogeneous());
  const Eigen::Vector3d l2 = q[1].homogeneous().cross(q[3].homogeneous());
  const Eigen::Vector3d x = l1.cross(l2);
  if (std::abs(x.z()) < 1e-15) return std::nullopt;
  return x.hnormalized();
}
}  // namespace

Eigen::Vector2d SquareCentrePx(const std::array<Eigen::Vector2d, 4>& corners_px,
                               const CameraIntrinsics& camera) {
  const Eigen::Vector2d mean =
      0.25 * (corners_px[0] + corners_px[1] + corners_px[2] + corners_px[3]);
  if (camera.fx > 0 && camera.fy > 0) {
    const double valid_radius = camera.ValidRadius();
    std::array<Eigen::Vector2d, 4> normalised;
    bool ok = true;
    for (int i = 0; i < 4 && ok; ++i) {
      const auto n = camera.Unproject(corners_px[i], valid_radius);
      if (n) normalised[i] = *n; else ok = false;
    }
    if (ok) {
      if (const auto centre = DiagonalIntersection(normalised)) {
        if (const auto px = camera.Project(centre->homogeneous(), valid_radius)) return *px;
      }
    }
  }
  return DiagonalIntersection(corners_px).value_or(mean);
}

}  // namespace ringsim
