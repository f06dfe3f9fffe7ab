// Scratch analysis: why do the photos' corners reproject worse than the twins'?
#include <Eigen/Dense>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "calib/board_photo.h"
#include "calib/board_view.h"
#include "core/camera_io.h"
#include "detector/pose.h"

using namespace ringsim;
using Eigen::Vector2d;

struct View {
  std::string stem;
  bool train = false;
  std::vector<Vector2d> px;           // detected
  std::vector<Eigen::Vector3d> obj;   // board
  std::vector<int> row, col;
  Rigid3d pose;
  std::vector<Vector2d> res;          // detected - projected
  double rms = 0;
};

static std::vector<Vector2d> Residuals(const View& v, const CameraIntrinsics& cam, const Rigid3d& pose) {
  std::vector<Vector2d> r;
  for (size_t i = 0; i < v.px.size(); ++i) r.push_back(v.px[i] - *cam.Project(pose * v.obj[i]));
  return r;
}
static double Rms(const std::vector<Vector2d>& r) {
  double s = 0; for (auto& x : r) s += x.squaredNorm(); return std::sqrt(s / r.size());
}

static cv::Mat K(const CameraIntrinsics& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}
static cv::Mat D(const CameraIntrinsics& c) {
  cv::Mat d(1, 5, CV_64F); for (int i = 0; i < 5; ++i) d.at<double>(i) = c.distortion[i]; return d;
}
static std::vector<cv::Point2f> P2(const std::vector<Vector2d>& p) {
  std::vector<cv::Point2f> o; for (auto& x : p) o.emplace_back(x.x(), x.y()); return o;
}
static std::vector<cv::Point3f> P3(const std::vector<Eigen::Vector3d>& p) {
  std::vector<cv::Point3f> o; for (auto& x : p) o.emplace_back(x.x(), x.y(), x.z()); return o;
}
// Held-out RMS with OpenCV's model: pose by IPPE + LM (solvePnP iterative from IPPE guess).
static double CvRms(const std::vector<cv::Point3f>& obj, const std::vector<cv::Point2f>& img,
                    const cv::Mat& k, const cv::Mat& d, std::vector<Vector2d>* res = nullptr) {
  cv::Mat rvec, tvec;
  cv::solvePnP(obj, img, k, d, rvec, tvec, false, cv::SOLVEPNP_IPPE);
  cv::solvePnPRefineLM(obj, img, k, d, rvec, tvec);
  std::vector<cv::Point2f> proj;
  cv::projectPoints(obj, rvec, tvec, k, d, proj);
  double s = 0;
  if (res) res->clear();
  for (size_t i = 0; i < img.size(); ++i) {
    const double dx = img[i].x - proj[i].x, dy = img[i].y - proj[i].y;
    s += dx * dx + dy * dy;
    if (res) res->emplace_back(dx, dy);
  }
  return std::sqrt(s / img.size());
}

// Monomials of total degree <= deg in (x, y).
static Eigen::VectorXd Mono(double x, double y, int deg) {
  std::vector<double> m;
  for (int d = 0; d <= deg; ++d) for (int i = 0; i <= d; ++i) m.push_back(std::pow(x, d - i) * std::pow(y, i));
  return Eigen::Map<Eigen::VectorXd>(m.data(), m.size());
}

int main(int argc, char** argv) {
  if (argc < 5) { std::fprintf(stderr, "usage: residuals CAMERA DETCFG TRAINSTEMS(csv) IMAGES...\n"); return 2; }
  const CameraIntrinsics cam = LoadCameraFile(argv[1]);
  BoardDetector bd = LoadBoardDetector(argv[2]);
  std::set<std::string> train;
  { std::stringstream ss(argv[3]); std::string s; while (std::getline(ss, s, ',')) train.insert(s); }
  const auto corners = bd.layout.InnerCorners();
  std::vector<View> views;
  for (int a = 4; a < argc; ++a) {
    cv::Mat g = cv::imread(argv[a], cv::IMREAD_GRAYSCALE | cv::IMREAD_IGNORE_ORIENTATION);
    ImageU8 img(g.cols, g.rows);
    for (int y = 0; y < g.rows; ++y) std::copy(g.ptr<uint8_t>(y), g.ptr<uint8_t>(y) + g.cols, img.row(y));
    auto det = FindBoard(img, cam, bd.layout, *bd.detector);
    if (!det) { std::fprintf(stderr, "%s: no board\n", argv[a]); continue; }
    View v;
    v.stem = std::filesystem::path(argv[a]).stem().string();
    v.train = train.count(v.stem) > 0;
    std::map<std::string, Eigen::Vector3d> by_name;
    for (auto& c : corners) by_name[c.name] = c.marker_m;
    for (auto& k : det->keypoints) {
      v.px.push_back(k.image_px);
      v.obj.push_back(by_name.at(k.name));
      int r, c; std::sscanf(k.name.c_str(), "corner_%d_%d", &r, &c);
      v.row.push_back(r); v.col.push_back(c);
    }
    v.pose = *det->cam_from_marker;
    v.res = Residuals(v, cam, v.pose);
    v.rms = Rms(v.res);
    views.push_back(v);
  }
  const char* mode = std::getenv("MODE") ? std::getenv("MODE") : "all";
  const std::string m(mode);

  // ---- 1. per view: rms, neighbour correlation, per-view smooth fit in board coords.
  if (m == "all" || m == "stats") {
    std::printf("# per view: rms, neighbour corr (adjacent corners), share of residual^2 explained by a\n"
                "# per-view quadratic (6 coeff x 2) in board coords [white-noise expectation 12/(2N) = %.2f]\n",
                12.0 / (2 * corners.size()));
    for (auto& v : views) {
      double num = 0, den = 0; int pairs = 0;
      for (size_t i = 0; i < v.px.size(); ++i) { den += v.res[i].squaredNorm(); }
      den /= v.px.size();
      for (size_t i = 0; i < v.px.size(); ++i)
        for (size_t j = i + 1; j < v.px.size(); ++j)
          if (std::abs(v.row[i] - v.row[j]) + std::abs(v.col[i] - v.col[j]) == 1) { num += v.res[i].dot(v.res[j]); ++pairs; }
      const double corr = num / pairs / den;
      Eigen::MatrixXd A(v.px.size(), 6); Eigen::MatrixXd B(v.px.size(), 2);
      for (size_t i = 0; i < v.px.size(); ++i) {
        A.row(i) = Mono(v.obj[i].x() / 0.1, v.obj[i].y() / 0.1, 2).transpose();
        B.row(i) = v.res[i].transpose();
      }
      Eigen::MatrixXd X = A.colPivHouseholderQr().solve(B);
      const double expl = 1 - (B - A * X).squaredNorm() / B.squaredNorm();
      // mean residual and its direction
      Vector2d mean = Vector2d::Zero(); for (auto& r : v.res) mean += r; mean /= v.res.size();
      std::printf("%s %s rms %.3f  nbr_corr %+.2f  quad_expl %.2f  mean (%+.3f %+.3f)\n", v.stem.c_str(),
                  v.train ? "T" : "H", v.rms, corr, expl, mean.x(), mean.y());
    }
  }
  // ---- 2. residual field in image coords shared by photos: fit on train, apply to held-out.
  if (m == "all" || m == "field") {
    const double hw = cam.width / 2.0, hh = cam.height / 2.0;
    for (int deg = 1; deg <= 5; ++deg) {
      auto fit = [&](bool use_train) {
        std::vector<Eigen::VectorXd> rows; std::vector<Vector2d> rhs;
        for (auto& v : views) if (v.train == use_train)
          for (size_t i = 0; i < v.px.size(); ++i) {
            rows.push_back(Mono((v.px[i].x() - cam.cx) / hw, (v.px[i].y() - cam.cy) / hh, deg));
            rhs.push_back(v.res[i]);
          }
        Eigen::MatrixXd A(rows.size(), rows[0].size()), B(rows.size(), 2);
        for (size_t i = 0; i < rows.size(); ++i) { A.row(i) = rows[i].transpose(); B.row(i) = rhs[i].transpose(); }
        return Eigen::MatrixXd(A.colPivHouseholderQr().solve(B));
      };
      const Eigen::MatrixXd X = fit(true);
      double before = 0, after = 0; int n = 0;
      std::vector<double> b, a;
      for (auto& v : views) {
        if (v.train) continue;
        std::vector<Vector2d> corrected;
        for (size_t i = 0; i < v.px.size(); ++i) {
          Eigen::VectorXd mo = Mono((v.px[i].x() - cam.cx) / hw, (v.px[i].y() - cam.cy) / hh, deg);
          corrected.push_back(v.px[i] - Vector2d(mo.dot(X.col(0)), mo.dot(X.col(1))));
        }
        auto est = EstimatePlanarPose(corrected, v.obj, cam, PoseOptions{});
        const double r = est->best.rms_reprojection_px;
        b.push_back(v.rms); a.push_back(r); before += v.rms; after += r; ++n;
      }
      std::sort(b.begin(), b.end()); std::sort(a.begin(), a.end());
      std::printf("image-field deg %d (%ld coeffs x2), fit on train, held-out: median rms %.3f -> %.3f\n", deg,
                  X.rows(), (b[n / 2 - 1] + b[n / 2]) / 2, (a[n / 2 - 1] + a[n / 2]) / 2);
    }
  }
  // ---- 3. recalibration experiments (train -> held-out, pose-only on held-out).
  if (m == "all" || m == "calib") {
    std::vector<std::vector<cv::Point3f>> tobj; std::vector<std::vector<cv::Point2f>> timg;
    for (auto& v : views) if (v.train) { tobj.push_back(P3(v.obj)); timg.push_back(P2(v.px)); }
    auto heldout = [&](const cv::Mat& k, const cv::Mat& d, const std::vector<cv::Point3f>* obj_override) {
      std::vector<double> r;
      for (auto& v : views) if (!v.train) r.push_back(CvRms(obj_override ? *obj_override : P3(v.obj), P2(v.px), k, d));
      std::sort(r.begin(), r.end()); const size_t n = r.size();
      return n % 2 ? r[n / 2] : (r[n / 2 - 1] + r[n / 2]) / 2;
    };
    std::printf("given calibration: held-out median rms (cv) %.3f\n", heldout(K(cam), D(cam), nullptr));
    struct Case { const char* name; int flags; int ndist; };
    const Case cases[] = {
        {"5-coef fix-aspect (as given)", cv::CALIB_FIX_ASPECT_RATIO, 5},
        {"5-coef free aspect", 0, 5},
        {"k1k2p1p2 (k3 fixed)", cv::CALIB_FIX_K3, 5},
        {"rational", cv::CALIB_RATIONAL_MODEL, 8},
        {"5-coef + thin prism", cv::CALIB_THIN_PRISM_MODEL, 12},
        {"rational + thin prism", cv::CALIB_RATIONAL_MODEL | cv::CALIB_THIN_PRISM_MODEL, 12},
        {"5-coef + tilted", cv::CALIB_TILTED_MODEL, 14},
    };
    for (auto& c : cases) {
      cv::Mat k = K(cam), d = cv::Mat::zeros(1, c.ndist, CV_64F);
      std::vector<cv::Mat> rv, tv;
      const double rms = cv::calibrateCamera(tobj, timg, cv::Size(cam.width, cam.height), k, d, rv, tv,
                                             c.flags);
      std::printf("calib %-30s train rms %.3f  held-out median rms %.3f  f %.1f %.1f c %.1f %.1f\n", c.name,
                  rms, heldout(k, d, nullptr), k.at<double>(0, 0), k.at<double>(1, 1), k.at<double>(0, 2),
                  k.at<double>(1, 2));
    }
    // Board released (non-flat / mis-printed board): calibrateCameraRO.
    for (int flags : {cv::CALIB_FIX_ASPECT_RATIO, cv::CALIB_RATIONAL_MODEL}) {
      cv::Mat k = K(cam), d = cv::Mat::zeros(1, flags == cv::CALIB_RATIONAL_MODEL ? 8 : 5, CV_64F);
      std::vector<cv::Mat> rv, tv; cv::Mat newobj;
      const int fixed = bd.layout.squares_x - 2;  // the top-right corner, as OpenCV's sample
      const double rms = cv::calibrateCameraRO(tobj, timg, cv::Size(cam.width, cam.height), fixed, k, d, rv, tv,
                                               newobj, flags);
      std::vector<cv::Point3f> no(newobj.begin<cv::Point3f>(), newobj.end<cv::Point3f>());
      double dz = 0, dxy = 0;
      for (size_t i = 0; i < no.size(); ++i) {
        dz = std::max<double>(dz, std::abs(no[i].z));
        dxy = std::max<double>(dxy, std::hypot(no[i].x - tobj[0][i].x, no[i].y - tobj[0][i].y));
      }
      std::printf("calibRO %s train rms %.3f held-out median rms %.3f (board max |z| %.2f mm, max xy shift %.2f mm)\n",
                  flags == cv::CALIB_RATIONAL_MODEL ? "rational" : "5-coef", rms, heldout(k, d, &no), dz * 1e3, dxy * 1e3);
    }
  }
  // ---- 4. dump
  if (const char* csv = std::getenv("CSV")) {
    FILE* f = std::fopen(csv, "w");
    std::fprintf(f, "stem,train,row,col,x_px,y_px,dx_px,dy_px,X_m,Y_m\n");
    for (auto& v : views)
      for (size_t i = 0; i < v.px.size(); ++i)
        std::fprintf(f, "%s,%d,%d,%d,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f\n", v.stem.c_str(), v.train, v.row[i], v.col[i],
                     v.px[i].x(), v.px[i].y(), v.res[i].x(), v.res[i].y(), v.obj[i].x(), v.obj[i].y());
    std::fclose(f);
  }
  return 0;
}
