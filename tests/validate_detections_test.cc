// `ringsim validate --detections FILE --name NAME` (validate/recorded_detections.h): a user's
// detections, in ringsim's JSON lines, BOP's results CSV and COCO's keypoint results, scored
// like a built-in detector. Cross-checks: `ringsim detect`'s own lines read back give the
// built-in's rows exactly; BOP poses and COCO keypoints made from the labels' truth plus seeded
// noise give back that noise as the errors; bad files give one line per defect, exit 2 and no
// output folder.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>

#include "core/file_io.h"
#include "core/json_io.h"
#include "render/frame_truth.h"
#include "tests/test_util.h"
#include "validate/frame_label.h"
#include "validate/frame_rows.h"
#include "validate/summary.h"
#include "validate/sweep_runner.h"

namespace ringsim {
namespace {

constexpr int kFrames = 3;

std::string Frame6(int f) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", f);
  return buf;
}

class Detections : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir("vdet"));
    data_ = new std::string(*dir_ + "/data");
    const auto r = testing::RunRingsim("render --scene " + testing::SourcePath("configs/scenes/four_markers.yaml") +
                                       " --out " + *data_ + " --frames " + std::to_string(kFrames));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static std::string Images() {
    std::string images;
    for (int f = 0; f < kFrames; ++f) images += " " + *data_ + "/" + Frame6(f) + ".png";
    return images;
  }
  static FrameTruth Label(int f) { return LoadFrameTruth(*data_ + "/" + Frame6(f) + ".json"); }
  // Rows of one detector by (frame, marker).
  static std::map<std::pair<int64_t, int>, FrameRow> RowsOf(const std::string& out, const std::string& detector) {
    std::map<std::pair<int64_t, int>, FrameRow> rows;
    for (const FrameRow& r : ReadFramesCsv(FramesCsvPath(out))) {
      if (r.detector == detector) rows[{r.frame, r.marker}] = r;
    }
    return rows;
  }
  static std::string* dir_;
  static std::string* data_;
};
std::string* Detections::dir_ = nullptr;
std::string* Detections::data_ = nullptr;

std::vector<std::string> SplitLines(const std::string& s) {
  std::vector<std::string> lines;
  size_t at = 0;
  while (at < s.size()) {
    const size_t end = s.find('\n', at);
    lines.push_back(s.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return lines;
}

int CountLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST_F(Detections, RingsimLinesScoreLikeTheBuiltIn) {
  const std::string dir = testing::MakeTempDir("vdet_lines");
  auto r = testing::RunRingsim("detect --detector aruco --camera " + *data_ + "/000000.json" + Images());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(CountLines(r.out), kFrames);
  WriteFileAtomic(dir + "/lines.jsonl", r.out);
  // The same detections without their poses (ringsim poses the keypoints), and without the
  // second image's line (a miss).
  std::string keypoints_only, dropped;
  const std::vector<std::string> lines = SplitLines(r.out);
  for (size_t i = 0; i < lines.size(); ++i) {
    nlohmann::json j = nlohmann::json::parse(lines[i]);
    for (auto& d : j["detections"]) {
      d["cam_from_marker"] = nullptr;
      d.erase("alternative_cam_from_marker");
      d.erase("alternative_reprojection_error_px");
    }
    keypoints_only += j.dump() + "\n";
    if (i != 1) dropped += lines[i] + "\n";
  }
  WriteFileAtomic(dir + "/keypoints.jsonl", keypoints_only);
  WriteFileAtomic(dir + "/dropped.jsonl", dropped);
  const std::string out = dir + "/out";
  r = testing::RunRingsim("validate --dataset " + *data_ + " --detector aruco --threads 1 --detections " + dir +
                          "/lines.jsonl --name mine --detections " + dir + "/keypoints.jsonl --name mine_kp" +
                          " --detections " + dir + "/dropped.jsonl --name mine_drop --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto builtin = RowsOf(out, "aruco"), mine = RowsOf(out, "mine"), kp = RowsOf(out, "mine_kp"),
             drop = RowsOf(out, "mine_drop");
  ASSERT_EQ(builtin.size(), static_cast<size_t>(kFrames));
  ASSERT_EQ(mine.size(), builtin.size());
  ASSERT_EQ(kp.size(), builtin.size());
  ASSERT_EQ(drop.size(), builtin.size());
  for (const auto& [key, b] : builtin) {
    ASSERT_TRUE(b.detected) << key.first;
    const FrameRow& m = mine.at(key);
    // The same detections, poses as given: the same errors.
    EXPECT_EQ(m.detected, b.detected);
    EXPECT_NEAR(m.error.translation_norm_mm, b.error.translation_norm_mm, 1e-9);
    EXPECT_NEAR(m.error.rotation_geodesic_deg, b.error.rotation_geodesic_deg, 1e-9);
    EXPECT_NEAR(m.keypoint_error_px, b.keypoint_error_px, 1e-9);
    EXPECT_EQ(m.family, "aruco");
    // Posed from the keypoints by the built-ins' backend: the keypoints are the same and the
    // pose near the built-in's (which OpenCV's ArUco refines its own way).
    const FrameRow& k = kp.at(key);
    EXPECT_TRUE(k.has_pose);
    EXPECT_NEAR(k.keypoint_error_px, b.keypoint_error_px, 1e-9);
    EXPECT_NEAR(k.error.translation_norm_mm, b.error.translation_norm_mm, /*tol_mm=*/2.0);
    EXPECT_NEAR(k.error.rotation_geodesic_deg, b.error.rotation_geodesic_deg, /*tol_deg=*/1.0);
    EXPECT_EQ(drop.at(key).detected, key.first != 1) << key.first;
  }
  const nlohmann::json summary = LoadJsonFile(SummaryPath(out));
  EXPECT_FALSE(summary["detectors"]["aruco"].contains("source"));
  EXPECT_NE(summary["detectors"]["mine"]["source"].get<std::string>().find("lines.jsonl"), std::string::npos);
  // The typed summary reads the source back and writes the same bytes.
  const Summary typed = LoadSummaryFile(SummaryPath(out));
  EXPECT_EQ(typed.detectors.at("mine").source, summary["detectors"]["mine"]["source"].get<std::string>());
  EXPECT_EQ(SummaryJsonText(typed), ReadFileBytes(SummaryPath(out)));
  const std::string report = ReadFileBytes(out + "/report.md");
  EXPECT_NE(report.find("Detections of `mine_kp`"), std::string::npos);

  // An edited detection file is another validation: not resumed into the same folder.
  WriteFileAtomic(dir + "/lines.jsonl", dropped);
  r = testing::RunRingsim("validate --dataset " + *data_ + " --detector aruco --threads 1 --detections " + dir +
                          "/lines.jsonl --name mine --detections " + dir + "/keypoints.jsonl --name mine_kp" +
                          " --detections " + dir + "/dropped.jsonl --name mine_drop --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("fingerprint"), std::string::npos) << r.err;
}

// Lines of two detectors in one file (ringsim detect --detector ring,aruco): --name picks
// the lines of that detector; a name that is none of them is refused.
TEST_F(Detections, LinesOfSeveralDetectorsArePickedByName) {
  const std::string dir = testing::MakeTempDir("vdet_multi");
  auto r = testing::RunRingsim("detect --detector ring,aruco --camera " + *data_ + "/000000.json" + Images());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(CountLines(r.out), 2 * kFrames);
  WriteFileAtomic(dir + "/both.jsonl", r.out);
  r = testing::RunRingsim("validate --dataset " + *data_ + " --threads 1 --detections " + dir +
                          "/both.jsonl --name ring --detections " + dir + "/both.jsonl --name aruco --out " + dir + "/o");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string family : {"ring", "aruco"}) {
    const auto rows = RowsOf(dir + "/o", family);
    ASSERT_EQ(rows.size(), static_cast<size_t>(kFrames)) << family;
    for (const auto& [key, row] : rows) {
      EXPECT_EQ(row.family, family);
      EXPECT_TRUE(row.detected) << family << " " << key.first;
    }
  }
  r = testing::RunRingsim("validate --dataset " + *data_ + " --detections " + dir + "/both.jsonl --name mine --out " +
                          dir + "/o2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--name must be one of them"), std::string::npos) << r.err;
  EXPECT_FALSE(FileExists(dir + "/o2"));
}

// BOP rows made from the truth with a seeded pose error: the validation's errors are that
// error. The export is the two files the reader uses (objects.json, 000000/scene_gt.json).
TEST_F(Detections, BopRowsGiveBackTheirPoseError) {
  const std::string dir = testing::MakeTempDir("vdet_bop");
  const std::string exp = dir + "/bop";
  EnsureWritableDirectory(exp + "/000000");
  nlohmann::json objects = nlohmann::json::object(), gt = nlohmann::json::object();
  const FrameTruth first = Label(0);
  for (size_t m = 0; m < first.markers.size(); ++m) {
    objects[std::to_string(m + 1)] = {{"family", first.markers[m].family}, {"variant", first.markers[m].variant},
                                      {"id", first.markers[m].id}};
  }
  for (int f = 0; f < kFrames; ++f) gt[std::to_string(f)] = nlohmann::json::array();
  WriteFileAtomic(exp + "/objects.json", objects.dump());
  WriteFileAtomic(exp + "/000000/scene_gt.json", gt.dump());
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0, 1);
  std::string csv = "scene_id,im_id,obj_id,score,R,t,time\n";
  std::map<int, double> expected_t_mm, expected_r_deg;
  int aruco = -1;
  for (size_t m = 0; m < first.markers.size(); ++m) aruco = first.markers[m].family == "aruco" ? static_cast<int>(m) : aruco;
  ASSERT_GE(aruco, 0);
  for (int f = 0; f < kFrames; ++f) {
    const Rigid3d truth = Label(f).markers[static_cast<size_t>(aruco)].cam_from_marker.ToRigid();
    const Eigen::Vector3d dt_mm(noise(rng), noise(rng), noise(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(noise(rng), noise(rng), noise(rng)).normalized();
    const double angle_rad = 0.01 * std::abs(noise(rng));
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix() * truth.RotationMatrix();
    const Eigen::Vector3d t_mm = truth.translation * 1e3 + dt_mm;
    expected_t_mm[f] = dt_mm.norm();
    expected_r_deg[f] = angle_rad * 180 / M_PI;
    char line[1024];
    std::snprintf(line, sizeof(line), "0,%d,%d,0.9,%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g,%.17g %.17g %.17g,0.25\n",
                  f, aruco + 1, r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2),
                  t_mm.x(), t_mm.y(), t_mm.z());
    csv += line;
  }
  WriteFileAtomic(dir + "/results.csv", csv);
  const std::string out = dir + "/out";
  const auto r = testing::RunRingsim("validate --dataset " + *data_ + " --threads 1 --detections " + dir +
                                     "/results.csv --name mine --export " + exp + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = RowsOf(out, "mine");
  ASSERT_EQ(rows.size(), static_cast<size_t>(kFrames));
  for (const auto& [key, row] : rows) {
    EXPECT_TRUE(row.detected) << key.first;
    EXPECT_NEAR(row.error.translation_norm_mm, expected_t_mm.at(static_cast<int>(key.first)), 1e-6);
    EXPECT_NEAR(row.error.rotation_geodesic_deg, expected_r_deg.at(static_cast<int>(key.first)), 1e-6);
    EXPECT_TRUE(std::isnan(row.keypoint_error_px));
    EXPECT_NEAR(row.time_ms, 250, 1e-9);
  }
}

// COCO results made from the labels' keypoints (+ 0.5, COCO's corner convention) with a
// seeded pixel error, one point of each marked v = 0: the keypoint error is the mean of the
// error over the other points, and ringsim poses them.
TEST_F(Detections, CocoKeypointsGiveBackTheirError) {
  const std::string dir = testing::MakeTempDir("vdet_coco");
  const std::string exp = dir + "/coco";
  EnsureWritableDirectory(exp);
  const FrameTruth first = Label(0);
  const TruthMarker* board = nullptr;
  for (const TruthMarker& m : first.markers) board = m.family == "checkerboard" ? &m : board;
  ASSERT_NE(board, nullptr);
  nlohmann::json names = nlohmann::json::array();
  for (const auto& k : board->keypoints) names.push_back(k.name);
  nlohmann::json images = nlohmann::json::array();
  for (int f = 0; f < kFrames; ++f) {
    nlohmann::json image = {{"id", 100 + f}, {"file_name", Frame6(f) + ".png"}};
    if (f != 2) image["ringsim_frame"] = f;  // frame 2 by its file name
    images.push_back(image);
  }
  const nlohmann::json ann = {
      {"images", images},
      {"annotations", nlohmann::json::array()},
      {"categories", {{{"id", 1}, {"name", "checkerboard_" + board->variant}, {"keypoints", names}}}}};
  WriteFileAtomic(exp + "/annotations.json", ann.dump());
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.05);
  nlohmann::json results = nlohmann::json::array();
  std::map<int, double> expected_px;
  for (int f = 0; f < kFrames; ++f) {
    const FrameTruth label = Label(f);
    const TruthMarker* m = nullptr;
    for (const TruthMarker& t : label.markers) m = t.family == "checkerboard" ? &t : m;
    nlohmann::json kp = nlohmann::json::array();
    double sum = 0;
    int n = 0;
    for (size_t k = 0; k < m->keypoints.size(); ++k) {
      ASSERT_TRUE(m->keypoints[k].image_px.has_value());
      const Eigen::Vector2d e(noise(rng), noise(rng));
      const Eigen::Vector2d p = *m->keypoints[k].image_px + e + Eigen::Vector2d(0.5, 0.5);
      const int v = k == static_cast<size_t>(f) ? 0 : 2;
      kp.push_back(p.x());
      kp.push_back(p.y());
      kp.push_back(v);
      if (v > 0) {
        sum += e.norm();
        ++n;
      }
    }
    expected_px[f] = sum / n;
    results.push_back({{"image_id", 100 + f}, {"category_id", 1}, {"keypoints", kp}, {"score", 0.8}});
  }
  WriteFileAtomic(dir + "/results.json", results.dump());
  const std::string out = dir + "/out";
  const auto r = testing::RunRingsim("validate --dataset " + *data_ + " --threads 1 --detections " + dir +
                                     "/results.json --name mine --export " + exp + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = RowsOf(out, "mine");
  ASSERT_EQ(rows.size(), static_cast<size_t>(kFrames));
  for (const auto& [key, row] : rows) {
    EXPECT_TRUE(row.detected) << key.first;
    EXPECT_EQ(row.family, "checkerboard");
    EXPECT_NEAR(row.keypoint_error_px, expected_px.at(static_cast<int>(key.first)), 1e-9);
    EXPECT_TRUE(row.has_pose);
    // 0.05 px of noise on 42 corners of a 90 mm board at 2 m: well under a millimetre.
    EXPECT_LT(row.error.translation_norm_mm, 2.0);
  }
}

// The readers against `ringsim export`'s own output: BOP rows that give each frame's true
// ArUco pose, and the COCO export's own ArUco annotations as results, score with no error
// (the export's +0.5 undone by the reader).
TEST_F(Detections, ExportsOfRingsimMatchTheReaders) {
  const std::string dir = testing::MakeTempDir("vdet_export");
  const std::string data = dir + "/data";
  auto r = testing::RunRingsim("render --exr --scene " + testing::SourcePath("configs/scenes/four_markers.yaml") +
                               " --out " + data + " --frames 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string format : {"bop", "coco"}) {
    r = testing::RunRingsim("export --format " + format + " --dataset " + data + " --out " + dir + "/" + format);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const nlohmann::json objects = LoadJsonFile(dir + "/bop/objects.json");
  std::string csv;
  for (int f = 0; f < 2; ++f) {
    const FrameTruth label = LoadFrameTruth(data + "/" + Frame6(f) + ".json");
    for (const TruthMarker& m : label.markers) {
      if (m.family != "aruco") continue;
      std::string obj_id;
      for (const auto& [key, o] : objects.items()) {
        if (o["family"] == m.family && o["id"] == m.id && o["variant"] == m.variant) obj_id = key;
      }
      ASSERT_FALSE(obj_id.empty());
      const Eigen::Matrix3d& rot = m.cam_from_marker.rotation;
      const Eigen::Vector3d t_mm = m.cam_from_marker.translation_m * 1e3;
      char line[1024];
      std::snprintf(line, sizeof(line), "0,%d,%s,1,%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g,%.17g %.17g %.17g,-1\n",
                    f, obj_id.c_str(), rot(0, 0), rot(0, 1), rot(0, 2), rot(1, 0), rot(1, 1), rot(1, 2), rot(2, 0),
                    rot(2, 1), rot(2, 2), t_mm.x(), t_mm.y(), t_mm.z());
      csv += line;
    }
  }
  WriteFileAtomic(dir + "/results.csv", csv);
  const nlohmann::json coco = LoadJsonFile(dir + "/coco/annotations.json");
  int aruco_category = -1;
  for (const auto& c : coco["categories"]) aruco_category = c["name"] == "aruco" ? c["id"].get<int>() : aruco_category;
  ASSERT_GE(aruco_category, 0);
  nlohmann::json results = nlohmann::json::array();
  for (const auto& a : coco["annotations"]) {
    if (a["category_id"] != aruco_category) continue;
    results.push_back({{"image_id", a["image_id"]}, {"category_id", a["category_id"]},
                       {"keypoints", a["keypoints"]}, {"score", 1}});
  }
  ASSERT_EQ(results.size(), 2u);
  WriteFileAtomic(dir + "/results.json", results.dump());
  const std::string out = dir + "/out";
  r = testing::RunRingsim("validate --dataset " + data + " --threads 1 --detections " + dir +
                          "/results.csv --name from_bop --export " + dir + "/bop --detections " + dir +
                          "/results.json --name from_coco --export " + dir + "/coco --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto bop = RowsOf(out, "from_bop"), from_coco = RowsOf(out, "from_coco");
  ASSERT_EQ(bop.size(), 2u);
  ASSERT_EQ(from_coco.size(), 2u);
  for (const auto& [key, row] : bop) {
    EXPECT_TRUE(row.detected);
    EXPECT_NEAR(row.error.translation_norm_mm, 0, 1e-6);
    EXPECT_NEAR(row.error.rotation_geodesic_deg, 0, 1e-6);
    EXPECT_TRUE(std::isnan(row.time_ms));
  }
  for (const auto& [key, row] : from_coco) {
    EXPECT_TRUE(row.detected);
    EXPECT_NEAR(row.keypoint_error_px, 0, 1e-9);
    // Exact keypoints posed by PnP: the pose is the truth up to the solver's tolerance.
    EXPECT_LT(row.error.translation_norm_mm, 0.01);
  }
}

// One line per defect, exit 2, no output folder; `file:line: what` (COCO: `file:[index]`).
TEST_F(Detections, BadFilesListEveryDefect) {
  const std::string dir = testing::MakeTempDir("vdet_bad");
  struct Case {
    std::string name, text, extra;
    int defects;
  };
  const std::string rotation2 = "{\"rotation\":[[1,0,0],[0,1,0],[0,0,2]],\"translation_m\":[0,0,1]}";
  std::vector<Case> cases = {
      {"lines.jsonl",
       "{\"image\": \"nope.png\", \"detections\": []}\n"                                   // not in the dataset
       "{\"image\": \"000001.png\"}\n"                                                     // detections missing
       "{\"image\": \"000002.png\", \"detections\": [{\"family\": \"aruco\", \"id\": 1, \"center_px\": [1, 2], "
       "\"cam_from_marker\": " + rotation2 + "}]}\n"                                       // not a rotation
       "{\"image\": \"000000.png\", \"detections\": []}\n"
       "{\"image\": \"somewhere/000000.png\", \"detections\": []}\n"                      // duplicate
       "not json\n"                                                                        // not JSON
       "{\"image\": \"000001.png\", \"detections\": [], \"tme_ms\": 3}\n"                  // unknown key
       "{\"image\": \"000002.png\", \"detections\": [{\"family\": \"aruco\", \"id\": 1, \"keypoints\": "
       "[{\"name\": \"top_left\", \"image_px\": [NaN, 2]}]}]}\n",                              // NaN
       " --family aruco", 7},
      {"results.csv",
       "scene_id,im_id,obj_id,score,R,t,time\n"
       "0,0,9,1,1 0 0 0 1 0 0 0 1,0 0 2000,-1\n"                    // unknown obj_id
       "0,7,1,1,1 0 0 0 1 0 0 0 1,0 0 2000,-1\n"                    // im_id not in the dataset
       "0,0,1,1,1 0 0 0 1 0 0 0 2,0 0 2000,-1\n"                    // not a rotation
       "0,1,1,1,1 0 0 0 1 0 0 0 1,0 nan 2000,-1\n"                  // NaN
       "0,2,1,1,1 0 0 0 1 0 0 0 1,0 0 2000,-1\n"
       "0,2,1,1,1 0 0 0 1 0 0 0 1,0 0 2000,-1\n"                    // duplicate
       "0,2,1,1,1 0 0 0 1 0 0 0 1\n",                               // fields missing
       "", 6},
      {"results.json",
       "[{\"image_id\": 99, \"category_id\": 1, \"keypoints\": [1, 2, 2, 3, 4, 2, 5, 6, 2, 7, 8, 2], \"score\": 1},\n"
       " {\"image_id\": 100, \"category_id\": 5, \"keypoints\": [1, 2, 2, 3, 4, 2, 5, 6, 2, 7, 8, 2], \"score\": 1},\n"
       " {\"image_id\": 100, \"category_id\": 1, \"keypoints\": [1, 2, 2], \"score\": 1},\n"
       " {\"image_id\": 101, \"category_id\": 1, \"keypoints\": [1, 2, 2, 3, 4, 2, 5, 6, 2, 7, 8, 2]},\n"
       " {\"image_id\": 102, \"category_id\": 1, \"keypoints\": [1, 2, 2, 3, 4, 2, 5, 6, 2, 7, 8, 2], \"score\": 1},\n"
       " {\"image_id\": 102, \"category_id\": 1, \"keypoints\": [1, 2, 2, 3, 4, 2, 5, 6, 2, 7, 8, 2], \"score\": 1}]\n",
       "", 5},
  };
  // The exports the BOP and COCO files are read against (as in the round-trip tests).
  EnsureWritableDirectory(dir + "/bop/000000");
  WriteFileAtomic(dir + "/bop/objects.json", R"({"1": {"family": "aruco", "variant": "DICT_4X4_50", "id": 1}})");
  WriteFileAtomic(dir + "/bop/000000/scene_gt.json", R"({"0": [], "1": [], "2": []})");
  EnsureWritableDirectory(dir + "/coco");
  WriteFileAtomic(dir + "/coco/annotations.json",
                  R"({"images": [{"id": 100, "file_name": "000000.png"}, {"id": 101, "file_name": "000001.png"},
                      {"id": 102, "file_name": "000002.png"}],
                      "categories": [{"id": 1, "name": "aruco",
                                      "keypoints": ["top_left", "top_right", "bottom_right", "bottom_left"]}]})");
  cases[1].extra = " --export " + dir + "/bop";
  cases[2].extra = " --export " + dir + "/coco";
  for (const Case& c : cases) {
    const std::string file = dir + "/" + c.name;
    WriteFileAtomic(file, c.text);
    const std::string out = dir + "/out_" + c.name;
    const auto r = testing::RunRingsim("validate --dataset " + *data_ + " --detections " + file + " --name mine" +
                                       c.extra + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << c.name << "\n" << r.err;
    EXPECT_EQ(CountLines(r.err), c.defects) << c.name << "\n" << r.err;
    size_t at = 0;
    for (int line = 0; line < CountLines(r.err); ++line) {
      const size_t end = r.err.find('\n', at);
      EXPECT_NE(r.err.substr(at, end - at).find(file + ":"), std::string::npos) << c.name << " line " << line << "\n" << r.err;
      at = end + 1;
    }
    EXPECT_FALSE(FileExists(out)) << c.name;
  }
  // BOP and COCO results without their export.
  const auto r = testing::RunRingsim("validate --dataset " + *data_ + " --detections " + dir +
                                     "/results.csv --name mine --out " + dir + "/o");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--export"), std::string::npos) << r.err;
  EXPECT_FALSE(FileExists(dir + "/o"));
}

}  // namespace
}  // namespace ringsim
