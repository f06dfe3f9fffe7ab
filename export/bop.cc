#include "export/bop.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "export/export_frame.h"
#include "render/image_io.h"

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
};
using ObjectKey = std::tuple<std::string, std::string, int, double>;
ObjectKey KeyOf(const TruthMarker& m) { return {m.family, m.variant, m.id, m.size_m}; }

class MarkerObjects {
 public:
  explicit MarkerObjects(const std::vector<FrameTruth>& labels) {
    std::map<ObjectKey, MarkerObject> by_key;  // sorted: obj_ids do not depend on frame order
    for (const FrameTruth& label : labels) {
      for (const TruthMarker& m : label.markers) {
        MarkerObject o;
        o.family = m.family;
        o.variant = m.variant;
        o.id = m.id;
        o.size_m = m.size_m;
        o.half_extent_m = m.sheet_half_extent_m.value_or(Eigen::Vector2d::Zero());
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

std::string SheetPly(const MarkerObject& object) {
  const double hx = object.half_extent_m.x() * 1000, hy = object.half_extent_m.y() * 1000;
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "ply\nformat ascii 1.0\ncomment ringsim %s id %d variant %s: the printed sheet, "
                "mm, marker frame (z toward the viewer)\nelement vertex 4\nproperty float x\n"
                "property float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                "property float nz\nelement face 2\nproperty list uchar int vertex_indices\n"
                "end_header\n%.6f %.6f 0 0 0 1\n%.6f %.6f 0 0 0 1\n%.6f %.6f 0 0 0 1\n"
                "%.6f %.6f 0 0 0 1\n3 0 1 2\n3 0 2 3\n",
                object.family.c_str(), object.id, object.variant.empty() ? "-" : object.variant.c_str(),
                -hx, -hy, hx, -hy, hx, hy, -hx, hy);
  return buf;
}

void WriteJson(const std::string& path, const nlohmann::json& j) { WriteFileAtomic(path, j.dump(1) + "\n"); }

}  // namespace

void BopExportOptions::Check() const {
  if (split.empty() || !std::all_of(split.begin(), split.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
      })) {
    throw Error("", "--split", "must be a non-empty name of [a-z0-9_], got '" + split + "'");
  }
  if (scene_id < 0 || scene_id > 999999) {
    throw Error("", "--scene-id", "must be in [0, 999999], got " + std::to_string(scene_id));
  }
}

BopExportStats ExportBop(const std::string& dataset_dir, const std::string& out_dir,
                         const BopExportOptions& options) {
  options.Check();
  const std::vector<std::string> label_paths = ListFrameLabels(dataset_dir);
  // Pass 1, labels only: refuse distortion before anything is written, and number the objects.
  std::vector<FrameTruth> labels;
  for (const std::string& path : label_paths) {
    labels.push_back(LoadFrameTruth(path));
    if (labels.back().camera.HasDistortion()) {
      throw Error(path, "camera.distortion",
                  "BOP has no distortion model (cam_K only); export an undistorted dataset");
    }
  }
  const MarkerObjects objects(labels);

  StagedDir staged(out_dir);
  const std::string& staging = staged.path();
  const fs::path root(staging);
  const fs::path scene = root / options.split / Digits6(options.scene_id);
  for (const char* sub : {"rgb", "depth", "mask", "mask_visib"}) EnsureWritableDirectory((scene / sub).string());
  EnsureWritableDirectory((root / "models").string());

  BopExportStats stats;
  nlohmann::json scene_camera = nlohmann::json::object(), scene_gt = nlohmann::json::object(),
                 scene_gt_info = nlohmann::json::object();
  bool one_camera = true;
  double first_depth_scale = 0;
  for (size_t f = 0; f < label_paths.size(); ++f) {
    const ExportFrame frame = LoadExportFrame(label_paths[f]);
    const CameraIntrinsics& camera = frame.label.camera;
    const CameraIntrinsics& first = labels.front().camera;
    one_camera = one_camera && camera.width == first.width && camera.height == first.height &&
                 camera.fx == first.fx && camera.fy == first.fy && camera.cx == first.cx &&
                 camera.cy == first.cy;
    const std::string im = Digits6(frame.image_id);
    const std::string key = std::to_string(frame.image_id);
    if (scene_gt.contains(key)) throw Error(frame.label_path, "", "two labels with image id " + key);
    const double depth_scale = DepthScaleMm(frame.depth_m);
    if (f == 0) first_depth_scale = depth_scale;
    scene_camera[key] = {{"cam_K", RowMajor(camera.K())}, {"depth_scale", depth_scale}};
    CopyFileTo(frame.image_path, (scene / "rgb" / (im + ".png")).string());
    WritePng16((scene / "depth" / (im + ".png")).string(), DepthImage(frame.depth_m, depth_scale));

    const std::vector<ImageU8> sheets = SheetMasks(frame);
    nlohmann::json gt = nlohmann::json::array(), info = nlohmann::json::array();
    for (size_t m = 0; m < frame.label.markers.size(); ++m) {
      const TruthMarker& marker = frame.label.markers[m];
      const ImageU8 visible = VisibleMask(frame, static_cast<int>(m));
      const std::string name = im + "_" + Digits6(static_cast<int64_t>(m)) + ".png";
      WritePng8((scene / "mask" / name).string(), sheets[m]);
      WritePng8((scene / "mask_visib" / name).string(), visible);
      const MaskBox whole = WholeSilhouette(camera, marker, sheets[m]);
      const MaskBox visib = BoxOfMask(visible);
      int64_t valid = 0;
      for (size_t i = 0; i < sheets[m].size(); ++i) {
        if (sheets[m].data()[i] && frame.depth_m.data()[i] > 0) ++valid;
      }
      const Eigen::Vector3d t_mm = marker.cam_from_marker.translation_m * 1000.0;
      gt.push_back({{"cam_R_m2c", RowMajor(marker.cam_from_marker.ToRigid().RotationMatrix())},
                    {"cam_t_m2c", {t_mm.x(), t_mm.y(), t_mm.z()}},
                    {"obj_id", objects.ObjId(marker)}});
      info.push_back({{"bbox_obj", Bbox(whole)},
                      {"bbox_visib", Bbox(visib)},
                      {"px_count_all", whole.count},
                      {"px_count_valid", valid},
                      {"px_count_visib", visib.count},
                      {"visib_fract", whole.count ? static_cast<double>(visib.count) / whole.count : 0.0}});
      ++stats.annotations;
    }
    scene_gt[key] = gt;
    scene_gt_info[key] = info;
    ++stats.images;
  }
  WriteJson((scene / "scene_camera.json").string(), scene_camera);
  WriteJson((scene / "scene_gt.json").string(), scene_gt);
  WriteJson((scene / "scene_gt_info.json").string(), scene_gt_info);
  if (one_camera) {
    const CameraIntrinsics& c = labels.front().camera;
    WriteJson((root / "camera.json").string(),
              {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"width", c.width},
               {"height", c.height}, {"depth_scale", first_depth_scale}});
  }
  nlohmann::json models_info = nlohmann::json::object();
  for (const MarkerObject& object : objects.objects()) {
    const std::string key = std::to_string(object.obj_id);
    WriteFileAtomic((root / "models" / ("obj_" + Digits6(object.obj_id) + ".ply")).string(), SheetPly(object));
    const double hx = object.half_extent_m.x() * 1000, hy = object.half_extent_m.y() * 1000;
    models_info[key] = {{"diameter", 2 * std::hypot(hx, hy)}, {"min_x", -hx}, {"min_y", -hy},
                        {"min_z", 0.0}, {"size_x", 2 * hx}, {"size_y", 2 * hy}, {"size_z", 0.0}};
  }
  WriteJson((root / "models" / "models_info.json").string(), models_info);
  WriteJson((root / "objects.json").string(), objects.ToJson());
  stats.objects = static_cast<int>(objects.objects().size());
  staged.Commit();
  return stats;
}

}  // namespace ringsim
