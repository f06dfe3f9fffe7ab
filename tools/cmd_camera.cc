// `ringsim camera fit`: fit a camera model (scene/camera_model.h) to photographs of a
// checkerboard (calib/camera_fit.h), write it to a file any scene can name, print the fit.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calib/board_photo.h"
#include "calib/camera_fit.h"
#include "core/camera_io.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/rng.h"
#include "scene/board_shape.h"
#include "scene/camera_model.h"
#include "tools/commands.h"

namespace ringsim::tools {
namespace {

struct CameraFitCliOptions {
  std::string camera;
  std::string detector_config;
  std::string out;
  int iterations = CameraFitOptions().iterations;
  uint64_t seed = 1;
  bool flat_board = false;
  std::vector<std::string> images;
};

nlohmann::json StatsJson(const BoardStatsSummary& s) {
  return {{"paper_dn", s.paper_dn},           {"ink_dn", s.ink_dn},
          {"noise_paper_dn", s.noise_paper_dn}, {"noise_ink_dn", s.noise_ink_dn},
          {"edge_width_px", s.edge_width_px}};
}

void PrintRow(const char* name, double photo, double twin, const char* unit) {
  std::printf("  %-16s photo %8.3f  twin %8.3f  twin/photo %6.3f  %s\n", name, photo, twin,
              photo != 0 ? twin / photo : 0.0, unit);
}

// The photos, each found and posed on the board (calib/board_photo.h).
std::vector<BoardPhoto> LoadPhotos(const CameraFitCliOptions& cli, const CameraIntrinsics& camera,
                                   const BoardDetector& board) {
  for (const auto& path : cli.images) {
    if (!FileExists(path)) throw Error(path, "", "image file not found");
  }
  std::vector<BoardPhoto> photos;
  for (size_t i = 0; i < cli.images.size(); ++i) {
    photos.push_back(LoadBoardPhoto(cli.images[i], camera, board.layout, *board.detector,
                                    DeriveSeed(cli.seed, 1000 + i)));
  }
  return photos;
}

// The model file's `fit:` section: the inputs, the statistics and each step's quality.
nlohmann::json FitJson(const CameraFitCliOptions& cli, const CameraFitOptions& options,
                       const CameraFitSummary& fit) {
  nlohmann::json fit_json;
  fit_json["photos"] = cli.images;
  fit_json["camera"] = cli.camera;
  fit_json["detector_config"] = cli.detector_config;
  fit_json["iterations"] = cli.iterations;
  fit_json["seed"] = cli.seed;
  fit_json["photo"] = StatsJson(fit.photo);
  fit_json["twin"] = StatsJson(fit.twin);
  fit_json["exposures"] = fit.exposures;
  fit_json["quality"] = {{"tone_rms", fit.tone_rms},
                         {"profile_gamma", fit.profile_gamma},
                         {"saturated_squares", fit.saturated_squares},
                         {"levels_from_exposures", fit.levels_from_exposures},
                         {"vignetting_rms", fit.vignetting_rms},
                         {"noise_rms_dn2", fit.noise_rms_dn2},
                         {"width_slope_px", fit.width_slope_px},
                         {"jpeg_table_error", fit.jpeg_table_error}};
  nlohmann::json candidates = nlohmann::json::array();
  for (const auto& c : fit.board.candidates) {
    candidates.push_back({{"height_degree", c.height_degree},
                          {"inplane_degree", c.inplane_degree},
                          {"terms", c.terms},
                          {"cv_rms_px", c.cv_rms_px}});
  }
  fit_json["board_shape"] = {{"fitted", options.fit_board_shape},
                             {"flat_cv_rms_px", fit.board.flat_cv_rms_px},
                             {"cv_rms_px", fit.board.cv_rms_px},
                             {"flat_rms_px", fit.board.flat_rms_px},
                             {"shaped_rms_px", fit.board.shaped_rms_px},
                             {"candidates", candidates}};
  return fit_json;
}

// What the fit found, as `ringsim camera fit` prints it.
void PrintFit(const CameraFitCliOptions& cli, const CameraFitOptions& options, const CameraFitSummary& fit) {
  const CameraModel& m = fit.model;
  std::printf("camera model fitted on %d photos -> %s\n", fit.photos, cli.out.c_str());
  std::printf("  blur sigma        %.3f px at the centre, %.3f px at the corner (width slope %.3f px per r^2)\n",
              m.psf_sigma_px, m.psf_sigma_edge_px, fit.width_slope_px);
  std::printf("  levels            black %.1f DN, white %.1f DN, gamma %.2f from %s (edge profile: "
              "gamma %.2f, fit rms %.3f)\n",
              m.black_level_dn, m.white_level_dn, m.gamma,
              fit.levels_from_exposures ? "the photos' paper/ink levels" : "the edge profile",
              fit.profile_gamma, fit.tone_rms);
  std::printf("  saturation        %.1f DN (%d saturated paper squares)\n", m.saturation_dn,
              fit.saturated_squares);
  std::printf("  light fall-off    k2 %.3f (rms %.3f of the paper squares' linear level)\n",
              m.vignetting_k2, fit.vignetting_rms);
  std::printf("  noise             read %.3f DN, shot gain %.4f DN (photon transfer rms %.3f DN^2)\n",
              m.read_noise_dn, m.shot_noise_gain_dn, fit.noise_rms_dn2);
  if (m.jpeg_quality > 0) {
    std::printf("  JPEG              quality %d (table error %.2f per entry)\n", m.jpeg_quality,
                fit.jpeg_table_error);
  } else {
    std::printf("  JPEG              none (lossless input)\n");
  }
  if (!options.fit_board_shape) {
    std::printf("  board shape       the nominal flat board (--flat-board)\n");
  } else if (fit.board.candidates.empty()) {
    std::printf("  board shape       the nominal flat board (%d photos: cross-validation needs %d)\n",
                fit.photos, options.board_shape.min_views);
  } else {
    std::vector<double> flat = fit.board.flat_rms_px, shaped = fit.board.shaped_rms_px;
    std::printf("  board shape       height degree %d, in-plane degree %d (%d terms) by leave-one-photo-out "
                "cross-validation: corner RMS of the left-out photo %.3f px flat -> %.3f px; in sample "
                "median %.3f -> %.3f px\n",
                fit.board.shape.height_degree, fit.board.shape.inplane_degree,
                BoardShapeHeightTerms(fit.board.shape.height_degree) +
                    BoardShapeInplaneTerms(fit.board.shape.inplane_degree),
                fit.board.flat_cv_rms_px, fit.board.cv_rms_px, MedianOf(flat), MedianOf(shaped));
  }
  std::printf("fit quality: medians over the photos and over their twins (each at its photo's "
              "exposure, so paper matches by construction) after %d rounds\n",
              cli.iterations);
  PrintRow("paper level", fit.photo.paper_dn, fit.twin.paper_dn, "DN");
  PrintRow("ink level", fit.photo.ink_dn, fit.twin.ink_dn, "DN");
  PrintRow("noise paper", fit.photo.noise_paper_dn, fit.twin.noise_paper_dn, "DN");
  PrintRow("noise ink", fit.photo.noise_ink_dn, fit.twin.noise_ink_dn, "DN");
  PrintRow("edge 10-90", fit.photo.edge_width_px, fit.twin.edge_width_px, "px");
}

void RunCameraFit(const CameraFitCliOptions& cli) {
  CameraFitOptions options;
  options.iterations = cli.iterations;
  options.noise_seed = cli.seed;
  options.fit_board_shape = !cli.flat_board;
  options.CheckUserOptions();
  const CameraIntrinsics camera = LoadCameraFile(cli.camera);
  camera.Check(cli.camera);
  BoardDetector board = LoadBoardDetector(cli.detector_config);
  const std::vector<BoardPhoto> photos = LoadPhotos(cli, camera, board);
  const CameraFitSummary fit = FitCameraModel(photos, board.layout, options);
  const nlohmann::json fit_json = FitJson(cli, options, fit);
  // JSON is YAML: the `fit:` section is one flow mapping the loader skips.
  const std::string text = "# ringsim camera fit: a camera model for scenes (`camera_model: " +
                           cli.out + "`), scene/camera_model.h\n" +
                           CameraModelToYaml(fit.model) + BoardShapeToYaml(fit.board.shape) +
                           "fit: " + fit_json.dump() + "\n";
  WriteFileAtomic(cli.out, text);

  PrintFit(cli, options, fit);
}

}  // namespace

void AddCameraCommand(CLI::App& app) {
  CLI::App* camera = app.add_subcommand("camera", "Camera models fitted to photographs");
  camera->require_subcommand(1);
  auto options = std::make_shared<CameraFitCliOptions>();
  CLI::App* fit = camera->add_subcommand(
      "fit", "Fit blur, levels, tone curve, light fall-off, noise and JPEG quality to "
             "checkerboard photographs; write a camera model file scenes can name");
  fit->add_option("--camera", options->camera,
                  "Calibration: OpenCV YAML, ROS camera_info, ringsim preset or frame label")
      ->required();
  fit->add_option("--detector-config", options->detector_config,
                  "Checkerboard detector config naming the board (configs/detectors/checkerboard_9x6.yaml)")
      ->required();
  fit->add_option("--out", options->out, "Camera model YAML to write")->required();
  fit->add_option("--iterations", options->iterations, "Refinement rounds by simulation")
      ->capture_default_str();
  fit->add_option("--seed", options->seed, "Seed of the twins' noise")->capture_default_str();
  fit->add_flag("--flat-board", options->flat_board,
                "Do not fit the board's shape (step 9): the nominal flat board");
  fit->add_option("images", options->images, "Photographs of the board (PNG or JPEG)")->required();
  fit->callback([options] { RunCameraFit(*options); });
}

}  // namespace ringsim::tools
