#include "calib/board_shape_fit.h"

#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "core/error.h"

namespace ringsim {
namespace {

// A view's pose as Ceres parameters: angle-axis (rad) then translation (m).
struct PoseParams {
  double values[6];
};

PoseParams ToParams(const Rigid3d& cam_from_board) {
  PoseParams p;
  const Eigen::Vector3d rvec = cam_from_board.Rvec();
  for (int k = 0; k < 3; ++k) {
    p.values[k] = rvec[k];
    p.values[3 + k] = cam_from_board.translation[k];
  }
  return p;
}

Rigid3d FromParams(const PoseParams& p) {
  return Rigid3d::FromRvecTvec(Eigen::Vector3d(p.values[0], p.values[1], p.values[2]),
                               Eigen::Vector3d(p.values[3], p.values[4], p.values[5]));
}

// One corner: the pixel residual of the shaped board point through the calibration
// (core/camera.h's model: k1, k2, p1, p2, k3 in OpenCV's order).
struct CornerCost {
  const CameraIntrinsics* camera;
  double half_extent_m;
  int height_degree, inplane_degree, height_terms;
  Eigen::Vector2d printed_m, observed_px;
  const double* fixed_shape;  // non-null: the shape is a constant (pose-only solve)

  template <typename T>
  bool operator()(T const* const* params, T* residual) const {
    const T* pose = params[0];
    std::vector<T> shape_storage;
    const T* shape = nullptr;
    if (fixed_shape) {
      const int n = height_terms + BoardShapeInplaneTerms(inplane_degree);
      for (int i = 0; i < n; ++i) shape_storage.push_back(T(fixed_shape[i]));
      shape = shape_storage.data();
    } else {
      shape = params[1];
    }
    T board[3];
    BoardShapePointT(half_extent_m, height_degree, inplane_degree, shape, shape + height_terms,
                     printed_m, board);
    T cam[3];
    ceres::AngleAxisRotatePoint(pose, board, cam);
    for (int k = 0; k < 3; ++k) cam[k] += pose[3 + k];
    const T x = cam[0] / cam[2], y = cam[1] / cam[2];
    const auto& d = camera->distortion;
    const T r2 = x * x + y * y;
    const T radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    const T xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
    const T yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
    residual[0] = camera->fx * xd + camera->cx - observed_px.x();
    residual[1] = camera->fy * yd + camera->cy - observed_px.y();
    return true;
  }
};

struct Layout {
  int height_degree = 0, inplane_degree = 0;
  int HeightTerms() const { return BoardShapeHeightTerms(height_degree); }
  int Terms() const { return HeightTerms() + BoardShapeInplaneTerms(inplane_degree); }
};

BoardShape MakeShape(const Layout& layout, double half_extent_m, const std::vector<double>& coefficients) {
  BoardShape s;
  s.half_extent_m = half_extent_m;
  s.height_degree = layout.HeightTerms() > 0 ? layout.height_degree : 0;
  s.inplane_degree = layout.inplane_degree;
  s.height_mm.assign(coefficients.begin(), coefficients.begin() + layout.HeightTerms());
  s.inplane_mm.assign(coefficients.begin() + layout.HeightTerms(), coefficients.end());
  return s;
}

ceres::Solver::Options SolverOptions() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = 200;
  o.num_threads = 1;  // the same bytes whatever the machine
  o.logging_type = ceres::SILENT;
  return o;
}

CornerCost MakeCost(const CameraIntrinsics& camera, double half_extent_m, const Layout& layout,
                    const BoardCornerView& view, size_t i, const double* fixed_shape) {
  return CornerCost{&camera,        half_extent_m,        layout.height_degree,
                    layout.inplane_degree, layout.HeightTerms(), view.printed_m[i],
                    view.image_px[i], fixed_shape};
}

// Poses and shape together over `views`; returns the coefficients (poses updated).
std::vector<double> FitShapeCoefficients(const std::vector<const BoardCornerView*>& views,
                                         const CameraIntrinsics& camera, double half_extent_m,
                                         const Layout& layout, std::vector<PoseParams>* poses) {
  std::vector<double> coefficients(layout.Terms(), 0.0);
  if (coefficients.empty()) return coefficients;
  ceres::Problem problem;
  poses->clear();
  for (const BoardCornerView* v : views) poses->push_back(ToParams(v->cam_from_board));
  for (size_t j = 0; j < views.size(); ++j) {
    for (size_t i = 0; i < views[j]->image_px.size(); ++i) {
      auto* cost = new ceres::DynamicAutoDiffCostFunction<CornerCost, 8>(
          new CornerCost(MakeCost(camera, half_extent_m, layout, *views[j], i, nullptr)));
      cost->AddParameterBlock(6);
      cost->AddParameterBlock(static_cast<int>(coefficients.size()));
      cost->SetNumResiduals(2);
      problem.AddResidualBlock(cost, nullptr, (*poses)[j].values, coefficients.data());
    }
  }
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(), &problem, &summary);
  return coefficients;
}

// The pose of one view on a fixed shape; RMS out.
Rigid3d SolvePose(const BoardCornerView& view, const CameraIntrinsics& camera, double half_extent_m,
                  const Layout& layout, const std::vector<double>& coefficients, double* rms_px) {
  PoseParams pose = ToParams(view.cam_from_board);
  ceres::Problem problem;
  for (size_t i = 0; i < view.image_px.size(); ++i) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<CornerCost, 8>(
        new CornerCost(MakeCost(camera, half_extent_m, layout, view, i, coefficients.data())));
    cost->AddParameterBlock(6);
    cost->SetNumResiduals(2);
    problem.AddResidualBlock(cost, nullptr, pose.values);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(), &problem, &summary);
  if (rms_px) *rms_px = std::sqrt(2 * summary.final_cost / std::max<size_t>(1, view.image_px.size()));
  return FromParams(pose);
}

}  // namespace

void BoardShapeFitOptions::CheckInto(OptionCheck* c) const {
  c->Within("max_height_degree", max_height_degree, 0, 6);
  c->Within("max_inplane_degree", max_inplane_degree, 0, 6);
  c->Within("parsimony", parsimony, 0.0, 1.0);
  c->AtLeast("min_views", min_views, 3);
}

BoardCornerView CornerViewOf(const MarkerDetection& board, const CheckerboardLayout& layout) {
  RINGSIM_CHECK(board.cam_from_marker.has_value());
  std::map<std::string, Eigen::Vector2d> printed;
  for (const NamedPoint3d& c : layout.InnerCorners()) printed[c.name] = c.marker_m.head<2>();
  BoardCornerView view;
  for (const DetectedKeypoint& k : board.keypoints) {
    const auto it = printed.find(k.name);
    RINGSIM_CHECK(it != printed.end());
    view.image_px.push_back(k.image_px);
    view.printed_m.push_back(it->second);
  }
  view.cam_from_board = *board.cam_from_marker;
  return view;
}

double CornerGridHalfWidth(const CheckerboardLayout& layout) {
  return 0.5 * layout.square_m * (layout.squares_x - 2);
}

Rigid3d SolveShapedBoardPose(const BoardCornerView& view, const BoardShape& shape,
                             const CameraIntrinsics& camera, double* rms_px) {
  Layout layout{shape.height_degree, shape.inplane_degree};
  std::vector<double> coefficients = shape.height_mm;
  coefficients.insert(coefficients.end(), shape.inplane_mm.begin(), shape.inplane_mm.end());
  if (coefficients.empty()) coefficients.push_back(0);  // the cost reads no entry; data() must exist
  return SolvePose(view, camera, shape.half_extent_m, layout, coefficients, rms_px);
}

BoardShapeFitSummary FitBoardShape(const std::vector<BoardCornerView>& views,
                                   const CameraIntrinsics& camera, double half_extent_m,
                                   const BoardShapeFitOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  BoardShapeFitSummary out;
  out.shape.half_extent_m = half_extent_m;
  for (const auto& v : views) {
    double rms = 0;
    SolveShapedBoardPose(v, out.shape, camera, &rms);
    out.flat_rms_px.push_back(rms);
  }
  out.shaped_rms_px = out.flat_rms_px;
  if (static_cast<int>(views.size()) < options.min_views) return out;

  // Leave-one-photo-out cross-validation of every degree pair.
  std::vector<int> height_degrees = {0};
  for (int d = 2; d <= options.max_height_degree; ++d) height_degrees.push_back(d);
  for (int hd : height_degrees) {
    for (int id = 0; id <= options.max_inplane_degree; ++id) {
      const Layout layout{hd, id};
      double ss = 0;
      size_t n = 0;
      for (size_t leave = 0; leave < views.size(); ++leave) {
        std::vector<const BoardCornerView*> fit;
        for (size_t j = 0; j < views.size(); ++j) {
          if (j != leave) fit.push_back(&views[j]);
        }
        std::vector<PoseParams> poses;
        const BoardShape shape =
            MakeShape(layout, half_extent_m, FitShapeCoefficients(fit, camera, half_extent_m, layout, &poses));
        double rms = 0;
        SolveShapedBoardPose(views[leave], shape, camera, &rms);
        ss += rms * rms * views[leave].image_px.size();
        n += views[leave].image_px.size();
      }
      out.candidates.push_back({hd, id, layout.Terms(), std::sqrt(ss / std::max<size_t>(1, n))});
    }
  }
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : out.candidates) best = std::min(best, c.cv_rms_px);
  const BoardShapeCandidate* chosen = nullptr;
  for (const auto& c : out.candidates) {
    if (c.cv_rms_px <= best * (1 + options.parsimony) &&
        (!chosen || c.terms < chosen->terms || (c.terms == chosen->terms && c.cv_rms_px < chosen->cv_rms_px))) {
      chosen = &c;
    }
  }
  out.flat_cv_rms_px = out.candidates.front().cv_rms_px;
  out.cv_rms_px = chosen->cv_rms_px;

  const Layout layout{chosen->height_degree, chosen->inplane_degree};
  std::vector<const BoardCornerView*> all;
  for (const auto& v : views) all.push_back(&v);
  std::vector<PoseParams> poses;
  const BoardShape fitted =
      MakeShape(layout, half_extent_m, FitShapeCoefficients(all, camera, half_extent_m, layout, &poses));
  bool usable = true;  // a degenerate fit (coefficients out of BoardShape's range) keeps the flat board
  for (const auto* list : {&fitted.height_mm, &fitted.inplane_mm}) {
    for (double c : *list) usable = usable && std::isfinite(c) && std::abs(c) <= 50;
  }
  if (!usable) {
    out.cv_rms_px = out.flat_cv_rms_px;
    return out;
  }
  out.shape = fitted;
  for (size_t j = 0; j < views.size(); ++j) {
    SolveShapedBoardPose(views[j], out.shape, camera, &out.shaped_rms_px[j]);
  }
  return out;
}

}  // namespace ringsim
