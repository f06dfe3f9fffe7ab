// Scratch: board shape models fitted with the given intrinsics fixed; judged on held-out photos.
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <Eigen/Dense>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "calib/board_photo.h"
#include "core/camera_io.h"

using namespace ringsim;
using Eigen::Vector2d;

struct View {
  std::string stem; bool train = false;
  std::vector<Vector2d> px; std::vector<Eigen::Vector3d> obj;
  double pose[6];  // angle-axis, t
};
CameraIntrinsics g_cam;
double g_half = 0.1;  // board coordinates normalised by this (m)

// Shape: params layout: [nz height coeffs][nxy in-plane coeffs x 2]
struct ShapeSpec { int zdeg = 0; int xydeg = 0; bool free = false; };
// Monomials of total degree 2..deg (1, X, Y are pose gauge for height).
template <typename T> T IPow(T x, int k) { T r(1); for (int i = 0; i < k; ++i) r *= x; return r; }
template <typename T> void HeightMonos(T x, T y, int deg, std::vector<T>* m) {
  for (int d = 2; d <= deg; ++d) for (int i = 0; i <= d; ++i) m->push_back(IPow(x, d - i) * IPow(y, i));
}
int NumHeight(int deg) { int n = 0; for (int d = 2; d <= deg; ++d) n += d + 1; return n; }
// In-plane: affine beyond similarity (2 params: x-scale vs y-scale, shear) at deg 1, then degree 2..deg monomials x2.
int NumXY(int deg) { if (deg < 1) return 0; int n = 2; for (int d = 2; d <= deg; ++d) n += 2 * (d + 1); return n; }

template <typename T>
void BoardPoint(const ShapeSpec& s, const T* shape, const Eigen::Vector3d& nominal, int index, T* p) {
  T x = T(nominal.x() / g_half), y = T(nominal.y() / g_half);
  if (s.free) {
    p[0] = T(nominal.x()) + shape[3 * index]; p[1] = T(nominal.y()) + shape[3 * index + 1]; p[2] = shape[3 * index + 2];
    return;
  }
  std::vector<T> hm; HeightMonos(x, y, s.zdeg, &hm);
  T h(0); for (size_t i = 0; i < hm.size(); ++i) h += shape[i] * hm[i] * T(1e-3);
  const T* q = shape + hm.size();
  T dx(0), dy(0);
  if (s.xydeg >= 1) {
    dx += q[0] * x; dy += -q[0] * y;  // anisotropic scale
    dx += q[1] * y; dy += q[1] * x;   // symmetric shear
    int k = 2;
    for (int d = 2; d <= s.xydeg; ++d) for (int i = 0; i <= d; ++i) {
      T mono = IPow(x, d - i) * IPow(y, i);
      dx += q[k++] * mono; dy += q[k++] * mono;
    }
  }
  // shape units: height mm, in-plane in mm
  p[0] = T(nominal.x()) + dx * T(1e-3); p[1] = T(nominal.y()) + dy * T(1e-3); p[2] = h;
}
template <typename T> void ProjectT(const T* pose, const T* X, T* uv) {
  T pc[3]; ceres::AngleAxisRotatePoint(pose, X, pc);
  pc[0] += pose[3]; pc[1] += pose[4]; pc[2] += pose[5];
  const T x = pc[0] / pc[2], y = pc[1] / pc[2];
  const auto& d = g_cam.distortion;
  const T r2 = x * x + y * y;
  const T rad = T(1) + T(d[0]) * r2 + T(d[1]) * r2 * r2 + T(d[4]) * r2 * r2 * r2;
  const T xd = x * rad + T(2 * d[2]) * x * y + T(d[3]) * (r2 + T(2) * x * x);
  const T yd = y * rad + T(d[2]) * (r2 + T(2) * y * y) + T(2 * d[3]) * x * y;
  uv[0] = T(g_cam.fx) * xd + T(g_cam.cx); uv[1] = T(g_cam.fy) * yd + T(g_cam.cy);
}
struct Cost {
  ShapeSpec s; Eigen::Vector3d nominal; Vector2d obs; int index;
  template <typename T> bool operator()(T const* const* params, T* r) const {
    const T* pose = params[0]; const T* shape = params[1];
    T X[3]; BoardPoint(s, shape, nominal, index, X);
    T uv[2]; ProjectT(pose, X, uv);
    r[0] = uv[0] - T(obs.x()); r[1] = uv[1] - T(obs.y()); return true;
  }
};
struct PoseOnlyCost {
  ShapeSpec s; Eigen::Vector3d nominal; Vector2d obs; int index; const double* shape;
  template <typename T> bool operator()(const T* pose, T* r) const {
    std::vector<T> sh; int n = s.free ? 3 * 54 : NumHeight(s.zdeg) + NumXY(s.xydeg);
    for (int i = 0; i < n; ++i) sh.push_back(T(shape[i]));
    T X[3]; BoardPoint(s, sh.data(), nominal, index, X);
    T uv[2]; ProjectT(pose, X, uv);
    r[0] = uv[0] - T(obs.x()); r[1] = uv[1] - T(obs.y()); return true;
  }
};

static double Median(std::vector<double> v) { std::sort(v.begin(), v.end()); size_t n = v.size(); return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2; }

int NumShape(const ShapeSpec& s, size_t npts) { return s.free ? 3 * npts : std::max(1, NumHeight(s.zdeg) + NumXY(s.xydeg)); }

// Fit shape on views with train==use_train; returns shape and train RMS.
std::vector<double> FitShape(std::vector<View>& views, const ShapeSpec& s, bool use_train, double* rms) {
  const size_t npts = views[0].obj.size();
  std::vector<double> shape(NumShape(s, npts), 0.0);
  ceres::Problem problem;
  int nres = 0;
  for (auto& v : views) {
    if (v.train != use_train) continue;
    for (size_t i = 0; i < v.px.size(); ++i) {
      auto* c = new ceres::DynamicAutoDiffCostFunction<Cost, 8>(new Cost{s, v.obj[i], v.px[i], (int)i});
      c->AddParameterBlock(6); c->AddParameterBlock(shape.size()); c->SetNumResiduals(2);
      problem.AddResidualBlock(c, nullptr, v.pose, shape.data());
      ++nres;
    }
  }
  if (s.free) {  // gauge: fix 3 points' x, y, z... simpler: fix corner 0 fully, corner 8 fully, corner 45 z
    // use SubsetManifold-like: set constant via bounds
    for (int idx : {0, 8, 45}) for (int k = 0; k < 3; ++k) {
      problem.SetParameterLowerBound(shape.data(), 3 * idx + k, -1e-12);
      problem.SetParameterUpperBound(shape.data(), 3 * idx + k, 1e-12);
    }
  }
  if (NumHeight(s.zdeg) + NumXY(s.xydeg) == 0 && !s.free) problem.SetParameterBlockConstant(shape.data());
  ceres::Solver::Options o; o.max_num_iterations = 200; o.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary sum; ceres::Solve(o, &problem, &sum);
  *rms = std::sqrt(2 * sum.final_cost / nres);
  return shape;
}
double g_last_corr = 0;
double ViewRms(View v, const ShapeSpec& s, const std::vector<double>& shape) {
  ceres::Problem problem;
  for (size_t i = 0; i < v.px.size(); ++i)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PoseOnlyCost, 2, 6>(new PoseOnlyCost{s, v.obj[i], v.px[i], (int)i, shape.data()}), nullptr, v.pose);
  ceres::Solver::Options o; o.max_num_iterations = 100; ceres::Solver::Summary sum; ceres::Solve(o, &problem, &sum);
  std::vector<Vector2d> res;
  for (size_t i = 0; i < v.px.size(); ++i) { double r[2]; PoseOnlyCost c{s, v.obj[i], v.px[i], (int)i, shape.data()}; c(v.pose, r); res.emplace_back(r[0], r[1]); }
  double num = 0, den = 0; int pairs = 0;
  for (auto& r : res) den += r.squaredNorm(); den /= res.size();
  for (size_t i = 0; i < res.size(); ++i) for (size_t j = i + 1; j < res.size(); ++j) {
    const int ri = i / 9, ci = i % 9, rj = j / 9, cj = j % 9;
    if (std::abs(ri - rj) + std::abs(ci - cj) == 1) { num += res[i].dot(res[j]); ++pairs; }
  }
  g_last_corr = num / pairs / den;
  return std::sqrt(2 * sum.final_cost / v.px.size());
}

int main(int argc, char** argv) {
  g_cam = LoadCameraFile(argv[1]);
  BoardDetector bd = LoadBoardDetector(argv[2]);
  std::set<std::string> train; { std::stringstream ss(argv[3]); std::string s; while (std::getline(ss, s, ',')) train.insert(s); }
  const auto corners = bd.layout.InnerCorners();
  std::map<std::string, Eigen::Vector3d> by_name; for (auto& c : corners) by_name[c.name] = c.marker_m;
  g_half = bd.layout.square_m * (bd.layout.squares_x - 2) / 2;
  std::vector<View> views;
  for (int a = 4; a < argc; ++a) {
    cv::Mat g = cv::imread(argv[a], cv::IMREAD_GRAYSCALE);
    ImageU8 img(g.cols, g.rows);
    for (int y = 0; y < g.rows; ++y) std::copy(g.ptr<uint8_t>(y), g.ptr<uint8_t>(y) + g.cols, img.row(y));
    auto det = FindBoard(img, g_cam, bd.layout, *bd.detector);
    if (!det) continue;
    View v; v.stem = std::filesystem::path(argv[a]).stem().string(); v.train = train.count(v.stem) > 0;
    for (auto& k : det->keypoints) { v.px.push_back(k.image_px); v.obj.push_back(by_name.at(k.name)); }
    Eigen::AngleAxisd aa(det->cam_from_marker->rotation);
    Eigen::Vector3d w = aa.angle() * aa.axis();
    for (int k = 0; k < 3; ++k) { v.pose[k] = w[k]; v.pose[3 + k] = det->cam_from_marker->translation[k]; }
    views.push_back(v);
  }
  struct Case { const char* name; ShapeSpec s; };
  std::vector<Case> cases = std::getenv("ONLY") ? std::vector<Case>{{"flat", {0, 0, false}}, {"height2+inplane3", {2, 3, false}}} : std::vector<Case>{{"flat", {0, 0, false}}, {"height deg2", {2, 0, false}}, {"height deg3", {3, 0, false}},
                             {"height deg4", {4, 0, false}}, {"height deg5", {5, 0, false}}, {"in-plane affine", {0, 1, false}},
                             {"in-plane deg2", {0, 2, false}}, {"in-plane deg3", {0, 3, false}},
                             {"height2+affine", {2, 1, false}}, {"height3+affine", {3, 1, false}}, {"height4+affine", {4, 1, false}},
                             {"height3+inplane3", {3, 3, false}},
                             {"free xyz per corner", {0, 0, true}}, {"height2+inplane3", {2, 3, false}}};
  if (std::getenv("CV")) {
    for (int zd : {0, 2, 3, 4}) for (int xd : {0, 1, 2, 3, 4}) {
      ShapeSpec sp{zd, xd, false};
      double ss = 0; int n = 0;
      std::vector<std::string> tstems; for (auto& v : views) if (v.train) tstems.push_back(v.stem);
      for (auto& leave : tstems) {
        std::vector<View> vs;
        for (auto v : views) if (v.train) { if (v.stem == leave) v.train = false; vs.push_back(v); }
        double trms; auto shape = FitShape(vs, sp, true, &trms);
        for (auto& v : vs) if (!v.train) { double r = ViewRms(v, sp, shape); ss += r * r; ++n; }
      }
      std::vector<View> vs = views; double trms; auto shape = FitShape(vs, sp, true, &trms);
      std::vector<double> h; for (auto& v : vs) if (!v.train) h.push_back(ViewRms(v, sp, shape));
      std::printf("height %d inplane %d: LOO-CV rms over fit photos %.4f   held-out median %.3f\n", zd, xd, std::sqrt(ss / n), Median(h));
    }
    return 0;
  }
  for (auto& c : cases) {
    std::vector<View> vs = views;
    double trms; auto shape = FitShape(vs, c.s, true, &trms);
    std::vector<double> h, t;
    for (auto& v : vs) (v.train ? t : h).push_back(ViewRms(v, c.s, shape));
    // Also the same shape fitted on the held-out photos (consistency of the shape itself).
    std::vector<View> vs2 = views; double hrms; auto shape2 = FitShape(vs2, c.s, false, &hrms);
    std::printf("%-22s params %3zu  train median %.3f  held-out median %.3f   (fit on held-out: its rms %.3f)  coeffs:",
                c.name, shape.size(), Median(t), Median(h), hrms);
    if (!c.s.free) { for (size_t i = 0; i < shape.size(); ++i) std::printf(" %+.3f/%+.3f", shape[i], shape2[i]); }
    std::printf("\n");
    if (std::getenv("PERVIEW")) for (auto& v : vs) { const double r = ViewRms(v, c.s, shape); std::printf("   %s %s rms %.3f nbr_corr %+.2f\n", v.stem.c_str(), v.train ? "T" : "H", r, g_last_corr); }
  }
}
