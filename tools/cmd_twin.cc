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

void RunTwin(const TwinCliOptions& cli) {
  const CameraIntrinsics camera = LoadCameraFile(cli.camera);
  camera.Check(cli.camera);
  const CameraModel model = LoadCameraModelFile(cli.camera_model);
  const BoardShape shape = LoadBoardShapeFile(cli.camera_model);
  const std::set<std::string> fit_names = FitPhotoNames(cli.camera_model);
  BoardDetector board = LoadBoardDetector(cli.detector_config);
  std::set<std::string> stems;
  for (const auto& path : cli.images) {
    if (!FileExists(path)) throw Error(path, "", "image file not found");
    if (!stems.insert(std::filesystem::path(path).stem().string()).second) {
      throw Error(path, "", "two photos share the stem '" + std::filesystem::path(path).stem().string() +
                                "': their twins would overwrite each other");
    }
  }
  EnsureWritableDirectory(cli.out);
  const FolderLock lock(cli.out);  // one writer per folder (a sweep's, a render's, ...)

  std::vector<TwinResult> results;
  for (size_t i = 0; i < cli.images.size(); ++i) {
    const std::string& path = cli.images[i];
    const BoardPhoto photo = LoadBoardPhoto(path, camera, board.layout, *board.detector,
                                            DeriveSeed(cli.seed, 1000 + i));
    TwinResult r = MakeTwin(photo, model, shape, board.layout, *board.detector, DeriveSeed(cli.seed, i));
    r.in_fit = fit_names.count(FileName(path)) > 0;
    const std::string stem = std::filesystem::path(path).stem().string();
    FrameLabelInfo info;
    info.image = stem + ".png";
    info.seed = DeriveSeed(cli.seed, i);
    info.visible_fraction = VisibleFractions(r.scene);
    info.render = RenderOptionsFromScene(r.scene);
    nlohmann::json label = MakeFrameLabel(r.scene, info);
    label["camera_model"] = CameraModelToJson(model);
    label["twin_of"] = path;
    label["relative_exposure"] = r.relative_exposure;
    if (r.shaped) label["board_shape_of"] = cli.camera_model;
    const std::string label_text = label.dump(2) + "\n";
    WritePng8(cli.out + "/" + stem + ".png", r.twin, {{"ringsim.label", label.dump()}});
    WriteFileAtomic(cli.out + "/" + stem + ".json", label_text);
    std::printf("%s: twin %s/%s.png (paper %.1f / %.1f DN, noise %.2f / %.2f DN, edge %.2f / %.2f px)\n",
                path.c_str(), cli.out.c_str(), stem.c_str(), r.photo_stats.paper_dn,
                r.twin_stats.paper_dn, r.photo_stats.noise_paper_dn, r.twin_stats.noise_paper_dn,
                r.photo_stats.edge_width_px, r.twin_stats.edge_width_px);
    results.push_back(std::move(r));
  }
  const TwinJudgement judgement = JudgeTwins(results);
  WriteFileAtomic(cli.out + "/report.md",
                  TwinReportMarkdown(results, model, shape, cli.camera_model, judgement));
  nlohmann::json stats = TwinReportJson(results, judgement);
  stats["board_shape"] = {{"half_extent_m", shape.half_extent_m},
                          {"height_degree", shape.height_degree},
                          {"inplane_degree", shape.inplane_degree},
                          {"height_mm", shape.height_mm},
                          {"inplane_mm", shape.inplane_mm}};
  WriteFileAtomic(cli.out + "/twin_stats.json", stats.dump(2) + "\n");
  std::printf("judged on %d photos%s: noise twin/photo %.3f (paper) %.3f (ink), edge width %.3f, "
              "levels |diff| %.1f / %.1f DN, corner RMS %.3f -> %s/report.md\n",
              judgement.photos, judgement.held_out ? " the fit did not see" : " (all in the fit)",
              judgement.noise_paper_ratio, judgement.noise_ink_ratio, judgement.edge_width_ratio,
              judgement.paper_level_diff_dn, judgement.ink_level_diff_dn, judgement.corner_rms_ratio,
              cli.out.c_str());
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
