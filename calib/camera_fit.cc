#include "calib/camera_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/rng.h"
#include "render/camera_response.h"

namespace ringsim {
namespace {

constexpr double kGaussian1090 = 2.5631;  // 10-90 % rise of a Gaussian edge, in sigma
constexpr double kBox1090Px = 0.8;        // 10-90 % rise of the pixel's box filter alone
// Squares brighter than this (or than 10 DN below saturation) are near the ceiling: clipping
// takes their noise away and bends their level, so photon transfer and the level fits leave
// them out.
constexpr double kUnclippedMaxDn = 240;
// A paper square is saturated when its noise is below this share of the darker paper
// squares' (median over those more than kSaturatedBandDn below the brightest)...
constexpr double kSaturatedNoiseShare = 0.35;
// ... and its level within this of the brightest paper square's (a JPEG can smooth a square
// that is not saturated; it cannot put it at the ceiling).
constexpr double kSaturatedBandDn = 6;
// The unclipped paper levels must span this much for the level line of step 4.
constexpr double kMinLevelSpanDn = 15;

double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// sigma whose edge rises over `width_px` (step 7); at least 0.05 px.
double SigmaForWidth(double width_px) {
  return std::max(0.05, std::sqrt(std::max(0.0, width_px * width_px - kBox1090Px * kBox1090Px)) /
                            kGaussian1090);
}

struct ToneFit {
  double gamma = 1;
  double rms = 0;
};

// Step 4's edge-profile fit on the pooled profile, binned at 0.1 px (median p per bin).
ToneFit FitTone(const std::vector<Eigen::Vector2d>& profile, double e_ink, double e_paper,
                double window_px) {
  constexpr double kBinPx = 0.1;
  std::map<int, std::vector<double>> bins;
  for (const auto& s : profile) bins[static_cast<int>(std::floor(s.x() / kBinPx))].push_back(s.y());
  std::vector<double> d, p, w;
  for (auto& [bin, values] : bins) {
    if (values.size() < 5) continue;
    d.push_back((bin + 0.5) * kBinPx);
    w.push_back(static_cast<double>(values.size()));
    p.push_back(MedianOf(values));
  }
  ToneFit best;
  double best_cost = std::numeric_limits<double>::infinity();
  double total_w = 0;
  for (double wi : w) total_w += wi;
  if (d.empty()) return best;
  for (double gamma = 0.3; gamma <= 3.0 + 1e-9; gamma += 0.05) {
    const double gi = std::pow(e_ink, 1 / gamma), gp = std::pow(e_paper, 1 / gamma);
    for (double s = 0.2; s <= std::min(3.0, window_px / 2); s += 0.02) {
      for (double d0 = -1.0; d0 <= 1.0 + 1e-9; d0 += 0.05) {
        double cost = 0;
        for (size_t i = 0; i < d.size(); ++i) {
          const double e = e_ink + (e_paper - e_ink) * Phi((d[i] - d0) / s);
          const double r = p[i] - (std::pow(e, 1 / gamma) - gi) / (gp - gi);
          cost += w[i] * r * r;
        }
        if (cost < best_cost) {
          best_cost = cost;
          best.gamma = gamma;
        }
      }
    }
  }
  best.rms = std::sqrt(best_cost / total_w);
  return best;
}

// Black and white so that levels with effective exposures alpha_paper > alpha_ink (the
// (E V)^(1/gamma) of each) come out at paper_dn and ink_dn; black >= 0.
void SolveLevels(double paper_dn, double ink_dn, double alpha_paper, double alpha_ink,
                 CameraModel* model) {
  double span = (paper_dn - ink_dn) / std::max(1e-6, alpha_paper - alpha_ink);
  double black = paper_dn - span * alpha_paper;
  if (black < 0) {  // more ink light than the reflectances allow (flare): keep paper right
    black = 0;
    span = paper_dn / std::max(1e-6, alpha_paper);
  }
  model->black_level_dn = std::min(black, 254.0);
  model->white_level_dn = std::clamp(model->black_level_dn + std::max(span, 1.0),
                                     model->black_level_dn + 1, 4096.0);
}

// Variances `v_ink`, `v_paper` at levels ink_dn < paper_dn as read^2 + gain (level - black).
void SolveNoise(double v_ink, double v_paper, double ink_dn, double paper_dn, CameraModel* model) {
  double gain = (v_paper - v_ink) / std::max(1.0, paper_dn - ink_dn);
  gain = std::clamp(gain, 0.0, 16.0);
  const double read2 = std::max(0.0, v_ink - gain * std::max(0.0, ink_dn - model->black_level_dn));
  model->shot_noise_gain_dn = gain;
  model->read_noise_dn = std::min(64.0, std::sqrt(read2));
}

// Photon-transfer points: the median level and variance of the ink squares and of the
// unclipped paper squares, each the median over photos (all paper photos when every one is
// clipped).
struct NoiseLevels {
  double ink_dn = 0, v_ink = 0, paper_dn = 0, v_paper = 0;
};
NoiseLevels NoiseAtLevels(const std::vector<BoardImageStats>& stats, double unclipped_max_dn) {
  std::vector<double> ink, v_ink, paper, v_paper, paper_all, v_paper_all;
  for (const auto& s : stats) {
    if (std::isfinite(s.noise_ink_dn)) {
      ink.push_back(s.ink_dn);
      v_ink.push_back(s.noise_ink_dn * s.noise_ink_dn);
    }
    if (std::isfinite(s.noise_paper_dn)) {
      paper_all.push_back(s.paper_dn);
      v_paper_all.push_back(s.noise_paper_dn * s.noise_paper_dn);
      if (s.paper_dn <= unclipped_max_dn) {
        paper.push_back(s.paper_dn);
        v_paper.push_back(s.noise_paper_dn * s.noise_paper_dn);
      }
    }
  }
  if (paper.empty()) {
    paper = paper_all;
    v_paper = v_paper_all;
  }
  return {MedianOf(ink), MedianOf(v_ink), MedianOf(paper), MedianOf(v_paper)};
}

// w = A + B r^2 over the edges; B = 0 unless r^2 spans >= 0.2.
Eigen::Vector2d FitWidthField(const std::vector<BoardImageStats>& stats) {
  std::vector<double> r2, width;
  for (const auto& s : stats) {
    for (const auto& e : s.edges) {
      r2.push_back(e.radius * e.radius);
      width.push_back(e.width_px);
    }
  }
  if (r2.empty()) return {0, 0};
  const auto [lo, hi] = std::minmax_element(r2.begin(), r2.end());
  if (*hi - *lo < 0.2 || r2.size() < 10) return {MedianOf(width), 0};
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < r2.size(); ++i) {
    const Eigen::Vector2d row(1, r2[i]);
    ata += row * row.transpose();
    atb += row * width[i];
  }
  return ata.ldlt().solve(atb);
}

std::vector<BoardImageStats> MeasureAll(const std::vector<BoardPhoto>& photos,
                                        const std::vector<ImageU8>& images,
                                        const CheckerboardLayout& layout,
                                        const BoardStatsOptions& options) {
  std::vector<BoardImageStats> out;
  for (size_t i = 0; i < photos.size(); ++i) {
    out.push_back(MeasureBoardImage(images[i], photos[i].view, layout, options));
  }
  return out;
}

}  // namespace

void CameraFitOptions::CheckInto(OptionCheck* c) const {
  c->Within("iterations", iterations, 0, kMaxIterations);
  stats.CheckInto(c);
  board_shape.CheckInto(c);
}

void CameraFitOptions::CheckUserOptions() const {
  OptionCheck check;
  check.Within("--iterations", iterations, 0, kMaxIterations);
  if (!check.ok()) throw Error("", check.key(), check.reason());
}

BoardStatsSummary Summarise(const std::vector<BoardImageStats>& stats) {
  std::vector<double> paper, ink, noise_paper, noise_ink, width;
  for (const auto& s : stats) {
    paper.push_back(s.paper_dn);
    ink.push_back(s.ink_dn);
    noise_paper.push_back(s.noise_paper_dn);
    noise_ink.push_back(s.noise_ink_dn);
    width.push_back(s.edge_width_px);
  }
  return {MedianOf(paper), MedianOf(ink), MedianOf(noise_paper), MedianOf(noise_ink),
          MedianOf(width)};
}

double MatchExposure(const BoardPhoto& photo, double photo_paper_dn, const CheckerboardLayout& layout,
                     const CameraModel& model, uint64_t noise_seed, const BoardStatsOptions& options,
                     int rounds) {
  const double e_paper = photo.view.scene.render.paper_reflectance;
  const double span = model.white_level_dn - model.black_level_dn;
  // Analytic: the paper squares' median fall-off, the tone curve inverted.
  const BoardImageStats ideal = MeasureBoardImage(photo.image, photo.view, layout, options);
  std::vector<double> fall_off;
  for (const auto& sq : ideal.squares) {
    if (!sq.black) fall_off.push_back(CameraModelVignetting(model, sq.radius));
  }
  const double v = fall_off.empty() ? 1.0 : MedianOf(fall_off);
  auto linear = [&](double dn) {
    return std::pow(std::clamp((dn - model.black_level_dn) / span, 1e-4, 1.0), model.gamma);
  };
  double exposure = std::clamp(linear(photo_paper_dn) / (e_paper * v), 1e-3, 1e3);
  for (int round = 0; round < rounds; ++round) {
    const ImageU8 twin =
        ApplyCameraModel(photo.view.reflectance, photo.view.scene.camera, model, noise_seed, exposure);
    const double twin_paper = MeasureBoardImage(twin, photo.view, layout, options).paper_dn;
    if (!std::isfinite(twin_paper)) break;
    exposure = std::clamp(exposure * linear(photo_paper_dn) / linear(twin_paper), 1e-3, 1e3);
  }
  return exposure;
}

namespace {

// The fit's fixed inputs: the photos' camera and the board's two printed reflectances.
struct FitContext {
  const std::vector<BoardPhoto>& photos;
  const CheckerboardLayout& layout;
  const CameraFitOptions& options;
  const CameraIntrinsics& camera;
  double e_paper = 0, e_ink = 0;
};

// Step 1.
std::vector<BoardImageStats> MeasurePhotos(const FitContext& fit) {
  std::vector<ImageU8> images;
  for (const auto& p : fit.photos) images.push_back(p.image);
  return MeasureAll(fit.photos, images, fit.layout, fit.options.stats);
}

// Step 2.
void FitJpegQuality(const std::vector<BoardPhoto>& photos, CameraFitSummary* summary) {
  std::map<int, int> votes;
  for (const auto& p : photos) {
    if (p.jpeg) ++votes[p.jpeg->quality];
  }
  if (votes.empty()) return;
  CameraModel& model = summary->model;
  model.jpeg_quality = std::max_element(votes.begin(), votes.end(), [](auto a, auto b) {
                         return a.second < b.second;
                       })->first;
  for (const auto& p : photos) {
    if (p.jpeg && p.jpeg->quality == model.jpeg_quality) summary->jpeg_table_error = p.jpeg->table_error;
  }
}

// Step 3. Returns the highest level the later steps take as unclipped.
double FitSaturation(const std::vector<BoardImageStats>& measured, CameraFitSummary* summary) {
  double top = 0;  // saturation is a ceiling: saturated squares pile up at the top
  for (const auto& s : measured) {
    for (const auto& sq : s.squares) {
      if (!sq.black) top = std::max(top, sq.median_dn);
    }
  }
  std::vector<double> below_noise, near_top;
  for (const auto& s : measured) {
    for (const auto& sq : s.squares) {
      if (sq.black) continue;
      if (sq.median_dn < top - kSaturatedBandDn) below_noise.push_back(sq.noise_dn);
    }
  }
  const double reference = MedianOf(below_noise);  // NaN without darker paper squares
  for (const auto& s : measured) {
    for (const auto& sq : s.squares) {
      if (!sq.black && sq.median_dn >= top - kSaturatedBandDn &&
          sq.noise_dn < kSaturatedNoiseShare * reference) {
        near_top.push_back(sq.median_dn);
      }
    }
  }
  summary->saturated_squares = static_cast<int>(near_top.size());
  if (below_noise.size() >= 3 && near_top.size() >= 3) {
    summary->model.saturation_dn = std::min(255.0, MedianOf(near_top));
  }
  return std::min(kUnclippedMaxDn, summary->model.saturation_dn - 10);
}

// Step 4, the line over the photos' (paper, ink) levels: true when they span enough to give
// (black, gamma).
bool FitLevelLine(const std::vector<BoardImageStats>& measured, double ratio, double unclipped_max_dn,
                  CameraModel* model) {
  std::vector<std::pair<double, double>> levels;  // (paper, ink) of unclipped photos
  for (const auto& s : measured) {
    if (s.paper_dn <= unclipped_max_dn && std::isfinite(s.ink_dn)) levels.emplace_back(s.paper_dn, s.ink_dn);
  }
  double lo = 255, hi = 0;
  for (const auto& [p, i] : levels) {
    lo = std::min(lo, p);
    hi = std::max(hi, p);
  }
  if (levels.size() < 3 || hi - lo < kMinLevelSpanDn) return false;
  // ink = black + (paper - black) k, k = ratio^(1 / gamma): a line over the photos.
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  for (const auto& [p, i] : levels) {
    const Eigen::Vector2d row(1, p);
    ata += row * row.transpose();
    atb += row * i;
  }
  const Eigen::Vector2d line = ata.ldlt().solve(atb);
  double k = line[1], black = k < 1 ? line[0] / (1 - k) : -1;
  if (!(black >= 0) || !(k > 0 && k < 1)) {  // through the origin: black 0
    double num = 0, den = 0;
    for (const auto& [p, i] : levels) {
      num += p * i;
      den += p * p;
    }
    k = std::clamp(num / den, 1e-3, 0.99);
    black = 0;
  }
  model->gamma = std::clamp(std::log(ratio) / std::log(k), 0.2, 5.0);
  model->black_level_dn = std::min(black, 200.0);
  return true;
}

// Step 4: the tone curve, from the levels when the photos' exposures differ, else from the
// edge profile; then black and white.
void FitToneCurve(const FitContext& fit, const std::vector<BoardImageStats>& measured,
                  double unclipped_max_dn, CameraFitSummary* summary) {
  CameraModel& model = summary->model;
  std::vector<Eigen::Vector2d> profile;
  for (const auto& s : measured) profile.insert(profile.end(), s.profile.begin(), s.profile.end());
  const ToneFit tone = FitTone(profile, fit.e_ink, fit.e_paper, fit.options.stats.edge_window_px);
  summary->profile_gamma = tone.gamma;
  summary->tone_rms = tone.rms;
  model.gamma = tone.gamma;
  summary->levels_from_exposures = FitLevelLine(measured, fit.e_ink / fit.e_paper, unclipped_max_dn, &model);
  if (!summary->levels_from_exposures) {
    SolveLevels(summary->photo.paper_dn, summary->photo.ink_dn, std::pow(fit.e_paper, 1 / model.gamma),
                std::pow(fit.e_ink, 1 / model.gamma), &model);
  } else {
    model.white_level_dn = model.black_level_dn + (summary->photo.paper_dn - model.black_level_dn) /
                                                      std::pow(fit.e_paper, 1 / model.gamma);
  }
}

// Step 5, then white again at the squares' median fall-off (white refers to r = 0 and to the
// median photo's exposure).
void FitFallOff(const FitContext& fit, const std::vector<BoardImageStats>& measured,
                double unclipped_max_dn, CameraFitSummary* summary) {
  CameraModel& model = summary->model;
  struct Point {
    size_t photo;
    double r2, u;
  };
  std::vector<Point> points;
  for (size_t i = 0; i < measured.size(); ++i) {
    for (const auto& sq : measured[i].squares) {
      if (sq.black || sq.median_dn > unclipped_max_dn) continue;
      const double x = (sq.median_dn - model.black_level_dn) / (model.white_level_dn - model.black_level_dn);
      if (x > 0) points.push_back({i, sq.radius * sq.radius, std::pow(x, model.gamma)});
    }
  }
  double k2 = 0;
  std::vector<double> c(measured.size(), 1.0);
  double r2_lo = 1, r2_hi = 0;
  for (const auto& p : points) {
    r2_lo = std::min(r2_lo, p.r2);
    r2_hi = std::max(r2_hi, p.r2);
  }
  if (points.size() >= 10 && r2_hi - r2_lo >= 0.05) {
    for (int round = 0; round < 20; ++round) {  // alternate c_photo and k2 (bilinear)
      std::vector<double> sum(measured.size(), 0), count(measured.size(), 0);
      for (const auto& p : points) {
        sum[p.photo] += p.u / (1 + k2 * p.r2);
        count[p.photo] += 1;
      }
      for (size_t i = 0; i < c.size(); ++i) c[i] = count[i] > 0 ? sum[i] / count[i] : 1.0;
      double num = 0, den = 0;
      for (const auto& p : points) {
        num += p.r2 * (p.u / c[p.photo] - 1);
        den += p.r2 * p.r2;
      }
      k2 = std::clamp(num / den, -0.9, 0.5);
    }
  }
  double ss = 0;
  for (const auto& p : points) {
    const double r = p.u / (c[p.photo] * (1 + k2 * p.r2)) - 1;
    ss += r * r;
  }
  summary->vignetting_rms = points.empty() ? 0 : std::sqrt(ss / points.size());
  model.vignetting_k2 = k2;
  std::vector<double> fall_off;
  for (const auto& p : points) fall_off.push_back(1 + k2 * p.r2);
  const double v = fall_off.empty() ? 1.0 : MedianOf(fall_off);
  model.white_level_dn = std::clamp(model.black_level_dn + (summary->photo.paper_dn - model.black_level_dn) /
                                                               std::pow(fit.e_paper * v, 1 / model.gamma),
                                    model.black_level_dn + 1, 4096.0);
}

double ModelVariance(const CameraModel& model, double level) {
  return model.read_noise_dn * model.read_noise_dn +
         model.shot_noise_gain_dn * std::max(0.0, level - model.black_level_dn);
}

// Step 6. Returns the photos' photon-transfer points (step 8 scales the model at them).
NoiseLevels FitNoise(const std::vector<BoardImageStats>& measured, double unclipped_max_dn,
                     CameraFitSummary* summary) {
  CameraModel& model = summary->model;
  const NoiseLevels photo_noise = NoiseAtLevels(measured, unclipped_max_dn);
  SolveNoise(photo_noise.v_ink, photo_noise.v_paper, photo_noise.ink_dn, photo_noise.paper_dn, &model);
  // How well one line holds each photo's own (level, variance) points.
  double ss = 0;
  int n = 0;
  auto add = [&](double level, double noise) {
    if (!std::isfinite(noise)) return;
    ss += std::pow(noise * noise - ModelVariance(model, level), 2);
    ++n;
  };
  for (const auto& s : measured) {
    add(s.ink_dn, s.noise_ink_dn);
    if (s.paper_dn <= unclipped_max_dn) add(s.paper_dn, s.noise_paper_dn);
  }
  summary->noise_rms_dn2 = n > 0 ? std::sqrt(ss / n) : 0;
  return photo_noise;
}

// Step 7. Returns the photos' width field [A, B] (step 8 matches the twins' to it).
Eigen::Vector2d FitBlur(const std::vector<BoardImageStats>& measured, CameraFitSummary* summary) {
  const Eigen::Vector2d field = FitWidthField(measured);
  summary->width_slope_px = field[1];
  summary->model.psf_sigma_px = SigmaForWidth(field[0]);
  summary->model.psf_sigma_edge_px = SigmaForWidth(field[0] + field[1]);
  return field;
}

// Step 8's twins: each fit photo rendered through the model at its matched exposure, then
// measured like the photos (their exposures into summary->exposures).
std::vector<BoardImageStats> RenderAndMeasureTwins(const FitContext& fit,
                                                   const std::vector<BoardImageStats>& measured,
                                                   CameraFitSummary* summary) {
  std::vector<ImageU8> twins;
  for (size_t i = 0; i < fit.photos.size(); ++i) {
    const uint64_t seed = DeriveSeed(fit.options.noise_seed, i);
    summary->exposures[i] = MatchExposure(fit.photos[i], measured[i].paper_dn, fit.layout, summary->model,
                                          seed, fit.options.stats, /*rounds=*/2);
    twins.push_back(ApplyCameraModel(fit.photos[i].view.reflectance, fit.camera, summary->model, seed,
                                     summary->exposures[i]));
  }
  return MeasureAll(fit.photos, twins, fit.layout, fit.options.stats);
}

// One round of step 8: black (and gamma), noise and blur corrected by photo / twin.
void RefineRound(const FitContext& fit, const std::vector<BoardImageStats>& measured,
                 const std::vector<BoardImageStats>& twin, const NoiseLevels& photo_noise,
                 const Eigen::Vector2d& field, double unclipped_max_dn, CameraFitSummary* summary) {
  CameraModel& model = summary->model;
  const double ratio = fit.e_ink / fit.e_paper;
  // Ink: the twins' paper matches by exposure; move black so that ink follows
  // (ink = black + (paper - black) k, d ink / d black = 1 - k).
  std::vector<double> ink_error;
  for (size_t i = 0; i < twin.size(); ++i) ink_error.push_back(measured[i].ink_dn - twin[i].ink_dn);
  const double k = std::pow(ratio, 1 / model.gamma);
  const double new_black = model.black_level_dn + MedianOf(ink_error) / (1 - k);
  model.black_level_dn = std::clamp(new_black, 0.0, 200.0);
  if (new_black < 0) {
    // Black cannot go below 0: the rest of the ink error goes into the tone curve
    // (d ink / d k = paper - black at black 0).
    const double rest = -new_black * (1 - k);
    const double k_new = std::clamp(k - rest / std::max(1.0, summary->photo.paper_dn), 1e-3, 0.99);
    model.gamma = std::clamp(std::log(ratio) / std::log(k_new), 0.2, 5.0);
  }
  model.white_level_dn = std::max(model.white_level_dn, model.black_level_dn + 1);
  // Noise: the model's variance at each level, scaled by photo / twin. JPEG has a dead zone:
  // noise below its quantisation step vanishes, so the twin's noise is steep in the model's
  // near there; half steps (the square root of the ratio, at most 4x in variance) keep the
  // rounds from overshooting.
  const NoiseLevels twin_noise = NoiseAtLevels(twin, unclipped_max_dn);
  auto step = [](double v_photo, double v_twin) {
    return std::sqrt(std::clamp(v_photo / std::max(v_twin, 1e-6), 1.0 / 16, 16.0));
  };
  SolveNoise(ModelVariance(model, photo_noise.ink_dn) * step(photo_noise.v_ink, twin_noise.v_ink),
             ModelVariance(model, photo_noise.paper_dn) * step(photo_noise.v_paper, twin_noise.v_paper),
             photo_noise.ink_dn, photo_noise.paper_dn, &model);
  // Blur: the twin's width is w_t^2 = (2.563 sigma)^2 + c^2, where c (the pixel, JPEG and
  // the measurement) is what the twin shows beyond the Gaussian; keep c, solve for sigma.
  const Eigen::Vector2d twin_field = FitWidthField(twin);
  auto resolve = [](double sigma, double w_photo, double w_twin) {
    const double g = kGaussian1090 * sigma;
    const double c2 = std::max(0.01, w_twin * w_twin - g * g);
    return std::clamp(std::sqrt(std::max(0.0, w_photo * w_photo - c2)) / kGaussian1090, 0.05, 10.0);
  };
  const double photo_w_centre = field[0], photo_w_corner = field[0] + field[1];
  model.psf_sigma_px = resolve(model.psf_sigma_px, photo_w_centre, twin_field[0]);
  model.psf_sigma_edge_px =
      field[1] == 0 ? model.psf_sigma_px
                    : resolve(model.psf_sigma_edge_px, photo_w_corner, twin_field[0] + twin_field[1]);
}

// Step 8: `iterations` rounds, then the final twins' statistics.
void RefineBySimulation(const FitContext& fit, const std::vector<BoardImageStats>& measured,
                        const NoiseLevels& photo_noise, const Eigen::Vector2d& field,
                        double unclipped_max_dn, CameraFitSummary* summary) {
  summary->exposures.assign(fit.photos.size(), 1.0);
  for (int round = 0; round < fit.options.iterations; ++round) {
    const std::vector<BoardImageStats> twin = RenderAndMeasureTwins(fit, measured, summary);
    RefineRound(fit, measured, twin, photo_noise, field, unclipped_max_dn, summary);
  }
  summary->twin = Summarise(RenderAndMeasureTwins(fit, measured, summary));
}

// Step 9.
void FitBoardShapeStep(const FitContext& fit, CameraFitSummary* summary) {
  summary->board.shape.half_extent_m = CornerGridHalfWidth(fit.layout);
  if (!fit.options.fit_board_shape) return;
  std::vector<BoardCornerView> corners;
  for (const auto& p : fit.photos) corners.push_back(CornerViewOf(p.board, fit.layout));
  summary->board = FitBoardShape(corners, fit.camera, CornerGridHalfWidth(fit.layout), fit.options.board_shape);
}

}  // namespace

CameraFitSummary FitCameraModel(const std::vector<BoardPhoto>& photos,
                                const CheckerboardLayout& layout, const CameraFitOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  RINGSIM_CHECK(!photos.empty());
  const RenderOptions& render = photos[0].view.scene.render;
  const FitContext fit{photos, layout, options, photos[0].view.scene.camera, render.paper_reflectance,
                       render.ink_reflectance};
  CameraFitSummary summary;
  summary.photos = static_cast<int>(photos.size());
  const std::vector<BoardImageStats> measured = MeasurePhotos(fit);  // Step 1.
  summary.photo = Summarise(measured);
  FitJpegQuality(photos, &summary);                                        // Step 2.
  const double unclipped_max_dn = FitSaturation(measured, &summary);       // Step 3.
  FitToneCurve(fit, measured, unclipped_max_dn, &summary);                 // Step 4.
  FitFallOff(fit, measured, unclipped_max_dn, &summary);                   // Step 5.
  const NoiseLevels photo_noise = FitNoise(measured, unclipped_max_dn, &summary);  // Step 6.
  const Eigen::Vector2d field = FitBlur(measured, &summary);               // Step 7.
  RefineBySimulation(fit, measured, photo_noise, field, unclipped_max_dn, &summary);  // Step 8.
  summary.model.Check();
  FitBoardShapeStep(fit, &summary);                                        // Step 9.
  return summary;
}

}  // namespace ringsim
