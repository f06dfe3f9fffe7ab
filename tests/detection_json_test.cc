// DetectionFromJson reads back what DetectionToJson writes, and refuses each kind of defect
// with the key that is wrong; PoseFromKeypoints poses keypoint-only detections like the
// built-ins do.
#include <gtest/gtest.h>

#include <cmath>

#include "core/camera.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "core/marker_geometry.h"
#include "core/rng.h"
#include "detector/detection_json.h"
#include "ring_synth.h"
#include "test_util.h"
#include "validate/frame_detector.h"

namespace ringsim {
namespace {

using testing::ErrorOf;
using testing::FacingPose;

Rigid3d RandomPose(Rng& rng) {
  return FacingPose(rng.Uniform(0.5, 4), rng.Uniform(0, 1.0), rng.Uniform(0, 2 * M_PI),
                    rng.Uniform(-M_PI, M_PI), rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2));
}

MarkerDetection RandomDetection(Rng& rng) {
  MarkerDetection d;
  d.family = rng.Uniform() < 0.5 ? "aruco" : "ring";
  d.id = static_cast<int>(rng.Uniform(0, 50));
  d.centre_px = {rng.Uniform(0, 2000), rng.Uniform(0, 2000)};
  const int n = static_cast<int>(rng.Uniform(0, 7));
  for (int k = 0; k < n; ++k) {
    d.keypoints.push_back({"k" + std::to_string(k), {rng.Uniform(-1, 2000), rng.Uniform(-1, 2000)}});
  }
  if (n == 0 || rng.Uniform() < 0.6) d.cam_from_marker = RandomPose(rng);
  d.reprojection_error_px = rng.Uniform(0, 2);
  if (rng.Uniform() < 0.5) {
    d.alternative_cam_from_marker = RandomPose(rng);
    d.alternative_reprojection_error_px = rng.Uniform(0, 5);
  }
  d.time_ms = rng.Uniform(0, 100);
  d.score = rng.Uniform(0, 1);
  if (rng.Uniform() < 0.5) d.checks = {{"a_gate", rng.Uniform()}, {"b_gate", rng.Uniform()}};
  return d;
}

void ExpectPoseEq(const std::optional<Rigid3d>& a, const std::optional<Rigid3d>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (!a) return;
  // The matrix <-> quaternion conversion rounds: equal to a few ulps, not bit for bit.
  EXPECT_LT((a->rotation.toRotationMatrix() - b->rotation.toRotationMatrix()).norm(), 1e-12);
  EXPECT_EQ(a->translation, b->translation);
}

TEST(DetectionJson, ReadsBackEveryFieldItWrites) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const MarkerDetection d = RandomDetection(rng);
    const nlohmann::json j = DetectionToJson(d);
    const MarkerDetection back = DetectionFromJson(JsonNode(j, "dets.jsonl:1", "detections[0]"));
    EXPECT_EQ(back.family, d.family);
    EXPECT_EQ(back.id, d.id);
    EXPECT_EQ(back.centre_px, d.centre_px);
    ASSERT_EQ(back.keypoints.size(), d.keypoints.size());
    for (size_t k = 0; k < d.keypoints.size(); ++k) {
      EXPECT_EQ(back.keypoints[k].name, d.keypoints[k].name);
      EXPECT_EQ(back.keypoints[k].image_px, d.keypoints[k].image_px);
    }
    ExpectPoseEq(back.cam_from_marker, d.cam_from_marker);
    ExpectPoseEq(back.alternative_cam_from_marker, d.alternative_cam_from_marker);
    EXPECT_EQ(back.reprojection_error_px, d.reprojection_error_px);
    EXPECT_EQ(back.time_ms, d.time_ms);
    EXPECT_EQ(back.score, d.score);
    EXPECT_EQ(back.checks, d.checks);
  }
}

TEST(DetectionJson, CentreDefaultsToTheMeanOfTheKeypoints) {
  const nlohmann::json j = nlohmann::json::parse(
      R"({"family": "aruco", "id": 3, "keypoints": [{"name": "a", "image_px": [0, 0]},
          {"name": "b", "image_px": [10, 4]}]})");
  const MarkerDetection d = DetectionFromJson(JsonNode(j, "f"));
  EXPECT_EQ(d.centre_px, Eigen::Vector2d(5, 2));
  EXPECT_FALSE(d.cam_from_marker.has_value());
}

std::string Refusal(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  return ErrorOf([&] { DetectionFromJson(JsonNode(j, "dets.jsonl:4", "detections[1]")); });
}

TEST(DetectionJson, RefusesEachDefectNamingItsKey) {
  const std::string kp = R"("keypoints": [{"name": "a", "image_px": [1, 2]}])";
  EXPECT_EQ(Refusal(R"({"id": 1, )" + kp + "}"), "dets.jsonl:4:detections[1].family: missing");
  EXPECT_EQ(Refusal(R"({"family": "aruco", "id": -1, )" + kp + "}"),
            "dets.jsonl:4:detections[1].id: must be >= 0, got -1");
  EXPECT_EQ(Refusal(R"({"family": "aruco", "id": 1.5, )" + kp + "}"),
            "dets.jsonl:4:detections[1].id: expected an integer");
  EXPECT_NE(Refusal(R"({"family": "aruco", "id": 1, "keypoint": [], )" + kp + "}")
                .find("detections[1].keypoint: unknown key"),
            std::string::npos);
  EXPECT_EQ(Refusal(R"({"family": "aruco", "id": 1})"),
            "dets.jsonl:4:detections[1]: a detection needs keypoints or a cam_from_marker pose");
  EXPECT_EQ(Refusal(R"({"family": "aruco", "id": 1, "keypoints": [{"name": "a", "image_px": [1, 2]},
                        {"name": "a", "image_px": [3, 4]}]})"),
            "dets.jsonl:4:detections[1].keypoints[1].name: keypoint 'a' given twice");
  EXPECT_EQ(Refusal(R"({"family": "aruco", "id": 1, "keypoints": [{"name": "a", "image_px": [1]}]})"),
            "dets.jsonl:4:detections[1].keypoints[0].image_px: expected [x, y]");
  EXPECT_EQ(Refusal(R"({"family": "aruco", "id": 1, "score": 2, )" + kp + "}"),
            "dets.jsonl:4:detections[1].score: must be in [0, 1]");
  // A reflection: orthonormal, determinant -1.
  EXPECT_EQ(Refusal(R"({"family": "aruco", "id": 1, "center_px": [1, 1], "cam_from_marker":
                        {"rotation": [[1,0,0],[0,1,0],[0,0,-1]], "translation_m": [0, 0, 2]}})"),
            "dets.jsonl:4:detections[1].cam_from_marker.rotation: a reflection (determinant -1), "
            "not a rotation");
  EXPECT_EQ(Refusal(R"({"family": "aruco", "id": 1, "center_px": [1, 1], "cam_from_marker":
                        {"rotation": [[1,0,0],[0,2,0],[0,0,1]], "translation_m": [0, 0, 2]}})"),
            "dets.jsonl:4:detections[1].cam_from_marker.rotation: not a rotation matrix");
  EXPECT_EQ(Refusal(R"({"family": "aruco", "id": 1, "cam_from_marker":
                        {"rotation": [[1,0,0],[0,1,0],[0,0,1]], "translation_m": [0, 0, 2]}})"),
            "dets.jsonl:4:detections[1]: a detection without keypoints needs center_px (the "
            "marker centre in the image)");
  // A NaN reaches the reader only from code (a Python float), never from JSON text.
  nlohmann::json j = nlohmann::json::parse(R"({"family": "aruco", "id": 1, )" + kp + "}");
  j["keypoints"][0]["image_px"][0] = std::nan("");
  EXPECT_EQ(ErrorOf([&] { DetectionFromJson(JsonNode(j, "f")); }),
            "f:keypoints[0].image_px: not finite");
}

TEST(PoseFromKeypoints, PosesKeypointOnlyDetectionsAtTheirTruth) {
  CameraIntrinsics camera;
  camera.width = 1280;
  camera.height = 1024;
  camera.fx = camera.fy = 2000;
  camera.cx = 639.5;
  camera.cy = 511.5;
  camera.distortion = {-0.1, 0.05, 0.001, -0.001, 0};
  Rng rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const double size_m = rng.Uniform(0.03, 0.2);
    const Rigid3d truth = RandomPose(rng);
    FrameTruth label;
    label.camera = camera;
    TruthMarker marker;
    marker.family = "aruco";
    marker.id = 5;
    marker.size_m = size_m;
    marker.cam_from_marker = truth;
    MarkerDetection d;
    d.family = "aruco";
    d.id = 5;
    for (const NamedPoint3d& p : SquareTagKeypoints(size_m)) {
      TruthKeypoint k;
      k.name = p.name;
      k.marker_m = p.marker_m;
      marker.keypoints.push_back(k);
      const auto px = camera.Project(truth * p.marker_m);
      ASSERT_TRUE(px.has_value());
      d.keypoints.push_back({p.name, *px});
    }
    label.markers.push_back(marker);
    // A second detection of an id the label does not hold stays unposed.
    MarkerDetection stranger = d;
    stranger.id = 6;
    std::vector<MarkerDetection> dets = {d, stranger};
    EXPECT_EQ(PoseFromKeypoints(label, camera, &dets), 1);
    ASSERT_TRUE(dets[0].cam_from_marker.has_value());
    EXPECT_FALSE(dets[1].cam_from_marker.has_value());
    EXPECT_LT((dets[0].cam_from_marker->translation - truth.translation).norm(), /*tol_m=*/1e-7);
    EXPECT_LT(dets[0].cam_from_marker->rotation.angularDistance(truth.rotation), /*tol_rad=*/1e-7);
    EXPECT_LT(dets[0].reprojection_error_px, 1e-6);
  }
}

}  // namespace
}  // namespace ringsim
