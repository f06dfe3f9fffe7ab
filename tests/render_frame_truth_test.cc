// The frame truth crosses from render/ to validate/ as typed data and becomes JSON only at the
// file edge (render/frame_truth.h). Reading a written label must give back, to the bit, every
// field the validator and the exports use, so that a sweep's rows (scored on the truth in
// memory) equal `ringsim validate` of the images it saved (scored on the files).
#include <gtest/gtest.h>

#include <cmath>

#include "render/frame_truth.h"
#include "render/label.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

FrameTruth FourMarkerTruth() {
  const Scene scene = LoadSceneFile(testing::SourcePath("configs/scenes/four_markers.yaml"),
                                    testing::SourcePath("configs/cameras"));
  FrameLabelInfo info;
  info.image = "000003.png";
  info.seed = 42;
  info.exposure_us = 1500.0;
  info.visible_fraction.assign(scene.markers.size(), 0.75);
  FrameTruth truth = MakeFrameTruth(scene, info);
  // The optional keys a sweep and the physical camera add.
  truth.experiment = "exp";
  truth.group = "p1/m0";
  truth.sweep = {{"point", 1}, {"distance_m", 2.5}, {"yaw_deg", 30}};
  truth.lab_condition = "only_print_scale";
  truth.markers[0].arm_cam_from_marker =
      Rigid3d::FromRvecTvec(Eigen::Vector3d(3.1, 0.02, -0.01), Eigen::Vector3d(0.01, -0.02, 2.5));
  truth.markers[1].cam_from_marker_open =
      Rigid3d::FromRvecTvec(Eigen::Vector3d(3.0, 0.1, 0.2), Eigen::Vector3d(0.1, 0.1, 3));
  truth.markers[1].cam_from_marker_close =
      Rigid3d::FromRvecTvec(Eigen::Vector3d(3.0, 0.1, 0.3), Eigen::Vector3d(0.1, 0.1, 3.01));
  return truth;
}

void ExpectSamePose(const TruthPose& a, const TruthPose& b) {
  EXPECT_EQ(a.rotation, b.rotation);
  EXPECT_EQ(a.translation_m, b.translation_m);
  EXPECT_EQ(a.ToRigid().rotation.coeffs(), b.ToRigid().rotation.coeffs());
}

TEST(FrameTruth, ReadingTheWrittenLabelGivesBackEveryFieldExactly) {
  const FrameTruth truth = FourMarkerTruth();
  ASSERT_EQ(truth.markers.size(), 4u);
  // Through the text, as a label file or the PNG's tEXt chunk carries it.
  const FrameTruth back = FrameTruthFromJson(nlohmann::json::parse(FrameTruthToJson(truth).dump(2)), "x.json");
  EXPECT_EQ(back.file, "x.json");
  EXPECT_EQ(back.image, truth.image);
  EXPECT_EQ(back.seed, truth.seed);
  EXPECT_EQ(back.camera.width, truth.camera.width);
  EXPECT_EQ(back.camera.fx, truth.camera.fx);
  EXPECT_EQ(back.camera.cx, truth.camera.cx);
  EXPECT_EQ(back.camera.distortion, truth.camera.distortion);
  EXPECT_EQ(back.exposure_us, truth.exposure_us);
  EXPECT_EQ(back.experiment, truth.experiment);
  EXPECT_EQ(back.group, truth.group);
  EXPECT_EQ(back.sweep, truth.sweep);
  EXPECT_EQ(back.lab_condition, truth.lab_condition);
  ASSERT_EQ(back.markers.size(), truth.markers.size());
  int projected = 0;
  for (size_t m = 0; m < truth.markers.size(); ++m) {
    const TruthMarker& a = truth.markers[m];
    const TruthMarker& b = back.markers[m];
    EXPECT_EQ(b.family, a.family);
    EXPECT_EQ(b.id, a.id);
    EXPECT_EQ(b.size_m, a.size_m);
    EXPECT_EQ(b.variant, a.variant);
    EXPECT_EQ(b.visible_fraction, a.visible_fraction);
    ASSERT_TRUE(b.sheet_half_extent_m.has_value());
    EXPECT_EQ(*b.sheet_half_extent_m, *a.sheet_half_extent_m);
    ExpectSamePose(b.cam_from_marker, a.cam_from_marker);
    for (const auto& [x, y] : {std::make_pair(&a.arm_cam_from_marker, &b.arm_cam_from_marker),
                               std::make_pair(&a.cam_from_marker_open, &b.cam_from_marker_open),
                               std::make_pair(&a.cam_from_marker_close, &b.cam_from_marker_close)}) {
      ASSERT_EQ(x->has_value(), y->has_value()) << m;
      if (x->has_value()) ExpectSamePose(**y, **x);
    }
    ASSERT_EQ(b.keypoints.size(), a.keypoints.size());
    for (size_t k = 0; k < a.keypoints.size(); ++k) {
      EXPECT_EQ(b.keypoints[k].name, a.keypoints[k].name);
      EXPECT_EQ(b.keypoints[k].marker_m, a.keypoints[k].marker_m);
      EXPECT_EQ(b.keypoints[k].in_image, a.keypoints[k].in_image);
      ASSERT_EQ(b.keypoints[k].image_px.has_value(), a.keypoints[k].image_px.has_value());
      if (a.keypoints[k].image_px) {
        EXPECT_EQ(*b.keypoints[k].image_px, *a.keypoints[k].image_px);
        ++projected;
      }
    }
  }
  EXPECT_GT(projected, 20);
}

// The pose is kept as the label's rotation matrix: a quaternion rebuilt from the matrix is
// not the scene's quaternion to the bit, and the validator must see the one a reader sees.
TEST(FrameTruth, PosesAreTheMatrixTheLabelHolds) {
  const Rigid3d pose = Rigid3d::FromRvecTvec(Eigen::Vector3d(3.0, 0.3, -0.2), Eigen::Vector3d(0.2, -0.1, 2.0));
  const TruthPose recorded = pose;
  EXPECT_EQ(recorded.rotation, pose.RotationMatrix());
  EXPECT_EQ(recorded.translation_m, pose.translation);
  EXPECT_NEAR(recorded.ToRigid().rotation.angularDistance(pose.rotation), 0, 1e-15);
  EXPECT_EQ(recorded.ToRigid().rotation.coeffs(), Rigid3d(pose.RotationMatrix(), pose.translation).rotation.coeffs());
}

// Written again, the label read back is the label, but for the provenance sections the reader
// leaves out (render/frame_truth.h).
TEST(FrameTruth, RewritingALabelChangesOnlyTheProvenanceSections) {
  nlohmann::json written = FrameTruthToJson(FourMarkerTruth());
  nlohmann::json again = FrameTruthToJson(FrameTruthFromJson(written, "x.json"));
  for (const char* key : {"render", "background", "scene_file", "arm", "meshes", "cam_from_world",
                          "camera_model", "camera_physics", "lab"}) {
    written.erase(key);
    again.erase(key);
  }
  EXPECT_EQ(again, written) << again.dump(1);
}

}  // namespace
}  // namespace ringsim
