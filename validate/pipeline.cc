#include "validate/pipeline.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "detector/detector.h"
#include "calib/lab_calibration.h"
#include "render/camera_response.h"
#include "render/frame_job.h"
#include "scene/randomize.h"
#include "validate/image_read.h"
#include "validate/report.h"
#include "validate/summary.h"

namespace ringsim {
namespace {

using Clock = std::chrono::steady_clock;

// The FrameDetectors of one worker, by the detector's label: a registry detector wrapped in
// BuiltInFrameDetector, a user's made by its factory.
class DetectorCache {
 public:
  explicit DetectorCache(int worker) : worker_(worker) {}
  FrameDetector& Get(const ExperimentDetector& d) {
    auto it = cache_.find(d.label);
    if (it != cache_.end()) return *it->second;
    std::unique_ptr<FrameDetector> detector =
        d.make ? d.make(worker_) : std::make_unique<BuiltInFrameDetector>(d.name, d.preset, d.options);
    RINGSIM_CHECK(detector != nullptr);
    return *cache_.emplace(d.label, std::move(detector)).first->second;
  }

 private:
  int worker_ = 0;
  std::map<std::string, std::unique_ptr<FrameDetector>> cache_;
};

double SizeOfFamily(const FrameTruth& label, const std::string& family, bool* found) {
  for (const auto& m : label.markers) {
    if (m.family == family) {
      *found = true;
      return m.size_m;
    }
  }
  *found = false;
  return 0.09;
}

// What the detector is told beyond the image: by default the label's camera and marker sizes;
// the lab's calibration and print scale change them (scene/lab.h).
struct DetectorInputs {
  const CameraIntrinsics* camera = nullptr;  // nullptr: the label's
  double size_factor = 1;                    // told size = the label's (printed) size * this
};

// `image_path`: the image file when it is on disk ("" in a sweep that keeps no images).
std::vector<FrameRow> DetectAll(int64_t frame, const FrameTruth& label, const ImageU8& image,
                                const std::string& image_path,
                                const std::vector<ExperimentDetector>& detectors,
                                const SweepValues& values, const RowOptions& row_options,
                                DetectorCache* cache, bool only_present_families,
                                const DetectorInputs& inputs = DetectorInputs()) {
  std::vector<FrameRow> rows;
  for (const auto& d : detectors) {
    bool found = false;
    const double size_m = SizeOfFamily(label, d.Family(), &found) * inputs.size_factor;
    if (only_present_families && !found) continue;
    FrameDetector& detector = cache->Get(d);
    FrameInput input;
    input.frame = frame;
    input.image = &image;
    input.image_path = image_path;
    input.image_name = label.image;
    input.camera = inputs.camera ? inputs.camera : &label.camera;
    input.size_m = size_m;
    const auto t0 = Clock::now();
    std::vector<MarkerDetection> detections = detector.Detect(input);
    const double wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const double ms = detector.LastTimeMs().value_or(wall_ms);
    // A user's detector may report points only; the built-ins pose their own.
    if (!d.BuiltIn()) PoseFromKeypoints(label, *input.camera, &detections);
    auto r = MakeFrameRows(frame, d.label, d.Family(), label, detections, ms, values, row_options);
    for (FrameRow& row : r) row.over_budget = detector.LastOverBudget();
    rows.insert(rows.end(), r.begin(), r.end());
  }
  return rows;
}

// Where each user's detector's detections come from, by label (DetectorSummary::source).
std::map<std::string, std::string> SourcesOf(const std::vector<ExperimentDetector>& detectors) {
  std::map<std::string, std::string> sources;
  for (const auto& d : detectors) {
    if (!d.source.empty()) sources[d.label] = d.source;
  }
  return sources;
}

// The lab's calibrated camera of each camera of the sweep, by FramePlan::camera (-1: the
// base scene's camera).
using LabCalibrations = std::map<int, LabCalibrationResult>;

// Calibrates every camera of the sweep once (when a condition has lab.calibration) and writes
// DIR/lab.json: the conditions and each calibration against the truth.
LabCalibrations CalibrateLab(const Experiment& e, const std::string& out_dir) {
  LabCalibrations calibrations;
  bool any = false;
  for (int c = 0; c < e.NumConditions(); ++c) any |= e.LabOf(c).Any();
  if (!any) return calibrations;
  nlohmann::json j = {{"schema", "ringsim.lab/1"}, {"conditions", nlohmann::json::array()},
                      {"calibration", nlohmann::json::array()}};
  for (int c = 0; c < e.NumConditions(); ++c) {
    j["conditions"].push_back({{"name", e.conditions.empty() ? "" : e.conditions[static_cast<size_t>(c)].name},
                               {"lab", LabToJson(e.LabOf(c))}});
  }
  if (e.lab.calibration) {
    // Each camera of the camera axis once, by its index (two presets of one size are two
    // cameras); the base scene's camera without the axis.
    const int num_cameras = static_cast<int>(e.camera_values.size());
    for (int index = num_cameras > 0 ? 0 : -1; index < num_cameras; ++index) {
      FramePlan plan;
      plan.camera = index;
      Scene scene = e.base_scene;
      scene.camera = FrameCamera(e, plan);
      calibrations[index] = CalibrateLabCamera(scene, *e.lab.calibration, e.file);
      j["calibration"].push_back(LabCalibrationToJson(calibrations[index], scene.camera));
    }
  }
  WriteFileAtomic(out_dir + "/lab.json", j.dump(2) + "\n");
  return calibrations;
}

}  // namespace

void AddSweepKeys(const Experiment& e, const FramePlan& plan, const std::vector<Rigid3d>& commanded,
                  FrameTruth* truth) {
  // Keys beyond the contract, so the dataset validates the same way later (render/frame_truth.h).
  truth->experiment = e.name;
  truth->group = plan.group;
  truth->sweep = {{"point", static_cast<double>(plan.point)}};
  auto put = [&](const char* k, double v) {
    if (!std::isnan(v)) truth->sweep[k] = v;
  };
  put("distance_m", plan.values.distance_m);
  put("yaw_deg", plan.values.yaw_deg);
  put("pitch_deg", plan.values.pitch_deg);
  put("roll_deg", plan.values.roll_deg);
  put("exposure_us", plan.values.exposure_us);
  put("size_mm", plan.values.size_mm);
  put("offset_x_mm", plan.values.offset_x_mm);
  put("offset_y_mm", plan.values.offset_y_mm);
  const LabOptions& lab = e.LabOf(plan.condition);
  if (e.error_budget) truth->lab_condition = e.conditions[static_cast<size_t>(plan.condition)].name;
  if (lab.Any()) truth->record.lab = lab;
  if (e.HasArm()) {
    for (size_t m = 0; m < commanded.size() && m < truth->markers.size(); ++m) {
      truth->markers[m].arm_cam_from_marker = commanded[m];
    }
  }
}

void FinishOutput(const std::string& out_dir, const SummaryInfo& info, bool write_report,
                  const std::string& experiment_file, const std::map<std::string, std::string>& sources) {
  const auto rows = ReadFramesCsv(FramesCsvPath(out_dir));
  Summary summary = ComputeSummary(rows, info);
  for (const auto& [label, source] : sources) {
    auto it = summary.detectors.find(label);
    if (it != summary.detectors.end()) it->second.source = source;
  }
  WriteFileAtomic(SummaryPath(out_dir), SummaryJsonText(summary));
  if (write_report) WriteReport(out_dir, summary, experiment_file);
}

RunCounters RunExperiment(const Experiment& e, const std::string& out_dir,
                       const PipelineOptions& options) {
  EnsureWritableDirectory(out_dir);
  const std::string images_dir = out_dir + "/images";
  if (e.save_images) EnsureWritableDirectory(images_dir);
  RowOptions row_options;
  row_options.flip_threshold_deg = e.flip_threshold_deg;

  RunOptions run;
  run.out_dir = out_dir;
  run.shard = options.shard;
  run.threads = options.threads;
  run.progress = options.progress;
  run.stop_after_frames = options.stop_after_frames;
  run.fingerprint = {{"experiment", e.name}, {"hash", e.fingerprint}, {"seed", e.seed},
                     {"frames", e.NumFrames()}};
  // Only when there are any, so sweep.json of a run of the file as written is unchanged.
  if (!e.overrides.empty()) run.fingerprint["overrides"] = e.overrides;
  // lab.json, summary.json and the report are written by the folder lock's holder, after
  // sweep.json is checked: a sweep refused for another sweep's folder writes nothing.
  LabCalibrations calibrations;
  run.on_start = [&] { calibrations = CalibrateLab(e, out_dir); };
  run.on_finish = [&] {
    SummaryInfo info{e.name, e.file, e.seed, e.NumFrames(), e.overrides};
    FinishOutput(out_dir, info, options.write_report, e.file, SourcesOf(e.detectors));
  };
  auto factory = [&](int worker) -> FrameProcessor {
    auto cache = std::make_shared<DetectorCache>(worker);
    return [&e, &calibrations, cache, images_dir, row_options](int64_t frame) {
      const FramePlan plan = PlanFrame(e, frame);
      const LabOptions& lab = e.LabOf(plan.condition);
      std::vector<Rigid3d> commanded;
      Scene scene = BuildFrameScene(e, plan, &commanded);
      RandomDraws draws;  // with randomize: the frame's own scene, from its seed alone
      if (scene.randomize) scene = DrawRandomScene(scene, plan.seed, &draws);
      FrameJobOptions job;
      job.threads = 1;
      job.write_exr = e.save_exr;
      job.auxiliary = e.save_exr;  // only the EXR holds them
      // In memory: files are written only when the experiment keeps its images.
      FrameInMemory rendered = RenderFrameToMemory(scene, static_cast<int>(frame), plan.seed, job);
      if (lab.temporal_noise) {
        // The lab camera's temporal noise beyond the sensor model (scene/lab.h), in the 8-bit
        // image the detector sees.
        rendered.camera.grey8 = AddTemporalNoise(GreyU8(rendered), *lab.temporal_noise, plan.seed);
        rendered.camera.grey16 = ImageU16();
      }
      if (lab.jpeg) {
        // The lab's camera hands over JPEG (scene/lab.h): an 8-bit image through libjpeg.
        rendered.camera.grey8 = JpegRoundTrip(GreyU8(rendered), lab.jpeg->quality);
        rendered.camera.grey16 = ImageU16();
      }
      AddSweepKeys(e, plan, commanded, &rendered.truth);
      if (scene.randomize) rendered.truth.randomize = RandomDrawsToJson(draws);
      rendered.truth.file = rendered.stem + ".json";
      const FrameTruth& label = rendered.truth;
      if (e.save_images) WriteFrameFiles(rendered, images_dir, job);
      const ImageU8 image = GreyU8(rendered);
      DetectorInputs inputs;
      if (lab.calibration) inputs.camera = &calibrations.at(plan.camera).calibrated;
      if (lab.print_scale) inputs.size_factor = 1 / (1 + lab.print_scale->error);
      const std::string image_path = e.save_images ? images_dir + "/" + label.image : "";
      // A randomised frame's camera and exposure are its own draws, not the plan's.
      SweepValues values = plan.values;
      if (scene.randomize) {
        values.width_px = scene.camera.width;
        values.height_px = scene.camera.height;
        if (scene.physics.exposure_us) values.exposure_us = *scene.physics.exposure_us;
      }
      return DetectAll(frame, label, image, image_path, e.detectors, values, row_options, cache.get(),
                       /*only_present_families=*/true, inputs);
    };
  };
  return RunFrames(e.NumFrames(), factory, run);
}

ExperimentDetector DatasetDetector(const std::string& label) {
  ExperimentDetector d;
  // `ringsim validate` has read the list (and warned of old spellings) already.
  const DetectorSpec spec = ParseDetectorSpec(label, "", "--detector", nullptr);
  d.name = spec.name;
  d.preset = spec.preset;
  d.label = spec.label;
  DetectorRequest request;
  request.name = d.name;
  request.preset = d.preset;
  CreateDetector(request);
  return d;
}

namespace {

void RefuseRepeatedDetectors(const std::vector<ExperimentDetector>& detectors) {
  for (size_t i = 0; i < detectors.size(); ++i) {
    for (size_t k = 0; k < i; ++k) {
      if (detectors[k].label == detectors[i].label) {
        throw Error("", detectors[i].BuiltIn() ? "--detector" : "--name", "'" + detectors[i].label + "' given twice");
      }
    }
  }
}

// Frame index from each label's name; the dataset's labels must be distinct numbers, and the
// numbering may not leave so wide a gap that the gap rows dwarf the frames. Returns the
// frame count (the largest index + 1).
int64_t DatasetFrameNumbers(const std::string& dataset_dir, const std::vector<std::string>& labels,
                            std::vector<int64_t>* frames) {
  for (const auto& l : labels) {
    const std::string stem = std::filesystem::path(l).stem().string();
    if (stem.size() > 9) throw Error(l, "", "frame number above 999999999");
    frames->push_back(std::stoll(stem));
  }
  const int64_t num_frames = frames->empty() ? 0 : *std::max_element(frames->begin(), frames->end()) + 1;
  if (num_frames > 10 * static_cast<int64_t>(labels.size()) + 1000) {
    throw Error(dataset_dir, "", "frame numbers reach " + std::to_string(num_frames - 1) + " for " +
                                     std::to_string(labels.size()) + " labels: renumber the frames");
  }
  return num_frames;
}

// Every label and every image header is checked before frames.csv or sweep.json is written,
// so a bad label fails before the run instead of leaving both half done. Returns the files
// read, whose bytes go into the fingerprint, so an edited label is not resumed as if unchanged.
std::set<std::string> CheckDatasetLabels(const std::vector<std::string>& labels) {
  const FileReadRecorder recorder;
  for (const auto& l : labels) {
    const FrameTruth label = LoadFrameTruth(l);
    const std::string image_path = (std::filesystem::path(l).parent_path() / label.image).string();
    CheckImageSize(CheckImageFile(image_path), label.camera.width, label.camera.height, image_path, l);
  }
  return recorder.paths();
}

// The fingerprint of a dataset run: the folder, the detectors (a user's with its source,
// whose files' bytes are hashed) and the labels' bytes.
nlohmann::json DatasetFingerprint(const std::string& dataset_dir, const std::vector<ExperimentDetector>& detectors,
                                  size_t num_labels, const std::set<std::string>& label_files,
                                  const std::set<std::string>& input_files) {
  std::string detector_list;
  for (const auto& d : detectors) detector_list += d.label + (d.source.empty() ? "" : " <" + d.source + ">") + ",";
  std::set<std::string> hashed = label_files;
  for (const std::string& f : input_files) hashed.insert(std::filesystem::absolute(f).lexically_normal().string());
  return {{"dataset", std::filesystem::absolute(dataset_dir).lexically_normal().string()},
          {"detectors", detector_list},
          {"labels", num_labels},
          {"hash", FingerprintFiles(hashed, detector_list)}};
}

// A gap in the numbering: recorded as a frame with no rows of its own detectors.
std::vector<FrameRow> MissingFrameRows(int64_t frame, const std::vector<ExperimentDetector>& detectors) {
  std::vector<FrameRow> rows;
  for (const auto& d : detectors) {
    FrameRow r;
    r.frame = frame;
    r.detector = d.label;
    r.family = d.Family();
    r.group = "missing";
    r.sweep = SweepValues();
    rows.push_back(r);
  }
  return rows;
}

// A label's sweep values (NaN for an axis it does not record), its exposure and image size.
SweepValues LabelSweepValues(const FrameTruth& label) {
  SweepValues v;
  auto get = [&](const char* k) {
    auto f = label.sweep.find(k);
    return f == label.sweep.end() ? NAN : f->second;
  };
  v.point = label.sweep.count("point") ? static_cast<int>(label.sweep.at("point")) : 0;
  v.distance_m = get("distance_m");
  v.yaw_deg = get("yaw_deg");
  v.pitch_deg = get("pitch_deg");
  v.roll_deg = get("roll_deg");
  v.exposure_us = label.exposure_us && *label.exposure_us > 0 ? *label.exposure_us : get("exposure_us");
  v.size_mm = get("size_mm");
  v.offset_x_mm = get("offset_x_mm");
  v.offset_y_mm = get("offset_y_mm");
  v.width_px = label.camera.width;
  v.height_px = label.camera.height;
  return v;
}

}  // namespace

RunCounters RunDatasetValidation(const std::string& dataset_dir, const std::vector<ExperimentDetector>& detectors,
                              const std::string& out_dir, const PipelineOptions& options,
                              const std::set<std::string>& input_files) {
  const std::vector<std::string> labels = ListFrameLabels(dataset_dir);
  RefuseRepeatedDetectors(detectors);
  std::vector<int64_t> frames;
  const int64_t num_frames = DatasetFrameNumbers(dataset_dir, labels, &frames);
  const std::set<std::string> label_files = CheckDatasetLabels(labels);
  std::map<int64_t, std::string> label_of;
  for (size_t i = 0; i < labels.size(); ++i) label_of[frames[i]] = labels[i];

  RunOptions run;
  run.out_dir = out_dir;
  run.shard = options.shard;
  run.threads = options.threads;
  run.progress = options.progress;
  run.stop_after_frames = options.stop_after_frames;
  run.fingerprint = DatasetFingerprint(dataset_dir, detectors, labels.size(), label_files, input_files);
  RowOptions row_options;
  auto factory = [&](int worker) -> FrameProcessor {
    auto cache = std::make_shared<DetectorCache>(worker);
    return [&, cache](int64_t frame) {
      auto it = label_of.find(frame);
      if (it == label_of.end()) return MissingFrameRows(frame, detectors);
      const FrameTruth label = LoadFrameTruth(it->second);
      const std::string image_path = (std::filesystem::path(it->second).parent_path() / label.image).string();
      const ImageU8 image = ReadGreyImageFile(image_path);
      return DetectAll(frame, label, image, image_path, detectors, LabelSweepValues(label), row_options,
                       cache.get(), /*only_present_families=*/false);
    };
  };
  run.on_finish = [&] {
    SummaryInfo info{"dataset", "", 0, static_cast<int64_t>(labels.size()), {}};
    FinishOutput(out_dir, info, options.write_report, "", SourcesOf(detectors));
  };
  return RunFrames(num_frames, factory, run);
}

}  // namespace ringsim
