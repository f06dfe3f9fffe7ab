// The in-memory frame path (render/frame_job.h RenderFrameToMemory) against the file path
// (RenderFrameToFiles, what `ringsim render` writes): same pixels, same label, and a sweep
// that keeps no images writes no image files yet scores frames exactly as one that does.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

#include "core/file_io.h"
#include "core/json_io.h"
#include "render/frame_job.h"
#include "scene/scene.h"
#include "tests/test_util.h"
#include "validate/image_read.h"
#include "validate/pipeline.h"

namespace ringsim {
namespace {

std::string WriteScene(const std::string& dir, const std::string& extra) {
  const std::string path = dir + "/scene.yaml";
  std::ofstream(path)
      << "camera: {width: 120, height: 96, fx: 3000, fy: 3000, cx: 59.5, cy: 47.5,"
         " distortion: [-0.1, 0.02, 0, 0, 0]}\n"
         "render: {samples_per_pixel: 4}\n"
         "markers:\n"
         "  - {family: ring, id: 0, size_mm: 90,\n"
         "     cam_from_marker: {rvec_rad: [3.0, 0.2, 0.1], translation_m: [0.01, -0.02, 2]}}\n"
         "  - {family: apriltag, id: 3, size_mm: 40,\n"
         "     cam_from_marker: {rvec_rad: [3.14159, 0, 0], translation_m: [-0.06, 0.04, 2.1]}}\n"
         "seed: 5\n"
      << extra;
  return path;
}

// Renders the scene both ways and compares every pixel and the whole label.
void ExpectSameBothWays(const std::string& extra, int expected_cv_type) {
  const std::string dir = testing::MakeTempDir("frame_memory");
  const Scene scene = LoadSceneFile(WriteScene(dir, extra), testing::SourcePath("configs/cameras"));
  FrameJobOptions options;
  options.threads = 1;
  const uint64_t seed = 0x5eed1234ull;
  const FrameJobResult files = RenderFrameToFiles(scene, dir, 7, seed, options);
  const FrameInMemory memory = RenderFrameToMemory(scene, 7, seed, options);
  EXPECT_EQ(memory.stem, "000007");

  const cv::Mat png = cv::imread(files.image_path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), expected_cv_type);
  ASSERT_EQ(png.cols, 120);
  ASSERT_EQ(png.rows, 96);
  const bool sixteen = expected_cv_type == CV_16UC1;
  ASSERT_EQ(memory.sixteen_bit(), sixteen);
  int differing = 0, non_constant = 0;
  for (int y = 0; y < png.rows; ++y) {
    for (int x = 0; x < png.cols; ++x) {
      const int file_value = sixteen ? png.at<uint16_t>(y, x) : png.at<uint8_t>(y, x);
      const int memory_value = sixteen ? memory.camera.grey16(x, y) : memory.camera.grey8(x, y);
      differing += file_value != memory_value;
      non_constant += file_value != (sixteen ? png.at<uint16_t>(0, 0) : png.at<uint8_t>(0, 0));
    }
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(non_constant, 100) << "the frame shows no marker: the comparison would be vacuous";

  // The 8-bit view the detectors get equals what the validator reads back from the PNG.
  const ImageU8 grey = GreyU8(memory);
  const ImageU8 read_back = ReadGreyImageFile(files.image_path);
  ASSERT_EQ(grey.width(), read_back.width());
  int grey_differing = 0;
  for (size_t i = 0; i < grey.size(); ++i) grey_differing += grey.data()[i] != read_back.data()[i];
  EXPECT_EQ(grey_differing, 0);

  // The label: the file's JSON parses to exactly the in-memory object (doubles included).
  const nlohmann::json file_label = LoadJsonFile(files.label_path);
  const nlohmann::json memory_label = FrameTruthToJson(memory.truth);
  EXPECT_EQ(file_label, memory_label) << file_label.dump(1) << "\n" << memory_label.dump(1);
  EXPECT_EQ(memory.truth.image, "000007.png");
}

TEST(FrameMemory, IdealEightBitFrameEqualsItsFiles) { ExpectSameBothWays("", CV_8UC1); }

TEST(FrameMemory, SensorSixteenBitFrameEqualsItsFiles) {
  // Shot, read and fixed-pattern noise all seeded from the frame seed: the two renders must
  // draw the same noise.
  ExpectSameBothWays("exposure_us: 2000\n"
                     "light: {illuminance_lux: 1500}\n"
                     "optics: {f_number: 4, psf: diffraction, vignetting: none, defocus: false}\n"
                     "sensor: {read_noise_e: 5, bit_depth: 12, output_bit_depth: 16}\n",
                     CV_16UC1);
}

// A sweep without save_images leaves no image, label or scratch file behind, and gives the same
// rows as one that saves its images; validating the saved dataset gives them again.
TEST(FrameMemory, SweepWritesImagesOnlyWhenAsked) {
  const std::string dir = testing::MakeTempDir("frame_memory_sweep");
  auto write = [&](const std::string& name, bool save) {
    const std::string path = dir + "/" + name + ".yaml";
    std::ofstream(path) << "name: " << name << "\nscene: "
                        << testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml")
                        << "\nmarkers: [{family: ring, id: 0, size_mm: 90}, {family: apriltag, id: 0, size_mm: 90}]\n"
                           "detectors: [ring, apriltag]\nsweep: {distance_m: [1.5], yaw_deg: [20]}\n"
                           "seed: 3\nsave_images: "
                        << (save ? "true" : "false") << "\n";
    return LoadExperiment(path);
  };
  PipelineOptions options;
  options.threads = 2;
  options.progress = ProgressMode::kNone;
  options.write_report = false;
  const std::string plain = dir + "/plain", saved = dir + "/saved", validated = dir + "/validated";
  RunExperiment(write("plain", false), plain, options);
  RunExperiment(write("saved", true), saved, options);

  std::set<std::string> plain_files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(plain)) {
    plain_files.insert(entry.path().filename().string());
  }
  EXPECT_EQ(plain_files, (std::set<std::string>{"frames.csv", "sweep.json", "summary.json"}));
  EXPECT_EQ(testing::CountFiles(saved + "/images"), 4);  // 2 frames x (PNG + label)

  RunDatasetValidation(saved + "/images", {DatasetDetector("ring"), DatasetDetector("apriltag")}, validated, options);
  // (Validation runs every detector on every frame: its rows for absent families are left out.)
  auto rows_of = [](const std::string& d) {
    std::vector<FrameRow> rows = ReadFramesCsv(FramesCsvPath(d));
    SortRows(&rows);
    std::vector<std::string> lines;
    for (FrameRow r : rows) {
      if (r.marker < 0) continue;
      r.time_ms = 0;
      r.frame_rows = 0;  // the record's size counts the rows left out above
      lines.push_back(FormatRowLine(r));
    }
    return lines;
  };
  const auto a = rows_of(plain), b = rows_of(saved), c = rows_of(validated);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  EXPECT_NE(a[0].find(",1,0,1,"), std::string::npos) << "ring not detected: " << a[0];
}

// A sweep that moves the marker with the arm along a trajectory: the saved label carries the
// arm section and the commanded pose, and the rows score the estimate against that pose.
TEST(FrameMemory, ArmSweepRecordsCommandedPoses) {
  const std::string dir = testing::MakeTempDir("frame_memory_arm");
  const std::string path = dir + "/arm.yaml";
  std::ofstream(path) << "name: arm\nscene: " << testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml")
                      << "\nmarkers: [{family: ring, id: 0, size_mm: 90}]\ndetectors: [ring]\ntrajectory: "
                      << testing::SourcePath("configs/trajectories/paper_z.yaml") << "\narm: {file: "
                      << testing::SourcePath("configs/arms/ur5e.yaml")
                      << "}\nframes_per_point: 1\nsave_images: true\nseed: 3\n";
  PipelineOptions options;
  options.threads = 2;
  options.progress = ProgressMode::kNone;
  options.write_report = false;
  options.shard = Shard{0, 7};  // 3 of the 21 poses
  RunExperiment(LoadExperiment(path), dir + "/out", options);
  const auto rows = ReadFramesCsv(FramesCsvPath(dir + "/out"));
  ASSERT_EQ(rows.size(), 3u);
  for (const FrameRow& r : rows) {
    const nlohmann::json label = LoadJsonFile(dir + "/out/images/" + FrameStem(static_cast<int>(r.frame)) + ".json");
    ASSERT_TRUE(label.contains("arm")) << label.dump(1);
    EXPECT_EQ(label["arm"]["joints_deg"].size(), 6u);
    EXPECT_EQ(label["group"].get<std::string>().rfind("z_", 0), 0u);
    ASSERT_TRUE(r.has_arm);
    // Commanded = the trajectory's target (2-4 m on the axis); truth = commanded + the arm's
    // repeatability (0.03 mm per axis), so the two differ, but by well under a millimetre.
    EXPECT_NEAR(r.arm.translation.z(), r.sweep.distance_m, 1e-9);
    const double arm_mm = (r.truth.translation - r.arm.translation).norm() * 1e3;
    EXPECT_GT(arm_mm, 1e-4);
    EXPECT_LT(arm_mm, 0.5);
  }
}

}  // namespace
}  // namespace ringsim
