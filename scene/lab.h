// The lab's error sources: what a real lab adds to an ideal render, each one
// a sub-section of an experiment's `lab:` key (validate/experiment.h), each OFF unless its
// sub-section is present, so an experiment without `lab:` renders and measures exactly as
// before. docs/lab.md gives each default value with its source.
//
//   lab:                                  # or lab: ../lab/paper_lab.yaml (a file holding lab:)
//     calibration: {views: 15, squares: [10, 7], board_fraction: 0.5, distance_m: 0,
//                   max_tilt_deg: 30, fix_k3: true, seed: 1}
//         # the detector is given the intrinsics cv::calibrateCamera recovers from `views`
//         # rendered views of a board (squares x by y, filling board_fraction of the image
//         # width at distance_m; 0: the lens's focus distance, else 2 m) seen by the same
//         # camera (its optics, sensor, camera model), not the true intrinsics
//     print_scale: {error: 0.001}         # printed size = nominal * (1 + error); the detector
//                                         # is told the nominal size; (-0.5, 0.5)
//     sheet: {bow_mm: 0.5, bow_axis_deg: 0, wave_amplitude_mm: 0, wave_period_mm: 50}
//         # the sheet is not flat: height above its plane (toward the camera)
//         #   h(x', y') = bow_mm (1 - (x' / hx)^2) + wave_amplitude_mm sin(2 pi y' / period)
//         # with (x', y') the sheet coordinates turned by bow_axis_deg, hx the half extent
//     illumination: {gradient: 0.1, angle_deg: 0}
//         # light falls off across the image: factor 1 + gradient * (u cos a + v sin a), u, v the
//         # pixel's offset from the principal point over the half width / half height
//     vignetting: {k2: -0.1, k4: 0}       # extra fall-off 1 + k2 r^2 + k4 r^4 (r as in
//                                         # scene/camera_model.h), beside the lens's cos^4
//     hand_eye: {translation_mm: 0.5, rotation_deg: 0.05, seed: 1}
//         # the arm's base-to-camera transform is off by a fixed rigid error of exactly these
//         # sizes (directions drawn once from seed): what the arm reports (the label's
//         # arm_cam_from_marker) is E * commanded, E = cam_est_from_cam
//     jpeg: {quality: 90}                 # the image is JPEG-compressed at this IJG quality
//                                         # [1, 100] before detection
//     repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
//         # the arm puts the board off its commanded pose by a fresh draw per frame: each
//         # camera-frame translation component and each component of the rotation vector
//         # (about the board's origin) normal with these sigmas; the arm reports the commanded pose
//     vibration: {translation_sigma_mm: 0.016, rotation_sigma_deg: 0.003}
//         # the camera mount shakes: the camera stands off its nominal pose by a fresh rigid
//         # draw per frame (camera-frame components, rotation about the optical centre, normal
//         # with these sigmas); the whole scene moves in the camera frame, nothing reports it
//     focus_drift: {image_shift_sigma_um: 3}
//         # the lens's image distance is off its focused value by a fresh normal draw per
//         # frame (thermal drift of the barrel); the focus distance follows by the thin-lens
//         # law. Needs the scene's optics (no optics: no depth of field to drift)
//     temporal_noise: {sigma_dn: 2.5}
//         # zero-mean normal noise of this sigma (8-bit DN), fresh per pixel and frame, on the
//         # 8-bit image the detector sees (after the sensor model, before JPEG), rounded and
//         # clipped to [0, 255]
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/config.h"
#include "core/image.h"
#include "core/rigid3d.h"
#include "scene/marker_model.h"

namespace ringsim {

struct LabCalibration {
  int views = 15;                 // rendered board views, [3, 200]
  int squares_x = 10;             // board squares (inner corners one fewer), [3, 40]
  int squares_y = 7;              // [3, 40]; squares_x != squares_y (orientation)
  double board_fraction = 0.5;    // board width over image width at distance_m, (0, 1]
  double distance_m = 0;          // board distance, m, >= 0; 0: focus distance or 2 m
  double max_tilt_deg = 30;       // views tilt up to this about x and y, deg, [0, 60]
  bool fix_k3 = true;             // cv::CALIB_FIX_K3 (k3 is poorly constrained by a board)
  uint64_t seed = 1;              // poses and render noise of the views
};

struct LabPrintScale {
  double error = 0;  // printed / nominal - 1, (-0.5, 0.5)
};

struct LabSheet {
  double bow_mm = 0;             // bow height at the sheet's centre line, mm, [-50, 50]
  double bow_axis_deg = 0;       // the bow's axis (deg from the sheet's y axis)
  double wave_amplitude_mm = 0;  // mm, [0, 50]
  double wave_period_mm = 50;    // mm, > 0
};

struct LabIllumination {
  double gradient = 0;   // relative illumination change from the centre to the half width, [-0.9, 0.9]
  double angle_deg = 0;  // direction of the fall-off in the image (0: +x, 90: +y)
};

struct LabVignetting {
  double k2 = 0;  // [-1, 1]
  double k4 = 0;  // [-1, 1]; 1 + k2 + k4 > 0
};

struct LabHandEye {
  double translation_mm = 0;  // |t_E|, mm, >= 0
  double rotation_deg = 0;    // angle of R_E, deg, [0, 10]
  uint64_t seed = 1;          // directions of t_E and the axis of R_E
};

struct LabJpeg {
  int quality = 90;  // IJG quality, [1, 100]
};

// A per-frame rigid scatter: each translation component and each rotation-vector component
// normal with these sigmas (repeatability of the arm, vibration of the camera mount).
struct LabPoseScatter {
  double translation_sigma_mm = 0;  // per camera-frame axis, mm, [0, 100]
  double rotation_sigma_deg = 0;    // per rotation-vector component, deg, [0, 10]
};

struct LabFocusDrift {
  double image_shift_sigma_um = 0;  // sigma of the image distance's offset, um, [0, 1000]
};

struct LabTemporalNoise {
  double sigma_dn = 0;  // per pixel, 8-bit DN, [0, 50]
};

// Every source, nullopt: off.
struct LabOptions {
  std::optional<LabCalibration> calibration;
  std::optional<LabPrintScale> print_scale;
  std::optional<LabSheet> sheet;
  std::optional<LabIllumination> illumination;
  std::optional<LabVignetting> vignetting;
  std::optional<LabHandEye> hand_eye;
  std::optional<LabJpeg> jpeg;
  std::optional<LabPoseScatter> repeatability;
  std::optional<LabPoseScatter> vibration;
  std::optional<LabFocusDrift> focus_drift;
  std::optional<LabTemporalNoise> temporal_noise;

  bool Any() const;
  // The sources that are on, by their key, in the order of LabSourceNames().
  std::vector<std::string> On() const;
  // This with only the sources in `keep` on.
  LabOptions Only(const std::vector<std::string>& keep) const;
};

// calibration, print_scale, sheet, illumination, vignetting, hand_eye, jpeg, repeatability,
// vibration, focus_drift, temporal_noise.
const std::vector<std::string>& LabSourceNames();

// `node` is the lab map, or a string naming a file (relative to node's file) whose top-level
// `lab:` is read. Throws Error(file, "lab.<source>.<key>", ...) on anything wrong.
LabOptions ParseLabSection(const ConfigNode& node);

// Each source that is on, with its values by their keys (labels, summary.json).
nlohmann::json LabToJson(const LabOptions& lab);

// The printed marker: `base` scaled by 1 + print_scale and drawn on a sheet of height
// h(x, y) (LabSheet) as seen from `camera_in_marker` (the camera centre in the marker frame:
// a ray meets the raised sheet before it reaches the plane, at
//   q = p - h(q) / c_z (p - c_xy), solved by fixed-point iteration,
// and sees the ink printed at q). Keypoints are the printed points, raised by h. Either part
// may be absent. The marker frame stays the nominal sheet's (what the truth pose refers to).
std::shared_ptr<const MarkerModel> MakePrintedMarker(std::shared_ptr<const MarkerModel> base,
                                                     const std::optional<LabPrintScale>& scale,
                                                     const std::optional<LabSheet>& sheet,
                                                     const Eigen::Vector3d& camera_in_marker_m);
// h(p) of the sheet (m) at sheet point p (m), for a sheet of half extent `half_extent_m`.
double SheetHeight(const LabSheet& sheet, const Eigen::Vector2d& half_extent_m, const Eigen::Vector2d& p_m);

// The light field of illumination and vignetting at pixel (x, y): the factor on radiance.
double LabLightFactor(const std::optional<LabIllumination>& illumination,
                      const std::optional<LabVignetting>& vignetting, const CameraIntrinsics& camera,
                      double x, double y);
// Multiplies `radiance` by LabLightFactor per pixel.
void ApplyLabLight(const std::optional<LabIllumination>& illumination,
                   const std::optional<LabVignetting>& vignetting, const CameraIntrinsics& camera,
                   ImageF* radiance);

// E = cam_est_from_cam of a hand-eye error: |t| = translation_mm, angle = rotation_deg exactly,
// directions uniform on the sphere from `seed`.
Rigid3d HandEyeError(const LabHandEye& hand_eye);

// A rigid draw of `scatter` from `seed`: translation components (m) and rotation-vector
// components normal with its sigmas.
Rigid3d DrawPoseScatter(const LabPoseScatter& scatter, uint64_t seed);

// The per-frame pose sources (repeatability, vibration) as one camera-frame motion M: each
// marker's actual pose is M * its nominal cam_from_marker. Repeatability turns and shifts the
// board about its origin (cam_from_board' = (R q, t + dt)); vibration moves the camera
// (M = V * ...). Identity when neither is on. Each draw has its own stream of `frame_seed`.
Rigid3d LabFrameMotion(const LabOptions& lab, uint64_t frame_seed, const Rigid3d& cam_from_board);

// The focus distance (m) after the drift drawn from `frame_seed`: image distance
// v = f s / (s - f) moves by the draw, s' = f v' / (v' - f). `s` when the draw leaves v' <= f.
double DriftedFocusDistance(const LabFocusDrift& drift, double focal_length_mm, double focus_distance_m,
                            uint64_t frame_seed);

// `image` with the temporal noise of `noise` drawn from `frame_seed` added, rounded, clipped.
ImageU8 AddTemporalNoise(const ImageU8& image, const LabTemporalNoise& noise, uint64_t frame_seed);

}  // namespace ringsim
