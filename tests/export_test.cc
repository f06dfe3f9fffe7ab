// BOP and COCO exports against the labels they come from.
//
// A small dataset is rendered with EXR (ring, AprilTag, ArUco and checkerboard; the ArUco
// sheet half covers the ring), exported, and the files are read back and checked with code
// independent of the exporter: BOP's cam_K, cam_R_m2c and cam_t_m2c must reproject every
// label keypoint (K (R X + t), written out here), masks must cover the marker (every keypoint
// pixel, the sheet's analytic area, visible within whole), COCO's keypoints must be the
// label's plus half a pixel and their visibility must follow the occluder's projected sheet.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include "core/json_io.h"
#include "core/rng.h"
#include "export/bop.h"
#include "export/coco.h"
#include "render/frame_job.h"
#include "render/image_io.h"
#include "scene/marker_model.h"
#include "tests/test_util.h"
#include "validate/frame_label.h"

namespace ringsim {
namespace {

using testing::MakeTempDir;
using testing::RunRingsim;

constexpr double kPi = 3.14159265358979323846;

MarkerInstance Marker(const MarkerSpec& spec, const Eigen::Vector3d& rvec, const Eigen::Vector3d& t_m) {
  MarkerInstance m;
  m.model = CreateMarkerModel(spec, "export_test");
  m.cam_from_marker = Rigid3d::FromRvecTvec(rvec, t_m);
  return m;
}

// Frame i: the four families at seeded poses near facing the camera; the ArUco sheet sits in
// front of the ring, covering part of it.
Scene DatasetScene(int frame, bool distortion) {
  Rng rng(100 + frame);
  Scene scene;
  scene.source_file = "export_test";
  scene.camera.width = 320;
  scene.camera.height = 240;
  scene.camera.fx = scene.camera.fy = 600;
  scene.camera.cx = 160.2;
  scene.camera.cy = 118.7;
  if (distortion) scene.camera.distortion = {-0.1, 0.01, 0, 0, 0};
  scene.render.samples_per_pixel = 4;
  auto tilt = [&] {
    return Eigen::Vector3d(kPi + rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), rng.Uniform(-0.2, 0.2));
  };
  MarkerSpec ring;
  scene.markers.push_back(Marker(ring, tilt(), {rng.Uniform(-0.01, 0.01), 0.0, 1.0}));
  MarkerSpec aruco;
  aruco.family = "aruco";
  aruco.dictionary = "DICT_5X5_100";
  aruco.id = 7;
  aruco.size_m = 0.05;
  scene.markers.push_back(Marker(aruco, tilt(), {0.03, 0.025, 0.8}));
  MarkerSpec april;
  april.family = "apriltag";
  april.tag_family = "tag25h9";
  april.id = 3;
  april.size_m = 0.06;
  scene.markers.push_back(Marker(april, tilt(), {-0.14, -0.02, 1.1}));
  MarkerSpec board;
  board.family = "checkerboard";
  board.squares_x = 5;
  board.squares_y = 4;
  board.size_m = 0.1;
  scene.markers.push_back(Marker(board, tilt(), {0.25, -0.02, 1.5}));
  return scene;
}

std::string RenderDataset(const std::string& tag, int frames, bool distortion = false) {
  const std::string dir = MakeTempDir(tag);
  FrameJobOptions options;
  options.write_exr = true;
  for (int i = 0; i < frames; ++i) RenderFrameToFiles(DatasetScene(i, distortion), dir, i, 7 + i, options);
  return dir;
}

cv::Mat ReadMask(const std::string& path) {
  const cv::Mat mask = cv::imread(path, cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(mask.empty()) << path;
  return mask;
}

// K (R X + t), written out: the BOP reader's projection.
Eigen::Vector2d BopProject(const nlohmann::json& cam_k, const nlohmann::json& r, const nlohmann::json& t_mm,
                           const Eigen::Vector3d& x_m) {
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) {
    p[i] = r[3 * i].get<double>() * x_m.x() * 1000 + r[3 * i + 1].get<double>() * x_m.y() * 1000 +
           r[3 * i + 2].get<double>() * x_m.z() * 1000 + t_mm[i].get<double>();
  }
  const double u = cam_k[0].get<double>() * p.x() + cam_k[1].get<double>() * p.y() + cam_k[2].get<double>() * p.z();
  const double v = cam_k[3].get<double>() * p.x() + cam_k[4].get<double>() * p.y() + cam_k[5].get<double>() * p.z();
  const double w = cam_k[6].get<double>() * p.x() + cam_k[7].get<double>() * p.y() + cam_k[8].get<double>() * p.z();
  return {u / w, v / w};
}

TEST(ExportBop, ReprojectsEveryLabelKeypointAndMasksCoverTheMarker) {
  constexpr int kFrames = 2;
  const std::string dataset = RenderDataset("export_bop", kFrames);
  const std::string out = MakeTempDir("export_bop_out") + "/bop";
  const BopExportCounters stats = ExportBop({dataset}, out, BopExportOptions());
  EXPECT_EQ(stats.images, kFrames);
  EXPECT_EQ(stats.annotations, 4 * kFrames);
  EXPECT_EQ(stats.objects, 4);
  EXPECT_FALSE(std::filesystem::exists(out + ".partial"));

  const std::string scene_dir = out + "/test/000000";
  const nlohmann::json cameras = LoadJsonFile(scene_dir + "/scene_camera.json");
  const nlohmann::json gts = LoadJsonFile(scene_dir + "/scene_gt.json");
  const nlohmann::json infos = LoadJsonFile(scene_dir + "/scene_gt_info.json");
  const nlohmann::json objects = LoadJsonFile(out + "/objects.json");
  ASSERT_EQ(objects.size(), 4u);
  for (int i = 0; i < kFrames; ++i) {
    const FrameTruth label = LoadFrameTruth(dataset + "/" + FrameStem(i) + ".json");
    const std::string key = std::to_string(i), im = FrameStem(i);
    const nlohmann::json& cam_k = cameras.at(key).at("cam_K");
    ASSERT_EQ(gts.at(key).size(), label.markers.size());
    const cv::Mat depth = cv::imread(scene_dir + "/depth/" + im + ".png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(depth.type(), CV_16UC1);
    const double depth_scale = cameras.at(key).at("depth_scale").get<double>();
    for (size_t m = 0; m < label.markers.size(); ++m) {
      const TruthMarker& marker = label.markers[m];
      const nlohmann::json& gt = gts.at(key)[m];
      const nlohmann::json& info = infos.at(key)[m];
      SCOPED_TRACE(marker.family + " frame " + key);
      // The object is the label's marker.
      const nlohmann::json& object = objects.at(std::to_string(gt.at("obj_id").get<int>()));
      EXPECT_EQ(object.at("family"), marker.family);
      EXPECT_EQ(object.at("id"), marker.id);
      EXPECT_EQ(object.at("variant"), marker.variant);
      // Origin and every keypoint reproject onto the label.
      const Eigen::Vector2d origin = BopProject(cam_k, gt.at("cam_R_m2c"), gt.at("cam_t_m2c"), Eigen::Vector3d::Zero());
      const Eigen::Vector2d origin_label = *label.camera.Project(marker.cam_from_marker.translation_m);
      EXPECT_LT((origin - origin_label).norm(), /*reprojection_tol_px=*/1e-3);
      const cv::Mat mask = ReadMask(scene_dir + "/mask/" + im + "_" + FrameStem(static_cast<int>(m)) + ".png");
      const cv::Mat visib = ReadMask(scene_dir + "/mask_visib/" + im + "_" + FrameStem(static_cast<int>(m)) + ".png");
      for (const TruthKeypoint& k : marker.keypoints) {
        ASSERT_TRUE(k.image_px.has_value());
        const Eigen::Vector2d px = BopProject(cam_k, gt.at("cam_R_m2c"), gt.at("cam_t_m2c"), k.marker_m);
        EXPECT_LT((px - *k.image_px).norm(), /*reprojection_tol_px=*/1e-3) << k.name;
        EXPECT_EQ(mask.at<uint8_t>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x()))), 255)
            << k.name;
        if (k.name == "F" || k.name == "center") {
          // Depth at the marker's origin pixel: the sheet's depth there (a tilted sheet
          // changes depth by at most |slope| px across half a pixel).
          const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
          if (visib.at<uint8_t>(y, x)) {
            const double depth_mm = depth.at<uint16_t>(y, x) * depth_scale;
            EXPECT_NEAR(depth_mm, marker.cam_from_marker.translation_m.z() * 1000, depth_scale + 1.0);
          }
        }
      }
      // Visible pixels are sheet pixels.
      int visible = 0, whole = 0, stray = 0;
      for (int y = 0; y < mask.rows; ++y) {
        for (int x = 0; x < mask.cols; ++x) {
          whole += mask.at<uint8_t>(y, x) == 255;
          visible += visib.at<uint8_t>(y, x) == 255;
          stray += visib.at<uint8_t>(y, x) && !mask.at<uint8_t>(y, x);
        }
      }
      EXPECT_EQ(stray, 0);
      EXPECT_EQ(info.at("px_count_visib").get<int>(), visible);
      // The sheet's projected area (shoelace over its projected corners, all in the image
      // here): a pixel-centre count differs from it by less than half the perimeter.
      const Eigen::Vector2d h = *marker.sheet_half_extent_m;
      std::vector<Eigen::Vector2d> corners;
      for (const auto& s : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)}) {
        corners.push_back(BopProject(cam_k, gt.at("cam_R_m2c"), gt.at("cam_t_m2c"),
                                     Eigen::Vector3d(s.x() * h.x(), s.y() * h.y(), 0)));
      }
      double area = 0, perimeter = 0;
      for (int c = 0; c < 4; ++c) {
        const Eigen::Vector2d& a = corners[c];
        const Eigen::Vector2d& b = corners[(c + 1) % 4];
        area += 0.5 * (a.x() * b.y() - a.y() * b.x());
        perimeter += (b - a).norm();
      }
      EXPECT_NEAR(whole, std::abs(area), 0.5 * perimeter + 4);
      EXPECT_EQ(info.at("px_count_all").get<int>(), whole);  // all inside the image here
      // The box of pixel centres holds every corner to within the pixel-centre sampling
      // near a vertex (the quad is a thin wedge there: up to ~1.5 px).
      const nlohmann::json& bbox = info.at("bbox_obj");
      constexpr double kVertexTolPx = 2.0;
      for (const auto& c : corners) {
        EXPECT_GE(c.x(), bbox[0].get<int>() - kVertexTolPx);
        EXPECT_GE(c.y(), bbox[1].get<int>() - kVertexTolPx);
        EXPECT_LE(c.x(), bbox[0].get<int>() + bbox[2].get<int>() - 1 + kVertexTolPx);
        EXPECT_LE(c.y(), bbox[1].get<int>() + bbox[3].get<int>() - 1 + kVertexTolPx);
      }
      // The ring is half hidden by the ArUco sheet; the others are in full view. BOP counts
      // image pixels, the label sheet area: both fractions agree on a near-facing sheet.
      const double visib_fract = info.at("visib_fract").get<double>();
      EXPECT_NEAR(visib_fract, marker.visible_fraction, 0.06);
      if (marker.family == "ring") {
        EXPECT_LT(visib_fract, 0.95);
      } else {
        EXPECT_GT(visib_fract, 0.99);
      }
    }
  }
  EXPECT_TRUE(std::filesystem::exists(out + "/models/obj_000001.ply"));
  EXPECT_EQ(LoadJsonFile(out + "/models/models_info.json").size(), 4u);
  EXPECT_TRUE(std::filesystem::exists(scene_dir + "/gray/000001.png"));
  EXPECT_FALSE(std::filesystem::exists(scene_dir + "/rgb"));
}

TEST(ExportBop, RefusesDistortionAndLeavesNothing) {
  const std::string dataset = RenderDataset("export_bop_dist", 1, /*distortion=*/true);
  const std::string out = MakeTempDir("export_bop_dist_out") + "/bop";
  const std::string error = testing::ErrorOf([&] { ExportBop({dataset}, out, BopExportOptions()); });
  EXPECT_NE(error.find("camera.distortion"), std::string::npos) << error;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
}

// COCO polygons (iscrowd 0) as a mask: a pixel is set when its centre (x + 0.5, y + 0.5) in
// COCO's corner coordinates is inside one of the polygons (even-odd), the union of the list.
std::vector<uint8_t> RasterisePolygons(const nlohmann::json& polygons, int width, int height) {
  std::vector<uint8_t> mask(static_cast<size_t>(width) * height, 0);  // row-major
  EXPECT_TRUE(polygons.is_array());
  for (const auto& polygon : polygons) {
    EXPECT_EQ(polygon.size() % 2, 0u);
    EXPECT_GE(polygon.size(), 6u);
    const size_t n = polygon.size() / 2;
    for (int y = 0; y < height; ++y) {
      const double py = y + 0.5;
      for (int x = 0; x < width; ++x) {
        const double px = x + 0.5;
        bool inside = false;
        for (size_t i = 0, j = n - 1; i < n; j = i++) {
          const double xi = polygon[2 * i].get<double>(), yi = polygon[2 * i + 1].get<double>();
          const double xj = polygon[2 * j].get<double>(), yj = polygon[2 * j + 1].get<double>();
          if ((yi > py) != (yj > py) && px < xj + (py - yj) * (xi - xj) / (yi - yj)) inside = !inside;
        }
        if (inside) mask[static_cast<size_t>(y) * width + x] = 1;
      }
    }
  }
  return mask;
}

// Pixel (x, y) inside the convex quadrilateral `q` (either winding).
bool InsideQuad(const std::vector<Eigen::Vector2d>& q, const Eigen::Vector2d& p) {
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d e = q[(i + 1) % 4] - q[i], d = p - q[i];
    const double cross = e.x() * d.y() - e.y() * d.x();
    const int s = cross > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  return true;
}

TEST(ExportCoco, KeypointsArePixelCornerAndVisibilityFollowsOcclusion) {
  constexpr int kFrames = 2;
  const std::string dataset = RenderDataset("export_coco", kFrames);
  const std::string out = MakeTempDir("export_coco_out") + "/coco";
  const CocoExportCounters stats = ExportCoco({dataset}, out);
  EXPECT_EQ(stats.images, kFrames);
  EXPECT_EQ(stats.categories, 4);
  const nlohmann::json coco = LoadJsonFile(out + "/annotations.json");
  std::map<int, nlohmann::json> categories;
  for (const auto& c : coco.at("categories")) categories[c.at("id").get<int>()] = c;
  int occluded_keypoints = 0;
  std::map<int, int> frame_of;  // COCO image id -> ringsim frame
  for (const auto& image : coco.at("images")) {
    frame_of[image.at("id").get<int>()] = image.at("ringsim_frame").get<int>();
    EXPECT_EQ(image.at("id").get<int>(), image.at("ringsim_frame").get<int>() + 1);
    EXPECT_EQ(image.at("file_name"), FrameStem(image.at("ringsim_frame").get<int>()) + ".png");
  }
  for (const auto& a : coco.at("annotations")) {
    EXPECT_EQ(a.at("iscrowd"), 0);
    const int image_id = frame_of.at(a.at("image_id").get<int>());
    const int m = a.at("ringsim_marker").at("label_index").get<int>();
    const FrameTruth label = LoadFrameTruth(dataset + "/" + FrameStem(image_id) + ".json");
    const TruthMarker& marker = label.markers[static_cast<size_t>(m)];
    SCOPED_TRACE(marker.family + " frame " + std::to_string(image_id));
    const nlohmann::json& category = categories.at(a.at("category_id").get<int>());
    ASSERT_EQ(category.at("keypoints").size(), marker.keypoints.size());
    // The occluder: the ArUco sheet (label index 1), projected from its label pose.
    const TruthMarker& aruco = label.markers[1];
    std::vector<Eigen::Vector2d> occluder;
    for (const auto& s : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)}) {
      occluder.push_back(*label.camera.Project(aruco.cam_from_marker.ToRigid() *
          Eigen::Vector3d(s.x() * aruco.sheet_half_extent_m->x(), s.y() * aruco.sheet_half_extent_m->y(), 0)));
    }
    const nlohmann::json& kps = a.at("keypoints");
    const nlohmann::json& bbox = a.at("bbox");
    for (size_t k = 0; k < marker.keypoints.size(); ++k) {
      const TruthKeypoint& truth = marker.keypoints[k];
      EXPECT_EQ(category.at("keypoints")[k], truth.name);
      const double x = kps[3 * k].get<double>(), y = kps[3 * k + 1].get<double>();
      const int v = kps[3 * k + 2].get<int>();
      ASSERT_GT(v, 0) << truth.name;  // every keypoint is in the image here
      EXPECT_NEAR(x, truth.image_px->x() + 0.5, 1e-9);
      EXPECT_NEAR(y, truth.image_px->y() + 0.5, 1e-9);
      if (m != 1) {
        const bool behind = InsideQuad(occluder, *truth.image_px);
        // Within a pixel of the occluder's edge the nearest pixel may go either way.
        bool near_edge = false;
        for (int dx = -1; dx <= 1; ++dx) {
          for (int dy = -1; dy <= 1; ++dy) {
            near_edge |= InsideQuad(occluder, *truth.image_px + Eigen::Vector2d(dx, dy)) != behind;
          }
        }
        if (!near_edge) {
          EXPECT_EQ(v, behind ? 1 : 2) << truth.name;
        }
        occluded_keypoints += v == 1;
      }
      if (v == 2) {  // COCO box [x, y, w, h] in corner coordinates holds the visible point
        EXPECT_GE(x, bbox[0].get<double>());
        EXPECT_GE(y, bbox[1].get<double>());
        EXPECT_LE(x, bbox[0].get<double>() + bbox[2].get<double>());
        EXPECT_LE(y, bbox[1].get<double>() + bbox[3].get<double>());
      }
    }
    // The segmentation is the EXR's visible mask of this marker.
    const ImageF index = ReadExrChannel(dataset + "/" + FrameStem(image_id) + ".exr", "marker_index");
    const std::vector<uint8_t> mask = RasterisePolygons(a.at("segmentation"), index.width(), index.height());
    int area = 0, differ = 0;
    for (int y = 0; y < index.height(); ++y) {
      for (int x = 0; x < index.width(); ++x) {
        const bool set = mask[static_cast<size_t>(y) * index.width() + x];
        area += set;
        differ += set != (index(x, y) == static_cast<float>(m));
      }
    }
    EXPECT_EQ(differ, 0);
    EXPECT_EQ(a.at("area").get<int>(), area);
  }
  EXPECT_GT(occluded_keypoints, 0);  // the scene does hide some ring keypoints
}

TEST(FrameTruth, RecordsTheCodeBookSoALabelAloneRebuildsTheMarker) {
  const std::string dataset = RenderDataset("export_label", 1);
  const nlohmann::json label = LoadJsonFile(dataset + "/000000.json");
  const Scene scene = DatasetScene(0, false);
  Rng rng(5);
  for (size_t m = 0; m < scene.markers.size(); ++m) {
    const nlohmann::json& j = label.at("markers")[m];
    std::string yaml = "{family: " + j.at("family").get<std::string>() + ", id: " +
                       std::to_string(j.at("id").get<int>()) + ", size_mm: " +
                       std::to_string(j.at("size_m").get<double>() * 1000);
    if (j.contains("dictionary")) yaml += ", dictionary: " + j.at("dictionary").get<std::string>();
    if (j.contains("tag_family")) yaml += ", tag_family: " + j.at("tag_family").get<std::string>();
    if (j.contains("squares")) yaml += ", squares: " + j.at("squares").dump();
    yaml += "}";
    const auto rebuilt = CreateMarkerModel(ConfigNode::FromString(yaml, "label"), {});
    const MarkerModel& original = *scene.markers[m].model;
    EXPECT_EQ(rebuilt->variant(), original.variant()) << yaml;
    const Eigen::Vector2d h = original.HalfExtent_m();
    int differ = 0;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector2d p(rng.Uniform(-h.x(), h.x()), rng.Uniform(-h.y(), h.y()));
      differ += rebuilt->IsInk(p) != original.IsInk(p);
    }
    EXPECT_EQ(differ, 0) << yaml;
  }
  EXPECT_EQ(label.at("markers")[1].at("dictionary"), "DICT_5X5_100");
  EXPECT_EQ(label.at("markers")[2].at("tag_family"), "tag25h9");
  EXPECT_EQ(label.at("markers")[3].at("squares"), nlohmann::json({5, 4}));
}

TEST(ExportCli, BadInputIsOneLineAndLeavesNoOutput) {
  const std::string dataset = MakeTempDir("export_cli");
  // A label without its EXR.
  FrameJobOptions no_exr;
  RenderFrameToFiles(DatasetScene(0, false), dataset, 0, 1, no_exr);
  const std::string out = MakeTempDir("export_cli_out") + "/coco";
  for (const std::string format : {"coco", "bop"}) {
    const auto r = RunRingsim("export --format " + format + " --dataset " + dataset + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("000000.exr"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
    EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
  }
  const auto r = RunRingsim("export --format yolo --dataset " + dataset + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--format"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace ringsim
