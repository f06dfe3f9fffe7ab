// The user's own marker (family image), ChArUco boards and the AprilTag families with data
// outside the border: rendered with exact ground truth and found by their own libraries.
//
// Independent references: cv::QRCodeEncoder draws the image marker's PNG and
// cv::QRCodeDetector reads it back from ringsim's render; cv::aruco::CharucoBoard::draw is
// the pixel layout the charuco model must reproduce; libapriltag (through the apriltag
// detector) and cv::aruco::interpolateCornersCharuco (through the charuco detector) find the
// rendered markers, and their corners are compared with the label.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "core/camera_io.h"
#include "core/config.h"
#include "core/rng.h"
#include "detector/detector.h"
#include "render/image_io.h"
#include "render/label.h"
#include "render/renderer.h"
#include "scene/image_texture.h"
#include "scene/marker_model.h"
#include "tests/test_util.h"
#include "validate/experiment.h"

namespace ringsim {
namespace {

using testing::ErrorOf;
using testing::MakeTempDir;
using testing::SourcePath;

CameraIntrinsics PaperCamera1280() {
  return LoadCameraFile(SourcePath("configs/cameras/jhsm130bs_1280x1024.yaml"));
}

// A facing pose (marker +z toward the camera) tilted by up to max_tilt_rad, rolled at random,
// the marker centre on the ray through `target_px` at `distance_m`.
Rigid3d RandomPose(const CameraIntrinsics& camera, Rng& rng, double max_tilt_rad,
                   const Eigen::Vector2d& target_px, double distance_m) {
  const Eigen::Matrix3d facing = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double tilt = rng.Uniform(0, max_tilt_rad), azimuth = rng.Uniform(-M_PI, M_PI);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0)).toRotationMatrix() *
      facing * Eigen::AngleAxisd(rng.Uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector2d n = *camera.Unproject(target_px);
  return Rigid3d(r, Eigen::Vector3d(n.x(), n.y(), 1).normalized() * distance_m);
}

struct Rendered {
  Scene scene;
  ImageU8 grey;
  nlohmann::json label;
};

Rendered RenderOne(const std::shared_ptr<const MarkerModel>& model, const CameraIntrinsics& camera,
                   const Rigid3d& cam_from_marker, uint64_t seed) {
  Rendered out;
  out.scene.camera = camera;
  MarkerInstance marker;
  marker.model = model;
  marker.cam_from_marker = cam_from_marker;
  out.scene.markers.push_back(marker);
  out.scene.background.reflectance = 0.5;
  RenderOptions options;
  options.sample_seed = seed;
  options.threads = 2;
  out.grey = IdealGrey8(RenderFrame(out.scene, options).radiance);
  out.label = MakeFrameLabel(out.scene, {"x.png", seed, std::nullopt, {1.0}, options});
  return out;
}

Eigen::Vector2d LabelPoint(const nlohmann::json& label, const std::string& name) {
  for (const auto& k : label["markers"][0]["keypoints"]) {
    if (k["name"] == name) return {k["image_px"][0].get<double>(), k["image_px"][1].get<double>()};
  }
  ADD_FAILURE() << "no keypoint " << name;
  return Eigen::Vector2d::Constant(NAN);
}

// ---------------------------------------------------------------------------------------
// The texture sampler.

// The exact mean of a piecewise-constant texture over a box, texel by texel (the reference
// for the summed-area table).
double BruteBoxMean(const ImageF& v, double x0, double y0, double x1, double y1, double outside) {
  double sum = 0;
  for (int j = 0; j < v.height(); ++j) {
    for (int i = 0; i < v.width(); ++i) {
      const double w = std::max(0.0, std::min(x1, i + 0.5) - std::max(x0, i - 0.5));
      const double h = std::max(0.0, std::min(y1, j + 0.5) - std::max(y0, j - 0.5));
      sum += w * h * v(i, j);
    }
  }
  const double area = (x1 - x0) * (y1 - y0);
  const double on = std::max(0.0, std::min(x1, v.width() - 0.5) - std::max(x0, -0.5)) *
                    std::max(0.0, std::min(y1, v.height() - 0.5) - std::max(y0, -0.5));
  return (sum + (area - on) * outside) / area;
}

TEST(ImageTexture, BoxMeanIsTheExactIntegralOverAnyBox) {
  Rng rng(2401);
  for (int trial = 0; trial < 200; ++trial) {
    ImageF values(rng.UniformInt(1, 9), rng.UniformInt(1, 9));
    for (float& v : values.pixels()) v = static_cast<float>(rng.Uniform(0, 1));
    const ImageTexture texture(values);
    const double x0 = rng.Uniform(-2, values.width() + 1), y0 = rng.Uniform(-2, values.height() + 1);
    const double x1 = x0 + rng.Uniform(1e-3, 6), y1 = y0 + rng.Uniform(1e-3, 6);
    const double outside = rng.Uniform(0, 1);
    EXPECT_NEAR(texture.BoxMean(x0, y0, x1, y1, outside),
                BruteBoxMean(values, x0, y0, x1, y1, outside), /*mean_tol=*/1e-9)
        << "trial " << trial;
  }
}

TEST(ImageTexture, ReadsGreyPngsAndRefusesColourOnes) {
  const std::string dir = MakeTempDir("image_texture");
  ImageU8 grey(3, 2);
  for (int i = 0; i < 6; ++i) grey.data()[i] = static_cast<uint8_t>(51 * i);
  WritePng8(dir + "/g8.png", grey);
  const ImageTexture t8 = ReadGreyPngTexture(dir + "/g8.png", "scene.yaml", "markers[0].image");
  ASSERT_EQ(t8.width(), 3);
  ASSERT_EQ(t8.height(), 2);
  for (int i = 0; i < 6; ++i) EXPECT_FLOAT_EQ(t8.values()[static_cast<size_t>(i)], 51.0f * i / 255.0f);
  ImageU16 grey16(2, 2);
  grey16.data()[0] = 0;
  grey16.data()[1] = 65535;
  grey16.data()[2] = 1000;
  grey16.data()[3] = 30000;
  WritePng16(dir + "/g16.png", grey16);
  const ImageTexture t16 = ReadGreyPngTexture(dir + "/g16.png", "scene.yaml", "k");
  EXPECT_FLOAT_EQ(t16.values()[2], static_cast<float>(1000.0 / 65535.0));
  EXPECT_FLOAT_EQ(t16.values()[3], static_cast<float>(30000.0 / 65535.0));

  cv::Mat colour(4, 4, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::imwrite(dir + "/colour.png", colour);
  EXPECT_NE(ErrorOf([&] { ReadGreyPngTexture(dir + "/colour.png", "scene.yaml", "markers[0].image"); })
                .find("scene.yaml:markers[0].image: "),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadGreyPngTexture(dir + "/colour.png", "s", "k"); }).find("colour"),
            std::string::npos);
  {
    std::ofstream(dir + "/junk.png") << "not a png at all";
  }
  EXPECT_NE(ErrorOf([&] { ReadGreyPngTexture(dir + "/junk.png", "s", "k"); }).find("s:k: "),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadGreyPngTexture(dir + "/missing.png", "s", "k"); }).find("no such file"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------
// Family image: a QR code drawn by OpenCV.

// The homography from an image marker's PNG pixel frame (w x h px, centres at integers, so
// its edges at -0.5 and w - 0.5) to the camera image, for a sheet printed width_m wide at
// `pose`, from the four sheet corners alone, solved in double.
Eigen::Matrix3d SheetHomography(const CameraIntrinsics& camera, const Rigid3d& pose, double w,
                                double h, double width_m) {
  const double hx = 0.5 * width_m, hy = 0.5 * width_m * h / w;
  const std::vector<Eigen::Vector2d> texel_corners = {{-0.5, -0.5}, {w - 0.5, -0.5}, {w - 0.5, h - 0.5}, {-0.5, h - 0.5}};
  const std::vector<Eigen::Vector3d> sheet_corners = {{-hx, hy, 0}, {hx, hy, 0}, {hx, -hy, 0}, {-hx, -hy, 0}};
  Eigen::Matrix<double, 8, 8> a;
  Eigen::Matrix<double, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d s = texel_corners[i];
    const Eigen::Vector2d d = *camera.Project(pose * sheet_corners[i]);
    a.row(2 * i) << s.x(), s.y(), 1, 0, 0, 0, -d.x() * s.x(), -d.x() * s.y();
    a.row(2 * i + 1) << 0, 0, 0, s.x(), s.y(), 1, -d.y() * s.x(), -d.y() * s.y();
    b(2 * i) = d.x();
    b(2 * i + 1) = d.y();
  }
  const Eigen::Matrix<double, 8, 1> v = a.fullPivLu().solve(b);
  Eigen::Matrix3d m;
  m << v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7), 1;
  return m;
}

constexpr int kQrScale = 6;  // texels per QR module in the PNG

struct QrImage {
  std::string path;
  int modules = 0;  // symbol side in modules, quiet zone excluded
  int border = 0;   // quiet-zone modules each side in the PNG
  int width_px = 0;
};

QrImage WriteQrPng(const std::string& dir) {
  cv::Mat code;
  cv::QRCodeEncoder::create()->encode("ringsim", code);  // one pixel per module
  // cv::QRCodeEncoder 4.6 surrounds the symbol with a quiet zone; find the symbol's extent.
  int first = code.cols, last = -1;
  for (int y = 0; y < code.rows; ++y) {
    for (int x = 0; x < code.cols; ++x) {
      if (code.at<uint8_t>(y, x) < 128) {
        first = std::min(first, x);
        last = std::max(last, x);
      }
    }
  }
  QrImage qr;
  qr.modules = last - first + 1;
  qr.border = first;
  EXPECT_EQ(code.cols, qr.modules + 2 * qr.border);
  cv::Mat big;
  cv::resize(code, big, cv::Size(), kQrScale, kQrScale, cv::INTER_NEAREST);
  qr.path = dir + "/qr.png";
  qr.width_px = big.cols;
  EXPECT_TRUE(cv::imwrite(qr.path, big));
  return qr;
}

// The QR symbol's four outer corners in the PNG's pixel coordinates (centres at integers, so
// the texel edge between texels k - 1 and k sits at k - 0.5).
std::vector<ImageKeypoint> QrCornerKeypoints(const QrImage& qr) {
  const double a = qr.border * kQrScale - 0.5, b = (qr.border + qr.modules) * kQrScale - 0.5;
  return {{"top_left", {a, a}}, {"top_right", {b, a}}, {"bottom_right", {b, b}}, {"bottom_left", {a, b}}};
}

TEST(ImageMarker, QrCodeRendersAndItsKeypointsProjectExactly) {
  const std::string dir = MakeTempDir("image_marker_qr");
  const QrImage qr = WriteQrPng(dir);
  MarkerSpec spec;
  spec.family = "image";
  spec.size_m = 0.12;
  spec.image_path = qr.path;
  spec.image = std::make_shared<const ImageTexture>(ReadGreyPngTexture(qr.path, "test", "image"));
  spec.image_keypoints = QrCornerKeypoints(qr);
  const auto model = CreateMarkerModel(spec, "test");
  EXPECT_EQ(model->family(), "image");
  EXPECT_DOUBLE_EQ(2 * model->HalfExtent_m().x(), 0.12);

  CameraIntrinsics camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 800;
  camera.cx = 319.5;
  camera.cy = 241.25;
  Rng rng(24);
  cv::QRCodeDetector reader;
  for (int trial = 0; trial < 6; ++trial) {
    const Rigid3d pose = RandomPose(camera, rng, /*max_tilt_rad=*/0.6,
                                    {rng.Uniform(280, 360), rng.Uniform(200, 280)}, rng.Uniform(0.35, 0.5));
    const Rendered r = RenderOne(model, camera, pose, static_cast<uint64_t>(trial));
    // Independent route to the keypoints: the homography from the PNG's pixel frame to the
    // image, fixed by the projected corners of the printed sheet alone.
    const auto map = [&, h = SheetHomography(camera, pose, qr.width_px, qr.width_px, 0.12)](
                         const Eigen::Vector2d& texel) { return Eigen::Vector2d((h * texel.homogeneous()).hnormalized()); };
    for (const ImageKeypoint& k : spec.image_keypoints) {
      const Eigen::Vector2d mapped = map(k.image_px);
      const Eigen::Vector2d label = LabelPoint(r.label, k.name);
      EXPECT_NEAR(label.x(), mapped.x(), /*keypoint_tol_px=*/1e-6) << k.name << " trial " << trial;
      EXPECT_NEAR(label.y(), mapped.y(), /*keypoint_tol_px=*/1e-6) << k.name << " trial " << trial;
    }
    // The render is the code, the right way round: the image at each module's centre has the
    // module's colour (QR codes have no symmetry, so a flip or a turn would fail here), and
    // OpenCV's QR detector finds the symbol where the label's corners are.
    int agree = 0, modules = 0;
    const cv::Mat code_png = cv::imread(qr.path, cv::IMREAD_GRAYSCALE);
    for (int mv = 0; mv < qr.modules + 2 * qr.border; ++mv) {
      for (int mu = 0; mu < qr.modules + 2 * qr.border; ++mu) {
        const Eigen::Vector2d texel((mu + 0.5) * kQrScale - 0.5, (mv + 0.5) * kQrScale - 0.5);
        const Eigen::Vector2d px = map(texel);
        const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
        ASSERT_TRUE(r.grey.Contains(x, y));
        const bool ink = code_png.at<uint8_t>(static_cast<int>(texel.y() + 0.5), static_cast<int>(texel.x() + 0.5)) < 128;
        agree += (r.grey(x, y) < 128) == ink ? 1 : 0;
        ++modules;
      }
    }
    EXPECT_EQ(agree, modules) << "trial " << trial;
    const cv::Mat grey(r.grey.height(), r.grey.width(), CV_8UC1, const_cast<uint8_t*>(r.grey.data()));
    std::vector<cv::Point2f> found;
    ASSERT_TRUE(reader.detect(grey, found)) << "trial " << trial;
    ASSERT_EQ(found.size(), 4u);
    for (const cv::Point2f& f : found) {
      double best = 1e9;
      for (const ImageKeypoint& k : spec.image_keypoints) {
        best = std::min(best, (LabelPoint(r.label, k.name) - Eigen::Vector2d(f.x, f.y)).norm());
      }
      EXPECT_LT(best, /*qr_corner_tol_px=*/2.0) << "trial " << trial;
    }
  }
}

// A STag-like marker drawn by OpenCV's antialiased drawing (a square border and a circle,
// so the PNG has grey edge pixels), not square: its keypoints are the border's outer corners
// and the circle's centre.
TEST(ImageMarker, StagLikeDrawingRendersWithExactKeypoints) {
  const std::string dir = MakeTempDir("image_marker_stag");
  constexpr int kW = 240, kH = 200;
  cv::Mat drawing(kH, kW, CV_8UC1, cv::Scalar(255));
  cv::rectangle(drawing, cv::Point(20, 20), cv::Point(219, 179), cv::Scalar(0), cv::FILLED);
  cv::rectangle(drawing, cv::Point(44, 44), cv::Point(195, 155), cv::Scalar(255), cv::FILLED);
  cv::circle(drawing, cv::Point(120, 100), 40, cv::Scalar(0), cv::FILLED, cv::LINE_AA);
  ASSERT_TRUE(cv::imwrite(dir + "/stag.png", drawing));
  MarkerSpec spec;
  spec.family = "image";
  spec.size_m = 0.15;
  spec.image_path = dir + "/stag.png";
  spec.image = std::make_shared<const ImageTexture>(ReadGreyPngTexture(spec.image_path, "test", "image"));
  spec.image_keypoints = {{"top_left", {19.5, 19.5}}, {"top_right", {219.5, 19.5}},
                          {"bottom_right", {219.5, 179.5}}, {"bottom_left", {19.5, 179.5}},
                          {"circle", {120, 100}}};
  const auto model = CreateMarkerModel(spec, "test");
  EXPECT_NEAR(2 * model->HalfExtent_m().y(), 0.15 * kH / kW, 1e-15);
  CameraIntrinsics camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 900;
  camera.cx = 320.25;
  camera.cy = 239.5;
  Rng rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    const Rigid3d pose = RandomPose(camera, rng, 0.7, {rng.Uniform(280, 360), rng.Uniform(200, 280)}, rng.Uniform(0.5, 0.7));
    const Rendered r = RenderOne(model, camera, pose, static_cast<uint64_t>(trial));
    const Eigen::Matrix3d h = SheetHomography(camera, pose, kW, kH, 0.15);
    auto map = [&](const Eigen::Vector2d& t) { return Eigen::Vector2d((h * t.homogeneous()).hnormalized()); };
    for (const ImageKeypoint& k : spec.image_keypoints) {
      EXPECT_LT((LabelPoint(r.label, k.name) - map(k.image_px)).norm(), /*keypoint_tol_px=*/1e-6)
          << k.name << " trial " << trial;
    }
    // Ink at the circle's centre and on the border, paper in the white ring between them.
    auto grey_at = [&](const Eigen::Vector2d& texel) {
      const Eigen::Vector2d p = map(texel);
      return r.grey(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
    };
    EXPECT_LT(grey_at({120, 100}), 40) << "trial " << trial;
    EXPECT_LT(grey_at({31, 100}), 40) << "trial " << trial;
    EXPECT_GT(grey_at({60, 60}), 200) << "trial " << trial;
  }
}

// A texture finer than the pixels (a one-texel checker, mean grey 1/2) renders as the
// uniform grey it averages to: the sample footprints are box-filtered, so no sample sees a
// single texel. Point samples would scatter each pixel by about 0.45 / sqrt(16) of the
// paper-ink range.
TEST(ImageMarker, FineTextureIsAreaSampledWithoutAliasing) {
  const std::string dir = MakeTempDir("image_marker_fine");
  ImageU8 checker(400, 400);
  for (int y = 0; y < 400; ++y) {
    for (int x = 0; x < 400; ++x) checker(x, y) = (x + y) % 2 ? 255 : 0;
  }
  WritePng8(dir + "/fine.png", checker);
  MarkerSpec spec;
  spec.family = "image";
  spec.size_m = 0.1;
  spec.image_path = dir + "/fine.png";
  spec.image = std::make_shared<const ImageTexture>(ReadGreyPngTexture(spec.image_path, "t", "image"));
  const auto model = CreateMarkerModel(spec, "t");
  CameraIntrinsics camera;
  camera.width = 160;
  camera.height = 120;
  camera.fx = camera.fy = 300;
  camera.cx = 79.5;
  camera.cy = 59.5;
  Rng rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    // 0.1 m at 0.6 m is 50 px: 8 texels a pixel.
    const Rigid3d pose = RandomPose(camera, rng, 0.5, {80, 60}, 0.6);
    Rendered r;
    r.scene.camera = camera;
    r.scene.markers.push_back({model, pose});
    RenderOptions options;
    options.sample_seed = static_cast<uint64_t>(trial);
    options.threads = 2;
    const RenderedFrame frame = RenderFrame(r.scene, options);
    const double expected = 0.5 * (options.paper_reflectance + options.ink_reflectance);
    int inside = 0;
    double worst = 0;
    for (int y = 0; y < camera.height; ++y) {
      for (int x = 0; x < camera.width; ++x) {
        // Pixels whose whole footprint is on the sheet: the centre ray and its 8 neighbours hit it.
        bool all = true;
        for (int dy = -1; dy <= 1 && all; ++dy) {
          for (int dx = -1; dx <= 1 && all; ++dx) {
            all = frame.marker_index.Contains(x + dx, y + dy) && frame.marker_index(x + dx, y + dy) == 0;
          }
        }
        if (!all) continue;
        ++inside;
        worst = std::max(worst, std::abs(frame.radiance(x, y) - expected));
      }
    }
    EXPECT_GT(inside, 300);
    EXPECT_LT(worst, /*grey_tol=*/0.03 * (options.paper_reflectance - options.ink_reflectance))
        << "trial " << trial;
  }
}

std::string WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

TEST(ImageMarker, SceneEntryReadsTheImageBesideTheSceneAndRefusesEscapes) {
  const std::string dir = MakeTempDir("image_marker_scene");
  std::filesystem::create_directories(dir + "/scenes");
  ImageU8 img(20, 10, 255);
  for (int x = 5; x < 15; ++x) img(x, 4) = 0;
  WritePng8(dir + "/scenes/mine.png", img);
  WritePng8(dir + "/outside.png", img);
  auto load = [&](const std::string& body) {
    const std::string path = WriteText(dir + "/scenes/m.yaml", body);
    return CreateMarkerModel(ConfigNode::LoadFile(path).Child("marker"), {});
  };
  const auto model = load(
      "marker: {family: image, image: mine.png, size_mm: 40, id: 3,"
      " keypoints: [{name: a, image_px: [-0.5, -0.5]}, {name: b, image_px: [9.5, 4.5]}]}\n");
  EXPECT_EQ(model->id(), 3);
  ASSERT_EQ(model->Keypoints().size(), 2u);
  // 20 x 10 px printed 40 mm wide: 2 mm a pixel, the sheet 40 x 20 mm; (-0.5, -0.5) is the
  // top-left corner of the sheet, (9.5, 4.5) its centre.
  EXPECT_NEAR(model->Keypoints()[0].marker_m.x(), -0.02, 1e-15);
  EXPECT_NEAR(model->Keypoints()[0].marker_m.y(), 0.01, 1e-15);
  EXPECT_NEAR(model->Keypoints()[1].marker_m.norm(), 0.0, 1e-15);
  EXPECT_NEAR(model->HalfExtent_m().y(), 0.01, 1e-15);
  EXPECT_TRUE(model->IsInk({0.0, 0.001}));  // row 4 of the 10 (v = 4 spans y in [0, 2] mm)
  EXPECT_FALSE(model->IsInk({0.0, -0.003}));

  EXPECT_NE(ErrorOf([&] { load("marker: {family: image, image: ../outside.png, size_mm: 40}\n"); })
                .find("m.yaml:marker.image: '../outside.png' resolves outside"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([&] {
              load("marker: {family: image, image: ../outside.png, size_mm: 40, allow_outside_folder: true}\n");
            }),
            "<no error>");
  EXPECT_NE(ErrorOf([&] {
              load("marker: {family: image, image: mine.png, size_mm: 40, keypoints: [{name: a, image_px: [20, 0]}]}\n");
            }).find("marker.keypoints[0].image_px: must lie on the image"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              load("marker: {family: image, image: mine.png, size_mm: 40,"
                   " keypoints: [{name: a, image_px: [1, 1]}, {name: a, image_px: [2, 2]}]}\n");
            }).find("marker.keypoints[1].name: 'a' given twice"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { load("marker: {family: image, image: nothere.png, size_mm: 40}\n"); })
                .find("m.yaml:marker.image: "),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { load("marker: {family: image, image: mine.png, size_mm: 40, squares: [2, 2]}\n"); })
                .find("squares"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------
// ChArUco.

TEST(Charuco, ModelMatchesOpenCvCharucoBoardDraw) {
  for (const auto& [sx, sy, dictionary] :
       {std::tuple<int, int, std::string>{7, 6, "DICT_4X4_50"}, {5, 7, "DICT_5X5_100"}, {4, 4, "DICT_6X6_50"}}) {
    // Marker ratio 0.75; 168 px is a whole number of pixels per module for markers of 6, 7
    // and 8 modules (4x4, 5x5, 6x6 bits and their border).
    constexpr int kSquarePx = 224, kMarkerPx = 168;
    MarkerSpec spec;
    spec.family = "charuco";
    spec.squares_x = sx;
    spec.squares_y = sy;
    spec.size_m = 0.02 * sx;
    spec.marker_ratio = static_cast<double>(kMarkerPx) / kSquarePx;
    spec.dictionary = dictionary;
    const auto model = CreateMarkerModel(spec, "test");
    const int dict_index = static_cast<int>(
        std::find(ArucoDictionaryNames().begin(), ArucoDictionaryNames().end(), dictionary) -
        ArucoDictionaryNames().begin());
    const auto dict = cv::aruco::getPredefinedDictionary(dict_index);
    const auto board = cv::aruco::CharucoBoard::create(sx, sy, 0.02f, 0.015f, dict);
    cv::Mat drawn;
    board->draw(cv::Size(sx * kSquarePx, sy * kSquarePx), drawn, /*marginSize=*/0, /*borderBits=*/1);
    ASSERT_EQ(drawn.cols, sx * kSquarePx);
    int mismatches = 0;
    const double px_m = 0.02 / kSquarePx;
    for (int y = 0; y < drawn.rows; ++y) {
      for (int x = 0; x < drawn.cols; ++x) {
        const Eigen::Vector2d p((x + 0.5) * px_m - 0.5 * sx * 0.02, 0.5 * sy * 0.02 - (y + 0.5) * px_m);
        const bool ink = drawn.at<uint8_t>(y, x) < 128;
        if (ink != model->IsInk(p)) ++mismatches;
      }
    }
    // OpenCV warps each marker into its square; the module edges fall on pixel edges here, so
    // every pixel centre agrees.
    EXPECT_EQ(mismatches, 0) << sx << "x" << sy << " " << dictionary;
    // Keypoints are OpenCV's chessboard corners, in its id order (board frame: x right, y
    // down from the top-left corner).
    const auto keypoints = model->Keypoints();
    ASSERT_EQ(keypoints.size(), board->chessboardCorners.size());
    for (size_t i = 0; i < keypoints.size(); ++i) {
      const cv::Point3f c = board->chessboardCorners[i];
      EXPECT_NEAR(keypoints[i].marker_m.x(), c.x - 0.5 * sx * 0.02, 1e-7);
      EXPECT_NEAR(keypoints[i].marker_m.y(), 0.5 * sy * 0.02 - c.y, 1e-7);
    }
  }
}

TEST(Charuco, SceneEntryAndErrors) {
  const std::string dir = MakeTempDir("charuco_scene");
  auto load = [&](const std::string& body) {
    return CreateMarkerModel(ConfigNode::LoadFile(WriteText(dir + "/s.yaml", body)).Child("marker"), {});
  };
  const auto model = load("marker: {family: charuco, squares: [5, 7], square_mm: 30, marker_mm: 22, dictionary: DICT_4X4_50}\n");
  EXPECT_EQ(model->family(), "charuco");
  EXPECT_NEAR(model->size_m(), 0.15, 1e-12);
  EXPECT_EQ(model->Keypoints().size(), 4u * 6u);
  EXPECT_NE(ErrorOf([&] { load("marker: {family: charuco, squares: [5, 7], square_mm: 30, marker_mm: 30}\n"); })
                .find("s.yaml:marker.marker_mm: must be below square_mm"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              load("marker: {family: charuco, squares: [12, 12], square_mm: 30, marker_mm: 20, dictionary: DICT_4X4_50}\n");
            }).find("s.yaml:marker.squares: 12 x 12 squares need 72 markers; DICT_4X4_50 has 50"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { load("marker: {family: charuco, squares: [5, 7], size_mm: 150, square_mm: 30, marker_mm: 20}\n"); })
                .find("size_mm"),
            std::string::npos);
}

// Keypoint errors of a built-in detector on renders at 2 m on the paper's 1280 x 1024 camera.
struct DetectorCase {
  std::string detector;
  MarkerSpec spec;
  std::optional<std::string> options_yaml;
};

void ExpectFoundWithinATenthOfAPixelRms(const DetectorCase& c, double max_tilt_rad, uint64_t seed) {
  const CameraIntrinsics camera = PaperCamera1280();
  const auto model = CreateMarkerModel(c.spec, "test");
  DetectorRequest request;
  request.name = c.detector;
  request.size_m = model->size_m();
  const std::string dir = MakeTempDir("marker_families_" + c.detector);
  if (c.options_yaml) request.options = ConfigNode::LoadFile(WriteText(dir + "/d.yaml", *c.options_yaml));
  const auto detector = CreateDetector(request);
  Rng rng(seed);
  double worst = 0, sum_sq = 0;
  int corners = 0;
  constexpr int kTrials = 4;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Rigid3d pose = RandomPose(camera, rng, /*max_tilt_rad=*/max_tilt_rad,
                                    {rng.Uniform(540, 740), rng.Uniform(420, 600)}, /*distance_m=*/2.0);
    const Rendered r = RenderOne(model, camera, pose, seed + static_cast<uint64_t>(trial));
    const auto detections = detector->Detect(r.grey, camera);
    ASSERT_EQ(detections.size(), 1u) << c.detector << " trial " << trial;
    EXPECT_EQ(detections[0].family, model->family());
    EXPECT_EQ(detections[0].id, c.spec.id);
    EXPECT_GE(detections[0].keypoints.size(), 4u);
    double board_sq = 0;
    for (const DetectedKeypoint& k : detections[0].keypoints) {
      const double error = (k.image_px - LabelPoint(r.label, k.name)).norm();
      // cornerSubPix and libapriltag's edge fit scatter single corners of a sharp ideal render
      // by about 0.1 px; twice that is a wrong corner, not noise.
      EXPECT_LE(error, /*keypoint_max_tol_px=*/0.2) << c.detector << " " << k.name << " trial " << trial;
      worst = std::max(worst, error);
      board_sq += error * error;
      sum_sq += error * error;
      ++corners;
    }
    const double board_rms = std::sqrt(board_sq / static_cast<double>(detections[0].keypoints.size()));
    EXPECT_LE(board_rms, /*keypoint_rms_tol_px=*/0.1) << c.detector << " trial " << trial;
    EXPECT_TRUE(detections[0].cam_from_marker.has_value());
  }
  std::printf("%s: %d keypoints at 2 m, RMS error %.4f px, worst %.4f px\n", c.detector.c_str(), corners,
              std::sqrt(sum_sq / corners), worst);

}

TEST(Charuco, DetectorFindsRenderedBoardsAtTwoMetresWithinATenthOfAPixel) {
  DetectorCase c;
  c.detector = "charuco";
  c.spec.family = "charuco";
  c.spec.squares_x = 7;
  c.spec.squares_y = 6;
  c.spec.size_m = 7 * 0.03;
  c.spec.marker_ratio = 0.75;
  ExpectFoundWithinATenthOfAPixelRms(c, /*max_tilt_rad=*/40 * M_PI / 180, 70);
}

TEST(AprilTagFamilies, TagCircle21h7FoundAtTwoMetresWithinATenthOfAPixel) {
  DetectorCase c;
  c.detector = "apriltag";
  c.spec.family = "apriltag";
  c.spec.tag_family = "tagCircle21h7";
  c.spec.id = 11;
  c.spec.size_m = 0.09;
  c.options_yaml = "tag_family: tagCircle21h7\nquad_decimate: 1\n";
  ExpectFoundWithinATenthOfAPixelRms(c, /*max_tilt_rad=*/40 * M_PI / 180, 21);
}

// The charuco detector on images too small or too plain to hold a board: no detection, no
// crash (OpenCV's marker search and interpolation see every size from 1 x 1 up).
TEST(Charuco, DetectorTakesTinyImagesAndChecksItsOptions) {
  DetectorRequest request;
  request.name = "charuco";
  const auto detector = CreateDetector(request);
  Rng rng(3);
  for (int height = 1; height <= 40; height += 3) {
    for (int width = 1; width <= 40; width += 3) {
      CameraIntrinsics camera;
      camera.width = width;
      camera.height = height;
      camera.fx = camera.fy = 1.2 * width;
      camera.cx = (width - 1) / 2.0;
      camera.cy = (height - 1) / 2.0;
      ImageU8 image(width, height);
      for (uint8_t& v : image.pixels()) v = static_cast<uint8_t>(rng.UniformInt(0, 255));
      EXPECT_TRUE(detector->Detect(image, camera).empty());
    }
  }
  const std::string dir = MakeTempDir("charuco_options");
  auto error_of = [&](const std::string& yaml) {
    DetectorRequest bad;
    bad.name = "charuco";
    bad.options = ConfigNode::LoadFile(WriteText(dir + "/c.yaml", yaml));
    return ErrorOf([&] { CreateDetector(bad); });
  };
  EXPECT_NE(error_of("marker_ratio: 1\n").find("c.yaml:marker_ratio"), std::string::npos);
  EXPECT_NE(error_of("dictionary: DICT_9X9\n").find("c.yaml:dictionary: unknown ArUco dictionary"), std::string::npos);
  EXPECT_NE(error_of("squares: [11, 11]\n").find("squares: 11 x 11 squares need 60 markers"), std::string::npos);
  EXPECT_NE(error_of("pose_method: ippe_square\n").find("pose_method"), std::string::npos);
  EXPECT_NE(error_of("min_corners: 2\n").find("c.yaml:min_corners"), std::string::npos);
  EXPECT_NE(error_of("subpix_epsilon_px: 0\n").find("c.yaml:subpix_epsilon_px"), std::string::npos);
}

// An experiment takes image and ChArUco markers like any other: the image is read relative to
// the experiment file, the frame scenes carry the models, and a marker whose family no
// detector looks for is refused by name (no built-in detector finds family image).
TEST(MarkerFamiliesExperiment, ImageAndCharucoMarkersInAnExperiment) {
  const std::string dir = MakeTempDir("marker_families_experiment");
  ImageU8 img(16, 16, 255);
  for (int y = 4; y < 12; ++y) {
    for (int x = 4; x < 12; ++x) img(x, y) = 0;
  }
  WritePng8(dir + "/mine.png", img);
  const std::string head =
      "name: t\nscene: " + SourcePath("configs/experiments/scenes/jhsm_640.yaml") +
      "\nmarkers: [{family: image, image: mine.png, size_mm: 80, keypoints: [{name: c, image_px: [7.5, 7.5]}]},"
      " {family: charuco, squares: [5, 4], square_mm: 20, marker_mm: 15}]\n";
  const Experiment e = LoadExperiment(WriteText(dir + "/exp.yaml", head + "layout: together\ndetectors: [charuco]\nsweep: {distance_m: [2]}\n"));
  const Scene scene = BuildFrameScene(e, PlanFrame(e, 0), nullptr);
  ASSERT_EQ(scene.markers.size(), 2u);
  EXPECT_EQ(scene.markers[0].model->family(), "image");
  EXPECT_EQ(scene.markers[0].model->Keypoints()[0].marker_m.norm(), 0.0);
  EXPECT_EQ(scene.markers[1].model->family(), "charuco");
  EXPECT_NE(ErrorOf([&] { LoadExperiment(WriteText(dir + "/exp2.yaml", head + "detectors: [charuco]\nsweep: {distance_m: [2]}\n")); })
                .find("no detector for marker 0 (family image)"),
            std::string::npos);
}

}  // namespace
}  // namespace ringsim
