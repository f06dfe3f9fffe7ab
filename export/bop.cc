#include "export/bop.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "export/export_frame.h"
#include "render/image_io.h"
#include "scene/marker_model.h"

namespace ringsim {
namespace {
namespace fs = std::filesystem;

std::string Digits6(int64_t n) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06lld", static_cast<long long>(n));
  return buf;
}

// One BOP object per (family, variant, id, size): a model has one size.
struct MarkerObject {
  int obj_id = 0;
  std::string family, variant;
  int id = 0;
  double size_m = 0;
  Eigen::Vector2d half_extent_m = Eigen::Vector2d::Zero();  // the printed sheet
  std::shared_ptr<const MarkerModel> model;  // rebuilt from the label; null: not rebuildable
};

// The printed marker of a label entry, rebuilt from its family, id, size and code book
// (DESIGN §5: a label alone rebuilds the marker); null for a family this build cannot draw.
std::shared_ptr<const MarkerModel> ModelOf(const TruthMarker& m, const std::string& label_path) {
  MarkerSpec spec;
  spec.family = m.family;
  spec.id = m.id;
  spec.size_m = m.size_m;
  if (m.family == "aruco" && !m.variant.empty()) spec.dictionary = m.variant;
  if (m.family == "apriltag" && !m.variant.empty()) spec.tag_family = m.variant;
  if (m.family == "checkerboard" && !m.variant.empty() &&
      std::sscanf(m.variant.c_str(), "%dx%d", &spec.squares_x, &spec.squares_y) != 2) {
    throw Error(label_path, "variant", "expected the checkerboard's squares as \"XxY\", got '" + m.variant + "'");
  }
  if (m.family != "ring" && m.family != "aruco" && m.family != "apriltag" && m.family != "checkerboard") {
    return nullptr;
  }
  return CreateMarkerModel(spec, label_path, "markers.");
}
using ObjectKey = std::tuple<std::string, std::string, int, double>;
ObjectKey KeyOf(const TruthMarker& m) { return {m.family, m.variant, m.id, m.size_m}; }

class MarkerObjects {
 public:
  MarkerObjects(const std::vector<FrameTruth>& labels, const std::vector<std::string>& label_paths) {
    std::map<ObjectKey, MarkerObject> by_key;  // sorted: obj_ids do not depend on frame order
    for (size_t f = 0; f < labels.size(); ++f) {
      for (const TruthMarker& m : labels[f].markers) {
        if (by_key.count(KeyOf(m))) continue;
        MarkerObject o;
        o.family = m.family;
        o.variant = m.variant;
        o.id = m.id;
        o.size_m = m.size_m;
        o.half_extent_m = m.sheet_half_extent_m.value_or(Eigen::Vector2d::Zero());
        o.model = ModelOf(m, label_paths[f]);
        by_key.emplace(KeyOf(m), o);
      }
    }
    for (auto& [key, object] : by_key) {
      object.obj_id = static_cast<int>(objects_.size()) + 1;
      ids_[key] = object.obj_id;
      objects_.push_back(object);
    }
  }
  int ObjId(const TruthMarker& m) const { return ids_.at(KeyOf(m)); }
  const std::vector<MarkerObject>& objects() const { return objects_; }
  nlohmann::json ToJson() const {
    nlohmann::json j = nlohmann::json::object();
    for (const MarkerObject& o : objects_) {
      j[std::to_string(o.obj_id)] = {{"family", o.family}, {"variant", o.variant}, {"id", o.id},
                                     {"size_m", o.size_m}};
    }
    return j;
  }

 private:
  std::map<ObjectKey, int> ids_;
  std::vector<MarkerObject> objects_;
};

nlohmann::json Bbox(const MaskBox& box) {
  if (box.count == 0) return {-1, -1, -1, -1};
  return {box.x0, box.y0, box.width(), box.height()};
}

// The sheet's silhouette over the whole image plane (BOP's bbox_obj and px_count_all include
// what lies outside the image): pixel centres inside the projected sheet rectangle. Without
// distortion the rectangle projects to a convex quadrilateral when all four corners lie in
// front of the camera; otherwise (a sheet cut by the image plane) the in-image mask stands in.
MaskBox WholeSilhouette(const CameraIntrinsics& camera, const TruthMarker& marker,
                        const ImageU8& sheet_mask) {
  const Eigen::Vector2d h = *marker.sheet_half_extent_m;
  std::array<Eigen::Vector2d, 4> corners;
  const std::array<Eigen::Vector2d, 4> signs = {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1),
                                                Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p_cam =
        marker.cam_from_marker.ToRigid() * Eigen::Vector3d(signs[i].x() * h.x(), signs[i].y() * h.y(), 0);
    if (!(p_cam.z() > 0)) return BoxOfMask(sheet_mask);
    corners[i] = Eigen::Vector2d(camera.fx * p_cam.x() / p_cam.z() + camera.cx,
                                 camera.fy * p_cam.y() / p_cam.z() + camera.cy);
  }
  double min_x = corners[0].x(), max_x = min_x, min_y = corners[0].y(), max_y = min_y;
  for (const auto& c : corners) {
    min_x = std::min(min_x, c.x());
    max_x = std::max(max_x, c.x());
    min_y = std::min(min_y, c.y());
    max_y = std::max(max_y, c.y());
  }
  // A sheet seen edge-on or absurdly large would make this loop long; the in-image mask is
  // then the better answer anyway.
  if ((max_x - min_x) * (max_y - min_y) > 64.0 * camera.width * camera.height) {
    return BoxOfMask(sheet_mask);
  }
  double orientation = 0;  // sign of the quadrilateral's area
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d& a = corners[i];
    const Eigen::Vector2d& b = corners[(i + 1) % 4];
    orientation += a.x() * b.y() - a.y() * b.x();
  }
  MaskBox box;
  box.x0 = box.y0 = std::numeric_limits<int>::max();
  box.x1 = box.y1 = std::numeric_limits<int>::min();
  for (int y = static_cast<int>(std::ceil(min_y)); y <= static_cast<int>(std::floor(max_y)); ++y) {
    for (int x = static_cast<int>(std::ceil(min_x)); x <= static_cast<int>(std::floor(max_x)); ++x) {
      bool inside = true;
      for (int i = 0; i < 4 && inside; ++i) {
        const Eigen::Vector2d e = corners[(i + 1) % 4] - corners[i];
        const Eigen::Vector2d q = Eigen::Vector2d(x, y) - corners[i];
        inside = (e.x() * q.y() - e.y() * q.x()) * orientation >= 0;
      }
      if (!inside) continue;
      ++box.count;
      box.x0 = std::min(box.x0, x);
      box.y0 = std::min(box.y0, y);
      box.x1 = std::max(box.x1, x);
      box.y1 = std::max(box.y1, y);
    }
  }
  if (box.count == 0) return MaskBox();
  return box;
}

// Depth in mm per unit: the finest of 0.1, 1, 10, 100 mm that holds the farthest hit in 16 bits.
double DepthScaleMm(const ImageF& depth_m) {
  double max_mm = 0;
  for (const float z : depth_m.pixels()) {
    if (std::isfinite(z)) max_mm = std::max(max_mm, 1000.0 * z);
  }
  for (const double scale : {0.1, 1.0, 10.0, 100.0}) {
    if (max_mm / scale <= 65535.0) return scale;
  }
  return 1000.0;
}

ImageU16 DepthImage(const ImageF& depth_m, double depth_scale_mm) {
  ImageU16 out(depth_m.width(), depth_m.height(), 0);
  for (size_t i = 0; i < out.size(); ++i) {
    const double z = depth_m.data()[i];
    if (!(z > 0) || !std::isfinite(z)) continue;
    out.data()[i] = static_cast<uint16_t>(std::min(65535.0, std::round(1000.0 * z / depth_scale_mm)));
  }
  return out;
}

nlohmann::json RowMajor(const Eigen::Matrix3d& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.push_back(m(r, c));
  }
  return out;
}

// The printed sheet as a texture: kTextureSidePx on the sheet's longer side, square pixels
// centred on the sheet, row 0 at the top (largest y), each pixel the paper fraction of
// kTextureSubsamples^2 stratified IsInk samples (ink 0, paper 255), as `ringsim marker` prints.
constexpr int kTextureSidePx = 1024;
constexpr int kTextureSubsamples = 2;
ImageU8 SheetTexture(const MarkerModel& model, const Eigen::Vector2d& half_extent_m) {
  const double pitch_m = 2 * half_extent_m.maxCoeff() / kTextureSidePx;
  const int width = std::max(1, static_cast<int>(std::lround(2 * half_extent_m.x() / pitch_m)));
  const int height = std::max(1, static_cast<int>(std::lround(2 * half_extent_m.y() / pitch_m)));
  ImageU8 image(width, height);
  const double x0 = -0.5 * width * pitch_m, y0 = 0.5 * height * pitch_m;
  const double step = pitch_m / kTextureSubsamples;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      int paper = 0;
      for (int j = 0; j < kTextureSubsamples; ++j) {
        for (int i = 0; i < kTextureSubsamples; ++i) {
          paper += model.IsInk({x0 + u * pitch_m + (i + 0.5) * step, y0 - v * pitch_m - (j + 0.5) * step}) ? 0 : 1;
        }
      }
      image(u, v) = static_cast<uint8_t>(std::lround(255.0 * paper / (kTextureSubsamples * kTextureSubsamples)));
    }
  }
  return image;
}

// Turns of the printed sheet about its normal (z) by 90, 180 or 270 degrees that leave it
// looking the same: BOP's symmetries_discrete, each a row-major 4x4 model-to-model transform
// (translation 0 mm). A turn is a symmetry when the sheet's outline maps onto itself (90 and
// 270: a square sheet) and at most kSymmetryMismatch of the texture's pixels change by more
// than half the ink contrast (the texture grid is centred, so a turn maps pixel centres onto
// pixel centres; the allowance is for samples that land exactly on an ink edge). Of the
// built-in markers only checkerboards whose two sides have the same parity pass (180
// degrees; odd square boards also 90): the ring's E, the tags' codes and a 7 x 6 board are
// not symmetric.
constexpr double kSymmetryMismatch = 1e-3;
nlohmann::json DiscreteSymmetries(const ImageU8& texture) {
  nlohmann::json out = nlohmann::json::array();
  const int w = texture.width(), h = texture.height();
  for (const int quarter_turns : {1, 2, 3}) {
    if (quarter_turns != 2 && w != h) continue;
    int64_t mismatched = 0;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        // Marker (x, y) -> (-y, x) a quarter turn; in texture pixels (row down, square
        // texture) that is (u, v) -> (v, w - 1 - u).
        int tu = w - 1 - u, tv = h - 1 - v;
        if (quarter_turns == 1) {
          tu = v;
          tv = w - 1 - u;
        } else if (quarter_turns == 3) {
          tu = w - 1 - v;
          tv = u;
        }
        mismatched += std::abs(static_cast<int>(texture(u, v)) - static_cast<int>(texture(tu, tv))) > 127;
      }
    }
    if (mismatched > kSymmetryMismatch * w * h) continue;
    const double angle = quarter_turns * 0.5 * 3.14159265358979323846;
    const double c = std::round(std::cos(angle)), sn = std::round(std::sin(angle));
    out.push_back({c, sn == 0 ? 0.0 : -sn, 0.0, 0.0, sn, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0});
  }
  return out;
}

// The printed sheet as BOP reads a model (bop_toolkit inout.load_ply): two triangles in mm in
// the marker frame (z toward the viewer), per-vertex normals and texture_u / texture_v
// (OpenGL's convention, v = 0 at the bottom row of the texture image, which is the sheet's
// -y edge), and "comment TextureFile" naming the texture beside it, when there is one.
std::string SheetPly(const MarkerObject& object, const std::string& texture_file) {
  const double hx = object.half_extent_m.x() * 1000, hy = object.half_extent_m.y() * 1000;
  std::string ply = "ply\nformat ascii 1.0\n";
  ply += "comment ringsim " + object.family + " id " + std::to_string(object.id) + " variant " +
         (object.variant.empty() ? "-" : object.variant) + ": the printed sheet, mm, marker frame (z toward the viewer)\n";
  if (!texture_file.empty()) ply += "comment TextureFile " + texture_file + "\n";
  ply += "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
         "property float nx\nproperty float ny\nproperty float nz\n";
  if (!texture_file.empty()) ply += "property float texture_u\nproperty float texture_v\n";
  ply += "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  const double corners[4][4] = {{-hx, -hy, 0, 0}, {hx, -hy, 1, 0}, {hx, hy, 1, 1}, {-hx, hy, 0, 1}};
  for (const auto& c : corners) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%.6f %.6f 0 0 0 1", c[0], c[1]);
    ply += buf;
    if (!texture_file.empty()) {
      std::snprintf(buf, sizeof(buf), " %g %g", c[2], c[3]);
      ply += buf;
    }
    ply += "\n";
  }
  ply += "3 0 1 2\n3 0 2 3\n";
  return ply;
}

// BOP 19's test targets: the objects visible in at least this fraction (bop_toolkit's
// enumerate_test_targets, min_visib_fract).
constexpr double kMinVisibFract = 0.1;

void WriteJson(const std::string& path, const nlohmann::json& j) { WriteFileAtomic(path, j.dump(1) + "\n"); }

}  // namespace

void BopExportOptions::CheckInto(OptionCheck* check) const {
  if (split.empty() || !std::all_of(split.begin(), split.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
      })) {
    check->Fail("--split", "must be a non-empty name of [a-z0-9_], got '" + split + "'");
  }
  if (scene_id < 0 || scene_id > 999999) {
    check->Fail("--scene-id", "must be in [0, 999999], got " + std::to_string(scene_id));
  }
}

namespace {

// Pass 1, labels only: refuses distortion before anything is written.
std::vector<FrameTruth> LoadUndistortedLabels(const std::vector<std::string>& label_paths) {
  std::vector<FrameTruth> labels;
  for (const std::string& path : label_paths) {
    labels.push_back(LoadFrameTruth(path));
    if (labels.back().camera.HasDistortion()) {
      throw Error(path, "camera.distortion",
                  "BOP has no distortion model (cam_K only); export an undistorted dataset");
    }
  }
  return labels;
}

bool SameCamera(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx &&
         a.cy == b.cy;
}

// The scene's JSON files, filled frame by frame.
struct BopSceneFiles {
  nlohmann::json scene_camera = nlohmann::json::object(), scene_gt = nlohmann::json::object(),
                 scene_gt_info = nlohmann::json::object(), test_targets = nlohmann::json::array();
};

// One marker of a frame: its mask and visible mask, its ground truth and its gt_info entry
// (bop_toolkit's calc_gt_info: boxes, pixel counts, visible fraction).
void ExportBopMarker(const ExportFrame& frame, size_t m, const ImageU8& sheet, const MarkerObjects& objects,
                     const fs::path& scene, nlohmann::json* gt, nlohmann::json* info,
                     std::map<int, int>* targets) {
  const TruthMarker& marker = frame.label.markers[m];
  const ImageU8 visible = VisibleMask(frame, static_cast<int>(m));
  const std::string name = Digits6(frame.image_id) + "_" + Digits6(static_cast<int64_t>(m)) + ".png";
  WritePng8((scene / "mask" / name).string(), sheet);
  WritePng8((scene / "mask_visib" / name).string(), visible);
  const MaskBox whole = WholeSilhouette(frame.label.camera, marker, sheet);
  const MaskBox visib = BoxOfMask(visible);
  int64_t valid = 0;
  for (size_t i = 0; i < sheet.size(); ++i) {
    if (sheet.data()[i] && frame.depth_m.data()[i] > 0) ++valid;
  }
  const double visib_fract = whole.count ? static_cast<double>(visib.count) / whole.count : 0.0;
  if (visib_fract >= kMinVisibFract) ++(*targets)[objects.ObjId(marker)];
  const Eigen::Vector3d t_mm = marker.cam_from_marker.translation_m * 1000.0;
  gt->push_back({{"cam_R_m2c", RowMajor(marker.cam_from_marker.ToRigid().RotationMatrix())},
                 {"cam_t_m2c", {t_mm.x(), t_mm.y(), t_mm.z()}},
                 {"obj_id", objects.ObjId(marker)}});
  info->push_back({{"bbox_obj", Bbox(whole)},
                   {"bbox_visib", Bbox(visib)},
                   {"px_count_all", whole.count},
                   {"px_count_valid", valid},
                   {"px_count_visib", visib.count},
                   {"visib_fract", visib_fract}});
}

// One frame: its grey image, depth, masks and JSON entries. Returns its depth scale.
double ExportBopFrame(const ExportFrame& frame, const MarkerObjects& objects, const fs::path& scene,
                      const BopExportOptions& options, BopSceneFiles* files, BopExportCounters* stats) {
  const CameraIntrinsics& camera = frame.label.camera;
  const std::string im = Digits6(frame.image_id);
  const std::string key = std::to_string(frame.image_id);
  if (files->scene_gt.contains(key)) throw Error(frame.label_path, "", "two labels with image id " + key);
  const double depth_scale = DepthScaleMm(frame.depth_m);
  files->scene_camera[key] = {{"cam_K", RowMajor(camera.K())}, {"depth_scale", depth_scale}};
  CopyFileTo(frame.image_path, (scene / "gray" / (im + ".png")).string());
  WritePng16((scene / "depth" / (im + ".png")).string(), DepthImage(frame.depth_m, depth_scale));

  const std::vector<ImageU8> sheets = SheetMasks(frame);
  nlohmann::json gt = nlohmann::json::array(), info = nlohmann::json::array();
  std::map<int, int> targets;  // obj_id -> instances with visib_fract >= kMinVisibFract
  for (size_t m = 0; m < frame.label.markers.size(); ++m) {
    ExportBopMarker(frame, m, sheets[m], objects, scene, &gt, &info, &targets);
    ++stats->annotations;
  }
  for (const auto& [obj_id, count] : targets) {
    files->test_targets.push_back({{"im_id", frame.image_id}, {"inst_count", count}, {"obj_id", obj_id},
                                   {"scene_id", options.scene_id}});
  }
  files->scene_gt[key] = gt;
  files->scene_gt_info[key] = info;
  ++stats->images;
  return depth_scale;
}

// The models, their textures and models_info.json, in models/ for renderers and in
// models_eval/ for bop_toolkit's evaluation (eval_calc_errors reads model_type "eval"): the
// sheet is already a uniform two-triangle mesh.
void WriteBopModels(const MarkerObjects& objects, const fs::path& root) {
  nlohmann::json models_info = nlohmann::json::object();
  for (const MarkerObject& object : objects.objects()) {
    const std::string key = std::to_string(object.obj_id);
    const std::string stem = "obj_" + Digits6(object.obj_id);
    ImageU8 texture;
    if (object.model) texture = SheetTexture(*object.model, object.half_extent_m);
    const std::string texture_file = object.model ? stem + ".png" : "";
    const double hx = object.half_extent_m.x() * 1000, hy = object.half_extent_m.y() * 1000;
    models_info[key] = {{"diameter", 2 * std::hypot(hx, hy)}, {"min_x", -hx}, {"min_y", -hy},
                        {"min_z", 0.0}, {"size_x", 2 * hx}, {"size_y", 2 * hy}, {"size_z", 0.0}};
    if (object.model) {
      const nlohmann::json symmetries = DiscreteSymmetries(texture);
      if (!symmetries.empty()) models_info[key]["symmetries_discrete"] = symmetries;
    }
    for (const char* sub : {"models", "models_eval"}) {
      WriteFileAtomic((root / sub / (stem + ".ply")).string(), SheetPly(object, texture_file));
      if (object.model) WritePng8((root / sub / texture_file).string(), texture);
    }
  }
  for (const char* sub : {"models", "models_eval"}) WriteJson((root / sub / "models_info.json").string(), models_info);
}

}  // namespace

BopExportCounters ExportBop(const std::vector<std::string>& dataset_dirs, const std::string& out_dir,
                         const BopExportOptions& options) {
  ThrowIfInvalid(options);
  const std::vector<std::string> label_paths = ListDatasetLabels(dataset_dirs);
  const std::vector<FrameTruth> labels = LoadUndistortedLabels(label_paths);
  const MarkerObjects objects(labels, label_paths);  // numbers the objects

  StagedDir staged(out_dir);
  const fs::path root(staged.path());
  const fs::path scene = root / options.split / Digits6(options.scene_id);
  for (const char* sub : {"gray", "depth", "mask", "mask_visib"}) EnsureWritableDirectory((scene / sub).string());
  for (const char* sub : {"models", "models_eval"}) EnsureWritableDirectory((root / sub).string());

  BopExportCounters stats;
  BopSceneFiles files;
  bool one_camera = true;
  double first_depth_scale = 0;
  for (size_t f = 0; f < label_paths.size(); ++f) {
    const ExportFrame frame = LoadExportFrame(label_paths[f]);
    one_camera = one_camera && SameCamera(frame.label.camera, labels.front().camera);
    const double depth_scale = ExportBopFrame(frame, objects, scene, options, &files, &stats);
    if (f == 0) first_depth_scale = depth_scale;
  }
  WriteJson((scene / "scene_camera.json").string(), files.scene_camera);
  WriteJson((scene / "scene_gt.json").string(), files.scene_gt);
  WriteJson((scene / "scene_gt_info.json").string(), files.scene_gt_info);
  if (one_camera) {
    const CameraIntrinsics& c = labels.front().camera;
    WriteJson((root / "camera.json").string(),
              {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"width", c.width},
               {"height", c.height}, {"depth_scale", first_depth_scale}});
  }
  WriteJson((root / "test_targets_bop19.json").string(), files.test_targets);
  WriteBopModels(objects, root);
  WriteJson((root / "objects.json").string(), objects.ToJson());
  stats.objects = static_cast<int>(objects.objects().size());
  staged.Commit();
  return stats;
}

}  // namespace ringsim
