// Scene files (DESIGN §6): what is written is what is loaded, every bundled scene is
// valid and visible, and every kind of bad input names the file and the key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/rng.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using ::testing::HasSubstr;

class SceneFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("scene"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  std::string PresetsDir() const { return testing::SourcePath("configs/cameras"); }

  // Loads `text` and expects an Error whose message starts with "<file>:<key>:".
  void ExpectError(const std::string& text, const std::string& key,
                   const std::string& what_part = "") {
    const std::string path = Write("bad.yaml", text);
    try {
      LoadSceneFile(path, PresetsDir());
      ADD_FAILURE() << "no error for key " << key << " in:\n" << text;
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_THAT(message, HasSubstr(path + ":" + key + ":")) << text;
      EXPECT_THAT(message, HasSubstr(what_part));
      EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
    }
  }

  std::string dir_;
};

constexpr char kValidScene[] = R"(
camera: {width: 800, height: 600, fx: 1000.5, fy: 1001.5, cx: 399.25, cy: 300.75,
         distortion: [-0.1, 0.02, 0.001, -0.002, 0.003]}
render: {samples_per_pixel: 9, bit_depth: 16, paper_reflectance: 0.8, ink_reflectance: 0.1, threads: 2}
markers:
  - family: ring
    id: 0
    size_mm: 67.5
    cam_from_marker: {rvec_rad: [3.0, 0.1, -0.2], translation_m: [0.01, -0.02, 1.5]}
  - family: apriltag
    tag_family: tagStandard41h12
    id: 17
    size_mm: 50
    cam_from_marker: {rvec_rad: [2.9, 0, 0], translation_m: [0.1, 0, 2]}
  - family: aruco
    dictionary: DICT_6X6_250
    id: 249
    size_mm: 40
    cam_from_marker: {rvec_rad: [3.1, 0, 0.3], translation_m: [-0.1, 0, 2]}
  - family: checkerboard
    squares: [9, 6]
    size_mm: 180
    cam_from_marker: {rvec_rad: [3.14159265, 0, 0], translation_m: [0, 0.1, 2.5]}
background: {reflectance: 0.3, cam_from_plane: {rvec_rad: [3.14159265, 0, 0], translation_m: [0, 0, 3]}}
seed: 1234567890123
)";

TEST_F(SceneFileTest, RoundTripOfEveryKey) {
  const Scene scene = LoadSceneFile(Write("ok.yaml", kValidScene), PresetsDir());
  EXPECT_EQ(scene.camera.width, 800);
  EXPECT_EQ(scene.camera.height, 600);
  EXPECT_DOUBLE_EQ(scene.camera.fx, 1000.5);
  EXPECT_DOUBLE_EQ(scene.camera.fy, 1001.5);
  EXPECT_DOUBLE_EQ(scene.camera.cx, 399.25);
  EXPECT_DOUBLE_EQ(scene.camera.cy, 300.75);
  EXPECT_DOUBLE_EQ(scene.camera.distortion[0], -0.1);
  EXPECT_DOUBLE_EQ(scene.camera.distortion[4], 0.003);
  EXPECT_EQ(scene.render.samples_per_pixel, 9);
  EXPECT_EQ(scene.render.bit_depth, 16);
  EXPECT_DOUBLE_EQ(scene.render.paper_reflectance, 0.8);
  EXPECT_DOUBLE_EQ(scene.render.ink_reflectance, 0.1);
  EXPECT_EQ(scene.render.threads, 2);
  EXPECT_EQ(scene.seed, 1234567890123u);
  ASSERT_EQ(scene.markers.size(), 4u);

  const std::vector<std::string> families = {"ring", "apriltag", "aruco", "checkerboard"};
  const std::vector<int> ids = {0, 17, 249, 0};
  const std::vector<double> sizes_m = {0.0675, 0.05, 0.04, 0.18};
  const std::vector<std::string> variants = {"", "tagStandard41h12", "DICT_6X6_250", "9x6"};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(scene.markers[i].model->family(), families[i]);
    EXPECT_EQ(scene.markers[i].model->id(), ids[i]);
    EXPECT_EQ(scene.markers[i].model->variant(), variants[i]);
    EXPECT_NEAR(scene.markers[i].model->size_m(), sizes_m[i], 1e-15);
  }
  // The pose is OpenCV's rvec: compare with Rodrigues written out independently.
  const Eigen::Vector3d rvec(3.0, 0.1, -0.2);
  const Eigen::Matrix3d expected_r =
      Eigen::AngleAxisd(rvec.norm(), rvec.normalized()).toRotationMatrix();
  EXPECT_TRUE(scene.markers[0].cam_from_marker.RotationMatrix().isApprox(expected_r, 1e-12));
  EXPECT_TRUE(
      scene.markers[0].cam_from_marker.translation.isApprox(Eigen::Vector3d(0.01, -0.02, 1.5)));
  // Checkerboard [9, 6] of 180 mm: 20 mm squares, 8 x 5 inner corners.
  EXPECT_EQ(scene.markers[3].model->Keypoints().size(), 40u);
  EXPECT_DOUBLE_EQ(scene.background.reflectance, 0.3);
  ASSERT_TRUE(scene.background.cam_from_plane.has_value());
  EXPECT_NEAR(scene.background.cam_from_plane->translation.z(), 3.0, 1e-15);
}

TEST_F(SceneFileTest, DefaultsAndDistancePlane) {
  const Scene scene = LoadSceneFile(Write("min.yaml", R"(
camera: {preset: ts4mcl_180m_25mm}
markers:
  - {family: ring, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265, 0, 0], translation_m: [0, 0, 2]}}
background: {distance_m: 4}
)"),
                                    PresetsDir());
  EXPECT_EQ(scene.camera.width, 2048);
  EXPECT_DOUBLE_EQ(scene.camera.fx, 4545.45);
  EXPECT_DOUBLE_EQ(scene.camera.cx, 1023.5);
  const RenderOptions defaults;
  EXPECT_EQ(scene.render.samples_per_pixel, defaults.samples_per_pixel);
  EXPECT_EQ(scene.render.bit_depth, defaults.bit_depth);
  EXPECT_EQ(scene.seed, 0u);
  EXPECT_EQ(scene.markers[0].model->id(), 0);
  // The background plane faces the camera: its normal (plane z) points back along -z_cam,
  // and the camera axis hits it at depth 4 m.
  ASSERT_TRUE(scene.background.cam_from_plane.has_value());
  const Rigid3d& plane = *scene.background.cam_from_plane;
  EXPECT_TRUE((plane.RotationMatrix() * Eigen::Vector3d::UnitZ())
                  .isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_NEAR(plane.translation.z(), 4.0, 1e-15);
}

// Every bundled scene loads with the presets found next to it, and every keypoint of every
// marker projects inside the image (a scene whose markers leave the frame is a bad default).
// DESIGN §2: a scene pose is {rvec_rad | rvec_deg, translation_m}; degrees are the same
// rotation, and giving both is refused.
TEST_F(SceneFileTest, PoseInDegreesIsThePoseInRadians) {
  Rng rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d rvec_rad(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    const Eigen::Vector3d rvec_deg = rvec_rad * (180.0 / 3.14159265358979323846);
    auto scene_with = [&](const std::string& key, const Eigen::Vector3d& r) {
      char pose[200];
      std::snprintf(pose, sizeof(pose), "{%s: [%.17g, %.17g, %.17g], translation_m: [0, 0, 2]}", key.c_str(), r.x(),
                    r.y(), r.z());
      return LoadSceneFile(Write("p.yaml", "camera: {width: 64, height: 48, fx: 100, fy: 100, cx: 31.5, cy: 23.5}\n"
                                           "markers: [{family: ring, id: 0, size_mm: 90, cam_from_marker: " +
                                               std::string(pose) + "}]\n"),
                           PresetsDir());
    };
    const Rigid3d a = scene_with("rvec_rad", rvec_rad).markers[0].cam_from_marker;
    const Rigid3d b = scene_with("rvec_deg", rvec_deg).markers[0].cam_from_marker;
    EXPECT_LT((a.rotation.matrix() - b.rotation.matrix()).norm(), 1e-12);
  }
  ExpectError("camera: {width: 64, height: 48, fx: 100, fy: 100, cx: 31.5, cy: 23.5}\n"
              "markers: [{family: ring, id: 0, size_mm: 90, cam_from_marker: "
              "{rvec_rad: [3, 0, 0], rvec_deg: [180, 0, 0], translation_m: [0, 0, 2]}}]\n",
              "markers[0].cam_from_marker.rvec_deg");
}

TEST(SceneFiles, BundledScenesLoadAndTheirMarkersAreInView) {
  const std::string scenes_dir = testing::SourcePath("configs/scenes");
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(scenes_dir)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    ++count;
    const Scene scene = LoadSceneFile(entry.path().string(), "");
    ASSERT_FALSE(scene.markers.empty());
    for (const MarkerInstance& m : scene.markers) {
      const Eigen::Vector2d h = m.model->HalfExtent_m();
      std::vector<Eigen::Vector3d> points;
      for (const auto& k : m.model->Keypoints()) points.push_back(k.marker_m);
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0}) points.emplace_back(sx * h.x(), sy * h.y(), 0);
      }
      for (const Eigen::Vector3d& p : points) {
        const auto px = scene.camera.Project(m.cam_from_marker * p);
        ASSERT_TRUE(px.has_value()) << m.model->family();
        EXPECT_GT(px->x(), 0);
        EXPECT_GT(px->y(), 0);
        EXPECT_LT(px->x(), scene.camera.width - 1);
        EXPECT_LT(px->y(), scene.camera.height - 1);
      }
      // Facing the camera: the marker's +z points toward the camera centre.
      const Eigen::Vector3d normal_cam = m.cam_from_marker.RotationMatrix().col(2);
      EXPECT_LT(normal_cam.dot(m.cam_from_marker.translation), 0) << m.model->family();
    }
  }
  EXPECT_GE(count, 7);
}

TEST(SceneFiles, CameraPresetsMatchThePaper) {
  const CameraIntrinsics ts4 =
      LoadCameraFile(testing::SourcePath("configs/cameras/ts4mcl_180m_25mm.yaml"));
  EXPECT_EQ(ts4.width, 2048);
  EXPECT_EQ(ts4.height, 2048);
  // 25 mm lens over 5.5 um pixels.
  EXPECT_NEAR(ts4.fx, 25e-3 / 5.5e-6, 0.01);
  EXPECT_NEAR(ts4.fy, 25e-3 / 5.5e-6, 0.01);
  EXPECT_DOUBLE_EQ(ts4.cx, (2048 - 1) / 2.0);
  EXPECT_DOUBLE_EQ(ts4.cy, (2048 - 1) / 2.0);
  const CameraIntrinsics j1 =
      LoadCameraFile(testing::SourcePath("configs/cameras/jhsm130bs_1280x1024.yaml"));
  EXPECT_EQ(j1.width, 1280);
  EXPECT_EQ(j1.height, 1024);
  const CameraIntrinsics j2 =
      LoadCameraFile(testing::SourcePath("configs/cameras/jhsm130bs_640x480.yaml"));
  EXPECT_EQ(j2.width, 640);
  EXPECT_EQ(j2.height, 480);
  for (const CameraIntrinsics* c : {&j1, &j2}) {
    EXPECT_DOUBLE_EQ(c->cx, (c->width - 1) / 2.0);
    EXPECT_DOUBLE_EQ(c->cy, (c->height - 1) / 2.0);
  }
}

TEST(SceneFiles, PresetsFolderIsFoundBesideTheScenesFolder) {
  const std::string scene = testing::SourcePath("configs/scenes/default.yaml");
  EXPECT_TRUE(std::filesystem::equivalent(DefaultPresetsDir(scene, "/nonexistent"),
                                          testing::SourcePath("configs/cameras")));
  EXPECT_EQ(DefaultPresetsDir("/tmp/somewhere/x.yaml", "/fallback"), "/fallback");
  // A scene outside the repository with a preset still loads when run from the repo root.
  const std::string dir = testing::MakeTempDir("presets");
  std::ofstream(dir + "/s.yaml") << "camera: {preset: jhsm130bs_640x480}\nmarkers: []\n";
  const std::string cwd = std::filesystem::current_path().string();
  std::filesystem::current_path(testing::SourcePath(""));
  const Scene loaded = LoadSceneFile(dir + "/s.yaml", "");
  std::filesystem::current_path(cwd);
  EXPECT_EQ(loaded.camera.width, 640);
  std::filesystem::remove_all(dir);
}

// A camera preset by path as well as by name. A path (a '/' or a .yaml ending) is
// relative to the scene that names it, and brings the preset's optics and sensor as a name
// does; a bare name is still looked up in the presets folder.
TEST(SceneFiles, CameraPresetByPathIsRelativeToTheScene) {
  const std::string dir = testing::MakeTempDir("preset_path");
  std::filesystem::create_directories(dir + "/scenes");
  std::filesystem::create_directories(dir + "/my_cameras");
  // A copy of a preset under another name and folder, with its width changed so that the
  // test can tell which file was read.
  std::ifstream in(testing::SourcePath("configs/cameras/jhsm130bs_640x480.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("width: 640");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 10, "width: 600");
  std::ofstream(dir + "/my_cameras/cam.yaml") << text;
  const std::string body = "\nmarkers: []\nsensor: {}\n";
  std::ofstream(dir + "/scenes/relative.yaml") << "camera: {preset: ../my_cameras/cam.yaml}" << body;
  std::ofstream(dir + "/scenes/absolute.yaml") << "camera: {preset: " << dir << "/my_cameras/cam.yaml}" << body;
  std::ofstream(dir + "/scenes/by_name.yaml") << "camera: {preset: jhsm130bs_640x480}" << body;
  const std::string presets = testing::SourcePath("configs/cameras");
  const Scene by_name = LoadSceneFile(dir + "/scenes/by_name.yaml", presets);
  EXPECT_EQ(by_name.camera.width, 640);
  for (const char* name : {"relative.yaml", "absolute.yaml"}) {
    const Scene s = LoadSceneFile(dir + "/scenes/" + name, presets);
    EXPECT_EQ(s.camera.width, 600) << name;
    EXPECT_DOUBLE_EQ(s.camera.fx, by_name.camera.fx) << name;
    // `sensor: {}` is the preset's sensor, read from the same file as the intrinsics.
    ASSERT_TRUE(s.physics.sensor.has_value()) << name;
    EXPECT_EQ(s.physics.sensor->full_well_e, by_name.physics.sensor->full_well_e) << name;
  }
  std::ofstream(dir + "/scenes/missing.yaml") << "camera: {preset: ../my_cameras/nope.yaml}" << body;
  EXPECT_THAT(testing::ErrorOf([&] { LoadSceneFile(dir + "/scenes/missing.yaml", presets); }),
              HasSubstr("missing.yaml:camera.preset: unknown camera preset '../my_cameras/nope.yaml' (no " +
                        dir + "/scenes/../my_cameras/nope.yaml)"));
  EXPECT_EQ(ResolveCameraPreset("x", "/p", "/a/b.yaml"), "/p/x.yaml");
  EXPECT_EQ(ResolveCameraPreset("x.yaml", "/p", "/a/b.yaml"), "/a/x.yaml");
  EXPECT_EQ(ResolveCameraPreset("c/x", "/p", "<scene>"), "c/x");  // the working folder
  std::filesystem::remove_all(dir);
}

TEST_F(SceneFileTest, MissingFile) {
  const std::string path = dir_ + "/does_not_exist.yaml";
  try {
    LoadSceneFile(path, PresetsDir());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ":"));
    EXPECT_THAT(e.what(), HasSubstr("cannot open"));
  }
}

TEST_F(SceneFileTest, MalformedYaml) {
  const std::string path = Write("bad.yaml", "camera: {width: 640,\nmarkers: [\n");
  try {
    LoadSceneFile(path, PresetsDir());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ":"));
    EXPECT_THAT(e.what(), HasSubstr("malformed YAML"));
  }
}

// A scene with one line swapped out, to hit each check alone.
std::string Scene(const std::string& camera, const std::string& marker,
                  const std::string& extra = "") {
  return "camera: " + camera + "\nmarkers:\n  - " + marker + "\n" + extra;
}
constexpr char kCam[] = "{width: 640, height: 480, fx: 800, fy: 800}";
constexpr char kPose[] =
    "cam_from_marker: {rvec_rad: [3.14159265, 0, 0], translation_m: [0, 0, 2]}";
std::string Ring(const std::string& extra = "") {
  return std::string("{family: ring, size_mm: 90, ") + kPose + extra + "}";
}

TEST_F(SceneFileTest, UnknownKeysAreRejectedEverywhere) {
  ExpectError(Scene(kCam, Ring(), "lights: 3\n"), "lights", "unknown key");
  ExpectError(Scene(kCam, Ring(), "render: {spp: 4}\n"), "render.spp", "unknown key");
  ExpectError(Scene(kCam, Ring(", colour: red")), "markers[0].colour", "unknown key");
  ExpectError(Scene(kCam, Ring(", dictionary: DICT_4X4_50")), "markers[0].dictionary",
              "unknown key");
  ExpectError(Scene("{width: 640, height: 480, fx: 800, fy: 800, skew: 0}", Ring()), "camera.skew",
              "unknown key");
  ExpectError(Scene(kCam,
                    "{family: ring, size_mm: 90, cam_from_marker: {rvec_rad: [0, 0, 0], "
                    "translation_m: [0, 0, 2], t_m: 1}}"),
              "markers[0].cam_from_marker.t_m", "unknown key");
  ExpectError(Scene(kCam, Ring(), "background: {reflectance: 0.5, depth: 2}\n"), "background.depth",
              "unknown key");
  // The world sections (scene.h): gltf entries, the arm and its sub-sections.
  const std::string lab = testing::SourcePath("assets/lab/lab_scene.gltf");
  const std::string arm = testing::SourcePath("configs/arms/ur5e.yaml");
  ExpectError(Scene(kCam, Ring(), "gltf: [{file: " + lab + ", pose: 1}]\n"), "gltf[0].pose", "unknown key");
  ExpectError(Scene(kCam, Ring(), "gltf: [{file: " + lab + ", world_from_gltf: {rvec: [0, 0, 0]}}]\n"),
              "gltf[0].world_from_gltf.rvec", "unknown key");
  ExpectError(Scene(kCam, Ring(), "arm: {file: " + arm + ", speed: 1}\n"), "arm.speed", "unknown key");
  ExpectError(Scene(kCam, Ring(), "arm: {file: " + arm + ", marker: 0, repeatability: {sigma: 1}}\n"),
              "arm.repeatability.sigma", "unknown key");
  ExpectError(Scene(kCam, Ring(), "arm: {file: " + arm + ", links: {file: " + lab + ", pose: 0}}\n"),
              "arm.links.pose", "unknown key");
  ExpectError(Scene(kCam, Ring(), "arm: {file: absent_arm.yaml}\n"), "arm.file", "not found");
  ExpectError(Scene(kCam, Ring(), "world_from_cam: {translation_m: [0, 0, 1]}\narm: {file: " + arm +
                                      ", world_from_cam: {translation_m: [0, 0, 1]}}\n"),
              "arm.world_from_cam", "give it once");
}

TEST_F(SceneFileTest, BadCamera) {
  ExpectError(Scene("{width: 640, height: 480, fx: -800, fy: 800}", Ring()), "camera.fx", "> 0");
  ExpectError(Scene("{width: 640, height: 480, fx: 800, fy: 0}", Ring()), "camera.fy", "> 0");
  ExpectError(Scene("{width: 0, height: 480, fx: 800, fy: 800}", Ring()), "camera.width", ">= 1");
  ExpectError(Scene("{height: 480, fx: 800, fy: 800}", Ring()), "camera.width", "missing");
  ExpectError(Scene("{preset: no_such_camera}", Ring()), "camera.preset", "unknown camera preset");
  ExpectError(Scene("{width: 640, height: 480, fx: 800, fy: 800, distortion: [1, 2, 3]}", Ring()),
              "camera.distortion");
}

// Values that are finite but absurd rendered nothing or a null
// rotation with rc 0, and sizes beyond the limits ran for minutes or exhausted memory.
TEST_F(SceneFileTest, AbsurdValuesAndSizesBeyondTheLimitsAreRefused) {
  ExpectError(Scene(kCam, "{family: ring, size_mm: 90, cam_from_marker: {rvec_rad: [1e308, 0, 0], "
                          "translation_m: [0, 0, 2]}}"),
              "markers[0].cam_from_marker.rvec_rad", "within");
  ExpectError(Scene(kCam, "{family: ring, size_mm: 90, cam_from_marker: {rvec_rad: [3, 0, 0], "
                          "translation_m: [0, 0, 1e300]}}"),
              "markers[0].cam_from_marker.translation_m", "within");
  ExpectError(Scene("{width: 640, height: 480, fx: 800, fy: 800, cx: 1e308}", Ring()), "camera.cx", "within");
  ExpectError(Scene("{width: 640, height: 480, fx: 800, fy: 800, distortion: [1e308, 0, 0, 0]}", Ring()),
              "camera.distortion", "within");
  ExpectError(Scene("{width: 30000, height: 30000, fx: 800, fy: 800}", Ring()), "camera",
              "above render.max_pixels");
  // The limits are the scene's to raise.
  const std::string big = Write("big.yaml", Scene("{width: 30000, height: 30000, fx: 800, fy: 800}", Ring(),
                                                  "render: {max_pixels: 1000000000}\n"));
  EXPECT_EQ(LoadSceneFile(big, PresetsDir()).camera.width, 30000);
  std::string many = "camera: " + std::string(kCam) + "\nrender: {max_markers: 3}\nmarkers:\n";
  for (int i = 0; i < 4; ++i) many += "  - " + Ring() + "\n";
  ExpectError(many, "markers", "above render.max_markers");
}

TEST_F(SceneFileTest, BadMarkers) {
  ExpectError(Scene(kCam, std::string("{family: hexagon, size_mm: 90, ") + kPose + "}"),
              "markers[0].family", "unknown marker family");
  const std::string ring_ids = std::to_string(RingCodeBookT().size());  // one past the last
  ExpectError(Scene(kCam, Ring(", id: " + ring_ids)), "markers[0].id", "out of range");
  ExpectError(Scene(kCam, Ring(", id: -1")), "markers[0].id", ">= 0");
  ExpectError(Scene(kCam, std::string("{family: apriltag, id: 587, size_mm: 90, ") + kPose + "}"),
              "markers[0].id", "out of range for tag36h11");
  ExpectError(
      Scene(kCam, std::string("{family: apriltag, tag_family: tag16h5, id: 30, size_mm: 90, ") +
                      kPose + "}"),
      "markers[0].id", "out of range for tag16h5");
  ExpectError(Scene(kCam, std::string("{family: apriltag, tag_family: tag99h1, size_mm: 90, ") +
                              kPose + "}"),
              "markers[0].tag_family", "unknown AprilTag family");
  ExpectError(Scene(kCam, std::string("{family: aruco, id: 50, size_mm: 90, ") + kPose + "}"),
              "markers[0].id", "out of range for DICT_4X4_50");
  ExpectError(Scene(kCam, std::string("{family: aruco, dictionary: DICT_9X9_5, size_mm: 90, ") +
                              kPose + "}"),
              "markers[0].dictionary", "unknown ArUco dictionary");
  ExpectError(Scene(kCam, std::string("{family: checkerboard, id: 1, size_mm: 90, ") + kPose + "}"),
              "markers[0].id");
  ExpectError(Scene(kCam, std::string("{family: checkerboard, squares: [1, 6], size_mm: 90, ") +
                              kPose + "}"),
              "markers[0].squares");
  ExpectError(Scene(kCam, std::string("{family: checkerboard, squares: [7.5, 6], size_mm: 90, ") +
                              kPose + "}"),
              "markers[0].squares");
  ExpectError(Scene(kCam, std::string("{family: ring, size_mm: 0, ") + kPose + "}"),
              "markers[0].size_mm", "> 0");
  ExpectError(Scene(kCam, std::string("{family: ring, size_mm: -90, ") + kPose + "}"),
              "markers[0].size_mm", "> 0");
  ExpectError(Scene(kCam, "{family: ring, size_mm: 90}"), "markers[0].cam_from_marker", "missing");
  ExpectError(Scene(kCam,
                    "{family: ring, size_mm: 90, cam_from_marker: {rvec_rad: [0, 0], "
                    "translation_m: [0, 0, 2]}}"),
              "markers[0].cam_from_marker.rvec_rad", "expected 3 numbers");
  ExpectError(Scene(kCam,
                    "{family: ring, size_mm: 90, cam_from_marker: {rvec_rad: [0, 0, 0], "
                    "translation_m: [0, 0, -2]}}"),
              "markers[0].cam_from_marker.translation_m", "in front of the camera");
  ExpectError("camera: " + std::string(kCam) + "\n", "markers", "missing");
}

TEST_F(SceneFileTest, BadRenderAndBackground) {
  ExpectError(Scene(kCam, Ring(), "render: {samples_per_pixel: 8}\n"), "render.samples_per_pixel",
              "perfect square");
  ExpectError(Scene(kCam, Ring(), "render: {samples_per_pixel: 0}\n"), "render.samples_per_pixel");
  ExpectError(Scene(kCam, Ring(), "render: {bit_depth: 12}\n"), "render.bit_depth", "8 or 16");
  ExpectError(Scene(kCam, Ring(), "render: {paper_reflectance: 1.5}\n"),
              "render.paper_reflectance");
  ExpectError(Scene(kCam, Ring(), "render: {paper_reflectance: 0.5, ink_reflectance: 0.6}\n"),
              "render.ink_reflectance", "paper_reflectance");
  ExpectError(Scene(kCam, Ring(), "render: {threads: -1}\n"), "render.threads");
  ExpectError(Scene(kCam, Ring(), "background: {reflectance: -0.1}\n"), "background.reflectance");
  ExpectError(Scene(kCam, Ring(), "background: {distance_m: 0}\n"), "background.distance_m");
  ExpectError(Scene(kCam, Ring(),
                    "background: {distance_m: 3, cam_from_plane: {rvec_rad: [0, 0, 0], "
                    "translation_m: [0, 0, 3]}}\n"),
              "background.distance_m", "not both");
  ExpectError(Scene(kCam, Ring(), "seed: -4\n"), "seed");
  ExpectError(Scene(kCam, Ring(), "seed: abc\n"), "seed");
}

}  // namespace
}  // namespace ringsim
