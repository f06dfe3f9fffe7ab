#include "export/coco.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "export/export_frame.h"

namespace ringsim {
namespace {
namespace fs = std::filesystem;

// Uncompressed COCO RLE: column-major (x outer, y inner) runs, the first one of 0s.
nlohmann::json UncompressedRle(const ImageU8& mask) {
  nlohmann::json counts = nlohmann::json::array();
  bool current = false;
  int64_t run = 0;
  for (int x = 0; x < mask.width(); ++x) {
    for (int y = 0; y < mask.height(); ++y) {
      const bool set = mask(x, y) != 0;
      if (set != current) {
        counts.push_back(run);
        run = 0;
        current = set;
      }
      ++run;
    }
  }
  counts.push_back(run);
  return {{"counts", counts}, {"size", {mask.height(), mask.width()}}};
}

std::string CategoryName(const TruthMarker& m) {
  return m.family == "checkerboard" && !m.variant.empty() ? m.family + "_" + m.variant : m.family;
}

// 1-based pairs of keypoint indices: lines a viewer draws between keypoints.
nlohmann::json Skeleton(const TruthMarker& m) {
  std::map<std::string, int> index;
  for (size_t k = 0; k < m.keypoints.size(); ++k) index[m.keypoints[k].name] = static_cast<int>(k) + 1;
  std::vector<std::pair<std::string, std::string>> pairs;
  if (m.family == "ring") {
    pairs = {{"A", "B"}, {"B", "C"}, {"C", "D"}, {"D", "A"}, {"A", "E"}, {"E", "F"}};
  } else if (m.family == "apriltag" || m.family == "aruco") {
    pairs = {{"top_left", "top_right"}, {"top_right", "bottom_right"},
             {"bottom_right", "bottom_left"}, {"bottom_left", "top_left"}};
  } else if (m.family == "checkerboard") {
    for (const auto& [name, i] : index) {
      int row = 0, col = 0;
      if (std::sscanf(name.c_str(), "corner_%d_%d", &row, &col) != 2) continue;
      pairs.push_back({name, "corner_" + std::to_string(row) + "_" + std::to_string(col + 1)});
      pairs.push_back({name, "corner_" + std::to_string(row + 1) + "_" + std::to_string(col)});
    }
  }
  nlohmann::json skeleton = nlohmann::json::array();
  for (const auto& [a, b] : pairs) {
    if (index.count(a) && index.count(b)) skeleton.push_back({index[a], index[b]});
  }
  return skeleton;
}

}  // namespace

CocoExportStats ExportCoco(const std::string& dataset_dir, const std::string& out_dir) {
  const std::vector<std::string> label_paths = ListFrameLabels(dataset_dir);
  // Categories first (labels only), so their ids do not depend on which frame shows them.
  std::map<std::string, TruthMarker> category_markers;  // name -> a marker of that layout
  for (const std::string& path : label_paths) {
    for (const TruthMarker& m : LoadFrameTruth(path).markers) {
      auto [it, inserted] = category_markers.emplace(CategoryName(m), m);
      std::vector<std::string> a, b;
      for (const auto& k : it->second.keypoints) a.push_back(k.name);
      for (const auto& k : m.keypoints) b.push_back(k.name);
      if (a != b) throw Error(path, "markers", "two " + it->first + " markers with different keypoints");
    }
  }
  nlohmann::json categories = nlohmann::json::array();
  std::map<std::string, int> category_ids;
  for (const auto& [name, m] : category_markers) {
    const int id = static_cast<int>(categories.size()) + 1;
    category_ids[name] = id;
    nlohmann::json names = nlohmann::json::array();
    for (const auto& k : m.keypoints) names.push_back(k.name);
    categories.push_back({{"id", id}, {"name", name}, {"supercategory", "fiducial_marker"},
                          {"keypoints", names}, {"skeleton", Skeleton(m)}});
  }

  StagedDir staged(out_dir);
  const std::string& staging = staged.path();
  EnsureWritableDirectory((fs::path(staging) / "images").string());
  nlohmann::json images = nlohmann::json::array(), annotations = nlohmann::json::array();
  CocoExportStats stats;
  for (const std::string& path : label_paths) {
    const ExportFrame frame = LoadExportFrame(path);
    const CameraIntrinsics& camera = frame.label.camera;
    const std::string file_name = fs::path(path).stem().string() + ".png";
    CopyFileTo(frame.image_path, (fs::path(staging) / "images" / file_name).string());
    images.push_back({{"id", frame.image_id}, {"file_name", file_name}, {"width", camera.width},
                      {"height", camera.height}});
    ++stats.images;
    for (size_t m = 0; m < frame.label.markers.size(); ++m) {
      const TruthMarker& marker = frame.label.markers[m];
      const ImageU8 visible = VisibleMask(frame, static_cast<int>(m));
      const MaskBox box = BoxOfMask(visible);
      if (box.count == 0) continue;  // nothing of it to annotate
      nlohmann::json keypoints = nlohmann::json::array();
      int labelled = 0;
      for (const TruthKeypoint& k : marker.keypoints) {
        int v = 0;
        double x = 0, y = 0;
        if (k.image_px) {
          const int px = static_cast<int>(std::lround(k.image_px->x()));
          const int py = static_cast<int>(std::lround(k.image_px->y()));
          if (px >= 0 && py >= 0 && px < camera.width && py < camera.height) {
            v = frame.marker_index(px, py) == static_cast<float>(m) ? 2 : 1;
            x = k.image_px->x() + kCocoPixelShift;
            y = k.image_px->y() + kCocoPixelShift;
          }
        }
        if (v > 0) ++labelled;
        keypoints.push_back(x);
        keypoints.push_back(y);
        keypoints.push_back(v);
      }
      annotations.push_back(
          {{"id", static_cast<int>(annotations.size()) + 1},
           {"image_id", frame.image_id},
           {"category_id", category_ids.at(CategoryName(marker))},
           {"iscrowd", 0},
           {"bbox", {box.x0, box.y0, box.width(), box.height()}},
           {"area", box.count},
           {"segmentation", UncompressedRle(visible)},
           {"keypoints", keypoints},
           {"num_keypoints", labelled},
           {"ringsim_marker", {{"family", marker.family}, {"id", marker.id},
                               {"variant", marker.variant}, {"size_m", marker.size_m},
                               {"label_index", m}}}});
      ++stats.annotations;
    }
  }
  const nlohmann::json coco = {
      {"info", {{"description", "ringsim dataset " + dataset_dir},
                {"pixel_convention", "COCO: (0, 0) is the top-left corner of the top-left pixel; "
                                     "ringsim coordinates + 0.5"}}},
      {"images", images},
      {"annotations", annotations},
      {"categories", categories}};
  WriteFileAtomic((fs::path(staging) / "annotations.json").string(), coco.dump(1) + "\n");
  stats.categories = static_cast<int>(categories.size());
  staged.Commit();
  return stats;
}

}  // namespace ringsim
