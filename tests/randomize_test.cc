// Randomised scenes (scene/randomize.h): every draw within its range and recorded, markers
// never overlapping, the visible fraction met, the masks agreeing with the projected sheets,
// and the same bytes for the same seed whatever the thread count, frame by frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/config.h"
#include "core/json_io.h"
#include "core/rng.h"
#include "render/frame_job.h"
#include "render/image_io.h"
#include "scene/randomize.h"
#include "scene/scene.h"
#include "tests/test_util.h"
#include "validate/experiment.h"
#include "validate/frame_label.h"

namespace ringsim {
namespace {

namespace fs = std::filesystem;
using testing::MakeTempDir;
using testing::RunRingsim;

constexpr double kPi = 3.14159265358979323846;

const char* kSceneYaml =
    "camera: {width: 320, height: 240, fx: 400, fy: 400, cx: 159.5, cy: 119.5}\n"
    "render: {samples_per_pixel: 1}\n"
    "markers:\n"
    "  - {family: ring, id: 2, size_mm: 90}\n"
    "  - {family: aruco, id: 3, size_mm: 60}\n"
    "  - {family: apriltag, id: 4, size_mm: 60}\n"
    "  - {family: checkerboard, size_mm: 90}\n"
    "light: {illuminance_lux: 800}\n"
    "exposure_us: 1000\n"
    "seed: 5\n"
    "randomize:\n"
    "  markers_per_frame: [2, 4]\n"
    "  pose: {distance_m: [0.7, 2.0], position_in_view: 0.7, tilt_deg: [0, 50], roll_deg: [-30, 30],\n"
    "         min_visible_fraction: 0.95, min_gap_px: 2}\n"
    "  light: {illuminance_lux: {log_uniform: [200, 4000]}, ambient_fraction: [0.1, 0.4], direction_deg: [0, 45]}\n"
    "  exposure_us: {log_uniform: [300, 3000]}\n"
    "  motion: {speed_m_per_s: [0, 0.2], angular_speed_deg_per_s: [0, 5]}\n";

std::string WriteScene(const std::string& dir, const std::string& yaml = kSceneYaml) {
  const std::string path = dir + "/scene.yaml";
  std::ofstream(path) << yaml;
  return path;
}

// Pixel centres inside the convex quadrilateral of the projected sheet corners (no
// distortion in these scenes, so the sheet projects to exactly that quadrilateral).
std::vector<uint8_t> SheetPixels(const CameraIntrinsics& camera, const MarkerInstance& m) {
  const Eigen::Vector2d h = m.model->HalfExtent_m();
  std::vector<Eigen::Vector2d> q;
  for (const auto& s : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)}) {
    q.push_back(*camera.Project(m.cam_from_marker * Eigen::Vector3d(s.x() * h.x(), s.y() * h.y(), 0)));
  }
  std::vector<uint8_t> mask(static_cast<size_t>(camera.width) * camera.height, 0);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      int sign = 0;
      bool inside = true;
      for (int i = 0; i < 4 && inside; ++i) {
        const Eigen::Vector2d e = q[(i + 1) % 4] - q[i], d = Eigen::Vector2d(x, y) - q[i];
        const int s = e.x() * d.y() - e.y() * d.x() > 0 ? 1 : -1;
        inside = sign == 0 || s == sign;
        sign = s;
      }
      if (inside) mask[static_cast<size_t>(y) * camera.width + x] = 1;
    }
  }
  return mask;
}

TEST(Randomize, DrawsStayInTheirRangesAreRecordedAndNeverOverlap) {
  const std::string dir = MakeTempDir("randomize_draws");
  const Scene base = LoadSceneFile(WriteScene(dir), "");
  ASSERT_TRUE(base.randomize);
  const CameraIntrinsics& camera = base.camera;
  std::set<double> distances;
  for (uint64_t seed = 0; seed < 150; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    RandomDraws draws;
    const Scene scene = DrawRandomScene(base, seed, &draws);
    // Same seed, same draws.
    RandomDraws again;
    DrawRandomScene(base, seed, &again);
    EXPECT_EQ(RandomDrawsToJson(draws), RandomDrawsToJson(again));
    ASSERT_GE(scene.markers.size(), 2u);
    ASSERT_LE(scene.markers.size(), 4u);
    ASSERT_EQ(draws.markers.size(), scene.markers.size());
    ASSERT_TRUE(draws.illuminance_lux && draws.exposure_us && draws.velocity_m_per_s);
    EXPECT_GE(*draws.illuminance_lux, 200);
    EXPECT_LE(*draws.illuminance_lux, 4000);
    EXPECT_GE(*draws.exposure_us, 300);
    EXPECT_LE(*draws.exposure_us, 3000);
    EXPECT_EQ(*scene.physics.exposure_us, *draws.exposure_us);
    EXPECT_LE(draws.velocity_m_per_s->norm(), 0.2 + 1e-12);
    // The light: E a from all directions plus a point light giving E (1 - a) 10 m away.
    const LightSettings& light = *scene.physics.light;
    EXPECT_NEAR(light.illuminance_lux, *draws.illuminance_lux * *draws.ambient_fraction, 1e-9);
    ASSERT_EQ(light.point_lights.size(), 1u);
    const Eigen::Vector3d centre(0, 0, 0.5 * (0.7 + 2.0));
    const double d = (light.point_lights[0].position_m - centre).norm();
    EXPECT_NEAR(light.point_lights[0].intensity_cd / (d * d), *draws.illuminance_lux * (1 - *draws.ambient_fraction), 1e-6);
    const double angle = std::acos(-(light.point_lights[0].position_m - centre).normalized().z()) * 180 / kPi;
    EXPECT_NEAR(angle, *draws.light_direction_deg, 1e-6);
    EXPECT_LE(angle, 45 + 1e-9);

    std::vector<uint8_t> covered(static_cast<size_t>(camera.width) * camera.height, 0);
    int previous = -1;
    for (size_t m = 0; m < scene.markers.size(); ++m) {
      const MarkerInstance& marker = scene.markers[m];
      const RandomMarkerDraw& draw = draws.markers[m];
      EXPECT_GT(draw.scene_marker, previous);  // distinct, in scene order
      previous = draw.scene_marker;
      EXPECT_EQ(marker.model->family(), base.markers[static_cast<size_t>(draw.scene_marker)].model->family());
      const Eigen::Vector3d t = marker.cam_from_marker.translation;
      EXPECT_NEAR(t.norm(), draw.distance_m, 1e-9);
      EXPECT_GE(t.norm(), 0.7);
      EXPECT_LE(t.norm(), 2.0);
      distances.insert(t.norm());
      // Tilt: the normal against the line to the camera, measured here from the pose.
      const Eigen::Vector3d normal = marker.cam_from_marker.RotationMatrix().col(2);
      const double tilt = std::acos(std::clamp(normal.dot(-t.normalized()), -1.0, 1.0)) * 180 / kPi;
      EXPECT_NEAR(tilt, draw.tilt_deg, 1e-6);
      EXPECT_LE(tilt, 50 + 1e-9);
      // The origin where the draw put it, in the central 70 % of the image.
      const Eigen::Vector2d origin = *camera.Project(t);
      EXPECT_LT((origin - draw.centre_px).norm(), 1e-6);
      EXPECT_GE(origin.x(), -0.5 + 0.15 * 320 - 1e-9);
      EXPECT_LE(origin.x(), 319.5 - 0.15 * 320 + 1e-9);
      EXPECT_GE(origin.y(), -0.5 + 0.15 * 240 - 1e-9);
      EXPECT_LE(origin.y(), 239.5 - 0.15 * 240 + 1e-9);
      // In view: a 40 x 40 grid of sheet points (not the drawer's 16 x 16) lies in the image
      // as much as asked, within the two grids' difference.
      const Eigen::Vector2d h = marker.model->HalfExtent_m();
      int inside = 0;
      for (int j = 0; j < 40; ++j) {
        for (int i = 0; i < 40; ++i) {
          const auto px = camera.Project(marker.cam_from_marker *
                                         Eigen::Vector3d(h.x() * ((i + 0.5) / 20 - 1), h.y() * ((j + 0.5) / 20 - 1), 0));
          inside += px && px->x() >= -0.5 && px->y() >= -0.5 && px->x() < 319.5 && px->y() < 239.5;
        }
      }
      EXPECT_GE(inside / 1600.0, 0.95 - /*grid_tol=*/0.05);
      // No two projected sheets share a pixel.
      const std::vector<uint8_t> pixels = SheetPixels(camera, marker);
      int shared = 0;
      for (size_t i = 0; i < pixels.size(); ++i) {
        shared += pixels[i] && covered[i];
        covered[i] |= pixels[i];
      }
      EXPECT_EQ(shared, 0);
    }
  }
  EXPECT_GT(distances.size(), 300u);  // every pose a new draw
}

// motion.instant_spacing_px: a frame's time_samples is its sheets' image travel over the
// shutter in steps of the spacing (clamped to [1, the scene's 16]), the travel agrees with a
// denser outline of the shutter's open and close poses (PoseAtTime, whose twist
// OpticsMotion.PoseAtTimeIsTheConstantTwist checks) projected here, and the choice draws no
// random number: every other draw is the one of the scene without the key.
TEST(Randomize, TimeSamplesFollowTheSheetsTravelOverTheShutter) {
  const std::string dir = MakeTempDir("randomize_instants");
  std::string fast = kSceneYaml;
  const std::string motion = "  motion: {speed_m_per_s: [0, 0.2], angular_speed_deg_per_s: [0, 5]}\n";
  ASSERT_NE(fast.find(motion), std::string::npos);
  fast.replace(fast.find(motion), motion.size(),
               "  motion: {speed_m_per_s: [0, 8], angular_speed_deg_per_s: [0, 60]}\n");
  std::string spaced = fast;
  spaced.replace(spaced.find("[0, 60]}"), 8, "[0, 60], instant_spacing_px: 0.5}");
  const Scene plain = LoadSceneFile(WriteScene(dir, fast), "");
  const Scene base = LoadSceneFile(WriteScene(dir, spaced), "");
  ASSERT_TRUE(base.randomize && base.randomize->instant_spacing_px);
  std::set<int> chosen;
  for (uint64_t seed = 0; seed < 60; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    RandomDraws draws, plain_draws;
    const Scene scene = DrawRandomScene(base, seed, &draws);
    const Scene plain_scene = DrawRandomScene(plain, seed, &plain_draws);
    nlohmann::json spaced_json = RandomDrawsToJson(draws);
    ASSERT_TRUE(spaced_json.contains("time_samples"));
    spaced_json.erase("time_samples");
    spaced_json.erase("motion_travel_px");
    EXPECT_EQ(spaced_json, RandomDrawsToJson(plain_draws));
    EXPECT_EQ(plain_scene.physics.motion->time_samples, 16);
    // The farthest image travel of 128 outline points per sheet between open and close.
    const double half_s = 0.5e-6 * scene.physics.shutter_us();
    double travel_px = 0;
    for (const MarkerInstance& marker : scene.markers) {
      const Rigid3d open = PoseAtTime(marker.cam_from_marker, *scene.physics.motion, -half_s);
      const Rigid3d close = PoseAtTime(marker.cam_from_marker, *scene.physics.motion, half_s);
      const Eigen::Vector2d h = marker.model->HalfExtent_m();
      for (int i = 0; i < 128; ++i) {
        const double s = 2.0 * (i % 32) / 32 - 1;
        const int side = i / 32;
        const Eigen::Vector2d q = side == 0 ? Eigen::Vector2d(s, -1) : side == 1 ? Eigen::Vector2d(1, s)
                                : side == 2 ? Eigen::Vector2d(-s, 1) : Eigen::Vector2d(-1, -s);
        const Eigen::Vector3d p(q.x() * h.x(), q.y() * h.y(), 0);
        travel_px = std::max(travel_px, (*base.camera.Project(close * p) - *base.camera.Project(open * p)).norm());
      }
    }
    ASSERT_TRUE(draws.motion_travel_px && draws.time_samples);
    EXPECT_NEAR(*draws.motion_travel_px, travel_px, /*twist_tol=*/1e-6 * (1 + travel_px));
    const int expected = std::clamp(static_cast<int>(std::ceil(*draws.motion_travel_px / 0.5)), 1, 16);
    EXPECT_EQ(*draws.time_samples, expected);
    EXPECT_EQ(scene.physics.motion->time_samples, expected);
    chosen.insert(expected);
  }
  // The speeds span frames of one instant, of several, and clamped at 16.
  EXPECT_TRUE(chosen.count(1) && chosen.count(16) && chosen.size() >= 4)
      << *chosen.begin() << ".." << *chosen.rbegin() << ", " << chosen.size() << " values";
  const std::string bad = WriteScene(dir, "camera: {width: 320, height: 240, fx: 400, fy: 400, cx: 159.5, cy: 119.5}\n"
                                          "markers: [{family: ring, id: 0, size_mm: 90}]\n"
                                          "randomize: {motion: {instant_spacing_px: 0}}\n");
  const std::string error = testing::ErrorOf([&] { LoadSceneFile(bad, ""); });
  EXPECT_NE(error.find("randomize.motion.instant_spacing_px"), std::string::npos) << error;
}

TEST(Randomize, BadSectionsNameTheirKey) {
  const std::string dir = MakeTempDir("randomize_bad");
  const std::string head =
      "camera: {width: 320, height: 240, fx: 400, fy: 400, cx: 159.5, cy: 119.5}\n"
      "markers: [{family: ring, id: 0, size_mm: 90}]\nrandomize:\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"  pose: {tilt_deg: [0, 95]}\n", "tilt_deg"},
      {"  pose: {distance_m: [3, 1]}\n", "distance_m"},
      {"  pose: {wobble: 1}\n", "wobble"},
      {"  exposure_us: {log_uniform: [0, 10]}\n", "log_uniform"},
      {"  markers_per_frame: [1.5, 2]\n", "markers_per_frame"},
      {"  defocus: {f_number: [2, 4]}\n", "defocus"},  // no optics section
      {"  camera_presets: [no_such_camera]\n", "camera_presets"},
  };
  for (const auto& [text, key] : cases) {
    const std::string path = WriteScene(dir, head + text);
    const std::string error = testing::ErrorOf([&] { LoadSceneFile(path, ""); });
    EXPECT_NE(error.find("randomize"), std::string::npos) << text << error;
    EXPECT_NE(error.find(key), std::string::npos) << text << error;
  }
  // A marker that cannot fit: the frame's error names randomize.pose.
  const Scene impossible = LoadSceneFile(
      WriteScene(dir, head + "  pose: {distance_m: 0.05, min_visible_fraction: 1, max_attempts: 20}\n"), "");
  const std::string error = testing::ErrorOf([&] { DrawRandomScene(impossible, 1, nullptr); });
  EXPECT_NE(error.find("randomize.pose"), std::string::npos) << error;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RandomizeCli, EachFrameANewSceneSameBytesAtOneAndTwoThreadsMasksMatchTheSheets) {
  const std::string dir = MakeTempDir("randomize_cli");
  const std::string scene_path = WriteScene(dir);
  constexpr int kFrames = 4;
  for (const std::string threads : {"1", "2"}) {
    const auto r = RunRingsim("render --scene " + scene_path + " --out " + dir + "/t" + threads + " --frames " +
                              std::to_string(kFrames) + " --exr --threads " + threads);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  std::set<std::string> poses;
  for (int i = 0; i < kFrames; ++i) {
    for (const std::string ext : {".png", ".json", ".exr"}) {
      const std::string name = FrameStem(i) + ext;
      EXPECT_EQ(ReadBytes(dir + "/t1/" + name), ReadBytes(dir + "/t2/" + name)) << name;
    }
    const nlohmann::json label = LoadJsonFile(dir + "/t1/" + FrameStem(i) + ".json");
    ASSERT_TRUE(label.contains("randomize"));
    const nlohmann::json& draws = label.at("randomize");
    ASSERT_EQ(draws.at("markers").size(), label.at("markers").size());
    for (size_t m = 0; m < label.at("markers").size(); ++m) {
      const auto t = label.at("markers")[m].at("cam_from_marker").at("translation_m");
      poses.insert(t.dump());
      const double distance = std::hypot(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
      EXPECT_NEAR(distance, draws.at("markers")[m].at("distance_m").get<double>(), 1e-9);
    }
    EXPECT_NEAR(label.at("exposure_us").get<double>(), draws.at("exposure_us").get<double>(), 1e-9);
    // The frame alone, from its label's seed and the scene file: the same bytes.
    const Scene base = LoadSceneFile(scene_path, "");
    RandomDraws redrawn;
    const uint64_t seed = label.at("seed").get<uint64_t>();
    FrameJobOptions options;
    options.write_exr = true;
    FrameInMemory frame = RenderFrameToMemory(DrawRandomScene(base, seed, &redrawn), i, seed, options);
    frame.truth.randomize = RandomDrawsToJson(redrawn);
    const std::string alone = dir + "/alone" + std::to_string(i);
    fs::create_directories(alone);
    WriteFrameFiles(frame, alone, options);
    EXPECT_EQ(ReadBytes(alone + "/" + FrameStem(i) + ".png"), ReadBytes(dir + "/t1/" + FrameStem(i) + ".png"));
    // Unoccluded markers (no overlap by construction): the EXR's mask is the projected sheet.
    const ImageF index = ReadExrChannel(dir + "/t1/" + FrameStem(i) + ".exr", "marker_index");
    for (size_t m = 0; m < frame.truth.markers.size(); ++m) {
      MarkerInstance instance;
      instance.model = base.markers[static_cast<size_t>(redrawn.markers[m].scene_marker)].model;
      instance.cam_from_marker = frame.truth.markers[m].cam_from_marker.ToRigid();
      const std::vector<uint8_t> sheet = SheetPixels(base.camera, instance);
      int both = 0, either = 0;
      for (int y = 0; y < index.height(); ++y) {
        for (int x = 0; x < index.width(); ++x) {
          const bool a = sheet[static_cast<size_t>(y) * index.width() + x] != 0;
          const bool b = index(x, y) == static_cast<float>(m);
          both += a && b;
          either += a || b;
        }
      }
      EXPECT_GE(static_cast<double>(both) / either, 0.99) << "frame " << i << " marker " << m;
    }
  }
  EXPECT_GE(poses.size(), static_cast<size_t>(2 * kFrames));  // no pose repeats
}

// frames.csv of a randomised sweep: each row's width_px, height_px and exposure_us are its
// frame's drawn camera preset and exposure (the label's), not the experiment's base scene.
TEST(RandomizeExperiment, FrameRowsCarryEachFramesDrawnCameraAndExposure) {
  const std::string dir = MakeTempDir("randomize_exp_rows");
  for (const auto& [name, w, h] : {std::tuple<const char*, int, int>{"small", 160, 120}, {"wide", 240, 120}}) {
    std::ofstream(dir + "/" + name + ".yaml")
        << "camera: {width: " << w << ", height: " << h << ", fx: 300, fy: 300, cx: " << (w - 1) / 2.0
        << ", cy: " << (h - 1) / 2.0 << "}\n";
  }
  std::ofstream(dir + "/scene.yaml") << "camera: {width: 320, height: 240, fx: 400, fy: 400, cx: 159.5, cy: 119.5}\n"
                                        "render: {samples_per_pixel: 1}\n"
                                        "markers: [{family: ring, id: 0, size_mm: 90}]\n"
                                        "light: {illuminance_lux: 800}\nexposure_us: 1000\nrandomize: {}\n";
  std::ofstream(dir + "/exp.yaml") << "name: t\nscene: scene.yaml\nmarkers: [{family: ring, id: 0, size_mm: 90}]\n"
                                      "detectors: [ring]\nframes_per_point: 8\nseed: 3\nsave_images: true\n"
                                      "randomize: {pose: {distance_m: [0.6, 1.2]}, exposure_us: [500, 3000],\n"
                                      "            camera_presets: [small.yaml, wide.yaml]}\n";
  const auto r = RunRingsim("sweep --config " + dir + "/exp.yaml --out " + dir + "/out --threads 2 --progress none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream csv(dir + "/out/frames.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> columns;
  std::stringstream header(line);
  for (std::string c; std::getline(header, c, ',');) columns.push_back(c);
  auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  std::set<int> widths;
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
    const int frame = std::stoi(cells.at(column("frame")));
    const nlohmann::json label = LoadJsonFile(dir + "/out/images/" + FrameStem(frame) + ".json");
    EXPECT_EQ(std::stoi(cells.at(column("width_px"))), label.at("camera").at("width").get<int>()) << "frame " << frame;
    EXPECT_EQ(std::stoi(cells.at(column("height_px"))), label.at("camera").at("height").get<int>()) << "frame " << frame;
    EXPECT_NEAR(std::stod(cells.at(column("exposure_us"))), label.at("randomize").at("exposure_us").get<double>(),
                /*csv_digits=*/1e-9 * label.at("randomize").at("exposure_us").get<double>())
        << "frame " << frame;
    widths.insert(std::stoi(cells.at(column("width_px"))));
    ++rows;
  }
  EXPECT_EQ(rows, 8);
  EXPECT_EQ(widths, (std::set<int>{160, 240}));
}

TEST(RandomizeExperiment, RefusesPoseAxesAndLoadsTheShippedDataset) {
  const std::string dir = MakeTempDir("randomize_exp");
  const std::string scene = WriteScene(dir);
  std::ofstream(dir + "/exp.yaml") << "name: t\nscene: scene.yaml\nmarkers: [{family: ring, id: 0, size_mm: 90}]\n"
                                      "detectors: [ring]\nsweep: {distance_m: [1, 2]}\n"
                                      "randomize: {pose: {distance_m: [1, 2]}}\n";
  const std::string error = testing::ErrorOf([&] { LoadExperiment(dir + "/exp.yaml"); });
  EXPECT_NE(error.find("randomize"), std::string::npos) << error;
  EXPECT_NE(error.find("distance_m"), std::string::npos) << error;
  const Experiment shipped = LoadExperiment(testing::SourcePath("configs/experiments/dataset_random.yaml"));
  EXPECT_TRUE(shipped.base_scene.randomize);
  EXPECT_TRUE(shipped.save_images && shipped.save_exr);
  EXPECT_EQ(shipped.NumFrames(), 1000);
}

}  // namespace
}  // namespace ringsim
