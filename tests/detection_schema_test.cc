// docs/detection.schema.json against what `ringsim detect` prints: every line, on renders of
// every family and on a photograph, validates; hand-broken lines do not, and the reader of
// detection files (DetectionFromJson) refuses what the schema refuses. The validator here
// implements the part of JSON Schema (draft 2020-12) the schema uses and refuses any other
// keyword, so the schema cannot silently rely on something left unchecked.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "core/json_reader.h"
#include "detector/detection_json.h"
#include "tests/test_util.h"
#include "validate/image_read.h"

namespace ringsim {
namespace {

class MiniSchema {
 public:
  explicit MiniSchema(nlohmann::json root) : root_(std::move(root)) {}

  // "" when `value` validates, else the first failure with its JSON path.
  std::string Check(const nlohmann::json& value) const { return Check(root_, value, "$"); }

 private:
  const nlohmann::json& Resolve(const std::string& ref) const {
    const std::string prefix = "#/$defs/";
    if (ref.rfind(prefix, 0) != 0) throw std::runtime_error("unsupported $ref " + ref);
    return root_.at("$defs").at(ref.substr(prefix.size()));
  }

  static bool HasType(const nlohmann::json& v, const std::string& type) {
    if (type == "object") return v.is_object();
    if (type == "array") return v.is_array();
    if (type == "string") return v.is_string();
    if (type == "number") return v.is_number();
    if (type == "integer") return v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
    if (type == "boolean") return v.is_boolean();
    if (type == "null") return v.is_null();
    throw std::runtime_error("unsupported type " + type);
  }

  std::string Check(const nlohmann::json& s, const nlohmann::json& v, const std::string& path) const {
    static const std::set<std::string> kKnown = {
        "$schema", "$id", "title", "description", "$defs", "$ref", "type", "properties", "required",
        "additionalProperties", "items", "minItems", "maxItems", "minimum", "maximum", "minLength", "anyOf"};
    for (const auto& [key, unused] : s.items()) {
      if (!kKnown.count(key)) throw std::runtime_error("the schema uses " + key + ", which this validator does not check");
    }
    if (s.contains("$ref")) {
      const std::string e = Check(Resolve(s["$ref"]), v, path);
      if (!e.empty()) return e;
    }
    if (s.contains("type") && !HasType(v, s["type"])) return path + ": not " + s["type"].get<std::string>();
    if (s.contains("anyOf")) {
      std::string errors;
      bool any = false;
      for (const auto& option : s["anyOf"]) {
        const std::string e = Check(option, v, path);
        if (e.empty()) any = true;
        errors += e + "; ";
      }
      if (!any) return path + ": no anyOf option holds (" + errors + ")";
    }
    if (v.is_object()) {
      for (const auto& r : s.value("required", nlohmann::json::array())) {
        if (!v.contains(r.get<std::string>())) return path + ": missing " + r.get<std::string>();
      }
      const nlohmann::json props = s.value("properties", nlohmann::json::object());
      for (const auto& [key, child] : v.items()) {
        if (props.contains(key)) {
          const std::string e = Check(props[key], child, path + "." + key);
          if (!e.empty()) return e;
        } else if (s.contains("additionalProperties")) {
          const nlohmann::json& extra = s["additionalProperties"];
          if (extra.is_boolean() && !extra.get<bool>()) return path + ": unknown key " + key;
          if (extra.is_object()) {
            const std::string e = Check(extra, child, path + "." + key);
            if (!e.empty()) return e;
          }
        }
      }
    }
    if (v.is_array()) {
      if (s.contains("minItems") && v.size() < s["minItems"].get<size_t>()) return path + ": too few items";
      if (s.contains("maxItems") && v.size() > s["maxItems"].get<size_t>()) return path + ": too many items";
      if (s.contains("items")) {
        for (size_t i = 0; i < v.size(); ++i) {
          const std::string e = Check(s["items"], v[i], path + "[" + std::to_string(i) + "]");
          if (!e.empty()) return e;
        }
      }
    }
    if (v.is_number()) {
      if (s.contains("minimum") && v.get<double>() < s["minimum"].get<double>()) return path + ": below minimum";
      if (s.contains("maximum") && v.get<double>() > s["maximum"].get<double>()) return path + ": above maximum";
    }
    if (v.is_string() && s.contains("minLength") && v.get<std::string>().size() < s["minLength"].get<size_t>()) {
      return path + ": too short";
    }
    return "";
  }

  nlohmann::json root_;
};

MiniSchema LoadSchema() { return MiniSchema(LoadJsonFile(testing::SourcePath("docs/detection.schema.json"))); }

std::vector<nlohmann::json> Lines(const std::string& out) {
  std::vector<nlohmann::json> lines;
  size_t at = 0;
  while (at < out.size()) {
    const size_t end = out.find('\n', at);
    lines.push_back(nlohmann::json::parse(out.substr(at, end - at)));
    at = end == std::string::npos ? out.size() : end + 1;
  }
  return lines;
}

// Every line validates and reads back through DetectionFromJson (the reader of detection
// files); returns how many detections they held.
int CheckLines(const MiniSchema& schema, const std::string& out) {
  int detections = 0;
  for (const nlohmann::json& line : Lines(out)) {
    EXPECT_EQ(schema.Check(line), "") << line.dump();
    EXPECT_NO_THROW(DetectionsFromJson(JsonNode(line["detections"], "line", "detections"))) << line.dump();
    detections += static_cast<int>(line["detections"].size());
  }
  return detections;
}

TEST(DetectionSchema, EveryLineDetectPrintsOnRendersValidates) {
  const MiniSchema schema = LoadSchema();
  const std::string dir = testing::MakeTempDir("schema");
  auto r = testing::RunRingsim("render --scene " + testing::SourcePath("configs/scenes/four_markers.yaml") +
                               " --out " + dir + " --frames 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = testing::RunRingsim("detect --detector ring,ring_paper,apriltag,aruco,checkerboard --camera " + dir +
                          "/000000.json " + dir + "/000000.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(Lines(r.out).size(), 5u);
  // One marker of each family, each found by its detector (ring and ring_paper: the ring).
  EXPECT_EQ(CheckLines(schema, r.out), 5) << r.out;
}

TEST(DetectionSchema, EveryLineDetectPrintsOnAPhotoValidates) {
  const std::string photo = "/usr/share/doc/opencv-doc/examples/data/left01.jpg";
  if (!std::filesystem::exists(photo)) GTEST_SKIP() << photo << " not installed (Debian package opencv-doc)";
  const MiniSchema schema = LoadSchema();
  const ImageHeader header = CheckImageFile(photo);
  const std::string dir = testing::MakeTempDir("schema_photo");
  // OpenCV's calibration of these views (opencv-doc's left_intrinsics.yml), rounded.
  WriteFileAtomic(dir + "/camera.yaml",
                  "%YAML:1.0\n---\nimage_width: " + std::to_string(header.width) +
                      "\nimage_height: " + std::to_string(header.height) +
                      "\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                      "   data: [ 536.07, 0., 342.37, 0., 536.01, 235.53, 0., 0., 1. ]\n"
                      "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
                      "   data: [ -0.265, -0.0467, 0.0018, -0.00031, 0.252 ]\n");
  auto r = testing::RunRingsim("detect --detector ring,ring_paper,apriltag,aruco --camera " + dir + "/camera.yaml " + photo);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(Lines(r.out).size(), 4u);
  CheckLines(schema, r.out);
  // The 9 x 6 board of the photograph: a detection with 54 keypoints and a pose.
  r = testing::RunRingsim("detect --detector-config " + testing::SourcePath("configs/detectors/checkerboard_9x6.yaml") +
                          " --size-mm 250 --camera " + dir + "/camera.yaml " + photo);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(CheckLines(schema, r.out), 1) << r.out;
}

TEST(DetectionSchema, BrokenLinesDoNotValidate) {
  const MiniSchema schema = LoadSchema();
  const nlohmann::json good = nlohmann::json::parse(
      R"({"image": "a.png", "detector": "mine", "time_ms": 1.5,
          "detections": [{"family": "aruco", "id": 3, "keypoints": [{"name": "top_left", "image_px": [1, 2]}]}]})");
  ASSERT_EQ(schema.Check(good), "");
  auto broken = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = good;
    edit(j);
    return j;
  };
  const std::vector<nlohmann::json> bad = {
      broken([](nlohmann::json& j) { j.erase("image"); }),
      broken([](nlohmann::json& j) { j["tme_ms"] = 1; }),
      broken([](nlohmann::json& j) { j["detections"][0]["id"] = -1; }),
      broken([](nlohmann::json& j) { j["detections"][0]["id"] = 1.5; }),
      broken([](nlohmann::json& j) { j["detections"][0].erase("keypoints"); }),
      broken([](nlohmann::json& j) { j["detections"][0]["keypoints"][0]["image_px"] = {1}; }),
      broken([](nlohmann::json& j) { j["detections"][0]["score"] = 2; }),
      broken([](nlohmann::json& j) {
        j["detections"][0].erase("keypoints");
        j["detections"][0]["cam_from_marker"] = {{"rotation", {{1, 0, 0}, {0, 1, 0}}}, {"translation_m", {0, 0, 1}}};
        j["detections"][0]["center_px"] = {1, 2};
      }),
  };
  for (const nlohmann::json& j : bad) {
    EXPECT_NE(schema.Check(j), "") << j.dump();
    // The reader refuses it too (the line's own keys are checked by the file reader).
    if (j.contains("image") && !j.contains("tme_ms")) {
      EXPECT_NE(testing::ErrorOf([&] { DetectionsFromJson(JsonNode(j["detections"], "f", "detections")); }), "<no error>")
          << j.dump();
    }
  }
}

}  // namespace
}  // namespace ringsim
