#include "validate/experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/camera_io.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/rng.h"
#include "detector/detector.h"
#include "scene/randomize.h"
#include "validate/command_detector.h"

namespace ringsim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// [a-z0-9_]+: experiment names and user detector names, which become folder and column names.
bool IsLowerIdentifier(const std::string& text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
           return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
         });
}

uint64_t Fnv1a(const std::string& bytes, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::vector<double> AxisValues(const ConfigNode& sweep, const std::string& key) {
  const ConfigNode node = sweep.Child(key);
  if (node.IsSequence()) {
    std::vector<double> v = sweep.Numbers(key);
    if (v.empty()) throw sweep.MakeError(key, "needs at least one value");
    return v;
  }
  if (!node.IsMap()) throw sweep.MakeError(key, "expected a list or {from, to, step}");
  node.CheckKeys({"from", "to", "step"});
  const double from = node.Number("from"), to = node.Number("to");
  const double step = node.Number("step", std::nullopt, 0, std::numeric_limits<double>::infinity(), true);
  if (to < from) throw node.MakeError("to", "must be >= from");
  // In double first: (to - from) / step can be far beyond int64 (from 0 to 1e300 in steps of
  // 10), and a cast of it would wrap to a count of 0 values.
  const double count = std::floor((to - from) / step + 1e-9) + 1;
  if (!(count <= 100000)) throw node.MakeError("step", "gives more than 100000 values");
  const int64_t n = static_cast<int64_t>(count);
  std::vector<double> v;
  for (int64_t i = 0; i < n; ++i) v.push_back(from + i * step);
  return v;
}

// The range of each axis, checked on every value before the first frame: poses within
// +-10^6 m (docs/decisions.md), a marker in front of the camera, a marker size within the
// checkerboard's (0, 10^6] mm, an exposure up to 1000 s.
void CheckAxisRange(const ConfigNode& sweep, const SweepAxis& axis) {
  for (size_t i = 0; i < axis.values.size(); ++i) {
    const double v = axis.values[i];
    struct Range {
      const char* axis;
      double lo, hi;
      bool lo_open, hi_open;
      const char* text;
    };
    static const Range kRanges[] = {
        {"distance_m", 0, 1e6, true, false, "in (0, 10^6] m"},
        {"exposure_us", 0, 1e9, false, false, "in [0, 10^9] us"},
        {"size_mm", 0, 1e6, true, false, "in (0, 10^6] mm"},
        {"yaw_deg", -90, 90, true, true, "in (-90, 90) deg"},
        {"pitch_deg", -90, 90, true, true, "in (-90, 90) deg"},
        {"roll_deg", -360, 360, false, false, "in [-360, 360] deg"},
        {"offset_x_mm", -1e9, 1e9, false, false, "in [-10^9, 10^9] mm"},
        {"offset_y_mm", -1e9, 1e9, false, false, "in [-10^9, 10^9] mm"},
    };
    bool ok = std::isfinite(v);
    std::string range = "finite";
    for (const Range& r : kRanges) {
      if (axis.name != r.axis) continue;
      ok = ok && (r.lo_open ? v > r.lo : v >= r.lo) && (r.hi_open ? v < r.hi : v <= r.hi);
      range = r.text;
    }
    if (!ok) {
      std::ostringstream what;
      what << "value " << v << " out of range (must be " << range << ")";
      throw sweep.MakeError(axis.name + (sweep.Child(axis.name).IsSequence() ? "[" + std::to_string(i) + "]" : ""),
                            what.str());
    }
  }
}

// A `{name, command, family, timeout_s}` entry: a user's program speaking the protocol of
// validate/command_detector.h. It runs in the experiment file's folder (the working
// directory for `--detectors`), so its relative paths mean what they mean beside the file;
// no word is rewritten.
ExperimentDetector ParseCommandDetector(const ConfigNode& d, const std::string& config_base,
                                        const std::vector<std::string>& registry_names) {
  d.CheckKeys({"name", "command", "family", "timeout_s"});
  ExperimentDetector ed;
  ed.name = d.String("name");
  if (!IsLowerIdentifier(ed.name)) throw d.MakeError("name", "expected [a-z0-9_]+, got '" + ed.name + "'");
  if (std::find(registry_names.begin(), registry_names.end(), ed.name) != registry_names.end()) {
    throw d.MakeError("name", "'" + ed.name + "' is a built-in detector's name; give the command its own");
  }
  ed.label = ed.name;
  CommandDetectorOptions options;
  const ConfigNode command = d.Child("command");
  if (!command.IsSequence()) {
    throw d.MakeError("command", "expected a list of words, e.g. [python3, my_detector.py]");
  }
  for (const ConfigNode& word : command.Elements()) {
    if (!word.IsScalar()) throw Error(word.file(), word.key_path(), "expected a word (a string)");
    options.command.push_back(word.yaml().as<std::string>());
  }
  options.family = d.String("family");
  options.timeout_s = d.Number("timeout_s", 10.0, 0, 86400, /*min_exclusive=*/true);
  if (!config_base.empty()) {
    options.working_dir =
        std::filesystem::absolute(std::filesystem::path(config_base)).parent_path().lexically_normal().string();
  }
  options.file = d.file();
  options.key = d.key_path();
  ThrowIfInvalid(options, options.file);
  ed.family = options.family;
  ed.source = "command: " + options.Words();
  ed.make = MakeCommandDetectorFactory(options);
  return ed;
}

// A `config:` entry: a --detector-config file (configs/detectors/), as `ringsim detect` and
// `ringsim bench` take it, relative to `config_base`; its `detector:` key may stand in for
// `name`.
void ReadDetectorConfigEntry(const ConfigNode& d, const std::string& config_base, ExperimentDetector* ed) {
  if (ed->options) throw d.MakeError("config", "give either options or config, not both");
  DetectorConfigFile config;
  try {
    config = LoadDetectorConfigFile(ResolvePath(config_base, d.String("config")));
  } catch (const Error& err) {
    throw Error(d.file(), d.key_path() + ".config", err.what());
  }
  ed->options = config.options;
  ed->name = d.Has("name") ? d.String("name") : config.detector;
  if (ed->name.empty()) throw d.MakeError("config", "the file has no 'detector:' key; give name");
  if (!config.detector.empty() && config.detector != ed->name) {
    throw d.MakeError("config", "the file is for detector '" + config.detector + "', not '" + ed->name + "'");
  }
}

// A built-in detector's entry: `ring_paper` as `--detector` spells it (old spellings such as
// ring-paper and ring:paper warn), or {name, preset, label, options | config}.
ExperimentDetector ParseBuiltInDetector(const ConfigNode& d, const std::string& config_base,
                                        std::vector<std::string>* warnings) {
  ExperimentDetector ed;
  if (d.IsScalar()) {
    const DetectorSpec spec = ParseDetectorSpec(d.yaml().as<std::string>(), d.file(), d.key_path(), warnings);
    ed.name = spec.name;
    ed.preset = spec.preset;
    return ed;
  }
  d.CheckKeys({"name", "preset", "label", "options", "config"});
  ed.preset = d.String("preset", "default");
  ed.label = d.String("label", "");
  if (auto o = d.FindChild("options")) ed.options = *o;
  if (d.Has("config")) {
    ReadDetectorConfigEntry(d, config_base, &ed);
    return ed;
  }
  const DetectorSpec spec = ParseDetectorSpec(d.String("name"), d.file(), d.KeyPath("name"), warnings);
  ed.name = spec.name;
  if (spec.preset != "default") {
    if (d.Has("preset") && ed.preset != spec.preset) {
      throw d.MakeError("preset", "'" + ed.preset + "' contradicts name '" + spec.label + "'");
    }
    ed.preset = spec.preset;
  }
  return ed;
}

// A built-in detector's name is in the registry; its label defaults to the name (+ "_" +
// preset when not the default).
void CheckBuiltInName(const ConfigNode& d, const std::vector<std::string>& names, ExperimentDetector* ed) {
  if (std::find(names.begin(), names.end(), ed->name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(d.file(), d.key_path(), "unknown detector '" + ed->name + "' (known: " + list + ")");
  }
  if (ed->label.empty()) ed->label = ed->preset == "default" ? ed->name : ed->name + "_" + ed->preset;
}

// Bad presets and options fail here, before any frame.
void CheckBuiltInCreates(const ConfigNode& d, const ExperimentDetector& ed) {
  DetectorRequest request;
  request.name = ed.name;
  request.preset = ed.preset;
  request.options = ed.options;
  try {
    CreateDetector(request);
  } catch (const Error& err) {
    throw Error(d.file(), d.key_path(), err.what());
  }
}

// The entries of a `detectors:` list (the file's, or `--detectors`'), each checked by creating
// its detector. `config_base`: the file `config:` paths are relative to ("" for the working
// directory).
std::vector<ExperimentDetector> ParseDetectors(const ConfigNode& list, const std::string& config_base,
                                               std::vector<std::string>* warnings) {
  std::vector<ExperimentDetector> out;
  const auto names = DetectorNames();
  for (const ConfigNode& d : list.Elements()) {
    const bool command = d.IsMap() && d.Has("command");
    ExperimentDetector ed =
        command ? ParseCommandDetector(d, config_base, names) : ParseBuiltInDetector(d, config_base, warnings);
    if (!command) CheckBuiltInName(d, names, &ed);
    for (const auto& other : out) {
      if (other.label == ed.label) throw Error(d.file(), d.key_path(), "label '" + ed.label + "' used twice");
    }
    if (!command) CheckBuiltInCreates(d, ed);
    out.push_back(std::move(ed));
  }
  return out;
}

}  // namespace

const std::vector<std::string>& SweepAxisNames() {
  static const std::vector<std::string> names = {"distance_m", "yaw_deg", "pitch_deg", "roll_deg",
                                                 "exposure_us", "size_mm", "offset_x_mm",
                                                 "offset_y_mm", "camera"};
  return names;
}

int64_t Experiment::NumPoints() const {
  int64_t n = (trajectory ? static_cast<int64_t>(trajectory->poses.size()) : 1) * NumConditions();
  for (const auto& a : axes) n *= static_cast<int64_t>(a.values.size());
  return n;
}

int64_t Experiment::NumFrames() const {
  return NumPoints() * (together ? 1 : static_cast<int64_t>(markers.size())) * frames_per_point;
}

namespace {

// `name:` and `description:`.
void ParseNameSection(const ConfigNode& root, Experiment* e) {
  e->name = root.String("name");
  if (!IsLowerIdentifier(e->name)) throw root.MakeError("name", "expected [a-z0-9_]+");
  e->description = root.String("description", "");
}

// `paper: {section, tables}`: where the paper shows the experiment's figures.
void ParsePaperTables(const ConfigNode& root, Experiment* e) {
  const std::optional<ConfigNode> paper = root.FindChild("paper");
  if (!paper) return;
  paper->CheckKeys({"section", "tables"});
  e->paper_section = paper->String("section", "");
  e->paper_tables = ParseExperimentPaperTables(*paper, e->file);
}

// `scene:`: the base scene. Returns the camera presets' folder, configs/cameras/: beside the
// experiments' folder, or above the scene's folder (configs/scenes/ or
// configs/experiments/scenes/).
std::string ParseSceneSection(const ConfigNode& root, Experiment* e) {
  e->scene_file = ResolvePath(e->file, root.String("scene"));
  std::string presets_dir = ResolvePath(e->file, "../cameras");
  for (const char* relative : {"../cameras", "../../cameras"}) {
    if (FileExists(presets_dir)) break;
    presets_dir = ResolvePath(e->scene_file, relative);
  }
  e->base_scene = LoadSceneFile(e->scene_file, presets_dir);
  return presets_dir;
}

// One `markers:` entry: the scene's marker keys (every family's, the image read once), plus
// offset_mm.
ExperimentMarker ParseExperimentMarker(const ConfigNode& m) {
  ExperimentMarker em;
  em.key = m.key_path();
  em.spec = ParseMarkerSpec(m, {"offset_mm"});
  if (m.Has("offset_mm")) {
    const auto o = m.Numbers("offset_mm");
    if (o.size() != 2 && o.size() != 3) throw m.MakeError("offset_mm", "expected [x, y] or [x, y, z] in mm");
    for (const double v : o) {
      if (!(std::abs(v) <= 1e9)) throw m.MakeError("offset_mm", "must be within +-10^9 mm (10^6 m)");
    }
    em.offset_m = Eigen::Vector3d(o[0], o[1], o.size() == 3 ? o[2] : 0.0) * 1e-3;
  }
  return em;
}

// `markers:` and `layout:`.
void ParseMarkersSection(const ConfigNode& root, Experiment* e) {
  const ConfigNode markers = root.Child("markers");
  if (!markers.IsSequence() || markers.Elements().empty()) {
    throw root.MakeError("markers", "expected a non-empty list of marker entries");
  }
  for (const ConfigNode& m : markers.Elements()) e->markers.push_back(ParseExperimentMarker(m));
  const std::string layout = root.Choice("layout", {"separate", "together"}, std::string("separate"));
  e->together = layout == "together";
}

// `--detectors`' list: without brackets a comma list of names; with them the YAML list as
// the file writes it.
ConfigNode DetectorsOverrideList(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t");
  const std::string yaml = first != std::string::npos && text[first] == '[' ? text : "[" + text + "]";
  const ConfigNode parsed = ConfigNode::FromString(yaml, "--detectors");
  const ConfigNode list(parsed.yaml(), "", "--detectors");
  if (!list.IsSequence() || list.Elements().empty()) {
    throw Error("", "--detectors", "expected a non-empty list of detectors, got '" + text + "'");
  }
  return list;
}

// `detectors:`, or `--detectors` in its place. The file's list is checked even when
// --detectors replaces it, so the file stays valid.
void ParseDetectorsSection(const ConfigNode& root, const ExperimentOverrides& overrides, Experiment* e) {
  const ConfigNode detectors = root.Child("detectors");
  if (!detectors.IsSequence() || detectors.Elements().empty()) {
    throw root.MakeError("detectors", "expected a non-empty list");
  }
  e->detectors = ParseDetectors(detectors, e->file, &e->warnings);
  if (overrides.detectors.empty()) return;
  const ConfigNode list = DetectorsOverrideList(overrides.detectors);
  e->detectors = ParseDetectors(list, "", &e->warnings);
  YAML::Emitter flow;
  flow << YAML::Flow << list.yaml();
  e->overrides.push_back(std::string("--detectors ") + flow.c_str());
}

// The `camera:` axis: preset names in configs/cameras/ or paths relative to the experiment
// file (ResolveCameraPreset); its values index Experiment::camera_values.
SweepAxis ParseCameraAxis(const ConfigNode& sweep, const std::string& presets_dir, Experiment* e) {
  SweepAxis axis;
  axis.name = "camera";
  const ConfigNode cams = sweep.Child("camera");
  if (!cams.IsSequence() || cams.Elements().empty()) {
    throw sweep.MakeError("camera", "expected a list of camera preset names");
  }
  for (const ConfigNode& c : cams.Elements()) {
    const std::string name = c.Text("a camera preset name");
    YAML::Node preset_node;
    preset_node["preset"] = name;
    const ConfigNode section(preset_node, e->file, c.key_path());
    try {
      e->camera_values.push_back(ParseCameraSection(section, presets_dir));
    } catch (const Error& err) {
      throw Error(e->file, c.key_path(), std::string("camera preset '") + name + "': " + err.what());
    }
    CheckRenderSize(e->camera_values.back(), e->base_scene.render, e->file, c.key_path());
    axis.values.push_back(static_cast<double>(e->camera_presets.size()));
    e->camera_presets.push_back(name);
  }
  return axis;
}

// `sweep:`: its axes in the file's order.
void ParseSweepSection(const ConfigNode& root, const std::string& presets_dir, Experiment* e) {
  const std::optional<ConfigNode> sweep = root.FindChild("sweep");
  if (!sweep) return;
  sweep->CheckKeys(SweepAxisNames());
  for (const std::string& key : sweep->Keys()) {
    if (key == "camera") {
      e->axes.push_back(ParseCameraAxis(*sweep, presets_dir, e));
      continue;
    }
    SweepAxis axis;
    axis.name = key;
    axis.values = AxisValues(*sweep, key);
    CheckAxisRange(*sweep, axis);
    e->axes.push_back(axis);
  }
}

// `trajectory:`: a file of poses (scene/trajectory.h).
void ParseTrajectorySection(const ConfigNode& root, Experiment* e) {
  if (!root.Has("trajectory")) return;
  const std::string file = ResolvePath(e->file, root.String("trajectory"));
  if (!FileExists(file)) throw root.MakeError("trajectory", "no such file: " + file);
  e->trajectory = LoadTrajectoryFile(file);
  if (e->trajectory->poses.empty()) throw root.MakeError("trajectory", "has no poses");
}

// `frames_per_point:` (or the trajectory poses' own `frames`, which must then agree, or
// `--frames-per-point`), `seed:`, `save_images:`, `save_exr:`, `flip_threshold_deg:`.
void ParseFramesSection(const ConfigNode& root, const ExperimentOverrides& overrides, Experiment* e) {
  if (e->trajectory && !root.Has("frames_per_point") && !overrides.frames_per_point) {
    e->frames_per_point = e->trajectory->poses.front().frames;
    for (const auto& pose : e->trajectory->poses) {
      if (pose.frames != e->frames_per_point) {
        throw root.MakeError("trajectory", "its poses take different numbers of frames (" +
                                               std::to_string(e->frames_per_point) + ", " +
                                               std::to_string(pose.frames) + "); set frames_per_point");
      }
    }
  } else {
    e->frames_per_point = root.Integer("frames_per_point", 1, 1, 100000);
  }
  if (overrides.frames_per_point) {
    const int64_t n = *overrides.frames_per_point;
    if (n < 1 || n > 100000) {
      throw Error("", "--frames-per-point", "expected 1 to 100000 frames per point, got " + std::to_string(n));
    }
    e->frames_per_point = static_cast<int>(n);
    // First in the list, whatever the order of the flags.
    e->overrides.insert(e->overrides.begin(), "--frames-per-point " + std::to_string(n));
  }
  e->seed = static_cast<uint64_t>(root.Integer64("seed", 0, 0));
  e->save_images = root.Boolean("save_images", false);
  e->save_exr = root.Boolean("save_exr", false);
  if (e->save_exr && !e->save_images) {
    throw root.MakeError("save_exr", "needs save_images: true (the EXR sits beside each image and label in images/)");
  }
  e->flip_threshold_deg = root.Number("flip_threshold_deg", 30.0, 0, 180, true);
}

// `groups:`: a mode, or a list of axes (checked against the sweep by ValidateExperiment).
// Without the key, a trajectory's own groups.
void ParseGroupsSection(const ConfigNode& root, Experiment* e) {
  const std::optional<ConfigNode> groups = root.FindChild("groups");
  if (!groups) {
    if (e->trajectory) e->groups_mode = "trajectory";
    return;
  }
  if (!groups->IsSequence()) {
    e->groups_mode = root.Choice("groups", {"point", "frame", "none", "trajectory"});
    return;
  }
  e->groups_mode = "axes";
  for (const ConfigNode& a : groups->Elements()) e->group_axes.push_back(a.Text("an axis name"));
}

// `arm_repeatability:` and `arm:`; the former replaces the arm file's repeatability.
void ParseArmSections(const ConfigNode& root, Experiment* e) {
  if (auto repeatability = root.FindChild("arm_repeatability")) {
    repeatability->CheckKeys({"translation_sigma_mm", "rotation_sigma_deg"});
    e->arm_translation_sigma_mm = repeatability->Number("translation_sigma_mm", 0.03, 0, 1e9);  // 10^6 m
    e->arm_rotation_sigma_deg = repeatability->Number("rotation_sigma_deg", 0.003, 0, 180);
  }
  const std::optional<ConfigNode> arm = root.FindChild("arm");
  if (!arm) return;
  arm->CheckKeys({"file", "mount", "world_from_base", "world_from_cam"});
  const std::string file = ResolvePath(e->file, arm->String("file"));
  if (!FileExists(file)) throw arm->MakeError("file", "no such file: " + file);
  e->arm = LoadArmFile(file);
  if (arm->Has("mount")) {
    e->arm_mount = arm->Choice("mount", {"arm", "rail"}) == "rail" ? Mount::kRail : Mount::kArm;
  }
  if (auto n = arm->FindChild("world_from_base")) e->arm->world_from_base = ReadPoseConfig(*n);
  if (auto n = arm->FindChild("world_from_cam")) e->arm->world_from_cam = ReadPoseConfig(*n);
  if (e->arm_translation_sigma_mm) {
    e->arm->repeatability.translation_sigma_mm = *e->arm_translation_sigma_mm;
    e->arm->repeatability.rotation_sigma_deg = *e->arm_rotation_sigma_deg;
  }
}

// `lab:`, or the file `--lab` names in its place.
void ParseLabSources(const ConfigNode& root, const std::string& lab_file, Experiment* e) {
  if (!lab_file.empty()) {
    const ConfigNode lab_root = ConfigNode::LoadFile(lab_file);
    lab_root.CheckKeys({"lab"});
    e->lab = ParseLabSection(lab_root.Child("lab"));
  } else if (auto lab = root.FindChild("lab")) {
    e->lab = ParseLabSection(*lab);
  }
}

// `randomize:`, over the base scene's own `randomize:`, if any; camera presets merge with the
// scene's physics sections as the scene's own section would.
void ParseRandomizeSection(const ConfigNode& root, const std::string& presets_dir, Experiment* e) {
  if (!root.Has("randomize")) return;
  e->base_scene.randomize = std::make_shared<const RandomizeSpec>(
      ParseRandomize(root.Child("randomize"), ConfigNode::LoadFile(e->scene_file), presets_dir,
                     e->base_scene.physics.optics.has_value()));
}

// `error_budget:`, and the lab conditions the sweep points run under (one without it).
void ParseErrorBudgetSection(const ConfigNode& root, Experiment* e) {
  e->error_budget = root.Boolean("error_budget", false);
  if (e->error_budget) e->error_budget_marginals = root.Boolean("error_budget_marginals", true);
  e->conditions = e->error_budget ? ErrorBudgetConditions(e->lab, e->error_budget_marginals)
                                  : std::vector<LabCondition>{{"", e->lab}};
}

// ---- Cross-section checks (ValidateExperiment), each on the sections already parsed.

// A frame that no detector looks at has no rows, which the sweep cannot record (it stops on
// a CHECK): with the separate layout every marker's family needs a detector, with together at
// least one. Named after the list that was used: the file's or `--detectors`.
void CheckDetectorsCoverMarkers(const Experiment& e, bool detectors_overridden) {
  const std::string where = detectors_overridden ? "" : e.file;
  const std::string key = detectors_overridden ? "--detectors" : "detectors";
  const auto looked_for = [&](const ExperimentMarker& m) {
    return std::any_of(e.detectors.begin(), e.detectors.end(),
                       [&](const ExperimentDetector& d) { return d.Family() == m.spec.family; });
  };
  if (e.together && std::none_of(e.markers.begin(), e.markers.end(), looked_for)) {
    throw Error(where, key, "no detector looks for any of the markers' families");
  }
  for (size_t m = 0; m < e.markers.size() && !e.together; ++m) {
    if (!looked_for(e.markers[m])) {
      throw Error(where, key, "no detector for marker " + std::to_string(m) + " (family " +
                  e.markers[m].spec.family + "), whose frames would have no rows (layout: separate)");
    }
  }
}

// The poses come from one place: a trajectory (then no geometric axis), or the distance_m
// axis, or randomize's draws.
void CheckPoseSource(const ConfigNode& root, const Experiment& e) {
  if (e.trajectory) {
    for (const auto& a : e.axes) {
      if (a.name != "exposure_us" && a.name != "size_mm" && a.name != "camera") {
        throw Error(e.file, "sweep." + a.name,
                    "the poses come from `trajectory`; only exposure_us, size_mm and camera may be swept");
      }
    }
    return;
  }
  bool has_distance = false;
  for (const auto& a : e.axes) has_distance |= a.name == "distance_m";
  if (!has_distance && !root.Has("randomize") && !e.base_scene.randomize) {
    throw root.MakeError("sweep", "needs a distance_m axis (or a trajectory, or randomize)");
  }
}

// An axis that changes no image is allowed (a config may be shared between cameras) but is
// almost always a mistake: the sweep would repeat the same frames and report noise as a
// trend. Exposure reaches the image only through the sensor (electrons) and, with motion
// blur, through the shutter when motion.shutter_us does not fix it (render/physical_camera.cc).
void WarnAxesThatChangeNothing(Experiment* e) {
  for (const auto& a : e->axes) {
    if (a.name != "exposure_us" || a.values.size() < 2) continue;
    const PhysicsSettings& physics = e->base_scene.physics;
    const bool through_shutter = physics.motion && !physics.motion->IsStatic() && !physics.motion->shutter_us;
    if (!physics.sensor && !through_shutter) {
      e->warnings.push_back(Error::Format(
          e->file, "sweep.exposure_us",
          "changes nothing: the scene " + e->scene_file + " has no sensor section (an ideal camera), "
          "so every exposure gives the same image; add `sensor:` to the scene or drop the axis"));
    }
  }
}

// `groups:`' axes are axes of the sweep; `groups: trajectory` needs a trajectory.
void CheckGroups(const ConfigNode& root, const Experiment& e) {
  if (e.groups_mode == "axes") {
    for (const ConfigNode& a : root.Child("groups").Elements()) {
      const std::string name = a.Text("an axis name");
      bool found = false;
      for (const auto& axis : e.axes) found |= axis.name == name;
      if (!found) throw Error(e.file, a.key_path(), "'" + name + "' is not an axis of sweep");
    }
  } else if (e.groups_mode == "trajectory" && !e.trajectory) {
    throw root.MakeError("groups", "'trajectory' needs a `trajectory:` file");
  }
}

// The rail mount (asked for, or the default without a trajectory) needs an arm with a rail.
void CheckArmMount(const ConfigNode& root, const Experiment& e) {
  if (!e.arm) return;
  if ((e.arm_mount == Mount::kRail || (!e.arm_mount && !e.trajectory)) && !e.arm->rail) {
    throw root.Child("arm").MakeError("mount", "'rail' but " + e.arm->source_file + " has no rail");
  }
}

// At most 10^7 frames, and no more markers than the scene renders.
void CheckSizes(const ConfigNode& root, const Experiment& e) {
  // In double first: the axes' product can overflow int64 (nine axes of 10^5 values).
  double frames = (e.trajectory ? static_cast<double>(e.trajectory->poses.size()) : 1.0) *
                  (e.together ? 1.0 : static_cast<double>(e.markers.size())) * e.frames_per_point;
  for (const auto& a : e.axes) frames *= static_cast<double>(a.values.size());
  if (frames > 1e7) throw root.MakeError("sweep", "more than 10^7 frames");
  if (static_cast<int64_t>(e.markers.size()) > e.base_scene.render.max_markers) {
    throw root.MakeError("markers", "more markers than the scene's render.max_markers");
  }
}

// The first frame of each sweep point, with the marker index of marker m.
FramePlan PlanMarkerAtPoint(const Experiment& e, int64_t point, size_t m) {
  const int64_t per_point = (e.together ? 1 : static_cast<int64_t>(e.markers.size())) * e.frames_per_point;
  FramePlan plan = PlanFrame(e, point * per_point);
  if (!e.together) plan.marker = static_cast<int>(m);
  return plan;
}

std::string PointName(const Experiment& e, const FramePlan& plan, int64_t point) {
  return plan.pose >= 0 ? "pose '" + e.trajectory->poses[plan.pose].name + "'"
                        : "sweep point " + std::to_string(point);
}

// Every arm target is reachable. The lab conditions do not move the arm, and under a
// trajectory neither do the other axes: one IK per pose suffices there.
void CheckArmReach(const ConfigNode& root, const Experiment& e) {
  if (!e.arm) return;
  const int64_t points = e.NumPoints() / e.NumConditions();
  const int64_t per_pose = points / (e.trajectory ? static_cast<int64_t>(e.trajectory->poses.size()) : 1);
  for (int64_t point = 0; point < points; ++point) {
    if (e.trajectory && point % per_pose != 0) continue;
    for (size_t m = 0; m < e.markers.size(); ++m) {
      const FramePlan p = PlanMarkerAtPoint(e, point, m);
      const Rigid3d target = TargetCamFromBoard(e, p) * Rigid3d(Eigen::Quaterniond::Identity(), e.markers[m].offset_m);
      const Mount mount = e.arm_mount ? *e.arm_mount : p.pose >= 0 ? e.trajectory->poses[p.pose].mount : Mount::kRail;
      const ArmMove move = MoveMarkerTo(*e.arm, target, mount, IkOptions(), 0);
      if (!move.reached) {
        throw root.MakeError(e.trajectory ? "trajectory" : "arm", "the arm cannot reach " + PointName(e, p, point) +
                                                                      " of marker " + std::to_string(m) + ": " +
                                                                      move.ik.message);
      }
      if (e.together) break;
    }
  }
}

// Every marker of every point in front of the camera (z > 0), as a scene requires of its
// markers: checked once per point (repeats and lab conditions do not move a marker). Under
// randomize the poses are drawn per frame, and each draw is in front by construction.
void CheckMarkersInFront(const ConfigNode& root, const Experiment& e) {
  if (root.Has("randomize") || e.base_scene.randomize) return;
  const int64_t points = e.NumPoints() / e.NumConditions();
  for (int64_t point = 0; point < points; ++point) {
    for (size_t m = 0; m < e.markers.size(); ++m) {
      const FramePlan p = PlanMarkerAtPoint(e, point, m);
      const double z =
          (TargetCamFromBoard(e, p) * Rigid3d(Eigen::Quaterniond::Identity(), e.markers[m].offset_m)).translation.z();
      if (!(z > 0)) {
        std::ostringstream what;
        what << "marker " << m << " at " << PointName(e, p, point) << " is at or behind the camera (z = " << z
             << " m; a marker needs z > 0)";
        throw root.MakeError(p.pose >= 0 ? "trajectory" : "sweep", what.str());
      }
    }
  }
}

// randomize: draws the marker poses, so no arm, trajectory or pose axis may also give them.
void CheckRandomize(const ConfigNode& root, const Experiment& e) {
  if (!e.base_scene.randomize) return;
  if (e.arm || e.trajectory) {
    throw root.MakeError("randomize", "draws the marker poses itself: remove `arm`/`trajectory` or `randomize`");
  }
  for (const SweepAxis& axis : e.axes) {
    if (axis.name != "exposure_us" && axis.name != "size_mm" && axis.name != "camera") {
      throw root.MakeError("randomize", "draws the marker poses itself: the sweep axis `" + axis.name +
                                            "` would change nothing; sweep exposure_us, size_mm or camera");
    }
  }
}

// The error budget needs a lab source to take away, and its conditions multiply the frames.
void CheckErrorBudget(const ConfigNode& root, const Experiment& e) {
  if (!e.error_budget) return;
  if (e.lab.On().empty()) throw root.MakeError("error_budget", "needs a `lab:` with at least one source");
  const double frames = static_cast<double>(e.NumFrames());
  if (frames > 1e7) throw root.MakeError("error_budget", "more than 10^7 frames");
}

// The checks that span sections, in the order of the sections they read.
void ValidateExperiment(const ConfigNode& root, const ExperimentOverrides& overrides, Experiment* e) {
  CheckDetectorsCoverMarkers(*e, !overrides.detectors.empty());
  CheckPoseSource(root, *e);
  WarnAxesThatChangeNothing(e);
  CheckGroups(root, *e);
  CheckArmMount(root, *e);
  CheckSizes(root, *e);
  CheckArmReach(root, *e);
  CheckMarkersInFront(root, *e);
  CheckRandomize(root, *e);
  CheckErrorBudget(root, *e);
}

// The overrides join the seed only when there are any: a run of the file as written keeps
// the fingerprint it had before overrides existed, so its folders still resume and merge. A
// user's detector joins by what it is (its command words and family), so a changed command
// is not resumed as the same sweep, whichever list (the file's or --detectors') named it.
std::string FingerprintExtra(const Experiment& e) {
  std::string extra = std::to_string(e.seed);
  for (const std::string& o : e.overrides) extra += "\n" + o;
  for (const ExperimentDetector& d : e.detectors) {
    if (!d.BuiltIn()) extra += "\ndetector " + d.label + " family " + d.Family() + " " + d.source;
  }
  return extra;
}

}  // namespace

Experiment LoadExperiment(const std::string& path, const std::string& lab_file,
                          const ExperimentOverrides& overrides) {
  // Every file read from here on (scene, camera presets, detector `config:` files, arm,
  // trajectory, glTF files and their buffers and images) goes into the fingerprint.
  const FileReadRecorder recorder;
  const ConfigNode root = ConfigNode::LoadFile(path);
  root.CheckKeys({"name", "description", "paper", "scene", "markers", "layout", "detectors",
                  "sweep", "frames_per_point", "seed", "save_images", "save_exr", "randomize", "groups",
                  "flip_threshold_deg", "arm_repeatability", "trajectory", "arm", "lab",
                  "error_budget", "error_budget_marginals"});
  Experiment e;
  e.file = path;
  ParseNameSection(root, &e);
  ParsePaperTables(root, &e);
  const std::string presets_dir = ParseSceneSection(root, &e);
  ParseMarkersSection(root, &e);
  ParseDetectorsSection(root, overrides, &e);
  ParseSweepSection(root, presets_dir, &e);
  ParseTrajectorySection(root, &e);
  ParseFramesSection(root, overrides, &e);
  ParseGroupsSection(root, &e);
  ParseArmSections(root, &e);
  ParseLabSources(root, lab_file, &e);
  ParseRandomizeSection(root, presets_dir, &e);
  ParseErrorBudgetSection(root, &e);
  ValidateExperiment(root, overrides, &e);
  e.fingerprint = FingerprintFiles(recorder.paths(), FingerprintExtra(e));
  return e;
}

std::vector<LabCondition> ErrorBudgetConditions(const LabOptions& lab, bool marginals) {
  const std::vector<std::string> on = lab.On();
  std::vector<LabCondition> conditions = {{"ideal", LabOptions()}, {"lab", lab}};
  for (const std::string& source : marginals ? on : std::vector<std::string>()) {
    std::vector<std::string> rest;
    for (const std::string& other : on) {
      if (other != source) rest.push_back(other);
    }
    conditions.push_back({"without_" + source, lab.Only(rest)});
  }
  for (const std::string& source : on) conditions.push_back({"only_" + source, lab.Only({source})});
  return conditions;
}

const LabOptions& Experiment::LabOf(int condition) const {
  if (conditions.empty()) return lab;
  RINGSIM_CHECK_GE(condition, 0);
  RINGSIM_CHECK_LT(condition, static_cast<int>(conditions.size()));
  return conditions[static_cast<size_t>(condition)].lab;
}

std::string FingerprintFiles(const std::set<std::string>& paths, const std::string& extra) {
  // Each file's hash, sorted: the same files on another machine (another absolute path, so
  // another order) give the same fingerprint, and shards from there still merge.
  std::vector<uint64_t> hashes;
  for (const std::string& p : paths) hashes.push_back(Fnv1a(ReadFileBytes(p)));
  std::sort(hashes.begin(), hashes.end());
  uint64_t h = Fnv1a(extra);
  for (uint64_t file_hash : hashes) h = Fnv1a(std::to_string(file_hash), h);
  char hex[32];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

namespace {

// The values of a sweep point's axes, by axis name, and each value's index on its axis.
struct PointAxisValues {
  std::map<std::string, double> value;
  std::map<std::string, int64_t> index;
};

// Decodes a sweep point: the lab condition slowest, the trajectory pose, then the axes, last
// axis fastest. Sets plan->condition and plan->pose.
PointAxisValues DecodePoint(const Experiment& e, FramePlan* plan) {
  int64_t index = plan->point;
  const int64_t per_condition = e.NumPoints() / e.NumConditions();
  plan->condition = static_cast<int>(index / per_condition);
  index %= per_condition;
  if (e.trajectory) {
    int64_t per_pose = 1;
    for (const auto& a : e.axes) per_pose *= static_cast<int64_t>(a.values.size());
    plan->pose = static_cast<int>(index / per_pose);
    index %= per_pose;
  }
  PointAxisValues out;
  for (int a = static_cast<int>(e.axes.size()) - 1; a >= 0; --a) {
    const auto& axis = e.axes[a];
    const int64_t n = static_cast<int64_t>(axis.values.size());
    out.index[axis.name] = index % n;
    out.value[axis.name] = axis.values[index % n];
    index /= n;
  }
  return out;
}

// A trajectory pose's nominal values, in the axes' terms: distance = camera z, offsets =
// camera x/y, angles from R = Ry(yaw) Rx(pitch) Rz(roll) * facing (as TargetCamFromBoard
// composes them), rounded to 10^-6 so that the same pose always prints the same.
void SetTrajectoryPoseValues(const TrajectoryPose& pose, SweepValues* values) {
  auto round = [](double v) { return std::round(v * 1e6) / 1e6 + 0.0; };  // + 0.0: no -0
  const Eigen::Vector3d t = pose.cam_from_marker.translation;
  values->distance_m = round(t.z());
  values->offset_x_mm = round(t.x() * 1e3);
  values->offset_y_mm = round(t.y() * 1e3);
  const Eigen::Quaterniond facing(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const Eigen::Matrix3d tilt = (pose.cam_from_marker.rotation * facing.inverse()).toRotationMatrix();
  // Ry * Rx * Rz: eulerAngles(1, 0, 2) gives the first angle in [0, pi]; prefer the branch
  // with |pitch| and |roll| smallest so that single-axis turns read back as themselves.
  const Eigen::Vector3d a = tilt.eulerAngles(1, 0, 2);
  const Eigen::Vector3d b(a[0] - M_PI, M_PI - a[1], a[2] - M_PI);
  auto wrap = [](double v) { return std::remainder(v, 2 * M_PI); };
  const Eigen::Vector3d other(wrap(b[0]), wrap(b[1]), wrap(b[2]));
  const Eigen::Vector3d aw(wrap(a[0]), wrap(a[1]), wrap(a[2]));
  const Eigen::Vector3d best = aw.cwiseAbs().sum() <= other.cwiseAbs().sum() ? aw : other;
  values->yaw_deg = round(best[0] / kDegToRad);
  values->pitch_deg = round(best[1] / kDegToRad);
  values->roll_deg = round(best[2] / kDegToRad);
}

// The relative protocol's group of a frame (Experiment::groups_mode), under the error
// budget's condition when there is one.
std::string FrameGroup(const Experiment& e, const FramePlan& p, const PointAxisValues& axes) {
  const std::string marker_tag = e.together ? "" : "/m" + std::to_string(p.marker);
  std::string group;
  if (e.groups_mode == "point") {
    group = "p" + std::to_string(p.point) + marker_tag;
  } else if (e.groups_mode == "frame") {
    group = "f" + std::to_string(p.frame);
  } else if (e.groups_mode == "trajectory") {
    group = e.trajectory->poses[p.pose].group + marker_tag;
  } else if (e.groups_mode == "axes") {
    group = "g";
    for (const auto& name : e.group_axes) group += "/" + name + "=" + std::to_string(axes.index.count(name) ? axes.index.at(name) : 0);
    group += marker_tag;
  }
  if (e.error_budget) group = "budget=" + e.conditions[static_cast<size_t>(p.condition)].name + "/" + group;
  return group;
}

}  // namespace

FramePlan PlanFrame(const Experiment& e, int64_t frame) {
  RINGSIM_CHECK_GE(frame, 0);
  RINGSIM_CHECK_LT(frame, e.NumFrames());
  FramePlan p;
  p.frame = frame;
  // An error budget's conditions share seeds (frame k of each condition draws alike), so its
  // conditions' frames pair and a source's added error is not buried in draw-to-draw scatter.
  const int64_t seed_frame = e.error_budget ? frame % (e.NumFrames() / e.NumConditions()) : frame;
  p.seed = DeriveSeed(e.seed, static_cast<uint64_t>(seed_frame));
  const int64_t per_point = (e.together ? 1 : static_cast<int64_t>(e.markers.size())) * e.frames_per_point;
  p.point = static_cast<int>(frame / per_point);
  const int64_t rest = frame % per_point;
  p.marker = e.together ? -1 : static_cast<int>(rest / e.frames_per_point);
  p.repeat = static_cast<int>(rest % e.frames_per_point);
  p.values.point = p.point;
  const PointAxisValues axes = DecodePoint(e, &p);
  auto get = [&](const char* name) { return axes.value.count(name) ? axes.value.at(name) : NAN; };
  p.values.distance_m = get("distance_m");
  p.values.yaw_deg = get("yaw_deg");
  p.values.pitch_deg = get("pitch_deg");
  p.values.roll_deg = get("roll_deg");
  p.values.exposure_us = get("exposure_us");
  p.values.size_mm = get("size_mm");
  p.values.offset_x_mm = get("offset_x_mm");
  p.values.offset_y_mm = get("offset_y_mm");
  if (p.pose >= 0) SetTrajectoryPoseValues(e.trajectory->poses[p.pose], &p.values);
  if (axes.value.count("camera")) p.camera = static_cast<int>(axes.value.at("camera"));
  const CameraIntrinsics& cam = FrameCamera(e, p);
  p.values.width_px = cam.width;
  p.values.height_px = cam.height;
  if (std::isnan(p.values.exposure_us) && e.base_scene.physics.exposure_us) {
    p.values.exposure_us = *e.base_scene.physics.exposure_us;
  }
  p.group = FrameGroup(e, p, axes);
  return p;
}

const CameraIntrinsics& FrameCamera(const Experiment& e, const FramePlan& plan) {
  if (plan.camera < 0) return e.base_scene.camera;
  RINGSIM_CHECK_LT(static_cast<size_t>(plan.camera), e.camera_values.size());
  return e.camera_values[static_cast<size_t>(plan.camera)];
}

Rigid3d TargetCamFromBoard(const Experiment& e, const FramePlan& plan) {
  if (plan.pose >= 0) return e.trajectory->poses[plan.pose].cam_from_marker;
  auto or0 = [](double v) { return std::isnan(v) ? 0.0 : v; };
  const Eigen::Quaterniond facing(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond tilt =
      Eigen::AngleAxisd(or0(plan.values.yaw_deg) * kDegToRad, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(or0(plan.values.pitch_deg) * kDegToRad, Eigen::Vector3d::UnitX()) *
      Eigen::AngleAxisd(or0(plan.values.roll_deg) * kDegToRad, Eigen::Vector3d::UnitZ());
  return Rigid3d(tilt * facing, Eigen::Vector3d(or0(plan.values.offset_x_mm) * 1e-3,
                                                or0(plan.values.offset_y_mm) * 1e-3, plan.values.distance_m));
}

namespace {

// Where the arm put the board of a frame: the commanded pose (what the controller reports) and
// the actual one (after the arm's repeatability error), and the arm's state for the scene.
struct FrameArmMove {
  ArmState state;
  Rigid3d board_commanded, board_actual;
};

// The arm carries the board (together) or the marker (separate): one move per frame, to the
// target of the marker `board_from_marker` places on the board.
FrameArmMove MoveArmForFrame(const Experiment& e, const FramePlan& plan, const Rigid3d& cam_from_board,
                             const Rigid3d& board_from_marker, int marker_index) {
  const Rigid3d nominal = cam_from_board * board_from_marker;
  const Rigid3d target = e.together ? cam_from_board : nominal;
  const Mount mount = e.arm_mount ? *e.arm_mount
                      : plan.pose >= 0 ? e.trajectory->poses[plan.pose].mount
                                       : Mount::kRail;
  const uint64_t noise_seed = DeriveSeed(plan.seed, 0x61726dull);
  const ArmMove move = MoveMarkerTo(*e.arm, target, mount, IkOptions(), noise_seed);
  if (!move.reached) {
    throw Error(e.file, "arm", "frame " + std::to_string(plan.frame) + ": the arm cannot reach the target: " +
                                   move.ik.message);
  }
  FrameArmMove out;
  out.state.arm_name = e.arm->name;
  out.state.joints_rad.assign(move.joints_rad.data(), move.joints_rad.data() + move.joints_rad.size());
  out.state.marker_index = marker_index;
  out.state.noise_seed = noise_seed;
  out.state.arm_file = e.arm->source_file;
  // What the arm moved is the board; the carried marker's poses are board * offset.
  const Rigid3d carried_from_marker = e.together ? board_from_marker : Rigid3d();
  out.state.cam_from_marker_commanded = move.cam_from_marker_commanded * carried_from_marker;
  out.state.cam_from_marker_actual = move.cam_from_marker_actual * carried_from_marker;
  // Board poses, so that every marker of the board follows the same move.
  const Rigid3d board_from_carried = e.together ? Rigid3d() : board_from_marker.Inverse();
  out.board_commanded = move.cam_from_marker_commanded * board_from_carried;
  out.board_actual = move.cam_from_marker_actual * board_from_carried;
  return out;
}

// `arm_repeatability:` without an arm: the true pose scatters around the nominal one, a
// normal translation (mm) and rotation vector (deg) per marker.
Rigid3d ScatterByRepeatability(const Experiment& e, const Rigid3d& nominal, Rng& rng) {
  const double t_sigma_m = *e.arm_translation_sigma_mm * 1e-3;
  const double r_sigma_rad = *e.arm_rotation_sigma_deg * kDegToRad;
  const Eigen::Vector3d dt(rng.Normal(0, t_sigma_m), rng.Normal(0, t_sigma_m), rng.Normal(0, t_sigma_m));
  const Eigen::Vector3d dr(rng.Normal(0, r_sigma_rad), rng.Normal(0, r_sigma_rad), rng.Normal(0, r_sigma_rad));
  const Eigen::Quaterniond q = dr.norm() > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(dr.norm(), dr.normalized()))
                                             : Eigen::Quaterniond::Identity();
  return Rigid3d(nominal.rotation * q, nominal.translation + dt);
}

}  // namespace

Scene BuildFrameScene(const Experiment& e, const FramePlan& plan, std::vector<Rigid3d>* commanded) {
  Scene scene = e.base_scene;
  scene.seed = plan.seed;
  const LabOptions& lab = e.LabOf(plan.condition);
  scene.lab_illumination = lab.illumination;
  scene.lab_vignetting = lab.vignetting;
  const Rigid3d hand_eye_error = lab.hand_eye ? HandEyeError(*lab.hand_eye) : Rigid3d();
  scene.camera = FrameCamera(e, plan);
  if (!std::isnan(plan.values.exposure_us)) scene.physics.exposure_us = plan.values.exposure_us;
  const Rigid3d cam_from_board = TargetCamFromBoard(e, plan);
  // The lab's per-frame sources (scene/lab.h): the arm's and the mount's scatter move what is
  // drawn, not what is reported; focus drift moves the lens's focus.
  const Rigid3d lab_motion = LabFrameMotion(lab, plan.seed, cam_from_board);
  if (lab.focus_drift && scene.physics.optics) {
    OpticsSettings& optics = *scene.physics.optics;
    optics.focus_distance_m =
        DriftedFocusDistance(*lab.focus_drift, optics.focal_length_mm, optics.focus_distance_m, plan.seed);
  }
  scene.markers.clear();
  scene.arm.reset();
  if (commanded) commanded->clear();
  Rng rng(DeriveSeed(plan.seed, 0x61726dull));  // "arm": its own stream, apart from the renderer's
  std::optional<FrameArmMove> arm_move;
  for (size_t m = 0; m < e.markers.size(); ++m) {
    if (!e.together && static_cast<int>(m) != plan.marker) continue;
    MarkerSpec spec = e.markers[m].spec;
    if (!std::isnan(plan.values.size_mm)) spec.size_m = plan.values.size_mm * 1e-3;
    MarkerInstance instance;
    instance.model = CreateMarkerModel(spec, e.file, e.markers[m].key + ".");
    const Rigid3d board_from_marker(Eigen::Quaterniond::Identity(), e.markers[m].offset_m);
    const Rigid3d nominal = cam_from_board * board_from_marker;
    instance.cam_from_marker = nominal;
    Rigid3d reported = nominal;
    if (e.arm) {
      if (!arm_move) {
        arm_move = MoveArmForFrame(e, plan, cam_from_board, board_from_marker, static_cast<int>(scene.markers.size()));
        scene.arm = arm_move->state;
      }
      reported = arm_move->board_commanded * board_from_marker;
      instance.cam_from_marker = arm_move->board_actual * board_from_marker;
    } else if (e.arm_translation_sigma_mm) {
      instance.cam_from_marker = ScatterByRepeatability(e, nominal, rng);
    }
    // The lab (scene/lab.h): the printed marker as seen from where the camera is, and what
    // an arm with a hand-eye error reports.
    instance.cam_from_marker = lab_motion * instance.cam_from_marker;
    instance.model = MakePrintedMarker(instance.model, lab.print_scale, lab.sheet,
                                       instance.cam_from_marker.Inverse().translation);
    if (lab.hand_eye) reported = hand_eye_error * reported;
    if (commanded) commanded->push_back(reported);
    scene.markers.push_back(instance);
  }
  return scene;
}

}  // namespace ringsim
