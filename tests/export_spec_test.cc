// The exports read back by readers written from each format's own documentation, not from
// the exporter: BOP (bop_toolkit docs/bop_datasets_format.md and inout.py: camera.json,
// models_info.json with symmetries_discrete, PLY with texture_u/texture_v and "comment
// TextureFile", gray/, depth/ with depth_scale, test_targets_bop19.json, models_eval/) and COCO
// (cocodataset.org/#format-data: ids from 1, info, licenses, polygons with iscrowd 0).
// The dataset is a sweep run as two shards and exported as one.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/json_io.h"
#include "core/rng.h"
#include "export/mask_polygon.h"
#include "render/frame_job.h"
#include "render/image_io.h"
#include "scene/marker_model.h"
#include "tests/test_util.h"
#include "validate/frame_label.h"

namespace ringsim {
namespace {

namespace fs = std::filesystem;
using testing::MakeTempDir;
using testing::RunRingsim;

// Even-odd: is the pixel centre (x + 0.5, y + 0.5) inside the flat [x1, y1, ...] polygon?
bool InsidePolygon(const std::vector<double>& xy, double px, double py) {
  const size_t n = xy.size() / 2;
  bool inside = false;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const double xi = xy[2 * i], yi = xy[2 * i + 1], xj = xy[2 * j], yj = xy[2 * j + 1];
    if ((yi > py) != (yj > py) && px < xj + (py - yj) * (xi - xj) / (yi - yj)) inside = !inside;
  }
  return inside;
}

// COCO's polygon list as pycocotools reads it (frPyObjects per polygon, merged as a union).
ImageU8 RasteriseCoco(const std::vector<std::vector<double>>& polygons, int width, int height) {
  ImageU8 mask(width, height, 0);
  for (const auto& polygon : polygons) {
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        if (InsidePolygon(polygon, x + 0.5, y + 0.5)) mask(x, y) = 255;
      }
    }
  }
  return mask;
}

int CountComponents4(const ImageU8& mask) {
  std::vector<int> seen(mask.size(), 0);
  int components = 0;
  for (int y = 0; y < mask.height(); ++y) {
    for (int x = 0; x < mask.width(); ++x) {
      if (!mask(x, y) || seen[static_cast<size_t>(y) * mask.width() + x]) continue;
      ++components;
      std::vector<std::pair<int, int>> stack = {{x, y}};
      seen[static_cast<size_t>(y) * mask.width() + x] = 1;
      while (!stack.empty()) {
        const auto [cx, cy] = stack.back();
        stack.pop_back();
        const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int nx = cx + dx[k], ny = cy + dy[k];
          if (nx < 0 || ny < 0 || nx >= mask.width() || ny >= mask.height() || !mask(nx, ny)) continue;
          int& s = seen[static_cast<size_t>(ny) * mask.width() + nx];
          if (!s) {
            s = 1;
            stack.push_back({nx, ny});
          }
        }
      }
    }
  }
  return components;
}

TEST(MaskPolygons, SeededMasksWithHolesAndDiagonalsRoundTrip) {
  Rng rng(25);
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 1 + static_cast<int>(rng.Uniform(0, 40)), h = 1 + static_cast<int>(rng.Uniform(0, 30));
    ImageU8 mask(w, h, 0);
    // Discs set, then smaller discs cleared (holes, islands in holes), then salt and pepper
    // (single pixels, diagonal contacts).
    for (int d = 0; d < 4; ++d) {
      const double cx = rng.Uniform(0, w), cy = rng.Uniform(0, h), r = rng.Uniform(0.5, 12);
      const bool value = d % 2 == 0;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          if (std::hypot(x - cx, y - cy) < r * (value ? 1.0 : 0.5)) mask(x, y) = value ? 255 : 0;
        }
      }
    }
    for (int k = 0; k < w * h / 8; ++k) {
      const int x = static_cast<int>(rng.Uniform(0, w)), y = static_cast<int>(rng.Uniform(0, h));
      mask(std::min(x, w - 1), std::min(y, h - 1)) = rng.Uniform(0, 1) < 0.5 ? 255 : 0;
    }
    const std::vector<std::vector<int>> polygons = MaskPolygons(mask);
    std::vector<std::vector<double>> as_double;
    int64_t count = 0;
    for (const uint8_t v : mask.pixels()) count += v != 0;
    double area = 0;
    for (const auto& p : polygons) {
      ASSERT_EQ(p.size() % 2, 0u);
      ASSERT_GE(p.size(), 8u);  // four corners at least (a pixel)
      as_double.emplace_back(p.begin(), p.end());
      const size_t n = p.size() / 2;
      for (size_t i = 0; i < n; ++i) {
        const size_t j = (i + 1) % n;
        area += 0.5 * (static_cast<double>(p[2 * i]) * p[2 * j + 1] - static_cast<double>(p[2 * j]) * p[2 * i + 1]);
      }
    }
    EXPECT_EQ(polygons.size(), static_cast<size_t>(CountComponents4(mask))) << "trial " << trial;
    EXPECT_EQ(area, static_cast<double>(count)) << "trial " << trial;
    const ImageU8 back = RasteriseCoco(as_double, w, h);
    int differ = 0;
    for (size_t i = 0; i < mask.size(); ++i) differ += (back.data()[i] != 0) != (mask.data()[i] != 0);
    EXPECT_EQ(differ, 0) << "trial " << trial << " " << w << "x" << h;
  }
}

// A minimal reader of BOP's PLY models (inout.load_ply's header rules, ASCII body).
struct PlyModel {
  std::string texture_file;
  std::vector<std::string> vertex_properties;
  std::vector<std::vector<double>> vertices;  // in vertex_properties order
  std::vector<std::vector<int>> faces;
};

PlyModel ReadPly(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  PlyModel model;
  std::string line;
  int num_vertices = 0, num_faces = 0;
  bool in_vertex = false;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string first;
    words >> first;
    if (line.rfind("comment TextureFile", 0) == 0) {
      model.texture_file = line.substr(line.find_last_of(' ') + 1);
    } else if (first == "element") {
      std::string what;
      int n = 0;
      words >> what >> n;
      in_vertex = what == "vertex";
      if (what == "vertex") num_vertices = n;
      if (what == "face") num_faces = n;
    } else if (first == "property" && in_vertex) {
      model.vertex_properties.push_back(line.substr(line.find_last_of(' ') + 1));
    } else if (first == "end_header") {
      break;
    }
  }
  for (int i = 0; i < num_vertices; ++i) {
    std::vector<double> v(model.vertex_properties.size());
    for (double& x : v) in >> x;
    model.vertices.push_back(v);
  }
  for (int i = 0; i < num_faces; ++i) {
    int n = 0;
    in >> n;
    std::vector<int> f(static_cast<size_t>(n));
    for (int& x : f) in >> x;
    model.faces.push_back(f);
  }
  EXPECT_TRUE(in.good()) << path;
  return model;
}

double Property(const PlyModel& model, size_t vertex, const std::string& name) {
  const auto it = std::find(model.vertex_properties.begin(), model.vertex_properties.end(), name);
  EXPECT_NE(it, model.vertex_properties.end()) << name;
  if (it == model.vertex_properties.end()) return 0;
  return model.vertices[vertex][static_cast<size_t>(it - model.vertex_properties.begin())];
}

std::shared_ptr<const MarkerModel> ModelFromObject(const nlohmann::json& object) {
  MarkerSpec spec;
  spec.family = object.at("family").get<std::string>();
  spec.id = object.at("id").get<int>();
  spec.size_m = object.at("size_m").get<double>();
  const std::string variant = object.at("variant").get<std::string>();
  if (spec.family == "aruco") spec.dictionary = variant;
  if (spec.family == "apriltag") spec.tag_family = variant;
  if (spec.family == "checkerboard") std::sscanf(variant.c_str(), "%dx%d", &spec.squares_x, &spec.squares_y);
  return CreateMarkerModel(spec, "objects.json");
}

std::string Write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

// Four markers side by side (together layout), the checkerboard 6 x 4 (both sides even: a
// 180-degree turn leaves it unchanged) and a 7 x 6 one (not), two distances, two frames each:
// four frames, run as shards 0/2 and 1/2.
std::string SweepConfig(const std::string& dir) {
  Write(dir + "/scene.yaml",
        "camera: {width: 320, height: 240, fx: 500, fy: 500, cx: 159.5, cy: 119.5}\n"
        "render: {samples_per_pixel: 4}\n"
        "markers:\n  - {family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], "
        "translation_m: [0, 0, 1.0]}}\nseed: 1\n");
  return Write(dir + "/exp.yaml",
               "name: export_spec\nscene: scene.yaml\nlayout: together\n"
               "markers:\n"
               "  - {family: ring, id: 3, size_mm: 70, offset_mm: [-110, 55]}\n"
               "  - {family: aruco, id: 5, size_mm: 50, dictionary: DICT_5X5_100, offset_mm: [0, 60]}\n"
               "  - {family: apriltag, id: 2, size_mm: 50, tag_family: tag25h9, offset_mm: [110, 55]}\n"
               "  - {family: checkerboard, squares: [6, 4], size_mm: 90, offset_mm: [-90, -60]}\n"
               "  - {family: checkerboard, squares: [7, 6], size_mm: 84, offset_mm: [90, -60]}\n"
               "detectors: [aruco]\n"
               "sweep: {distance_m: [1.0, 1.3]}\nframes_per_point: 2\nseed: 9\n"
               "save_images: true\nsave_exr: true\n");
}

TEST(ExportSpec, ShardedSweepIsOneBopAndOneCocoDatasetAsTheirReadersExpect) {
  const std::string dir = MakeTempDir("export_spec");
  const std::string config = SweepConfig(dir);
  for (const std::string shard : {"0", "1"}) {
    const auto r = RunRingsim("sweep --config " + config + " --out " + dir + "/shard" + shard + " --shard " + shard + "/2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const std::string shards = dir + "/shard0 " + dir + "/shard1";
  // Labels of the whole sweep, by frame, from both shards' images/.
  std::map<int, FrameTruth> labels;
  std::map<int, std::string> exr_of;
  for (const std::string shard : {"/shard0", "/shard1"}) {
    for (const std::string& path : ListFrameLabels(dir + shard + "/images")) {
      const int frame = std::stoi(fs::path(path).stem().string());
      EXPECT_EQ(labels.count(frame), 0u);
      labels[frame] = LoadFrameTruth(path);
      exr_of[frame] = dir + shard + "/images/" + FrameStem(frame) + ".exr";
      EXPECT_TRUE(fs::exists(exr_of[frame]));
    }
  }
  ASSERT_EQ(labels.size(), 4u);

  // BOP.
  const std::string bop = dir + "/bop";
  {
    const auto r = RunRingsim("export --format bop --dataset " + shards + " --out " + bop);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const std::string scene = bop + "/test/000000";
  // Every file bop_toolkit's evaluation (eval_bop19_pose: calc_errors with models_eval,
  // VSD with depth, calc_scores with the targets) and its renderers read.
  for (const std::string f : {"/camera.json", "/test_targets_bop19.json", "/models/models_info.json",
                              "/models_eval/models_info.json", "/test/000000/scene_camera.json",
                              "/test/000000/scene_gt.json", "/test/000000/scene_gt_info.json"}) {
    EXPECT_TRUE(fs::exists(bop + f)) << f;
  }
  EXPECT_FALSE(fs::exists(scene + "/rgb"));  // single-channel images live in gray/
  const nlohmann::json camera = LoadJsonFile(bop + "/camera.json");
  for (const char* k : {"cx", "cy", "fx", "fy", "width", "height", "depth_scale"}) EXPECT_TRUE(camera.contains(k)) << k;
  EXPECT_EQ(camera.at("width"), 320);
  const nlohmann::json objects = LoadJsonFile(bop + "/objects.json");
  const nlohmann::json models_info = LoadJsonFile(bop + "/models/models_info.json");
  EXPECT_EQ(LoadJsonFile(bop + "/models_eval/models_info.json"), models_info);
  ASSERT_EQ(objects.size(), 5u);
  ASSERT_EQ(models_info.size(), 5u);
  Rng rng(3);
  for (const auto& [obj_key, object] : objects.items()) {
    const std::string stem = "obj_" + FrameStem(std::stoi(obj_key));
    SCOPED_TRACE(stem + " " + object.dump());
    const nlohmann::json& info = models_info.at(obj_key);
    for (const std::string sub : {"/models/", "/models_eval/"}) {
      const PlyModel ply = ReadPly(bop + sub + stem + ".ply");
      ASSERT_EQ(ply.vertices.size(), 4u);
      ASSERT_EQ(ply.faces.size(), 2u);
      for (const auto& f : ply.faces) EXPECT_EQ(f.size(), 3u);
      ASSERT_FALSE(ply.texture_file.empty());
      const std::string texture_path = bop + sub + ply.texture_file;
      ASSERT_TRUE(fs::exists(texture_path)) << texture_path;
      // Extent and diameter from the vertices.
      double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9, diameter = 0;
      for (size_t i = 0; i < 4; ++i) {
        min_x = std::min(min_x, Property(ply, i, "x"));
        max_x = std::max(max_x, Property(ply, i, "x"));
        min_y = std::min(min_y, Property(ply, i, "y"));
        max_y = std::max(max_y, Property(ply, i, "y"));
        EXPECT_EQ(Property(ply, i, "z"), 0.0);
        for (size_t j = 0; j < 4; ++j) {
          diameter = std::max(diameter, std::hypot(Property(ply, i, "x") - Property(ply, j, "x"),
                                                   Property(ply, i, "y") - Property(ply, j, "y")));
        }
      }
      EXPECT_NEAR(info.at("min_x").get<double>(), min_x, 1e-5);
      EXPECT_NEAR(info.at("min_y").get<double>(), min_y, 1e-5);
      EXPECT_NEAR(info.at("size_x").get<double>(), max_x - min_x, 1e-5);
      EXPECT_NEAR(info.at("size_y").get<double>(), max_y - min_y, 1e-5);
      EXPECT_NEAR(info.at("diameter").get<double>(), diameter, 1e-5);
      // The texture draws the marker: at sheet points away from ink edges, the texel that
      // the PLY's UVs give (OpenGL: v up, so image row (1 - v) H) is dark exactly on ink.
      // The sheet is axis-aligned, so u and v are linear in x and y between the vertices.
      const cv::Mat texture = cv::imread(texture_path, cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(texture.empty());
      const auto model = ModelFromObject(object);
      auto uv_of = [&](double x_mm, double y_mm) {
        double u0 = 0, u1 = 0, v0 = 0, v1 = 0;
        for (size_t i = 0; i < 4; ++i) {
          if (Property(ply, i, "x") == min_x) u0 = Property(ply, i, "texture_u");
          if (Property(ply, i, "x") == max_x) u1 = Property(ply, i, "texture_u");
          if (Property(ply, i, "y") == min_y) v0 = Property(ply, i, "texture_v");
          if (Property(ply, i, "y") == max_y) v1 = Property(ply, i, "texture_v");
        }
        return Eigen::Vector2d(u0 + (u1 - u0) * (x_mm - min_x) / (max_x - min_x),
                               v0 + (v1 - v0) * (y_mm - min_y) / (max_y - min_y));
      };
      int checked = 0, wrong = 0;
      const double texel_mm = (max_x - min_x) / texture.cols;
      for (int i = 0; i < 3000; ++i) {
        const Eigen::Vector2d p_mm(rng.Uniform(min_x, max_x), rng.Uniform(min_y, max_y));
        const bool ink = model->IsInk(p_mm * 1e-3);
        bool near_edge = false;
        for (const auto& d : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1)}) {
          near_edge |= model->IsInk((p_mm + 1.5 * texel_mm * d) * 1e-3) != ink;
        }
        if (near_edge) continue;
        const Eigen::Vector2d uv = uv_of(p_mm.x(), p_mm.y());
        const int col = std::min(texture.cols - 1, static_cast<int>(uv.x() * texture.cols));
        const int row = std::min(texture.rows - 1, static_cast<int>((1 - uv.y()) * texture.rows));
        ++checked;
        wrong += (texture.at<uint8_t>(row, col) < 128) != ink;
      }
      EXPECT_GT(checked, 1000);
      EXPECT_EQ(wrong, 0);
    }
    // Symmetries: the 6 x 4 board's 180-degree turn, nothing for the others; every listed
    // transform maps the print onto itself (sampled, away from edges).
    const bool symmetric_board = object.at("family") == "checkerboard" && object.at("variant") == "6x4";
    ASSERT_EQ(info.contains("symmetries_discrete"), symmetric_board);
    if (symmetric_board) {
      const nlohmann::json& symmetries = info.at("symmetries_discrete");
      ASSERT_EQ(symmetries.size(), 1u);
      ASSERT_EQ(symmetries[0].size(), 16u);
      Eigen::Matrix4d t;
      for (int k = 0; k < 16; ++k) t(k / 4, k % 4) = symmetries[0][static_cast<size_t>(k)].get<double>();
      EXPECT_NEAR(t(0, 0), -1, 1e-12);
      EXPECT_NEAR(t(1, 1), -1, 1e-12);
      EXPECT_NEAR(t(2, 2), 1, 1e-12);
      const auto model = ModelFromObject(object);
      const Eigen::Vector2d h = model->HalfExtent_m();
      for (int i = 0; i < 1000; ++i) {
        const Eigen::Vector4d p(rng.Uniform(-h.x(), h.x()) * 1e3, rng.Uniform(-h.y(), h.y()) * 1e3, 0, 1);
        const Eigen::Vector4d q = t * p;
        EXPECT_EQ(model->IsInk(p.head<2>() * 1e-3), model->IsInk(q.head<2>() * 1e-3));
      }
    }
  }
  // scene_gt / scene_gt_info / scene_camera: every frame of both shards, image id = frame.
  const nlohmann::json scene_gt = LoadJsonFile(scene + "/scene_gt.json");
  const nlohmann::json scene_gt_info = LoadJsonFile(scene + "/scene_gt_info.json");
  const nlohmann::json scene_camera = LoadJsonFile(scene + "/scene_camera.json");
  ASSERT_EQ(scene_gt.size(), labels.size());
  std::map<std::pair<int, int>, int> expected_targets;  // (im_id, obj_id) -> inst_count
  for (const auto& [frame, label] : labels) {
    const std::string key = std::to_string(frame), im = FrameStem(frame);
    SCOPED_TRACE("frame " + key);
    ASSERT_TRUE(scene_gt.contains(key));
    ASSERT_EQ(scene_gt.at(key).size(), label.markers.size());
    EXPECT_EQ(scene_camera.at(key).at("cam_K").size(), 9u);
    for (const std::string sub : {"/gray/", "/depth/"}) EXPECT_TRUE(fs::exists(scene + sub + im + ".png")) << sub;
    const cv::Mat gray = cv::imread(scene + "/gray/" + im + ".png", cv::IMREAD_UNCHANGED);
    EXPECT_EQ(gray.channels(), 1);
    for (size_t m = 0; m < label.markers.size(); ++m) {
      const nlohmann::json& gt = scene_gt.at(key)[m];
      const nlohmann::json& object = objects.at(std::to_string(gt.at("obj_id").get<int>()));
      EXPECT_EQ(object.at("family"), label.markers[m].family);
      EXPECT_EQ(object.at("id"), label.markers[m].id);
      EXPECT_EQ(object.at("variant"), label.markers[m].variant);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(gt.at("cam_t_m2c")[i].get<double>(), label.markers[m].cam_from_marker.translation_m[i] * 1000, 1e-6);
      }
      const std::string mask = im + "_" + FrameStem(static_cast<int>(m)) + ".png";
      EXPECT_TRUE(fs::exists(scene + "/mask/" + mask));
      EXPECT_TRUE(fs::exists(scene + "/mask_visib/" + mask));
      if (scene_gt_info.at(key)[m].at("visib_fract").get<double>() >= 0.1) {
        ++expected_targets[{frame, gt.at("obj_id").get<int>()}];
      }
    }
  }
  // test_targets_bop19.json as enumerate_test_targets would write it from these files.
  std::map<std::pair<int, int>, int> targets;
  for (const auto& t : LoadJsonFile(bop + "/test_targets_bop19.json")) {
    EXPECT_EQ(t.at("scene_id"), 0);
    targets[{t.at("im_id").get<int>(), t.at("obj_id").get<int>()}] = t.at("inst_count").get<int>();
  }
  EXPECT_EQ(targets, expected_targets);
  EXPECT_FALSE(targets.empty());

  // COCO.
  const std::string coco_dir = dir + "/coco";
  {
    const auto r = RunRingsim("export --format coco --dataset " + shards + " --out " + coco_dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const nlohmann::json coco = LoadJsonFile(coco_dir + "/annotations.json");
  for (const char* k : {"year", "version", "description", "contributor", "url", "date_created"}) {
    EXPECT_TRUE(coco.at("info").contains(k)) << k;
  }
  std::set<int> licenses;
  for (const auto& l : coco.at("licenses")) {
    EXPECT_TRUE(l.contains("name") && l.contains("url"));
    licenses.insert(l.at("id").get<int>());
  }
  EXPECT_FALSE(licenses.empty());
  std::map<int, int> frame_of;
  for (const auto& image : coco.at("images")) {
    const int id = image.at("id").get<int>();
    EXPECT_GE(id, 1);
    EXPECT_EQ(frame_of.count(id), 0u);
    frame_of[id] = image.at("ringsim_frame").get<int>();
    EXPECT_EQ(image.at("file_name"), FrameStem(frame_of[id]) + ".png");
    EXPECT_TRUE(fs::exists(coco_dir + "/images/" + image.at("file_name").get<std::string>()));
    EXPECT_EQ(licenses.count(image.at("license").get<int>()), 1u);
    EXPECT_EQ(image.at("width"), 320);
  }
  EXPECT_EQ(frame_of.size(), labels.size());
  std::map<int, nlohmann::json> categories;
  for (const auto& c : coco.at("categories")) {
    EXPECT_GE(c.at("id").get<int>(), 1);
    EXPECT_TRUE(c.at("keypoints").is_array());
    EXPECT_TRUE(c.contains("family"));
    categories[c.at("id").get<int>()] = c;
  }
  std::set<int> annotation_ids;
  int annotations = 0;
  for (const auto& a : coco.at("annotations")) {
    EXPECT_GE(a.at("id").get<int>(), 1);
    EXPECT_TRUE(annotation_ids.insert(a.at("id").get<int>()).second);
    ASSERT_EQ(a.at("iscrowd"), 0);
    const int frame = frame_of.at(a.at("image_id").get<int>());
    const int m = a.at("ringsim_marker").at("label_index").get<int>();
    const nlohmann::json& category = categories.at(a.at("category_id").get<int>());
    EXPECT_EQ(category.at("family"), labels.at(frame).markers[static_cast<size_t>(m)].family);
    EXPECT_EQ(a.at("keypoints").size(), 3 * category.at("keypoints").size());
    std::vector<std::vector<double>> polygons;
    for (const auto& p : a.at("segmentation")) polygons.push_back(p.get<std::vector<double>>());
    const ImageU8 mask = RasteriseCoco(polygons, 320, 240);
    const ImageF index = ReadExrChannel(exr_of.at(frame), "marker_index");
    int differ = 0, area = 0;
    for (int y = 0; y < 240; ++y) {
      for (int x = 0; x < 320; ++x) {
        area += mask(x, y) != 0;
        differ += (mask(x, y) != 0) != (index(x, y) == static_cast<float>(m));
      }
    }
    EXPECT_EQ(differ, 0) << "frame " << frame << " marker " << m;
    EXPECT_EQ(a.at("area").get<int>(), area);
    ++annotations;
  }
  EXPECT_EQ(annotations, 5 * static_cast<int>(labels.size()));  // every marker is in view
}

TEST(ExportSpec, RefusesASweepWithoutImagesAndDuplicateFrames) {
  const std::string dir = MakeTempDir("export_spec_bad");
  std::string config = SweepConfig(dir);
  std::ifstream in(config);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // save_exr without save_images is refused before anything runs.
  const std::string no_images = text.substr(0, text.find("save_images")) + "save_exr: true\n";
  Write(dir + "/no_images.yaml", no_images);
  auto r = RunRingsim("sweep --config " + dir + "/no_images.yaml --out " + dir + "/a");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("save_exr"), std::string::npos) << r.err;
  // A sweep that kept no images: export names sweep.json's missing key.
  Write(dir + "/plain.yaml", text.substr(0, text.find("save_images")));
  ASSERT_EQ(RunRingsim("sweep --config " + dir + "/plain.yaml --out " + dir + "/plain --shard 0/4").exit_code, 0);
  r = RunRingsim("export --format coco --dataset " + dir + "/plain --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("save_images"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out"));
  // The same shard twice: one frame number in two folders.
  ASSERT_EQ(RunRingsim("sweep --config " + config + " --out " + dir + "/s0 --shard 0/4").exit_code, 0);
  fs::copy(dir + "/s0", dir + "/s0_copy", fs::copy_options::recursive);
  r = RunRingsim("export --format bop --dataset " + dir + "/s0 " + dir + "/s0_copy --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unique"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

}  // namespace
}  // namespace ringsim
