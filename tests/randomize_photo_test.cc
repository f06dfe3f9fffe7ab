// Photo backgrounds and distractor planes of randomised scenes (scene/randomize.h): the
// background behind every marker and covering the view, the draws recorded, the same bytes
// at one and two threads, and the occlusion seen by the labels: a keypoint behind a
// distractor (found here by intersecting the label's recorded quads with the keypoint's
// ray, not from the mask) is v = 1 in COCO, a free one v = 2; an unoccluded marker's mask is
// its projected sheet (IoU >= 0.99).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/json_io.h"
#include "render/frame_job.h"
#include "render/image_codec.h"
#include "render/image_io.h"
#include "scene/randomize.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

namespace fs = std::filesystem;
using testing::MakeTempDir;
using testing::RunRingsim;

// Two photos: a PNG and a JPEG with a smooth gradient and a few blobs.
void WritePhotos(const std::string& dir) {
  fs::create_directories(dir);
  ImageU8 a(300, 200), b(240, 320);
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) a(x, y) = static_cast<uint8_t>(40 + (x * 150) / a.width() + ((x / 30 + y / 30) % 2) * 40);
  }
  for (int y = 0; y < b.height(); ++y) {
    for (int x = 0; x < b.width(); ++x) b(x, y) = static_cast<uint8_t>(200 - (y * 120) / b.height());
  }
  WritePng8(dir + "/a.png", a);
  const std::vector<uint8_t> jpeg = EncodeGreyJpeg(b, 90);
  std::ofstream(dir + "/b.jpg", std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()),
                                                          static_cast<std::streamsize>(jpeg.size()));
  std::ofstream(dir + "/notes.txt") << "not an image: skipped\n";
}

std::string SceneYaml(const std::string& extra = "") {
  return "camera: {width: 320, height: 240, fx: 400, fy: 400, cx: 159.5, cy: 119.5}\n"
         "render: {samples_per_pixel: 1}\n"
         "markers:\n"
         "  - {family: ring, id: 2, size_mm: 90}\n"
         "  - {family: apriltag, id: 4, size_mm: 80}\n"
         "  - {family: checkerboard, size_mm: 90}\n"
         "light: {illuminance_lux: 800}\n"
         "exposure_us: 1000\n"
         "seed: 7\n"
         "randomize:\n"
         "  markers_per_frame: [1, 3]\n"
         "  pose: {distance_m: [0.7, 1.6], position_in_view: 0.6, tilt_deg: [0, 40], min_visible_fraction: 1}\n"
         "  images: {folders: [photos]}\n"
         "  background: {distance_m: [2, 4], tilt_deg: [0, 30]}\n"
         "  distractors: {count: [2, 3], size_m: [0.05, 0.12], distance_m: [0.3, 2], occluding_fraction: 0.8}\n" +
         extra;
}

std::string WriteScene(const std::string& dir, const std::string& yaml) {
  WritePhotos(dir + "/photos");
  std::ofstream(dir + "/scene.yaml") << yaml;
  return dir + "/scene.yaml";
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Eigen::Vector3d Vec(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// A label's {rotation: 3 x 3, translation_m: [3]}.
Rigid3d PoseOf(const nlohmann::json& j) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) r(i, k) = j.at("rotation")[i][k].get<double>();
  }
  return Rigid3d(r, Vec(j.at("translation_m")));
}

// Ray parameter s where the ray s * d meets the convex quad `q` (4 corners in order), with
// its edges moved outward by `grow` (a fraction of the quad's size; negative: inward), or
// nothing.
std::optional<double> HitQuad(const Eigen::Vector3d& d, const std::vector<Eigen::Vector3d>& q, double grow) {
  const Eigen::Vector3d n = (q[1] - q[0]).cross(q[3] - q[0]);
  if (std::abs(n.dot(d)) < 1e-12) return std::nullopt;
  const double s = n.dot(q[0]) / n.dot(d);
  if (s <= 0) return std::nullopt;
  const Eigen::Vector3d p = s * d;
  const Eigen::Vector3d centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d a = centre + (1 + grow) * (q[i] - centre), b = centre + (1 + grow) * (q[(i + 1) % 4] - centre);
    if ((b - a).cross(p - a).dot(n) < 0) return std::nullopt;
  }
  return s;
}

TEST(RandomizePhotos, BackgroundBehindEverythingCoversTheViewAndDrawsAreRecorded) {
  const std::string dir = MakeTempDir("randomize_photos");
  const Scene base = LoadSceneFile(WriteScene(dir, SceneYaml()), "");
  ASSERT_TRUE(base.randomize && base.randomize->photos);
  ASSERT_EQ(base.randomize->photos->paths.size(), 2u);  // the .txt is no photo
  const CameraIntrinsics& camera = base.camera;
  int occluding = 0;
  for (uint64_t seed = 0; seed < 60; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    RandomDraws draws;
    const Scene scene = DrawRandomScene(base, seed, &draws);
    RandomDraws again;
    DrawRandomScene(base, seed, &again);
    EXPECT_EQ(RandomDrawsToJson(draws), RandomDrawsToJson(again));
    ASSERT_TRUE(draws.background);
    ASSERT_GE(draws.distractors.size(), 2u);
    ASSERT_LE(draws.distractors.size(), 3u);
    ASSERT_EQ(scene.meshes.size(), base.meshes.size() + 1);
    EXPECT_EQ(scene.meshes.back()->meshes.size(), draws.distractors.size() + 1);
    const std::vector<Eigen::Vector3d>& bg = draws.background->corners_cam;
    // Every pixel's ray meets the background quad, beyond every marker corner on that ray's side.
    for (int y = 0; y < camera.height; y += 17) {
      for (int x = 0; x < camera.width; x += 17) {
        const Eigen::Vector3d d = *camera.UnprojectRay(Eigen::Vector2d(x, y), camera.ValidRadius());
        EXPECT_TRUE(HitQuad(d, bg, 0)) << x << ", " << y;
      }
    }
    const Eigen::Vector3d n = (bg[1] - bg[0]).cross(bg[3] - bg[0]).normalized();
    const double camera_side = n.dot(-bg[0]);
    for (const MarkerInstance& m : scene.markers) {
      const Eigen::Vector2d h = m.model->HalfExtent_m();
      for (const double sx : {-1.0, 1.0}) {
        for (const double sy : {-1.0, 1.0}) {
          const Eigen::Vector3d p = m.cam_from_marker * Eigen::Vector3d(sx * h.x(), sy * h.y(), 0);
          EXPECT_GT(n.dot(p - bg[0]) * (camera_side > 0 ? 1 : -1), 0.049);
        }
      }
    }
    for (const RandomPlaneDraw& p : draws.distractors) {
      const double longer = std::max(p.size_m.x(), p.size_m.y());
      EXPECT_GE(longer, 0.05 - 1e-12);
      EXPECT_LE(longer, 0.12 + 1e-12);
      EXPECT_NEAR((p.corners_cam[0] - p.corners_cam[1]).norm(), p.size_m.x(), 1e-9);
      EXPECT_NEAR((p.corners_cam[1] - p.corners_cam[2]).norm(), p.size_m.y(), 1e-9);
      if (p.occludes_marker >= 0) {
        ++occluding;
        const double marker_distance = scene.markers[static_cast<size_t>(p.occludes_marker)].cam_from_marker.translation.norm();
        EXPECT_LE(p.distance_m, 0.9 * marker_distance + 1e-9);
        EXPECT_GE(p.distance_m, 0.3 * marker_distance - 1e-9);
      }
    }
    const nlohmann::json j = RandomDrawsToJson(draws);
    ASSERT_TRUE(j.contains("background") && j.contains("distractors"));
    EXPECT_EQ(j.at("distractors").size(), draws.distractors.size());
    EXPECT_NE(j.at("background").at("image").get<std::string>().find("photos/"), std::string::npos);
    EXPECT_EQ(j.at("background").at("corners_cam_m").size(), 4u);
  }
  EXPECT_GT(occluding, 60);  // 0.8 of 2-3 a frame
}

TEST(RandomizePhotos, BadImageSectionsNameTheirKey) {
  const std::string dir = MakeTempDir("randomize_photos_bad");
  WritePhotos(dir + "/photos");
  fs::create_directories(dir + "/sub");
  const std::string head =
      "camera: {width: 320, height: 240, fx: 400, fy: 400, cx: 159.5, cy: 119.5}\n"
      "markers: [{family: ring, id: 0, size_mm: 90}]\nrandomize:\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"  background: {}\n", "needs an images section"},
      {"  images: {folders: [../photos]}\n", "outside the folder"},
      {"  images: {folders: [photos], max_images: 1}\n", "max_images"},
      {"  images: {folders: [nowhere]}\n", "not a folder"},
      {"  images: {folders: [photos]}\n  background: {tilt_deg: [0, 70]}\n", "tilt_deg"},
      {"  images: {folders: [photos]}\n  distractors: {count: [1.5, 2]}\n", "count"},
  };
  for (const auto& [text, expected] : cases) {
    std::ofstream(dir + "/sub/scene.yaml") << head + text;
    fs::create_directories(dir + "/sub/photos");
    fs::copy(dir + "/photos", dir + "/sub/photos", fs::copy_options::overwrite_existing | fs::copy_options::recursive);
    const std::string error = testing::ErrorOf([&] { LoadSceneFile(dir + "/sub/scene.yaml", ""); });
    EXPECT_NE(error.find("randomize"), std::string::npos) << text << error;
    EXPECT_NE(error.find(expected), std::string::npos) << text << error;
  }
  // ../ is allowed when asked for.
  std::ofstream(dir + "/sub/scene.yaml") << head + "  images: {folders: [../photos], allow_outside_folder: true}\n";
  EXPECT_EQ(LoadSceneFile(dir + "/sub/scene.yaml", "").randomize->photos->paths.size(), 2u);
}

TEST(RandomizePhotosCli, SameBytesAtOneAndTwoThreadsOccludedKeypointsAreV1MasksMatchSheets) {
  const std::string dir = MakeTempDir("randomize_photos_cli");
  const std::string scene_path = WriteScene(dir, SceneYaml());
  constexpr int kFrames = 6;
  for (const std::string threads : {"1", "2"}) {
    const auto r = RunRingsim("render --scene " + scene_path + " --out " + dir + "/t" + threads + " --frames " +
                              std::to_string(kFrames) + " --exr --threads " + threads);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  for (int i = 0; i < kFrames; ++i) {
    for (const std::string ext : {".png", ".json", ".exr"}) {
      const std::string name = FrameStem(i) + ext;
      EXPECT_EQ(ReadBytes(dir + "/t1/" + name), ReadBytes(dir + "/t2/" + name)) << name;
    }
  }
  const auto r = RunRingsim("export --format coco --dataset " + dir + "/t1 --out " + dir + "/coco");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json coco = LoadJsonFile(dir + "/coco/annotations.json");
  const Scene base = LoadSceneFile(scene_path, "");
  const CameraIntrinsics& camera = base.camera;
  int covered = 0, free = 0, unoccluded_markers = 0;
  for (const nlohmann::json& a : coco.at("annotations")) {
    const int frame = a.at("image_id").get<int>() - 1;
    const nlohmann::json label = LoadJsonFile(dir + "/t1/" + FrameStem(frame) + ".json");
    const int m = a.at("ringsim_marker").at("label_index").get<int>();
    const nlohmann::json& marker = label.at("markers")[static_cast<size_t>(m)];
    std::vector<std::vector<Eigen::Vector3d>> quads;
    for (const nlohmann::json& d : label.at("randomize").at("distractors")) {
      std::vector<Eigen::Vector3d> q;
      for (const nlohmann::json& c : d.at("corners_cam_m")) q.push_back(Vec(c));
      quads.push_back(q);
    }
    const Rigid3d pose = PoseOf(marker.at("cam_from_marker"));
    const Eigen::Vector3d normal = pose.RotationMatrix().col(2);
    const nlohmann::json& kp = a.at("keypoints");
    for (size_t k = 0; 3 * k < kp.size(); ++k) {
      const int v = kp[3 * k + 2].get<int>();
      if (v == 0) continue;
      const Eigen::Vector2d px(std::round(kp[3 * k].get<double>() - 0.5), std::round(kp[3 * k + 1].get<double>() - 0.5));
      const Eigen::Vector3d d = *camera.UnprojectRay(px, camera.ValidRadius());
      const double marker_s = normal.dot(pose.translation) / normal.dot(d);
      bool surely_covered = false, surely_free = true;
      for (const auto& q : quads) {
        const auto inner = HitQuad(d, q, -0.03), outer = HitQuad(d, q, 0.03);
        surely_covered = surely_covered || (inner && *inner < 0.95 * marker_s);
        surely_free = surely_free && !(outer && *outer < marker_s);
      }
      if (surely_covered) {
        ++covered;
        EXPECT_EQ(v, 1) << "frame " << frame << " marker " << m << " keypoint " << k;
      } else if (surely_free) {
        ++free;
        EXPECT_EQ(v, 2) << "frame " << frame << " marker " << m << " keypoint " << k;
      }
    }
  }
  // Unoccluded markers (no distractor quad over their sheet): the EXR's mask is the
  // projected sheet, computed here from the label's pose and the marker's size.
  for (int i = 0; i < kFrames; ++i) {
    const nlohmann::json label = LoadJsonFile(dir + "/t1/" + FrameStem(i) + ".json");
    const ImageF index = ReadExrChannel(dir + "/t1/" + FrameStem(i) + ".exr", "marker_index");
    for (size_t m = 0; m < label.at("markers").size(); ++m) {
      const nlohmann::json& marker = label.at("markers")[m];
      const Rigid3d pose = PoseOf(marker.at("cam_from_marker"));
      const int scene_marker = label.at("randomize").at("markers")[m].at("scene_marker").get<int>();
      const Eigen::Vector2d h = base.markers[static_cast<size_t>(scene_marker)].model->HalfExtent_m();
      const Eigen::Vector3d normal = pose.RotationMatrix().col(2);
      int both = 0, either = 0;
      bool occluded = false;
      for (int y = 0; y < index.height(); ++y) {
        for (int x = 0; x < index.width(); ++x) {
          const Eigen::Vector3d d = *camera.UnprojectRay(Eigen::Vector2d(x, y), camera.ValidRadius());
          const double s = normal.dot(pose.translation) / normal.dot(d);
          const Eigen::Vector3d local = pose.Inverse() * Eigen::Vector3d(s * d);
          const bool sheet = s > 0 && std::abs(local.x()) <= h.x() && std::abs(local.y()) <= h.y();
          if (sheet) {
            for (const nlohmann::json& q : label.at("randomize").at("distractors")) {
              std::vector<Eigen::Vector3d> quad;
              for (const nlohmann::json& c : q.at("corners_cam_m")) quad.push_back(Vec(c));
              const auto hit = HitQuad(d, quad, 0.03);
              occluded = occluded || (hit && *hit < s);
            }
          }
          const bool mask = index(x, y) == static_cast<float>(m);
          both += sheet && mask;
          either += sheet || mask;
        }
      }
      if (occluded) continue;
      ++unoccluded_markers;
      EXPECT_GE(static_cast<double>(both) / either, 0.99) << "frame " << i << " marker " << m;
    }
  }
  EXPECT_GT(covered, 0);
  EXPECT_GT(free, 0);
  EXPECT_GT(unoccluded_markers, 0);
}

}  // namespace
}  // namespace ringsim
