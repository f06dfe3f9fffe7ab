// Ground truth of a rendered frame: MakeFrameTruth builds the typed FrameTruth
// (render/frame_truth.h) from the scene; FrameTruthToJson writes it as the frame label of
// DESIGN §5 (schema ringsim.frame/1).
//
// Beyond the contract (never renamed): per keypoint "in_image"; per marker
// "sheet_half_extent_m"; top level "render", "background", "scene_file". With Scene::arm: top
// level "arm": {"name", "file", "marker_index", "joints_deg" (commanded), "noise_seed",
// "commanded": {"cam_from_marker"}, "actual": {"cam_from_marker"}} (poses as the markers'; the
// marker's own cam_from_marker is the actual one), and the carried marker gets
// "arm_cam_from_marker" (the commanded pose, what the arm reports). With meshes: top level
// "meshes" ([{"file", "meshes"}]) and "cam_from_world".
#pragma once

#include <nlohmann/json.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "render/frame_truth.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace ringsim {

// Fraction of each marker's printed sheet (by area on the sheet) that the camera sees:
// the sheet is sampled at grid x grid cell centres; a sample counts when it faces the
// camera (the printed side), projects inside the image, and the chief ray toward it meets
// this sheet first (no other marker, mesh or background plane in front, decided as the
// renderer does: EmbreeScene::Trace). Resolution 1/grid^2;
// independent of the image resolution and of the renderer's sampling.
// Rejected alternative: counting rendered marker-index pixels against the analytic
// projected area, which needs the projected area of a sheet clipped by the image and the
// lens model's valid radius, and is quantised by the pixels of small markers.
// Work is bounded: with many markers the grid shrinks so that markers * grid^2 stays within
// kVisibleFractionRays (never below 8 x 8), so a scene of 10^4 markers costs what 400 do.
constexpr int64_t kVisibleFractionRays = int64_t{4} << 20;
std::vector<double> VisibleFractions(const Scene& scene, int grid = 100);

struct FrameLabelInfo {
  std::string image;                   // image file name as written beside the label
  uint64_t seed = 0;                   // the frame's seed
  std::optional<double> exposure_us;   // null for the ideal render (no exposure modelled)
  std::vector<double> visible_fraction;  // per marker, VisibleFractions()
  RenderOptions render;                // recorded under "render"
};

FrameTruth MakeFrameTruth(const Scene& scene, const FrameLabelInfo& info);
// FrameTruthToJson(MakeFrameTruth(scene, info)): the label file's JSON (tests, benchmarks).
nlohmann::json MakeFrameLabel(const Scene& scene, const FrameLabelInfo& info);

}  // namespace ringsim
