#include "calib/twin.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/rng.h"
#include "render/camera_response.h"

namespace ringsim {
namespace {

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

std::string Stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

std::string List(const std::vector<double>& values, int digits) {
  std::string out = "[";
  for (size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + Fixed(values[i], digits);
  return out + "]";
}

std::string BoardShapeSentence(const BoardShape& shape) {
  if (shape.IsFlat()) return "Board: the nominal flat board (the model file has no `board_shape`).";
  // The shape's reach over the corner grid: the largest height and in-plane shift.
  double max_h = 0, max_d = 0;
  for (int i = -10; i <= 10; ++i) {
    for (int k = -10; k <= 10; ++k) {
      const Eigen::Vector2d p(0.1 * i * shape.half_extent_m, 0.1 * k * shape.half_extent_m);
      const Eigen::Vector3d q = BoardShapePoint(shape, p);
      max_h = std::max(max_h, std::abs(q.z()));
      max_d = std::max(max_d, (q.head<2>() - p).norm());
    }
  }
  return "Board shape `board_shape` (fitted on the fit's photos' corners): height degree " +
         std::to_string(shape.height_degree) + " " + List(shape.height_mm, 3) +
         " mm, in-plane degree " + std::to_string(shape.inplane_degree) + " " +
         List(shape.inplane_mm, 3) + " mm; over the square of half width " +
         Fixed(shape.half_extent_m * 1e3, 1) + " mm the sheet departs from the flat board by up to " +
         Fixed(max_h * 1e3, 3) + " mm in height and " + Fixed(max_d * 1e3, 3) + " mm in the plane.";
}

// Twin / photo of each level bin's noise and bands, medians over the judged photos that have
// the bin in both images.
void JudgeNoiseSpectrum(const std::vector<TwinResult>& results, bool held_out, TwinJudgement* j) {
  for (size_t bin = 0; bin < static_cast<size_t>(kNoiseLevelBins); ++bin) {
    std::vector<double> ratios;
    std::array<std::vector<double>, kNoiseBoxSizes.size()> band_ratios;
    for (const auto& r : results) {
      if (held_out && r.in_fit) continue;
      const NoiseSpectrum &p = r.photo_stats.noise, &t = r.twin_stats.noise;
      if (p.level_squares[bin] < kMinSquaresPerLevelBin) continue;
      if (t.level_squares[bin] < kMinSquaresPerLevelBin || !(p.level_dn[bin] > 0)) continue;
      ratios.push_back(t.level_dn[bin] / p.level_dn[bin]);
      for (size_t b = 0; b < kNoiseBoxSizes.size(); ++b) {
        band_ratios[b].push_back(t.band_dn[bin][b] / p.band_dn[bin][b]);
      }
    }
    j->level_photos[bin] = static_cast<int>(ratios.size());
    j->level_ratio[bin] = MedianOf(ratios);
    for (size_t b = 0; b < kNoiseBoxSizes.size(); ++b) j->band_ratio[bin][b] = MedianOf(band_ratios[b]);
  }
}

// The noise table: per photo and level bin, the noise and each band as photo / twin.
std::string NoiseSpectrumTable(const std::vector<TwinResult>& results) {
  std::ostringstream out;
  out << "| photo | in fit | level | squares | noise DN |";
  for (size_t b = 0; b < kNoiseBoxSizes.size(); ++b) out << " band " << NoiseBandName(b) << " DN |";
  out << "\n|---|---|---|---|---|";
  for (size_t b = 0; b < kNoiseBoxSizes.size(); ++b) out << "---|";
  out << "\n";
  for (const auto& r : results) {
    const NoiseSpectrum &p = r.photo_stats.noise, &t = r.twin_stats.noise;
    for (size_t bin = 0; bin < static_cast<size_t>(kNoiseLevelBins); ++bin) {
      if (p.level_squares[bin] == 0 && t.level_squares[bin] == 0) continue;
      out << "| " << Stem(r.photo_path) << " | " << (r.in_fit ? "yes" : "no") << " | "
          << NoiseLevelBinName(bin) << " | " << p.level_squares[bin] << " / " << t.level_squares[bin]
          << " | " << Fixed(p.level_dn[bin], 2) << " / " << Fixed(t.level_dn[bin], 2) << " |";
      for (size_t b = 0; b < kNoiseBoxSizes.size(); ++b) {
        out << " " << Fixed(p.band_dn[bin][b], 2) << " / " << Fixed(t.band_dn[bin][b], 2) << " |";
      }
      out << "\n";
    }
  }
  return out.str();
}

nlohmann::json NoiseSpectrumJson(const NoiseSpectrum& n) {
  return {{"band_px", kNoiseBoxSizes}, {"band_dn_by_level", n.band_dn},
          {"level_edges_dn", kNoiseLevelEdges}, {"level_dn", n.level_dn},
          {"level_squares", n.level_squares}};
}

// The judgement section: each target's median over the judged photos and its verdict.
std::string JudgementTable(const TwinJudgement& j) {
  std::ostringstream out;
  auto verdict = [](bool ok) { return ok ? "within" : "OUTSIDE"; };
  out << "\n## Judgement over " << j.photos << (j.held_out ? " photos the fit did not see" : " photos (all were in the fit)")
      << "\n\n"
      << "| statistic | median | target | |\n|---|---|---|---|\n"
      << "| noise twin/photo, paper | " << Fixed(j.noise_paper_ratio, 3) << " | 0.8-1.25 | "
      << verdict(j.noise_ok) << " |\n"
      << "| noise twin/photo, ink | " << Fixed(j.noise_ink_ratio, 3) << " | 0.8-1.25 | "
      << verdict(j.noise_ok) << " |\n"
      << "| edge width twin/photo | " << Fixed(j.edge_width_ratio, 3) << " | 0.8-1.25 | "
      << verdict(j.width_ok) << " |\n"
      << "| paper level abs(twin - photo), DN | " << Fixed(j.paper_level_diff_dn, 1) << " | <= 10 | "
      << verdict(j.levels_ok) << " |\n"
      << "| ink level abs(twin - photo), DN | " << Fixed(j.ink_level_diff_dn, 1) << " | <= 10 | "
      << verdict(j.levels_ok) << " |\n"
      << "| corner RMS twin/photo | " << Fixed(j.corner_rms_ratio, 3) << " | 0.5-2 | "
      << verdict(j.rms_ok) << " |\n";
  auto within = [](double r) { return r >= 0.85 && r <= 1.15; };
  for (size_t bin = 0; bin < j.level_ratio.size(); ++bin) {
    if (j.level_photos[bin] == 0) continue;
    const std::string at = "level " + NoiseLevelBinName(bin) + " (" +
                           std::to_string(j.level_photos[bin]) + " photos)";
    out << "| noise twin/photo, " << at << " | " << Fixed(j.level_ratio[bin], 3) << " | 0.85-1.15 | "
        << verdict(within(j.level_ratio[bin])) << " |\n";
    for (size_t b = 0; b < kNoiseBoxSizes.size(); ++b) {
      out << "| band " << NoiseBandName(b) << " twin/photo, " << at << " | "
          << Fixed(j.band_ratio[bin][b], 3) << " | 0.85-1.15 | " << verdict(within(j.band_ratio[bin][b]))
          << " |\n";
    }
  }
  return out.str();
}

}  // namespace

TwinResult MakeTwin(const BoardPhoto& photo, const CameraModel& model, const BoardShape& shape,
                    const CheckerboardLayout& layout, Detector& detector, uint64_t noise_seed,
                    const BoardStatsOptions& options) {
  TwinResult r;
  r.photo_path = photo.path;
  r.photo_corner_rms_px = photo.board.reprojection_error_px;
  r.photo_corner_rms_on_shape_px = r.photo_corner_rms_px;
  // The twin's view: the photo's own, or the shaped board at the photo's pose on that shape.
  BoardPhoto seen = photo;
  if (!shape.IsFlat()) {
    r.shaped = true;
    const BoardCornerView corners = CornerViewOf(photo.board, layout);
    const Rigid3d cam_from_board =
        SolveShapedBoardPose(corners, shape, photo.view.scene.camera, &r.photo_corner_rms_on_shape_px);
    BoardViewOptions view_options;
    view_options.samples_per_pixel = photo.view.scene.render.samples_per_pixel;
    view_options.threads = photo.view.scene.render.threads;
    view_options.background_reflectance = photo.view.scene.background.reflectance;
    seen.view = RenderBoardView(photo.view.scene.camera, layout, cam_from_board,
                                DeriveSeed(noise_seed, 0x766965ull), view_options, shape);  // "vie"
  }
  r.scene = seen.view.scene;
  r.scene.camera_model = model;
  r.photo_stats = MeasureBoardImage(photo.image, seen.view, layout, options);
  r.relative_exposure =
      MatchExposure(seen, r.photo_stats.paper_dn, layout, model, noise_seed, options, /*rounds=*/2);
  r.twin = ApplyCameraModel(seen.view.reflectance, r.scene.camera, model, noise_seed,
                            r.relative_exposure);
  r.twin_stats = MeasureBoardImage(r.twin, seen.view, layout, options);
  if (const auto found = FindBoard(r.twin, r.scene.camera, layout, detector)) {
    r.twin_corner_rms_px = found->reprojection_error_px;
  }
  return r;
}

TwinJudgement JudgeTwins(const std::vector<TwinResult>& results) {
  TwinJudgement j;
  bool any_held_out = false;
  for (const auto& r : results) any_held_out = any_held_out || !r.in_fit;
  j.held_out = any_held_out;
  std::vector<double> noise_paper, noise_ink, width, paper, ink, rms;
  for (const auto& r : results) {
    if (any_held_out && r.in_fit) continue;
    ++j.photos;
    const BoardImageStats &p = r.photo_stats, &t = r.twin_stats;
    noise_paper.push_back(t.noise_paper_dn / p.noise_paper_dn);
    noise_ink.push_back(t.noise_ink_dn / p.noise_ink_dn);
    width.push_back(t.edge_width_px / p.edge_width_px);
    paper.push_back(std::abs(t.paper_dn - p.paper_dn));
    ink.push_back(std::abs(t.ink_dn - p.ink_dn));
    // A twin whose board is not found counts as infinitely far off.
    rms.push_back(r.twin_corner_rms_px ? *r.twin_corner_rms_px / r.photo_corner_rms_px
                                       : std::numeric_limits<double>::infinity());
  }
  j.noise_paper_ratio = MedianOf(noise_paper);
  j.noise_ink_ratio = MedianOf(noise_ink);
  j.edge_width_ratio = MedianOf(width);
  j.paper_level_diff_dn = MedianOf(paper);
  j.ink_level_diff_dn = MedianOf(ink);
  j.corner_rms_ratio = MedianOf(rms);
  JudgeNoiseSpectrum(results, any_held_out, &j);
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  j.noise_ok = in(j.noise_paper_ratio, 0.8, 1.25) && in(j.noise_ink_ratio, 0.8, 1.25);
  j.width_ok = in(j.edge_width_ratio, 0.8, 1.25);
  j.levels_ok = j.paper_level_diff_dn <= 10 && j.ink_level_diff_dn <= 10;
  j.rms_ok = in(j.corner_rms_ratio, 0.5, 2.0);
  j.spectrum_ok = true;
  for (size_t bin = 0; bin < j.level_ratio.size(); ++bin) {
    if (j.level_photos[bin] == 0) continue;
    j.spectrum_ok = j.spectrum_ok && in(j.level_ratio[bin], 0.85, 1.15);
    for (double r : j.band_ratio[bin]) j.spectrum_ok = j.spectrum_ok && in(r, 0.85, 1.15);
  }
  return j;
}

std::string TwinReportMarkdown(const std::vector<TwinResult>& results, const CameraModel& model,
                               const BoardShape& shape, const std::string& model_path,
                               const TwinJudgement& j) {
  std::ostringstream out;
  out << "# Digital twins of board photographs\n\n"
      << "Camera model `" << model_path << "`: blur sigma " << Fixed(model.psf_sigma_px, 2)
      << " px (corner " << Fixed(model.psf_sigma_edge_px, 2) << "), black "
      << Fixed(model.black_level_dn, 1) << " DN, white " << Fixed(model.white_level_dn, 1)
      << " DN, gamma " << Fixed(model.gamma, 2) << ", fall-off k2 " << Fixed(model.vignetting_k2, 3)
      << ", read noise " << Fixed(model.read_noise_dn, 2) << " DN, shot gain "
      << Fixed(model.shot_noise_gain_dn, 4) << " DN, JPEG quality " << model.jpeg_quality << ".\n\n"
      << BoardShapeSentence(shape) << "\n\n"
      << "Each cell is photo / twin. Levels and noise are medians over the squares' interiors "
         "(noise: rms about a plane fitted to each square), edge width the median 10-90 % rise "
         "over the edges between squares, corner RMS the reprojection error of the detected "
         "corners at the pose solved from them on the nominal flat board (both photo and twin); "
         "`photo on shape` is the photo's corner RMS at its pose on the fitted board shape.\n\n"
      << "Light is the scene's: each twin is rendered at the exposure that puts its paper "
         "squares at the photo's paper level (column `exposure`), so the paper level matches by "
         "construction and the ink level, noise and edges are the model's predictions.\n\n"
      << "| photo | in fit | exposure | paper DN | ink DN | noise paper DN | noise ink DN | edge 10-90 px | corner RMS px | photo on shape px |\n"
      << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : results) {
    const BoardImageStats &p = r.photo_stats, &t = r.twin_stats;
    out << "| " << Stem(r.photo_path) << " | " << (r.in_fit ? "yes" : "no") << " | "
        << Fixed(r.relative_exposure, 3) << " | "
        << Fixed(p.paper_dn, 1) << " / " << Fixed(t.paper_dn, 1) << " | " << Fixed(p.ink_dn, 1)
        << " / " << Fixed(t.ink_dn, 1) << " | " << Fixed(p.noise_paper_dn, 2) << " / "
        << Fixed(t.noise_paper_dn, 2) << " | " << Fixed(p.noise_ink_dn, 2) << " / "
        << Fixed(t.noise_ink_dn, 2) << " | " << Fixed(p.edge_width_px, 2) << " / "
        << Fixed(t.edge_width_px, 2) << " | " << Fixed(r.photo_corner_rms_px, 3) << " / "
        << (r.twin_corner_rms_px ? Fixed(*r.twin_corner_rms_px, 3) : std::string("not found"))
        << " | " << (r.shaped ? Fixed(r.photo_corner_rms_on_shape_px, 3) : std::string("flat")) << " |\n";
  }
  out << "\n## Noise by spatial band and grey level\n\n"
      << "Band k: rms of (DN - mean of the k x k box starting at the pixel) over the "
         "interior of each square (white noise of rms s gives s sqrt(1 - 1/k^2)); noise: "
         "the squares' plane-residual rms; both medians over the squares whose level is in "
         "the bin. Each cell photo / twin.\n\n"
      << NoiseSpectrumTable(results);
  out << JudgementTable(j);
  return out.str();
}

nlohmann::json TwinReportJson(const std::vector<TwinResult>& results, const TwinJudgement& j) {
  auto stats = [](const BoardImageStats& s) {
    return nlohmann::json{{"paper_dn", s.paper_dn},
                          {"ink_dn", s.ink_dn},
                          {"noise_paper_dn", s.noise_paper_dn},
                          {"noise_ink_dn", s.noise_ink_dn},
                          {"edge_width_px", s.edge_width_px},
                          {"noise_spectrum", NoiseSpectrumJson(s.noise)},
                          {"squares", s.squares.size()},
                          {"edges", s.edges.size()}};
  };
  nlohmann::json photos = nlohmann::json::array();
  for (const auto& r : results) {
    photos.push_back({{"photo", r.photo_path},
                      {"twin", Stem(r.photo_path) + ".png"},
                      {"in_fit", r.in_fit},
                      {"relative_exposure", r.relative_exposure},
                      {"photo_stats", stats(r.photo_stats)},
                      {"twin_stats", stats(r.twin_stats)},
                      {"photo_corner_rms_px", r.photo_corner_rms_px},
                      {"shaped", r.shaped},
                      {"photo_corner_rms_on_shape_px", r.photo_corner_rms_on_shape_px},
                      {"twin_corner_rms_px", r.twin_corner_rms_px ? nlohmann::json(*r.twin_corner_rms_px)
                                                                  : nlohmann::json()}});
  }
  return {{"schema", "ringsim.twin/1"},
          {"photos", photos},
          {"judgement",
           {{"photos", j.photos},
            {"held_out", j.held_out},
            {"noise_paper_ratio", j.noise_paper_ratio},
            {"noise_ink_ratio", j.noise_ink_ratio},
            {"edge_width_ratio", j.edge_width_ratio},
            {"paper_level_diff_dn", j.paper_level_diff_dn},
            {"ink_level_diff_dn", j.ink_level_diff_dn},
            {"corner_rms_ratio", j.corner_rms_ratio},
            {"noise_ok", j.noise_ok},
            {"width_ok", j.width_ok},
            {"levels_ok", j.levels_ok},
            {"rms_ok", j.rms_ok},
            {"noise_band_ratio_by_level", j.band_ratio},
            {"noise_level_ratio", j.level_ratio},
            {"noise_level_photos", j.level_photos},
            {"spectrum_ok", j.spectrum_ok}}}};
}

}  // namespace ringsim
