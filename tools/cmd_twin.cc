// `ringsim twin`: digital twins of board photographs through a fitted camera model
// (calib/twin.h): DIR/<photo stem>.png and .json per photo, DIR/report.md, DIR/twin_stats.json.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "calib/board_photo.h"
#include "calib/twin.h"
#include "core/camera_io.h"
#include "core/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/rng.h"
#include "render/camera_response.h"
#include "render/image_io.h"
#include "render/label.h"
#include "scene/board_shape.h"
#include "scene/camera_model.h"
#include "tools/commands.h"

namespace ringsim::tools {
namespace {

struct TwinCliOptions {
  std::string camera;
  std::string camera_model;
  std::string detector_config;
  std::string out;
  uint64_t seed = 7;
  std::vector<std::string> images;
};

std::string FileName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

// The photos a model was fitted on (its `fit.photos`, by file name); empty when not recorded.
std::set<std::string> FitPhotoNames(const std::string& model_path) {
  std::set<std::string> names;
  const ConfigNode root = ConfigNode::LoadFile(model_path);
  if (const auto fit = root.FindChild("fit")) {
    if (const auto photos = fit->FindChild("photos")) {
      for (const ConfigNode& p : photos->Elements()) names.insert(FileName(p.Text("a photo file name")));
    }
  }
  return names;
}

// Every photo exists and no two share a stem (their twins would overwrite each other).
void CheckPhotoPaths(const std::vector<std::string>& images) {
  std::set<std::string> stems;
  for (const auto& path : images) {
    if (!FileExists(path)) throw Error(path, "", "image file not found");
    const std::string stem = std::filesystem::path(path).stem().string();
    if (!stems.insert(stem).second) {
      throw Error(path, "", "two photos share the stem '" + stem +
                                "': their twins would overwrite each other");
    }
  }
}

// The command's fixed inputs, read once.
struct TwinInputs {
  CameraIntrinsics camera;
  CameraModel model;
  BoardShape shape;
  std::set<std::string> fit_names;
  BoardDetector board;
};

// Photo `index`'s twin; DIR/<stem>.png (the label in its text chunk) and DIR/<stem>.json.
// With a shaped board the twin renders its own view, so the photo's flat one is not rendered.
TwinResult TwinOfPhoto(const TwinCliOptions& cli, const TwinInputs& in, size_t index) {
  const std::string& path = cli.images[index];
  Detector& detector = *in.board.detector;
  const BoardPhoto photo =
      in.shape.IsFlat()
          ? LoadBoardPhoto(path, in.camera, in.board.layout, detector, DeriveSeed(cli.seed, 1000 + index))
          : ReadBoardPhoto(path, in.camera, in.board.layout, detector);
  TwinResult r = MakeTwin(photo, in.model, in.shape, in.board.layout, detector,
                          DeriveSeed(cli.seed, index));
  r.in_fit = in.fit_names.count(FileName(path)) > 0;
  const std::string stem = std::filesystem::path(path).stem().string();
  FrameLabelInfo info;
  info.image = stem + ".png";
  info.seed = DeriveSeed(cli.seed, index);
  info.visible_fraction = VisibleFractions(r.scene);
  info.render = RenderOptionsFromScene(r.scene);
  nlohmann::json label = MakeFrameLabel(r.scene, info);
  label["camera_model"] = CameraModelToJson(in.model);
  label["twin_of"] = path;
  label["relative_exposure"] = r.relative_exposure;
  if (r.shaped) label["board_shape_of"] = cli.camera_model;
  WritePng8(cli.out + "/" + stem + ".png", r.twin, {{"ringsim.label", label.dump()}});
  WriteFileAtomic(cli.out + "/" + stem + ".json", label.dump(2) + "\n");
  std::printf("%s: twin %s/%s.png (paper %.1f / %.1f DN, noise %.2f / %.2f DN, edge %.2f / %.2f px)\n",
              path.c_str(), cli.out.c_str(), stem.c_str(), r.photo_stats.paper_dn,
              r.twin_stats.paper_dn, r.photo_stats.noise_paper_dn, r.twin_stats.noise_paper_dn,
              r.photo_stats.edge_width_px, r.twin_stats.edge_width_px);
  return r;
}

// DIR/report.md and DIR/twin_stats.json, and the judgement's one line.
void WriteTwinReports(const TwinCliOptions& cli, const TwinInputs& in,
                      const std::vector<TwinResult>& results) {
  const TwinJudgement judgement = JudgeTwins(results);
  WriteFileAtomic(cli.out + "/report.md",
                  TwinReportMarkdown(results, in.model, in.shape, cli.camera_model, judgement));
  nlohmann::json stats = TwinReportJson(results, judgement);
  stats["board_shape"] = {{"half_extent_m", in.shape.half_extent_m},
                          {"height_degree", in.shape.height_degree},
                          {"inplane_degree", in.shape.inplane_degree},
                          {"height_mm", in.shape.height_mm},
                          {"inplane_mm", in.shape.inplane_mm}};
  WriteFileAtomic(cli.out + "/twin_stats.json", stats.dump(2) + "\n");
  std::printf("judged on %d photos%s: noise twin/photo %.3f (paper) %.3f (ink), edge width %.3f, "
              "levels |diff| %.1f / %.1f DN, corner RMS %.3f -> %s/report.md\n",
              judgement.photos, judgement.held_out ? " the fit did not see" : " (all in the fit)",
              judgement.noise_paper_ratio, judgement.noise_ink_ratio, judgement.edge_width_ratio,
              judgement.paper_level_diff_dn, judgement.ink_level_diff_dn, judgement.corner_rms_ratio,
              cli.out.c_str());
  std::printf("noise twin/photo by level (2x2 3x3 5x5 bands):");
  for (size_t bin = 0; bin < judgement.level_ratio.size(); ++bin) {
    const NoiseBands& bands = judgement.band_ratio[bin];
    std::printf(" %s %.3f (%.3f %.3f %.3f; %d photos)", NoiseLevelBinName(bin).c_str(),
                judgement.level_ratio[bin], bands[0], bands[1], bands[2], judgement.level_photos[bin]);
  }
  std::printf(": %s\n", judgement.spectrum_ok ? "all within 15 %" : "NOT all within 15 %");
}

void RunTwin(const TwinCliOptions& cli) {
  TwinInputs in;
  in.camera = LoadCameraFile(cli.camera);
  in.camera.Check(cli.camera);
  in.model = LoadCameraModelFile(cli.camera_model);
  in.shape = LoadBoardShapeFile(cli.camera_model);
  in.fit_names = FitPhotoNames(cli.camera_model);
  in.board = LoadBoardDetector(cli.detector_config);
  CheckPhotoPaths(cli.images);
  EnsureWritableDirectory(cli.out);
  const FolderLock lock(cli.out);  // one writer per folder (a sweep's, a render's, ...)
  std::vector<TwinResult> results;
  for (size_t i = 0; i < cli.images.size(); ++i) results.push_back(TwinOfPhoto(cli, in, i));
  WriteTwinReports(cli, in, results);
}

}  // namespace

void AddTwinCommand(CLI::App& app) {
  auto options = std::make_shared<TwinCliOptions>();
  CLI::App* twin = app.add_subcommand(
      "twin", "Render the digital twin of each board photograph through a fitted camera model "
              "and report photo and twin statistics side by side");
  twin->add_option("--camera", options->camera,
                   "Calibration: OpenCV YAML, ROS camera_info, ringsim preset or frame label")
      ->required();
  twin->add_option("--camera-model", options->camera_model, "Camera model (ringsim camera fit)")
      ->required();
  twin->add_option("--detector-config", options->detector_config,
                   "Checkerboard detector config naming the board")
      ->required();
  twin->add_option("--out", options->out, "Output folder")->required();
  twin->add_option("--seed", options->seed, "Seed of the twins' noise and sampling")->capture_default_str();
  twin->add_option("images", options->images, "Photographs of the board (PNG or JPEG)")->required();
  twin->callback([options] { RunTwin(*options); });
}

}  // namespace ringsim::tools
