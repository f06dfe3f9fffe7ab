// Cross-checks of the marker models against the real libraries: each tag is rasterised
// fronto-parallel straight from IsInk (pixel edges on module edges, a plain loop), and
// libapriltag / cv::aruco / cv::findChessboardCorners must find the right id with their
// corners where Keypoints() says. This pins bit order, orientation (no mirror, no
// rotation) and the y-up marker frame, independently of the renderer.
#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "scene/marker_model.h"

namespace ringsim {
namespace {

// A fronto-parallel raster of the sheet: pixel (u, v) centre <-> marker point
// (-hx + (u + 0.5) p, hy - (v + 0.5) p), p = pixel pitch; `pad_px` grey pixels around it so
// that only the model's own quiet zone separates the pattern from a non-white background.
struct Raster {
  cv::Mat image;  // CV_8UC1
  double pitch_m = 0;
  Eigen::Vector2d half_extent_m;
  int pad_px = 0;

  Eigen::Vector2d ToPixel(const Eigen::Vector3d& p) const {
    return {(p.x() + half_extent_m.x()) / pitch_m - 0.5 + pad_px,
            (half_extent_m.y() - p.y()) / pitch_m - 0.5 + pad_px};
  }
};

constexpr uint8_t kWhite = 230, kBlack = 20, kGrey = 128;

Raster Rasterise(const MarkerModel& model, double pitch_m, int pad_px) {
  Raster r;
  r.pitch_m = pitch_m;
  r.half_extent_m = model.HalfExtent_m();
  r.pad_px = pad_px;
  const int w = static_cast<int>(std::lround(2 * r.half_extent_m.x() / pitch_m));
  const int h = static_cast<int>(std::lround(2 * r.half_extent_m.y() / pitch_m));
  r.image = cv::Mat(h + 2 * pad_px, w + 2 * pad_px, CV_8UC1, cv::Scalar(kGrey));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector2d p(-r.half_extent_m.x() + (u + 0.5) * pitch_m,
                              r.half_extent_m.y() - (v + 0.5) * pitch_m);
      r.image.at<uint8_t>(v + pad_px, u + pad_px) = model.IsInk(p) ? kBlack : kWhite;
    }
  }
  return r;
}

std::map<std::string, Eigen::Vector2d> KeypointPixels(const MarkerModel& model, const Raster& r) {
  std::map<std::string, Eigen::Vector2d> out;
  for (const NamedPoint3d& k : model.Keypoints()) out[k.name] = r.ToPixel(k.marker_m);
  return out;
}

// ---------------------------------------------------------------------------------------
// AprilTag. libapriltag reports pixel coordinates with pixel centres at integer + 0.5
// (its corners come from line fits on pixel-boundary samples, see kAprilTagPixelOffset);
// det->p[0..3] wrap counter-clockwise in the image starting bottom-left, i.e. in our
// names: bottom_left, bottom_right, top_right, top_left.
constexpr double kAprilTagPixelOffset = 0.5;  // libapriltag px = OpenCV px + offset

struct AprilFamily {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};
const AprilFamily kAprilFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
};

TEST(MarkerDecode, EveryAprilTagFamilyIsFoundByLibapriltag) {
  ASSERT_EQ(AprilTagFamilyNames().size(), std::size(kAprilFamilies));
  for (const AprilFamily& fam : kAprilFamilies) {
    apriltag_family_t* tf = fam.create();
    apriltag_detector_t* td = apriltag_detector_create();
    apriltag_detector_add_family_bits(td, tf, 0);  // exact decode: no bit errors allowed
    td->quad_decimate = 1;
    td->nthreads = 1;
    const int ncodes = static_cast<int>(tf->ncodes);
    for (int id : {0, 1, ncodes / 2, ncodes - 1}) {
      SCOPED_TRACE(std::string(fam.name) + " id " + std::to_string(id));
      MarkerSpec spec;
      spec.family = "apriltag";
      spec.tag_family = fam.name;
      spec.id = id;
      spec.size_m = 0.08;
      const auto model = CreateMarkerModel(spec, "test");
      const double module_m = spec.size_m / tf->width_at_border;
      const Raster r = Rasterise(*model, module_m / 8, /*pad_px=*/6);
      // libapriltag 3.3 does not export image_u8_create: wrap the cv::Mat's pixels.
      ASSERT_TRUE(r.image.isContinuous());
      image_u8_t im{r.image.cols, r.image.rows, r.image.cols, r.image.data};
      zarray_t* detections = apriltag_detector_detect(td, &im);
      ASSERT_EQ(zarray_size(detections), 1);
      apriltag_detection_t* det = nullptr;
      zarray_get(detections, 0, &det);
      EXPECT_EQ(det->id, id);
      EXPECT_EQ(det->hamming, 0);
      const auto expected = KeypointPixels(*model, r);
      const char* names[4] = {"bottom_left", "bottom_right", "top_right", "top_left"};
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector2d got(det->p[i][0] - kAprilTagPixelOffset,
                                  det->p[i][1] - kAprilTagPixelOffset);
        EXPECT_LT((got - expected.at(names[i])).norm(), /*corner_tol_px=*/0.25)
            << names[i] << " got " << got.transpose() << " expected "
            << expected.at(names[i]).transpose();
      }
      const Eigen::Vector2d centre(det->c[0] - kAprilTagPixelOffset,
                                   det->c[1] - kAprilTagPixelOffset);
      EXPECT_LT((centre - expected.at("center")).norm(), /*centre_tol_px=*/0.25);
      apriltag_detections_destroy(detections);
    }
    apriltag_detector_destroy(td);
    fam.destroy(tf);
  }
}

// ---------------------------------------------------------------------------------------
// ArUco: corners come in OpenCV's order (top-left, top-right, bottom-right, bottom-left of
// the marker as drawn), OpenCV pixel convention (centres at integers).
TEST(MarkerDecode, ArucoDictionariesAreFoundByOpenCv) {
  const std::vector<std::pair<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME>> dicts = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
      {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
  };
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  for (const auto& [name, value] : dicts) {
    const auto dictionary = cv::aruco::getPredefinedDictionary(value);
    const int count = dictionary->bytesList.rows;
    for (int id : {0, 1, count / 2, count - 1}) {
      SCOPED_TRACE(name + " id " + std::to_string(id));
      MarkerSpec spec;
      spec.family = "aruco";
      spec.dictionary = name;
      spec.id = id;
      spec.size_m = 0.05;
      const auto model = CreateMarkerModel(spec, "test");
      const double module_m = spec.size_m / (dictionary->markerSize + 2);
      const Raster r = Rasterise(*model, module_m / 8, /*pad_px=*/6);
      std::vector<std::vector<cv::Point2f>> corners;
      std::vector<int> ids;
      cv::aruco::detectMarkers(r.image, dictionary, corners, ids, params);
      ASSERT_EQ(ids.size(), 1u);
      EXPECT_EQ(ids[0], id);
      const auto expected = KeypointPixels(*model, r);
      const char* names[4] = {"top_left", "top_right", "bottom_right", "bottom_left"};
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector2d got(corners[0][i].x, corners[0][i].y);
        EXPECT_LT((got - expected.at(names[i])).norm(), /*corner_tol_px=*/0.15)
            << names[i] << " got " << got.transpose() << " expected "
            << expected.at(names[i]).transpose();
      }
    }
  }
}

TEST(MarkerDecode, ArucoModelMatchesOpenCvDrawMarker) {
  // Bit-exact against OpenCV's own drawing (one pixel per module, one-module border).
  for (const std::string& name : ArucoDictionaryNames()) {
    MarkerSpec spec;
    spec.family = "aruco";
    spec.dictionary = name;
    spec.size_m = 1.0;
    const int count = MarkerIdCount(spec, "test");
    for (int id : {0, count - 1}) {
      SCOPED_TRACE(name + " id " + std::to_string(id));
      spec.id = id;
      const auto model = CreateMarkerModel(spec, "test");
      cv::Mat drawn;
      const auto dictionary = cv::aruco::getPredefinedDictionary(static_cast<int>(
          std::find(ArucoDictionaryNames().begin(), ArucoDictionaryNames().end(), name) -
          ArucoDictionaryNames().begin()));
      const int side = dictionary->markerSize + 2;
      dictionary->drawMarker(id, side, drawn, 1);
      const double module_m = spec.size_m / side;
      for (int row = 0; row < side; ++row) {
        for (int col = 0; col < side; ++col) {
          const Eigen::Vector2d p((col - 0.5 * side + 0.5) * module_m,
                                  (0.5 * side - row - 0.5) * module_m);
          EXPECT_EQ(model->IsInk(p), drawn.at<uint8_t>(row, col) == 0) << row << "," << col;
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// Checkerboard: findChessboardCorners with pattern (squares_x - 1, squares_y - 1) returns
// the inner corners in Keypoints() order (corner_0_0 first: top-left, row-major), and keeps
// that order when the board is seen rotated in the image.
TEST(MarkerDecode, CheckerboardCornersFoundInKeypointOrder) {
  for (const auto& squares : std::vector<std::pair<int, int>>{{7, 6}, {9, 6}, {5, 4}}) {
    MarkerSpec spec;
    spec.family = "checkerboard";
    spec.squares_x = squares.first;
    spec.squares_y = squares.second;
    spec.size_m = 0.1;
    const auto model = CreateMarkerModel(spec, "test");
    const Raster r = Rasterise(*model, spec.size_m / spec.squares_x / 16, /*pad_px=*/0);
    const auto keypoints = model->Keypoints();
    const cv::Size pattern(spec.squares_x - 1, spec.squares_y - 1);
    ASSERT_EQ(static_cast<int>(keypoints.size()), pattern.area());
    for (int rotation = 0; rotation < 4; ++rotation) {
      SCOPED_TRACE(std::to_string(squares.first) + "x" + std::to_string(squares.second) +
                   " rotated " + std::to_string(90 * rotation) + " deg");
      cv::Mat image = r.image.clone();
      // Rotating the image by 90 deg clockwise maps pixel (u, v) to (H - 1 - v, u).
      std::vector<Eigen::Vector2d> expected;
      for (const auto& k : keypoints) expected.push_back(r.ToPixel(k.marker_m));
      for (int i = 0; i < rotation; ++i) {
        const int h = image.rows;
        cv::rotate(image, image, cv::ROTATE_90_CLOCKWISE);
        for (auto& e : expected) e = Eigen::Vector2d(h - 1 - e.y(), e.x());
      }
      std::vector<cv::Point2f> corners;
      ASSERT_TRUE(cv::findChessboardCorners(image, pattern, corners));
      cv::cornerSubPix(image, corners, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
      ASSERT_EQ(corners.size(), expected.size());
      for (size_t i = 0; i < corners.size(); ++i) {
        const Eigen::Vector2d got(corners[i].x, corners[i].y);
        EXPECT_LT((got - expected[i]).norm(), /*corner_tol_px=*/0.05)
            << keypoints[i].name << " got " << got.transpose() << " expected "
            << expected[i].transpose();
      }
    }
  }
}

}  // namespace
}  // namespace ringsim
