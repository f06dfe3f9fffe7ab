#include "validate/recorded_detections.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <tuple>
#include <utility>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "core/json_reader.h"
#include "detector/detection_json.h"
#include "validate/frame_label.h"

namespace ringsim {
namespace {
namespace fs = std::filesystem;

// COCO's keypoints are ringsim's + 0.5 (DESIGN §9).
constexpr double kCocoPixelShift = 0.5;
// BOP results often print rotations with few decimals: orthonormal within this (Frobenius
// norm of R^T R - I), then snapped to the nearest rotation.
constexpr double kBopRotationTol = 1e-4;

// The defects of one file: collected, each one line, then thrown together in file order.
class Defects {
 public:
  // `order`: the defect's line (or array index), so defects found in a later pass still print
  // in the file's order.
  void Add(const std::string& where, const std::string& what, int64_t order) {
    Add(Error::Format(where, "", what), order);
  }
  void Add(const std::string& line, int64_t order) {
    ++count_;
    if (static_cast<int>(lines_.size()) < kMaxDefects) lines_.emplace_back(order, line);
  }
  bool Full() const { return count_ >= kMaxDefects; }
  void ThrowIfAny() {
    if (count_ == 0) return;
    std::stable_sort(lines_.begin(), lines_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string message;
    for (const auto& l : lines_) message += (message.empty() ? "" : "\n") + l.second;
    if (count_ > static_cast<int>(lines_.size())) {
      message += "\n(" + std::to_string(count_ - static_cast<int>(lines_.size())) + " more defects not shown)";
    }
    throw Error(message);
  }

 private:
  std::vector<std::pair<int64_t, std::string>> lines_;
  int count_ = 0;
};

// "file:line", the place of a defect.
std::string At(const std::string& file, int64_t line) { return file + ":" + std::to_string(line); }

std::string Basename(const std::string& path) { return fs::path(path).filename().string(); }

std::string DetectFormat(const std::string& bytes) {
  for (char c : bytes) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') continue;
    if (c == '[') return "coco";
    if (c == '{') return "ringsim";
    return "bop";
  }
  return "ringsim";  // empty: no lines, every image a miss
}

std::vector<std::string> SplitLines(const std::string& bytes) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(bytes);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

bool Blank(const std::string& s) { return s.find_first_not_of(" \t") == std::string::npos; }

// Checks every detection against the file's family (given or taken from the first detection).
void CheckFamilies(const std::string& where, int64_t order, const std::vector<MarkerDetection>& detections,
                   bool family_given,
                   std::string* family, std::string* family_where, Defects* defects) {
  for (const MarkerDetection& d : detections) {
    if (family->empty()) {
      *family = d.family;
      *family_where = where;
    } else if (d.family != *family) {
      defects->Add(where, "a detection of family '" + d.family + "', but " +
                              (family_given ? "--family is '" + *family + "'"
                                            : "the file's detections are '" + *family + "' (" + *family_where +
                                                  "); one file holds one family, or give --family"),
                   order);
    }
  }
}

// ringsim detect's JSON lines.
void ReadRingsimLines(const DetectionsRequest& req, const std::string& bytes, const std::vector<DatasetFrame>& frames,
                      RecordedDetections* out, Defects* defects) {
  std::map<std::string, int64_t> frame_of_image;
  for (const DatasetFrame& f : frames) frame_of_image[Basename(f.label.image)] = f.frame;
  const std::vector<std::string> lines = SplitLines(bytes);
  // Pass 1: every line a JSON object; which detectors the lines name.
  std::vector<std::pair<int64_t, nlohmann::json>> objects;
  std::set<std::string> detector_names;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int64_t n = static_cast<int64_t>(i) + 1;
    if (Blank(lines[i])) continue;
    nlohmann::json j = nlohmann::json::parse(lines[i], nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) {
      // Python's json.dumps writes a NaN as NaN, which JSON does not have: say so.
      const bool nan = lines[i].find("NaN") != std::string::npos || lines[i].find("Infinity") != std::string::npos;
      defects->Add(At(req.file, n),
                   nan ? "holds NaN or Infinity: every number must be finite (and JSON has neither)"
                       : "not a JSON object (one detection line per image, as `ringsim detect` prints)",
                   n);
      continue;
    }
    if (j.contains("detector") && j["detector"].is_string()) detector_names.insert(j["detector"].get<std::string>());
    objects.emplace_back(n, std::move(j));
  }
  const bool filter = detector_names.size() > 1;
  if (filter && !detector_names.count(req.name)) {
    std::string names;
    for (const auto& d : detector_names) names += (names.empty() ? "" : ", ") + d;
    defects->Add(req.file, "the lines name the detectors " + names + ": --name must be one of them to choose", 0);
    return;
  }
  static const std::set<std::string> kKeys = {"image", "detector", "detections", "time_ms", "over_budget",
                                              "steps_ms"};
  std::map<int64_t, int64_t> line_of_frame;
  std::string family = req.family, family_where;
  for (auto& [n, j] : objects) {
    if (defects->Full()) break;
    const std::string where = At(req.file, n);
    const JsonNode node(j, where);
    // A line whose `detector` is not a string is not skipped: the checks below report it.
    if (filter && j.contains("detector") && j["detector"].is_string() && j["detector"].get<std::string>() != req.name) {
      continue;
    }
    try {
      for (const std::string& key : node.Keys()) {
        if (!kKeys.count(key)) {
          throw Error(where, key, "unknown key (allowed: detections, detector, image, over_budget, steps_ms, time_ms)");
        }
      }
      const std::string image = node["image"].String();
      auto f = frame_of_image.find(Basename(image));
      if (f == frame_of_image.end()) throw Error(where, "image", "'" + image + "' is not an image of the dataset");
      if (node.Has("detector")) node["detector"].String();
      RecordedFrame rec;
      if (!node["detections"].json().is_array()) node["detections"].Fail("expected a list of detections");
      rec.detections = DetectionsFromJson(node["detections"]);
      if (node.Has("time_ms")) {
        rec.time_ms = node["time_ms"].Number();
        if (!std::isfinite(rec.time_ms) || rec.time_ms < 0) node["time_ms"].Fail("must be a finite number >= 0");
      }
      if (node.Has("over_budget")) {
        if (!j["over_budget"].is_boolean()) node["over_budget"].Fail("expected true or false");
        rec.over_budget = j["over_budget"].get<bool>();
      }
      if (node.Has("steps_ms")) {
        const JsonNode steps = node["steps_ms"];
        if (!steps.json().is_object()) steps.Fail("expected {step: ms}");
        for (const std::string& k : steps.Keys()) {
          if (!std::isfinite(steps[k].Number())) steps[k].Fail("not a finite number");
        }
      }
      auto [it, inserted] = line_of_frame.emplace(f->second, n);
      if (!inserted) {
        throw Error(where, "image", "'" + image + "' given twice (first on line " + std::to_string(it->second) + ")");
      }
      CheckFamilies(where, n, rec.detections, !req.family.empty(), &family, &family_where, defects);
      out->detections += static_cast<int64_t>(rec.detections.size());
      out->frames[f->second] = std::move(rec);
    } catch (const Error& e) {
      defects->Add(e.what(), n);
    }
  }
  out->family = family;
}

// Parses a whole field as numbers separated by spaces; false on anything else.
bool ParseNumbers(const std::string& text, size_t count, std::vector<double>* values) {
  std::istringstream in(text);
  values->clear();
  std::string token;
  while (in >> token) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(token, &used);
    } catch (const std::exception&) {
      return false;
    }
    if (used != token.size()) return false;
    values->push_back(v);
  }
  return values->size() == count;
}

bool ParseInteger(const std::string& text, int64_t* value) {
  const size_t a = text.find_first_not_of(" \t"), b = text.find_last_not_of(" \t");
  if (a == std::string::npos) return false;
  const std::string t = text.substr(a, b - a + 1);
  size_t used = 0;
  try {
    *value = std::stoll(t, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == t.size();
}

// The BOP export's objects.json and its scene's image ids.
struct BopExport {
  struct Object {
    std::string family, variant;
    int id = 0;
  };
  std::map<int64_t, Object> objects;
  std::set<int64_t> scenes;
  std::set<int64_t> image_ids;  // of every scene
};

BopExport LoadBopExport(const std::string& dir, RecordedDetections* out) {
  BopExport e;
  const std::string objects_file = (fs::path(dir) / "objects.json").string();
  out->files.insert(objects_file);
  const nlohmann::json objects = LoadJsonFile(objects_file);
  const JsonNode root(objects, objects_file);
  if (!objects.is_object()) root.Fail("expected {obj_id: {family, variant, id}}");
  for (const std::string& key : root.Keys()) {
    int64_t obj_id = 0;
    if (!ParseInteger(key, &obj_id)) throw Error(objects_file, key, "not an obj_id");
    BopExport::Object o;
    o.family = root[key]["family"].String();
    o.variant = root[key].Has("variant") ? root[key]["variant"].String() : "";
    o.id = root[key]["id"].Int();
    e.objects[obj_id] = o;
  }
  // The scenes: NNNNNN/scene_gt.json in the export's root or in its split folders (BOP's
  // <split>/<scene_id>/, e.g. test/000000/); the image ids of all of them.
  std::vector<fs::path> roots = {fs::path(dir)};
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_directory()) roots.push_back(entry.path());
  }
  for (const fs::path& root : roots) {
    for (const auto& entry : fs::directory_iterator(root, ec)) {
      const std::string name = entry.path().filename().string();
      int64_t scene = 0;
      if (!entry.is_directory() || name.size() != 6 || !ParseInteger(name, &scene)) continue;
      const std::string gt_file = (entry.path() / "scene_gt.json").string();
      if (!fs::exists(gt_file)) continue;
      out->files.insert(gt_file);
      const nlohmann::json gt = LoadJsonFile(gt_file);
      if (!gt.is_object()) throw Error(gt_file, "", "expected {im_id: [...]}");
      e.scenes.insert(scene);
      for (const auto& [key, value] : gt.items()) {
        int64_t im_id = 0;
        if (!ParseInteger(key, &im_id)) throw Error(gt_file, key, "not an im_id");
        e.image_ids.insert(im_id);
      }
    }
  }
  if (e.scenes.empty()) throw Error(dir, "", "no BOP scene (NNNNNN/scene_gt.json, or SPLIT/NNNNNN/scene_gt.json): not a `ringsim export --format bop` folder");
  return e;
}

// The export must hold the dataset's frames, no more and no fewer.
void CheckExportFrames(const std::string& where, const std::set<int64_t>& export_frames,
                       const std::vector<DatasetFrame>& frames, const std::string& dataset_what, Defects* defects) {
  std::set<int64_t> dataset;
  for (const DatasetFrame& f : frames) dataset.insert(f.frame);
  std::string extra, missing;
  int n_extra = 0, n_missing = 0;
  for (int64_t f : export_frames) {
    if (!dataset.count(f) && n_extra++ < 5) extra += (extra.empty() ? "" : ", ") + std::to_string(f);
  }
  for (int64_t f : dataset) {
    if (!export_frames.count(f) && n_missing++ < 5) missing += (missing.empty() ? "" : ", ") + std::to_string(f);
  }
  if (n_extra > 0) {
    defects->Add(where, std::to_string(n_extra) + " " + dataset_what + " not frames of the dataset (" + extra +
                            (n_extra > 5 ? ", ..." : "") + "): an export of another dataset?", -1);
  }
  if (n_missing > 0) {
    defects->Add(where, std::to_string(n_missing) + " frames of the dataset not in the export (" + missing +
                            (n_missing > 5 ? ", ..." : "") + "): an export of another dataset?", -1);
  }
}

void ReadBopCsv(const DetectionsRequest& req, const std::string& bytes, const std::vector<DatasetFrame>& frames,
                RecordedDetections* out, Defects* defects) {
  if (req.export_dir.empty()) throw Error("", "--export", "BOP results need the BOP export of the dataset (--export DIR)");
  const BopExport bop = LoadBopExport(req.export_dir, out);
  CheckExportFrames(req.export_dir, bop.image_ids, frames, "image ids of the export are", defects);
  std::map<int64_t, const DatasetFrame*> frame_of;
  for (const DatasetFrame& f : frames) frame_of[f.frame] = &f;
  const std::vector<std::string> lines = SplitLines(bytes);
  std::map<std::pair<int64_t, int64_t>, int64_t> line_of_object;  // (im_id, obj_id) -> line
  std::map<int64_t, std::pair<double, int64_t>> time_of_image;    // im_id -> (time, line)
  std::string family = req.family, family_where;
  bool first = true;
  for (size_t i = 0; i < lines.size() && !defects->Full(); ++i) {
    const int64_t n = static_cast<int64_t>(i) + 1;
    const std::string where = At(req.file, n);
    auto bad = [&](const std::string& what) { defects->Add(where, what, n); };
    if (Blank(lines[i])) continue;
    std::vector<std::string> fields;
    std::stringstream in(lines[i]);
    std::string field;
    while (std::getline(in, field, ',')) fields.push_back(field);
    if (first) {
      first = false;
      if (lines[i].rfind("scene_id", 0) == 0) {
        if (lines[i] != "scene_id,im_id,obj_id,score,R,t,time") {
          bad("header is not scene_id,im_id,obj_id,score,R,t,time");
        }
        continue;
      }
    }
    if (fields.size() != 7) {
      bad(std::to_string(fields.size()) + " fields, expected 7 (scene_id,im_id,obj_id,score,R,t,time)");
      continue;
    }
    int64_t scene = 0, im_id = 0, obj_id = 0;
    std::vector<double> score, r, t, time;
    if (!ParseInteger(fields[0], &scene)) { bad("scene_id '" + fields[0] + "' is not an integer"); continue; }
    if (!bop.scenes.count(scene)) { bad("scene_id " + std::to_string(scene) + " is not a scene of the export"); continue; }
    if (!ParseInteger(fields[1], &im_id)) { bad("im_id '" + fields[1] + "' is not an integer"); continue; }
    auto f = frame_of.find(im_id);
    if (f == frame_of.end()) { bad("im_id " + std::to_string(im_id) + " is not an image of the dataset"); continue; }
    if (!ParseInteger(fields[2], &obj_id)) { bad("obj_id '" + fields[2] + "' is not an integer"); continue; }
    auto object = bop.objects.find(obj_id);
    if (object == bop.objects.end()) { bad("obj_id " + std::to_string(obj_id) + " is not in the export's objects.json"); continue; }
    if (!ParseNumbers(fields[3], 1, &score) || !std::isfinite(score[0])) { bad("score '" + fields[3] + "' is not a finite number"); continue; }
    if (!ParseNumbers(fields[4], 9, &r)) { bad("R is not 9 numbers separated by spaces"); continue; }
    if (!ParseNumbers(fields[5], 3, &t)) { bad("t is not 3 numbers separated by spaces"); continue; }
    if (!ParseNumbers(fields[6], 1, &time) || !std::isfinite(time[0]) || (time[0] < 0 && time[0] != -1)) {
      bad("time '" + fields[6] + "' is not seconds >= 0 or -1"); continue;
    }
    if (!std::all_of(r.begin(), r.end(), [](double v) { return std::isfinite(v); }) ||
        !std::all_of(t.begin(), t.end(), [](double v) { return std::isfinite(v); })) {
      bad("R or t holds a number that is not finite"); continue;
    }
    Eigen::Matrix3d rotation;
    rotation << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    const double off = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm();
    if (!(off < kBopRotationTol)) {
      bad("R is not a rotation (|R^T R - I| = " + std::to_string(off) + ")"); continue;
    }
    if (!(rotation.determinant() > 0)) { bad("R is a reflection (determinant -1), not a rotation"); continue; }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
    rotation = svd.matrixU() * svd.matrixV().transpose();
    const Eigen::Vector3d t_m = Eigen::Vector3d(t[0], t[1], t[2]) * 1e-3;
    if (!(t_m.z() > 0)) { bad("t puts the marker behind the camera (z <= 0)"); continue; }
    auto [dup, inserted] = line_of_object.emplace(std::make_pair(im_id, obj_id), n);
    if (!inserted) {
      bad("im_id " + std::to_string(im_id) + ", obj_id " + std::to_string(obj_id) +
                              " given twice (first on line " + std::to_string(dup->second) + ")");
      continue;
    }
    const double time_ms = time[0] < 0 ? NAN : time[0] * 1e3;
    auto [te, tnew] = time_of_image.emplace(im_id, std::make_pair(time_ms, n));
    if (!tnew && !(te->second.first == time_ms || (std::isnan(time_ms) && std::isnan(te->second.first)))) {
      bad("time differs from line " + std::to_string(te->second.second) +
                              " of the same image (BOP: one time per image)");
      continue;
    }
    MarkerDetection d;
    d.family = object->second.family;
    d.id = object->second.id;
    d.cam_from_marker = Rigid3d(rotation, t_m);
    d.score = std::clamp(score[0], 0.0, 1.0);
    const auto centre = f->second->label.camera.Project(t_m);
    d.centre_px = centre ? *centre : Eigen::Vector2d(NAN, NAN);
    CheckFamilies(where, n, {d}, !req.family.empty(), &family, &family_where, defects);
    RecordedFrame& rec = out->frames[im_id];
    rec.time_ms = time_ms;
    rec.detections.push_back(d);
    ++out->detections;
  }
  out->family = family;
}

// What a COCO results file is read against: the export's images (COCO image id -> frame)
// and categories (their family and keypoint names).
struct CocoCategory {
  std::string family;
  std::vector<std::string> keypoints;
};
struct CocoExportIndex {
  std::map<int64_t, int64_t> frame_of_image;
  std::map<int64_t, CocoCategory> categories;
};

CocoExportIndex ReadCocoExportIndex(const std::string& ann_file, const std::vector<DatasetFrame>& frames,
                                    Defects* defects) {
  const nlohmann::json ann = LoadJsonFile(ann_file);
  const JsonNode root(ann, ann_file);
  std::set<std::string> families;
  for (const DatasetFrame& f : frames) {
    for (const TruthMarker& m : f.label.markers) families.insert(m.family);
  }
  CocoExportIndex index;
  std::set<int64_t> export_frames;
  for (size_t i = 0; i < root["images"].ArraySize(); ++i) {
    const JsonNode image = root["images"][i];
    int64_t frame = 0;
    if (image.Has("ringsim_frame")) {
      frame = image["ringsim_frame"].Integer();
    } else {
      const std::string stem = fs::path(image["file_name"].String()).stem().string();
      if (!ParseInteger(stem, &frame)) image["file_name"].Fail("not NNNNNN.png (and no ringsim_frame)");
    }
    index.frame_of_image[image["id"].Integer()] = frame;
    export_frames.insert(frame);
  }
  CheckExportFrames(ann_file, export_frames, frames, "frames of the export's images are", defects);
  for (size_t i = 0; i < root["categories"].ArraySize(); ++i) {
    const JsonNode c = root["categories"][i];
    CocoCategory cat;
    const std::string name = c["name"].String();
    // The family whose name the category's is, or begins with + "_" (checkerboard_7x6);
    // the longest such family.
    for (const std::string& f : families) {
      if ((name == f || name.rfind(f + "_", 0) == 0) && f.size() > cat.family.size()) cat.family = f;
    }
    if (cat.family.empty()) cat.family = name;
    for (size_t k = 0; k < c["keypoints"].ArraySize(); ++k) cat.keypoints.push_back(c["keypoints"][k].String());
    index.categories[c["id"].Integer()] = cat;
  }
  return index;
}

// The detection of one COCO result row: its keypoints with v > 0 (COCO's pixel centres
// shifted to ours), their mean as the centre, and the id from marker_id or, when the row
// has none, from the one marker of its family the frame shows.
MarkerDetection CocoResultDetection(const JsonNode& r, const CocoCategory& cat, double score,
                                    const DatasetFrame& frame) {
  const JsonNode kp = r["keypoints"];
  if (kp.ArraySize() != 3 * cat.keypoints.size()) {
    kp.Fail(std::to_string(kp.ArraySize()) + " numbers; the category's " + std::to_string(cat.keypoints.size()) +
            " keypoints need " + std::to_string(3 * cat.keypoints.size()));
  }
  MarkerDetection d;
  d.family = cat.family;
  d.score = std::clamp(score, 0.0, 1.0);
  for (size_t k = 0; k < cat.keypoints.size(); ++k) {
    const double x = kp[3 * k].Number(), y = kp[3 * k + 1].Number(), v = kp[3 * k + 2].Number();
    if (!std::isfinite(x) || !std::isfinite(y)) kp[3 * k].Fail("keypoint not finite");
    if (v != 0 && v != 1 && v != 2) kp[3 * k + 2].Fail("visibility must be 0, 1 or 2");
    if (v == 0) continue;
    d.keypoints.push_back({cat.keypoints[k], Eigen::Vector2d(x - kCocoPixelShift, y - kCocoPixelShift)});
  }
  if (d.keypoints.empty()) kp.Fail("no keypoint with v > 0");
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const auto& k : d.keypoints) sum += k.image_px;
  d.centre_px = sum / static_cast<double>(d.keypoints.size());
  if (r.Has("marker_id")) {
    d.id = r["marker_id"].Int();
    if (d.id < 0) r["marker_id"].Fail("must be >= 0");
    return d;
  }
  int shown = 0;
  for (const TruthMarker& m : frame.label.markers) {
    if (m.family == d.family) {
      d.id = m.id;
      ++shown;
    }
  }
  if (shown != 1) {
    r.Fail(std::string("no marker_id, and the frame shows ") + (shown == 0 ? "no" : std::to_string(shown)) + " " +
           d.family + " markers: give marker_id");
  }
  return d;
}

void ReadCocoResults(const DetectionsRequest& req, const std::string& bytes, const std::vector<DatasetFrame>& frames,
                     RecordedDetections* out, Defects* defects) {
  if (req.export_dir.empty()) throw Error("", "--export", "COCO results need the COCO export of the dataset (--export DIR)");
  const std::string ann_file = (fs::path(req.export_dir) / "annotations.json").string();
  out->files.insert(ann_file);
  const CocoExportIndex index = ReadCocoExportIndex(ann_file, frames, defects);
  std::map<int64_t, const DatasetFrame*> dataset_frame;
  for (const DatasetFrame& f : frames) dataset_frame[f.frame] = &f;

  const nlohmann::json results = nlohmann::json::parse(bytes, nullptr, /*allow_exceptions=*/false);
  if (results.is_discarded() || !results.is_array()) {
    defects->Add(req.file, "not a JSON array of COCO keypoint results [{image_id, category_id, keypoints, score}]", 0);
    return;
  }
  static const std::set<std::string> kKeys = {"image_id", "category_id", "keypoints", "score", "marker_id", "bbox"};
  std::map<std::tuple<int64_t, std::string, int>, size_t> first_of;  // (frame, family, id) -> index
  std::string family = req.family, family_where;
  const JsonNode list(results, req.file);
  for (size_t i = 0; i < results.size() && !defects->Full(); ++i) {
    const JsonNode r = list[i];
    const std::string where = req.file + ":[" + std::to_string(i) + "]";
    try {
      if (!r.json().is_object()) r.Fail("expected {image_id, category_id, keypoints, score}");
      for (const std::string& key : r.Keys()) {
        if (!kKeys.count(key)) {
          throw Error(req.file, r.path() + "." + key,
                      "unknown key (allowed: bbox, category_id, image_id, keypoints, marker_id, score)");
        }
      }
      auto image = index.frame_of_image.find(r["image_id"].Integer());
      if (image == index.frame_of_image.end()) r["image_id"].Fail("not an image id of the export");
      auto frame = dataset_frame.find(image->second);
      if (frame == dataset_frame.end()) r["image_id"].Fail("its frame is not in the dataset");
      auto cat = index.categories.find(r["category_id"].Integer());
      if (cat == index.categories.end()) r["category_id"].Fail("not a category id of the export");
      const double score = r["score"].Number();
      if (!std::isfinite(score)) r["score"].Fail("not a finite number");
      const MarkerDetection d = CocoResultDetection(r, cat->second, score, *frame->second);
      auto [dup, inserted] = first_of.emplace(std::make_tuple(image->second, d.family, d.id), i);
      if (!inserted) {
        r.Fail("a second row for " + d.family + " " + std::to_string(d.id) + " in image " +
               std::to_string(r["image_id"].Integer()) + " (first at [" + std::to_string(dup->second) + "])");
      }
      CheckFamilies(where, static_cast<int64_t>(i), {d}, !req.family.empty(), &family, &family_where, defects);
      out->frames[image->second].detections.push_back(d);
      ++out->detections;
    } catch (const Error& e) {
      defects->Add(e.what(), static_cast<int64_t>(i));
    }
  }
  out->family = family;
}

class RecordedFrameDetector : public FrameDetector {
 public:
  explicit RecordedFrameDetector(std::shared_ptr<const RecordedDetections> recorded)
      : recorded_(std::move(recorded)) {}
  std::vector<MarkerDetection> Detect(const FrameInput& input) override {
    auto it = recorded_->frames.find(input.frame);
    if (it == recorded_->frames.end()) {
      last_ = nullptr;
      return {};
    }
    last_ = &it->second;
    return it->second.detections;
  }
  std::optional<double> LastTimeMs() const override { return last_ ? last_->time_ms : NAN; }
  bool LastOverBudget() const override { return last_ != nullptr && last_->over_budget; }

 private:
  std::shared_ptr<const RecordedDetections> recorded_;
  const RecordedFrame* last_ = nullptr;
};

}  // namespace

std::vector<DatasetFrame> LoadDatasetFrames(const std::string& dataset_dir) {
  std::vector<DatasetFrame> frames;
  for (const std::string& path : ListFrameLabels(dataset_dir)) {
    DatasetFrame f;
    int64_t number = 0;
    const std::string stem = fs::path(path).stem().string();
    if (!ParseInteger(stem, &number)) throw Error(path, "", "not a NNNNNN.json frame label");
    f.frame = number;
    f.label_file = path;
    f.label = LoadFrameTruth(path);
    frames.push_back(std::move(f));
  }
  std::sort(frames.begin(), frames.end(), [](const DatasetFrame& a, const DatasetFrame& b) { return a.frame < b.frame; });
  return frames;
}

RecordedDetections ReadRecordedDetections(const DetectionsRequest& req, const std::vector<DatasetFrame>& frames) {
  // The name is a frames.csv column value and a summary key: a plain word.
  if (req.name.empty() || req.name.size() > 64 ||
      req.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") !=
          std::string::npos) {
    throw Error("", "--name", "'" + req.name + "': 1-64 letters, digits, '_', '.' or '-'");
  }
  RecordedDetections out;
  out.name = req.name;
  out.files.insert(req.file);
  const std::string bytes = ReadFileBytes(req.file);
  out.format = req.format.empty() ? DetectFormat(bytes) : req.format;
  Defects defects;
  if (out.format == "ringsim") {
    ReadRingsimLines(req, bytes, frames, &out, &defects);
  } else if (out.format == "bop") {
    ReadBopCsv(req, bytes, frames, &out, &defects);
  } else if (out.format == "coco") {
    ReadCocoResults(req, bytes, frames, &out, &defects);
  } else {
    throw Error("", "--detections-format", "'" + out.format + "': expected ringsim, bop or coco");
  }
  if (out.family.empty()) {
    defects.Add(req.file, "no detections to take the family from: give --family", INT64_MAX);
  }
  defects.ThrowIfAny();
  static const std::map<std::string, std::string> kWhat = {
      {"ringsim", "ringsim detection lines"}, {"bop", "BOP results CSV"}, {"coco", "COCO keypoint results"}};
  out.source = "file: " + req.file + " (" + kWhat.at(out.format) +
               (req.export_dir.empty() ? "" : ", export " + req.export_dir) + ")";
  return out;
}

ExperimentDetector RecordedDetector(std::shared_ptr<const RecordedDetections> recorded) {
  ExperimentDetector d;
  d.label = recorded->name;
  d.name = recorded->name;
  d.family = recorded->family;
  d.source = recorded->source;
  d.make = [recorded](int) { return std::make_unique<RecordedFrameDetector>(recorded); };
  return d;
}

}  // namespace ringsim
