#include "export/coco.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "export/export_frame.h"
#include "export/mask_polygon.h"

namespace ringsim {
namespace {
namespace fs = std::filesystem;

// The one licence record: the images are rendered, their terms are the dataset owner's.
constexpr int kLicenseId = 1;
constexpr const char* kLicenseName = "unspecified (rendered by ringsim; set by the dataset's owner)";
constexpr const char* kLicenseUrl = "";

// UTC date "YYYY/MM/DD" (COCO's date_created spelling) of the newest label: when the dataset
// was rendered, so exporting the same files twice gives the same bytes.
std::string RenderDate(const std::vector<std::string>& label_paths) {
  std::filesystem::file_time_type newest = std::filesystem::file_time_type::min();
  for (const std::string& path : label_paths) {
    std::error_code ec;
    const auto t = std::filesystem::last_write_time(path, ec);
    if (!ec && t > newest) newest = t;
  }
  const auto system = std::chrono::time_point_cast<std::chrono::system_clock::duration>(
      newest - std::filesystem::file_time_type::clock::now() + std::chrono::system_clock::now());
  const std::time_t seconds = std::chrono::system_clock::to_time_t(system);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buf[16];
  std::strftime(buf, sizeof(buf), "%Y/%m/%d", &utc);
  return buf;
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

// Categories first (labels only), so their ids do not depend on which frame shows them:
// one per family and checkerboard layout, numbered from 1 in name order. Two markers of one
// category with different keypoints are refused.
nlohmann::json CocoCategories(const std::vector<std::string>& label_paths, std::map<std::string, int>* ids) {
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
  for (const auto& [name, m] : category_markers) {
    const int id = static_cast<int>(categories.size()) + 1;
    (*ids)[name] = id;
    nlohmann::json names = nlohmann::json::array();
    for (const auto& k : m.keypoints) names.push_back(k.name);
    categories.push_back({{"id", id}, {"name", name}, {"supercategory", "fiducial_marker"},
                          {"family", m.family}, {"variant", m.variant},
                          {"keypoints", names}, {"skeleton", Skeleton(m)}});
  }
  return categories;
}

// The keypoints as COCO's [x, y, v] triples: v = 2 where the marker itself is seen at the
// keypoint's pixel, 1 where something occludes it, 0 (at 0, 0) outside the image.
nlohmann::json CocoKeypoints(const ExportFrame& frame, size_t m, int* labelled) {
  const CameraIntrinsics& camera = frame.label.camera;
  nlohmann::json keypoints = nlohmann::json::array();
  *labelled = 0;
  for (const TruthKeypoint& k : frame.label.markers[m].keypoints) {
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
    if (v > 0) ++*labelled;
    keypoints.push_back(x);
    keypoints.push_back(y);
    keypoints.push_back(v);
  }
  return keypoints;
}

// The annotations of one image: one per marker with a visible pixel, its polygons from the
// visible mask (iscrowd 0).
void AddCocoAnnotations(const ExportFrame& frame, int image_id, const std::map<std::string, int>& category_ids,
                        nlohmann::json* annotations, CocoExportCounters* stats) {
  for (size_t m = 0; m < frame.label.markers.size(); ++m) {
    const TruthMarker& marker = frame.label.markers[m];
    const ImageU8 visible = VisibleMask(frame, static_cast<int>(m));
    const MaskBox box = BoxOfMask(visible);
    if (box.count == 0) continue;  // nothing of it to annotate
    int labelled = 0;
    const nlohmann::json keypoints = CocoKeypoints(frame, m, &labelled);
    annotations->push_back(
        {{"id", static_cast<int>(annotations->size()) + 1},
         {"image_id", image_id},
         {"category_id", category_ids.at(CategoryName(marker))},
         {"iscrowd", 0},
         {"bbox", {box.x0, box.y0, box.width(), box.height()}},
         {"area", box.count},
         {"segmentation", MaskPolygons(visible)},
         {"keypoints", keypoints},
         {"num_keypoints", labelled},
         {"ringsim_marker", {{"family", marker.family}, {"id", marker.id},
                             {"variant", marker.variant}, {"size_m", marker.size_m},
                             {"label_index", m}}}});
    ++stats->annotations;
  }
}

// COCO's info and licenses, dated by the newest label.
nlohmann::json CocoInfo(const std::vector<std::string>& dataset_dirs, const std::vector<std::string>& label_paths) {
  const std::string rendered = RenderDate(label_paths);
  std::string sources;
  for (const std::string& dir : dataset_dirs) sources += (sources.empty() ? "" : ", ") + dir;
  return {{"description", "ringsim dataset " + sources},
          {"url", ""},
          {"version", "1.0"},
          {"year", std::stoi(rendered.substr(0, 4))},
          {"contributor", "ringsim (rendered)"},
          {"date_created", rendered},
          {"pixel_convention", "COCO: (0, 0) is the top-left corner of the top-left pixel; "
                               "ringsim coordinates + 0.5"},
          {"image_id", "ringsim frame number + 1 (images[].ringsim_frame)"}};
}

}  // namespace

CocoExportCounters ExportCoco(const std::vector<std::string>& dataset_dirs, const std::string& out_dir) {
  const std::vector<std::string> label_paths = ListDatasetLabels(dataset_dirs);
  std::map<std::string, int> category_ids;
  const nlohmann::json categories = CocoCategories(label_paths, &category_ids);

  StagedDir staged(out_dir);
  const std::string& staging = staged.path();
  EnsureWritableDirectory((fs::path(staging) / "images").string());
  nlohmann::json images = nlohmann::json::array(), annotations = nlohmann::json::array();
  CocoExportCounters stats;
  for (const std::string& path : label_paths) {
    const ExportFrame frame = LoadExportFrame(path);
    const CameraIntrinsics& camera = frame.label.camera;
    const std::string file_name = fs::path(path).stem().string() + ".png";
    CopyFileTo(frame.image_path, (fs::path(staging) / "images" / file_name).string());
    const int image_id = frame.image_id + kCocoImageIdOffset;
    images.push_back({{"id", image_id}, {"file_name", file_name}, {"width", camera.width},
                      {"height", camera.height}, {"license", kLicenseId},
                      {"ringsim_frame", frame.image_id}});
    ++stats.images;
    AddCocoAnnotations(frame, image_id, category_ids, &annotations, &stats);
  }
  const nlohmann::json coco = {
      {"info", CocoInfo(dataset_dirs, label_paths)},
      {"licenses", {{{"id", kLicenseId}, {"name", kLicenseName}, {"url", kLicenseUrl}}}},
      {"images", images},
      {"annotations", annotations},
      {"categories", categories}};
  WriteFileAtomic((fs::path(staging) / "annotations.json").string(), coco.dump(1) + "\n");
  stats.categories = static_cast<int>(categories.size());
  staged.Commit();
  return stats;
}

}  // namespace ringsim
