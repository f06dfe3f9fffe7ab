// The ring detector's options: the presets, their ranges (CheckInto), the options of the
// small-marker pass's windows and the factory's option keys.
#include <algorithm>
#include <string>

#include "core/error.h"
#include "detector/ring_detector_stages.h"

namespace ringsim {

RingDetectorOptions RingDetectorOptions::Paper() {
  // Section 4 as written, Table 1's parameters: the recommended options (the in-class
  // defaults) with every value the paper's pipeline does differently set back.
  RingDetectorOptions o;
  o.preprocess.flood_from_origin_only = true;
  o.preprocess.skip_flat_regions = false;
  o.preprocess.skip_flat_gradient = false;
  o.preprocess.max_tile_edge_density = 1.0;
  o.segmentation.sector_width_deg = 10;
  o.segmentation.clamp_negative_gradient = true;
  o.segmentation.run_labelling = false;
  o.segmentation.split_two_sided = false;
  o.preprocess.close_gaps = false;
  o.gap_retry = false;
  o.median_retry = false;
  o.screen.min_semi_axis_px = 2;
  o.screen.min_area_px2 = 12;
  o.pairing.h_min = 1.55;
  o.pairing.h_max = 2.0;
  o.pairing.k = 0.06;
  o.pairing.delta_phi_allowance_px = 0;
  o.preprocess.blur_kernel_px = 5;
  o.preprocess.blur_sigma_px = 1.0;
  o.perspective_centres = false;
  o.subpixel.image_fit = false;
  o.subpixel.image_fit_iterations = 4;
  o.decode.max_line_distance_ratio = 0;
  o.decode.use_t_tolerance = false;
  o.decode.code_book_size = 1;
  o.decode.max_t_error = 0.03;
  o.decode.candidate_t_error = 0;
  o.decode.max_ring_size_ratio = 0;
  o.decode.min_diagonal_to_radius = 0;
  o.decode.max_diagonal_to_radius = 0;
  o.decode.min_centre_distance_to_radius = 0;
  o.decode.max_partner_distance_to_radius = 0;
  o.decode.max_diagonal_split_ratio = 0;
  o.decode.max_diagonal_ratio = 0;
  o.decode.reject_interior_centres = false;
  o.small.enabled = false;
  o.small.seed_lone_outer = false;
  o.pose_corrected_centres = false;
  o.verify.enabled = false;
  o.pose_method = PoseMethod::kEpnpLm;
  return o;
}

RingDetectorOptions RingDetectorOptions::Default() {
  return RingDetectorOptions();  // the in-class defaults (detector/ring_*.h say why each)
}

RingDetectorOptions RingDetectorOptions::Preset(const std::string& name) {
  if (name == "paper") return Paper();
  if (name == "default") return Default();
  throw Error("", "preset", "unknown ring preset '" + name + "' (expected paper or default)");
}


void SmallMarkerOptions::CheckInto(OptionCheck* c) const {
  c->Within("small.scale", scale, 2, 4);
  c->Above("small.seed_max_r_o_px", seed_max_r_o_px, 0.0);
  c->Above("small.window_radius_per_r_o", window_radius_per_r_o, 0.0);
  c->AtLeast("small.max_windows", max_windows, 1);
  c->Above("small.max_area_fraction", max_area_fraction, 0.0);
  c->AtMost("small.max_area_fraction", max_area_fraction, 1.0);
  c->AtLeast("small.always_allowed_area_px2", always_allowed_area_px2, 0);
  c->AtLeast("small.min_seeds_per_window", min_seeds_per_window, 1);
}

void RingVerifyOptions::CheckInto(OptionCheck* c) const {
  c->Above("max_centre_rms_to_radius", max_centre_rms_to_radius, 0.0);
  c->Above("max_circle_residual_to_radius", max_circle_residual_to_radius, 0.0);
  c->Above("max_fit_residual_to_radius", max_fit_residual_to_radius, 0.0);
  c->Above("max_width_ratio_error", max_width_ratio_error, 0.0);
  c->Above("max_concentricity_to_radius", max_concentricity_to_radius, 0.0);
  c->Above("max_foreign_edge_density", max_foreign_edge_density, 0.0);
  c->AtLeast("foreign_edge_margin_px", foreign_edge_margin_px, 0.0);
}

std::vector<std::tuple<const char*, double, double>> RingGates::Named(const RingVerifyOptions& o) const {
  return {{"centre_rms_to_radius", centre_rms_to_radius, o.max_centre_rms_to_radius},
          {"circle_residual_to_radius", circle_residual_to_radius, o.max_circle_residual_to_radius},
          {"fit_residual_to_radius", fit_residual_to_radius, o.max_fit_residual_to_radius},
          {"width_ratio_error", width_ratio_error, o.max_width_ratio_error},
          {"concentricity_to_radius", concentricity_to_radius, o.max_concentricity_to_radius},
          {"foreign_edge_density", foreign_edge_density, o.max_foreign_edge_density}};
}

void RingDetectorOptions::CheckInto(OptionCheck* c) const {
  c->Above("size_m", size_m, 0.0);
  c->Above("retry_max_ring_size_ratio", retry_max_ring_size_ratio, 1.0);
  c->Above("retry_max_area_fraction", retry_max_area_fraction, 0.0);
  c->AtMost("retry_max_area_fraction", retry_max_area_fraction, 1.0);
  c->AtLeast("retry_always_allowed_area_px2", retry_always_allowed_area_px2, 0);
  c->AtLeast("gap_retry_min_tilt_deg", gap_retry_min_tilt_deg, 0.0);
  c->Below("gap_retry_min_tilt_deg", gap_retry_min_tilt_deg, 90.0);
  c->AtLeast("median_retry_min_tilt_deg", median_retry_min_tilt_deg, 0.0);
  c->Below("median_retry_min_tilt_deg", median_retry_min_tilt_deg, 90.0);
  // A candidate tolerance wider than max_t_error needs the id check that applies max_t_error
  // (step 8 on the pose-corrected centres); without it, step 5 would round.
  if (decode.use_t_tolerance && decode.candidate_t_error > decode.max_t_error &&
      !(pose_corrected_centres && perspective_centres && estimate_pose)) {
    c->Fail("candidate_t_error", "must be <= max_t_error without pose_corrected_centres, got " +
                                     std::to_string(decode.candidate_t_error));
  }
  preprocess.CheckInto(c);
  segmentation.CheckInto(c);
  screen.CheckInto(c);
  pairing.CheckInto(c);
  subpixel.CheckInto(c);
  decode.CheckInto(c);
  small.CheckInto(c);
  verify.CheckInto(c);
}


RingDetectorOptions UpsampledPassOptions(const RingDetectorOptions& options, bool retry) {
  RingDetectorOptions sub = options;
  sub.small.enabled = false;
  // Lengths in pixels scale with the window: the same physical blur (sigma x scale, kernel
  // 2 k - 1: 3 -> 5 at 2x, better than 7) and centroid span along the normal; measured on
  // tests/ring_detector_test FindsSmallMarkersUnderNoise (docs/decisions.md, "Ring detector
  // stages").
  const int scale = options.small.scale;
  // The retry keeps the 1x blur (in window pixels, half the physical blur): it finds the
  // steep markers whose white gaps the scaled blur closes.
  if (sub.preprocess.blur_kernel_px > 1 && !retry) {
    sub.preprocess.blur_kernel_px = std::min(31, 2 * sub.preprocess.blur_kernel_px - 1);
    sub.preprocess.blur_sigma_px = std::min(10.0, scale * sub.preprocess.blur_sigma_px);
  }
  sub.subpixel.centroid_half_width_px = std::min(4.0, scale * sub.subpixel.centroid_half_width_px);
  // The image fit treats pixels as independent and models the edge as a box pixel's; upsampled
  // pixels are neither, and the fit is worse than none there (docs/decisions.md).
  sub.subpixel.image_fit = false;
  return sub;
}



RingDetectorOptions RingOptionsFromRequest(const DetectorRequest& request) {
  RingDetectorOptions options = RingDetectorOptions::Preset(request.preset);
  if (!(request.size_m > 0 && std::isfinite(request.size_m))) {
    throw Error("", "size_m", "must be a finite number > 0");
  }
  options.size_m = request.size_m;
  if (request.options) {
    const ConfigNode& node = *request.options;
    node.CheckKeys({"blur_kernel_px", "blur_sigma_px", "canny_low", "canny_high", "h_min", "h_max", "k",
                    "max_line_distance_px", "max_cross_ratio_error", "max_t_error", "code_book_size",
                    "candidate_t_error"});
    // Values are read without ranges here: RingDetectorOptions::CheckInto holds them, and its
    // first violation becomes the error below, with the key the user wrote.
    auto& pre = options.preprocess;
    pre.blur_kernel_px = node.Integer("blur_kernel_px", pre.blur_kernel_px);
    pre.blur_sigma_px = node.Number("blur_sigma_px", pre.blur_sigma_px);
    pre.canny_low = node.Number("canny_low", pre.canny_low);
    pre.canny_high = node.Number("canny_high", pre.canny_high);
    auto& pair = options.pairing;
    pair.h_min = node.Number("h_min", pair.h_min);
    pair.h_max = node.Number("h_max", pair.h_max);
    pair.k = node.Number("k", pair.k);
    auto& dec = options.decode;
    dec.max_line_distance_px = node.Number("max_line_distance_px", dec.max_line_distance_px);
    dec.max_cross_ratio_error = node.Number("max_cross_ratio_error", dec.max_cross_ratio_error);
    dec.max_t_error = node.Number("max_t_error", dec.max_t_error);
    dec.code_book_size = node.Integer("code_book_size", dec.code_book_size);
    dec.candidate_t_error = node.Number("candidate_t_error", dec.candidate_t_error);
    OptionCheck check;
    options.CheckInto(&check);
    if (!check.ok()) throw node.MakeError(check.key(), check.reason());
  }
  ThrowIfInvalid(options);
  return options;
}

}  // namespace ringsim
