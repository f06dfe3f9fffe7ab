// ringsim._ringsim: the C++ libraries behind the Python module (python/ringsim/__init__.py).
//
// Structured data crosses as JSON text (labels, cameras, detections, summaries), images as
// numpy arrays (2-D, uint8 or uint16, rows = y). ringsim::Error becomes ringsim.Error (a
// ValueError) with the same one-line `file:key: what is wrong` message. Long calls release
// the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/camera_io.h"
#include "core/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/input_budget.h"
#include "core/image.h"
#include "core/json_io.h"
#include "core/json_reader.h"
#include "core/rng.h"
#include "core/timing.h"
#include "detector/detection_json.h"
#include "detector/detector.h"
#include "export/bop.h"
#include "export/coco.h"
#include "render/frame_job.h"
#include "render/frame_truth.h"
#include "scene/randomize.h"
#include "scene/scene.h"
#include "validate/experiment.h"
#include "validate/frame_label.h"
#include "validate/pipeline.h"
#include "validate/recorded_detections.h"
#include "validate/sweep_runner.h"

namespace py = pybind11;

namespace ringsim {
namespace {

// An image handed to numpy without a second copy: the array views the image's own buffer,
// which a capsule owns (freed with the last array that refers to it).
template <typename T>
py::array ToNumpy(Image<T>&& image) {
  auto* owned = new Image<T>(std::move(image));
  const py::capsule free_image(owned, [](void* p) { delete static_cast<Image<T>*>(p); });
  const py::ssize_t height = owned->height(), width = owned->width();
  const py::ssize_t item = static_cast<py::ssize_t>(sizeof(T));
  return py::array_t<T>({height, width}, {item * width, item}, owned->data(), free_image);
}

// The largest side an image may have here: the cameras' limit (core/camera_io.cc, 1 << 16).
constexpr py::ssize_t kMaxImageSide = 1 << 16;

// Any 2-D uint8 or uint16 buffer (a numpy array of any strides, or another object with the
// buffer protocol) -> 8-bit grey as ringsim reads images: 16-bit through Grey16To8, as
// `ringsim detect` converts a 16-bit PNG. Rows whose pixels are adjacent are copied with one
// memcpy each, other strides are gathered; `image` is reused when it has the size already
// (a Detector keeps it across calls). Needs the GIL (the buffer is Python's).
void GreyFromBuffer(const py::handle& object, ImageU8* image) {
  auto type_name = [&] {
    std::string name = py::str(object.get_type().attr("__name__"));
    if (py::hasattr(object, "dtype")) name += " of dtype " + std::string(py::str(object.attr("dtype")));
    return name;
  };
  if (!PyObject_CheckBuffer(object.ptr())) {
    throw Error("", "image", "expected a 2-D numpy array of uint8 or uint16, got " + type_name());
  }
  py::buffer_info info;
  try {
    info = py::reinterpret_borrow<py::buffer>(object).request();
  } catch (const py::error_already_set&) {
    throw Error("", "image", "cannot read the array's buffer (" + type_name() + ")");
  }
  if (info.ndim != 2) {
    throw Error("", "image", "expected a 2-D (grey) array, got " + std::to_string(info.ndim) + " dimensions");
  }
  const py::ssize_t height = info.shape[0], width = info.shape[1];
  if (height < 1 || width < 1 || height > kMaxImageSide || width > kMaxImageSide) {
    throw Error("", "image", "shape (" + std::to_string(height) + ", " + std::to_string(width) +
                                 ") is outside 1-" + std::to_string(kMaxImageSide) + " pixels a side");
  }
  // Native or little-endian (this machine's) unsigned 8 or 16 bits: "B", "H", "<H", "=H".
  std::string format = info.format;
  if (!format.empty() && (format[0] == '<' || format[0] == '=' || format[0] == '@')) format.erase(0, 1);
  const bool u8 = format == "B" && info.itemsize == 1, u16 = format == "H" && info.itemsize == 2;
  if (!u8 && !u16) throw Error("", "image", "expected dtype uint8 or uint16, got " + type_name());
  const auto* base = static_cast<const uint8_t*>(info.ptr);
  const py::ssize_t row_stride = info.strides[0], pixel_stride = info.strides[1];
  const int w = static_cast<int>(width), h = static_cast<int>(height);
  if (u8) {
    if (image->width() != w || image->height() != h) *image = ImageU8(w, h);
    for (int y = 0; y < h; ++y) {
      const uint8_t* row = base + y * row_stride;
      uint8_t* out = image->row(y);
      if (pixel_stride == 1) {
        std::memcpy(out, row, static_cast<size_t>(w));
      } else {
        for (int x = 0; x < w; ++x) out[x] = row[x * pixel_stride];
      }
    }
    return;
  }
  ImageU16 wide(w, h);
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = base + y * row_stride;
    uint16_t* out = wide.row(y);
    if (pixel_stride == 2) {
      std::memcpy(out, row, static_cast<size_t>(w) * 2);
    } else {
      for (int x = 0; x < w; ++x) std::memcpy(out + x, row + x * pixel_stride, 2);
    }
  }
  *image = Grey16To8(wide);
}

// Dicts arrive as JSON text (json.dumps): held to the depth and node budget of every file
// ringsim reads (core/input_budget.h) before a parser builds anything from them.
nlohmann::json ParseJsonText(const std::string& text, const std::string& name) {
  CheckJsonBudget(text, name);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(name, "", std::string("malformed JSON: ") + e.what());
  }
}

ConfigNode ParseDocument(const std::string& text, bool is_path, const std::string& name) {
  if (is_path) return ConfigNode::LoadFile(text);
  CheckJsonBudget(text, name);
  return ConfigNode::FromString(text, name);
}

// (image, label JSON[, EXR channels]) of frame `frame_index` of a scene, as `ringsim render
// --scene S --seed SEED [--exr]` writes it (seed -1: the scene's seed; a `randomize:` scene
// draws frame N's scene as the command line's frame N). The channels are the
// EXR's (DESIGN §5): Y, Z, marker_index, marker_id, u, v, and E_lux, electrons with physics.
py::tuple Render(const std::string& scene_text, bool is_path, int64_t seed, const std::string& presets_dir,
                 int64_t frame_index, bool exr) {
  if (seed < -1) throw Error("", "seed", "must be >= 0, got " + std::to_string(seed));
  // FrameStem's six digits: the command line's frames are 000000-999999.
  if (frame_index < 0 || frame_index > 999999) {
    throw Error("", "frame", "must be in [0, 999999], got " + std::to_string(frame_index));
  }
  FrameInMemory frame;
  {
    py::gil_scoped_release release;
    const Scene scene = LoadScene(ParseDocument(scene_text, is_path, "<scene>"), presets_dir);
    const uint64_t sweep_seed = seed >= 0 ? static_cast<uint64_t>(seed) : scene.seed;
    FrameJobOptions options;
    options.write_exr = exr;
    const int index = static_cast<int>(frame_index);
    const uint64_t frame_seed = DeriveSeed(sweep_seed, static_cast<uint64_t>(index));
    // With `randomize:` the frame draws its scene from its seed, as `ringsim render` does.
    if (scene.randomize) {
      RandomDraws draws;
      frame = RenderFrameToMemory(DrawRandomScene(scene, frame_seed, &draws), index, frame_seed, options);
      frame.truth.randomize = RandomDrawsToJson(draws);
    } else {
      frame = RenderFrameToMemory(scene, index, frame_seed, options);
    }
  }
  const std::string label = FrameTruthToJson(frame.truth).dump();
  py::object image = frame.sixteen_bit() ? ToNumpy(std::move(frame.camera.grey16)) : ToNumpy(std::move(frame.camera.grey8));
  if (!exr) return py::make_tuple(image, label);
  RenderedFrame& r = frame.camera.rendered;
  py::dict channels;
  channels["Y"] = ToNumpy(std::move(r.radiance));
  channels["Z"] = ToNumpy(std::move(r.depth_m));
  channels["marker_index"] = ToNumpy(std::move(r.marker_index));
  channels["marker_id"] = ToNumpy(std::move(r.marker_id));
  channels["u"] = ToNumpy(std::move(r.u_m));
  channels["v"] = ToNumpy(std::move(r.v_m));
  if (!frame.camera.irradiance_lux.empty()) channels["E_lux"] = ToNumpy(std::move(frame.camera.irradiance_lux));
  if (!frame.camera.electrons.empty()) channels["electrons"] = ToNumpy(std::move(frame.camera.electrons));
  return py::make_tuple(image, label, channels);
}

CameraIntrinsics CameraOf(const std::string& camera_text, bool camera_is_path) {
  if (camera_is_path) return LoadCameraFile(camera_text);
  return CameraFromJson(ParseJsonText(camera_text, "<camera>"), "<camera>");
}

// One detector with its camera, kept across calls (ringsim.Detector): the detector's own
// buffers (the ring detector's scratch) and the input image's are reused from call to call.
class PyDetector {
 public:
  PyDetector(const std::string& camera_text, bool camera_is_path, const std::string& detector, double size_mm,
             const std::string& preset, const std::string& options_text, bool options_is_path)
      : camera_(CameraOf(camera_text, camera_is_path)), camera_name_(camera_is_path ? camera_text : "<camera>") {
    camera_.Check(camera_name_);
    // The command line's range (tools/cmd_detect.cc); %g, so 1e300 is not printed in full.
    if (!(size_mm > 0) || !(size_mm <= 1e5)) {
      char value[32];
      std::snprintf(value, sizeof(value), "%g", size_mm);
      throw Error("", "size_mm", std::string("must be in (0, 100000] mm, got ") + value);
    }
    // "ring_paper" as `--detector` spells it; the preset argument then agrees or is the default.
    const DetectorSpec spec = ParseDetectorSpec(detector, "", "detector", nullptr);
    if (spec.preset != "default" && preset != "default" && preset != spec.preset) {
      throw Error("", "preset", "'" + preset + "' contradicts detector '" + spec.label + "'");
    }
    DetectorRequest request;
    request.name = spec.name;
    request.size_m = size_mm * 1e-3;
    request.preset = spec.preset != "default" ? spec.preset : preset;
    if (options_is_path) {
      const DetectorConfigFile file = LoadDetectorConfigFile(options_text);
      if (!file.detector.empty() && file.detector != spec.name) {
        throw Error(options_text, "detector",
                    "the file is for '" + file.detector + "' but detector is '" + detector + "'");
      }
      request.options = file.options;
    } else if (!options_text.empty()) {
      request.options = ParseDocument(options_text, false, "<options>");
    }
    detector_ = CreateDetector(request);
  }

  // The detections of one image as `ringsim detect` prints them (a JSON list).
  std::string Detect(const py::handle& array) {
    const std::lock_guard<std::mutex> lock(mutex_);  // one call at a time: the buffers are shared
    GreyFromBuffer(array, &image_);
    if (image_.width() != camera_.width || image_.height() != camera_.height) {
      throw Error(camera_name_, "", "image is " + std::to_string(image_.width()) + "x" +
                                        std::to_string(image_.height()) + " but the camera is " +
                                        std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
    }
    std::vector<MarkerDetection> detections;
    {
      py::gil_scoped_release release;
      detections = detector_->Detect(image_, camera_);
    }
    nlohmann::json list = nlohmann::json::array();
    for (const auto& d : detections) list.push_back(DetectionToJson(d));
    return list.dump();
  }

 private:
  CameraIntrinsics camera_;
  std::string camera_name_;
  std::unique_ptr<Detector> detector_;
  ImageU8 image_;
  std::mutex mutex_;
};

// Runs an experiment into out_dir (as `ringsim sweep`) and returns summary.json's text and
// the experiment's warnings (Experiment::warnings; the package passes them to warnings.warn).
std::pair<std::string, std::vector<std::string>> Sweep(const std::string& config,
                                                       const std::string& out_dir, int threads) {
  py::gil_scoped_release release;
  const Experiment experiment = LoadExperiment(config);
  PipelineOptions options;
  options.threads = threads;
  options.progress = ProgressMode::kNone;
  RunExperiment(experiment, out_dir, options);
  return {LoadJsonFile(SummaryPath(out_dir)).dump(), experiment.warnings};
}

// ---------------------------------------------------------------------------------------
// A user's detector as a Python callable (DESIGN §10): fn(image, camera, **extras) -> a
// list of detection dicts, checked by DetectionsFromJson as every route's detections are.

// A callable as the package hands it over: ringsim/__init__.py has looked up which of the
// extras (size_m, frame, family) fn takes.
struct PythonDetectorSpec {
  std::string label;
  py::handle fn;                     // borrowed: the caller's dict keeps it alive for the call
  std::string family;                // "" : the markers' only family
  std::vector<std::string> extras;   // keyword arguments fn accepts
  std::string source;                // "python: module.qualname", for the report and fingerprint
};

// Calls fn with the GIL held, only for the call and the conversion of its result; the rest
// of the sweep runs without it. Holds no Python reference of its own, so it may be destroyed
// on a worker thread without the GIL.
class PythonFrameDetector : public FrameDetector {
 public:
  explicit PythonFrameDetector(PythonDetectorSpec spec) : spec_(std::move(spec)) {}

  std::vector<MarkerDetection> Detect(const FrameInput& input) override {
    RINGSIM_CHECK(input.image != nullptr && input.camera != nullptr);
    const std::string where = "frame " + std::to_string(input.frame) + ": python detector '" + spec_.label + "'";
    const std::string camera_text = CameraToJson(*input.camera).dump();
    std::string text;
    std::string failure;  // "raised ..." or "returned ..."
    {
      py::gil_scoped_acquire gil;
      // The exception's type and message, without the traceback: one line, as every error.
      auto describe = [](py::error_already_set& e) {
        return py::str(e.type().attr("__name__")).cast<std::string>() + ": " + py::str(e.value()).cast<std::string>();
      };
      py::object result;
      try {
        const ImageU8& grey = *input.image;
        py::array_t<uint8_t> image({grey.height(), grey.width()});
        std::memcpy(image.mutable_data(), grey.data(), grey.size());
        const py::module_ json = py::module_::import("json");
        py::dict kwargs;
        for (const std::string& extra : spec_.extras) {
          if (extra == "size_m") kwargs["size_m"] = input.size_m;
          if (extra == "frame") kwargs["frame"] = input.frame;
          if (extra == "family") kwargs["family"] = spec_.family;
        }
        const py::object camera = json.attr("loads")(camera_text);
        const auto t0 = std::chrono::steady_clock::now();
        result = spec_.fn(image, camera, **kwargs);
        last_time_ms_ = MsSince(t0);
      } catch (py::error_already_set& e) {
        failure = "raised " + describe(e);
      }
      if (failure.empty()) {
        try {
          // numpy numbers and arrays are written as their Python values (tolist); NaN and
          // infinities are refused here, as JSON has none.
          const py::cpp_function to_plain([](py::object value) -> py::object {
            if (py::hasattr(value, "tolist")) return value.attr("tolist")();
            throw py::type_error("a " + py::str(value.get_type().attr("__name__")).cast<std::string>() +
                                 " is no JSON value");
          });
          const py::module_ json = py::module_::import("json");
          text = json.attr("dumps")(result, py::arg("default") = to_plain, py::arg("allow_nan") = false)
                     .cast<std::string>();
        } catch (py::error_already_set& e) {
          failure = "returned what is no list of detection dicts (" + describe(e) + ")";
        }
      }
      result = py::object();  // released while the GIL is held
    }
    if (!failure.empty()) {
      for (char& c : failure) {
        if (c == '\n') c = ' ';
      }
      throw Error("", "detectors." + spec_.label, where + " " + failure);
    }
    try {
      CheckJsonBudget(text, "");
    } catch (const Error& err) {
      throw Error("", "detectors." + spec_.label, where + " returned what is " + err.what());
    }
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_array()) {
      const std::string shown = text.size() > 120 ? text.substr(0, 120) + "..." : text;
      throw Error("", "detectors." + spec_.label, where + " returned " + shown + ", expected a list of detection dicts");
    }
    std::vector<MarkerDetection> detections;
    try {
      detections = DetectionsFromJson(JsonNode(j, "", "detections"));
    } catch (const Error& err) {
      throw Error("", "detectors." + spec_.label, where + " returned an invalid detection: " + err.what());
    }
    for (size_t i = 0; i < detections.size(); ++i) {
      if (detections[i].family != spec_.family) {
        throw Error("", "detectors." + spec_.label,
                    where + " returned a detection of family '" + detections[i].family + "' (detections[" +
                        std::to_string(i) + "]); this detector's family is '" + spec_.family + "'");
      }
    }
    return detections;
  }

  // The time fn took, ms: without the wait for the GIL, which another worker's fn may hold.
  std::optional<double> LastTimeMs() const override { return last_time_ms_; }

 private:
  PythonDetectorSpec spec_;
  std::optional<double> last_time_ms_;
};

using PythonDetectorTuple = std::tuple<std::string, py::object, std::string, std::vector<std::string>, std::string>;

// The package's tuples (label, fn, family, extras, source) as specs; call with the GIL held.
std::vector<PythonDetectorSpec> PythonSpecs(const std::vector<PythonDetectorTuple>& tuples) {
  std::vector<PythonDetectorSpec> specs;
  const std::vector<std::string> registry = DetectorNames();
  for (const auto& [label, fn, family, extras, source] : tuples) {
    bool ok = !label.empty();
    for (char c : label) ok &= (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) throw Error("", "detectors", "a detector's name must be [a-z0-9_]+, got '" + label + "'");
    if (std::find(registry.begin(), registry.end(), label) != registry.end()) {
      throw Error("", "detectors." + label, "'" + label + "' is a built-in detector's name; give yours its own");
    }
    if (!py::isinstance<py::function>(fn) && !py::hasattr(fn, "__call__")) {
      throw Error("", "detectors." + label, "expected a callable fn(image, camera)");
    }
    specs.push_back({label, fn, family, extras, source});
  }
  return specs;
}

// The user detectors of `specs` as ExperimentDetectors; a spec without a family takes the
// only family of `families` (the markers').
std::vector<ExperimentDetector> PythonExperimentDetectors(const std::vector<PythonDetectorSpec>& specs,
                                                          const std::set<std::string>& families) {
  std::vector<ExperimentDetector> out;
  for (PythonDetectorSpec spec : specs) {
    if (spec.family.empty() && !families.empty()) {
      if (families.size() != 1) {
        throw Error("", "detectors." + spec.label,
                    "the markers are of " + std::to_string(families.size()) +
                        " families: give {\"fn\": fn, \"family\": ...}");
      }
      spec.family = *families.begin();
    }
    ExperimentDetector d;
    d.name = spec.label;
    d.label = spec.label;
    d.family = spec.family;
    d.source = spec.source;
    d.make = [spec](int /*worker*/) -> std::unique_ptr<FrameDetector> {
      return std::make_unique<PythonFrameDetector>(spec);
    };
    out.push_back(std::move(d));
  }
  return out;
}

// Sweep with the user's callables added after the experiment's detectors.
std::pair<std::string, std::vector<std::string>> SweepWithDetectors(
    const std::string& config, const std::string& out_dir, int threads,
    const std::vector<PythonDetectorTuple>& detectors) {
  const std::vector<PythonDetectorSpec> specs = PythonSpecs(detectors);
  py::gil_scoped_release release;
  Experiment experiment = LoadExperiment(config);
  std::set<std::string> families;
  for (const auto& m : experiment.markers) families.insert(m.spec.family);
  std::string extra;
  for (ExperimentDetector& d : PythonExperimentDetectors(specs, families)) {
    for (const auto& other : experiment.detectors) {
      if (other.label == d.label) throw Error(config, "detectors", "'" + d.label + "' is also in the experiment");
    }
    extra += "\ndetector " + d.label + " family " + d.Family() + " " + d.source;
    experiment.detectors.push_back(std::move(d));
  }
  // The callables join the fingerprint (as a command's words do), so a sweep run with other
  // detectors is not resumed as this one.
  if (!extra.empty()) experiment.fingerprint = FingerprintFiles({}, experiment.fingerprint + extra);
  PipelineOptions options;
  options.threads = threads;
  options.progress = ProgressMode::kNone;
  RunExperiment(experiment, out_dir, options);
  return {LoadJsonFile(SummaryPath(out_dir)).dump(), experiment.warnings};
}

// Validates a labelled dataset (as `ringsim validate`) with built-in detectors by name and
// the user's callables; returns summary.json's text.
// One entry of validate's `detections`: (name, file, format, family, export folder), as
// `ringsim validate --detections FILE --name NAME` and its per-file options.
using DetectionsTuple = std::tuple<std::string, std::string, std::string, std::string, std::string>;

std::string Validate(const std::string& dataset_dir, const std::string& out_dir,
                     const std::vector<std::string>& names, const std::vector<PythonDetectorTuple>& detectors,
                     const std::vector<DetectionsTuple>& detections, int threads) {
  const std::vector<PythonDetectorSpec> specs = PythonSpecs(detectors);
  py::gil_scoped_release release;
  if (names.empty() && specs.empty() && detections.empty()) {
    throw Error("", "detectors", "give at least one detector or detections file");
  }
  std::vector<ExperimentDetector> all;
  for (const auto& n : names) all.push_back(DatasetDetector(ParseDetectorSpec(n, "", "detectors", nullptr).label));
  // Detection files are read and checked before anything is written, as on the command line.
  std::set<std::string> input_files;
  if (!detections.empty()) {
    const std::vector<DatasetFrame> frames = LoadDatasetFrames(dataset_dir);
    for (const auto& [name, file, format, family, export_dir] : detections) {
      DetectionsRequest request;
      request.name = name;
      request.file = file;
      request.format = format;
      request.family = family;
      request.export_dir = export_dir;
      auto recorded = std::make_shared<const RecordedDetections>(ReadRecordedDetections(request, frames));
      input_files.insert(recorded->files.begin(), recorded->files.end());
      all.push_back(RecordedDetector(recorded));
    }
  }
  PipelineOptions options;
  options.threads = threads;
  options.progress = ProgressMode::kNone;
  // A family-less callable looks for the dataset's only family (RunDatasetValidation reads
  // and checks every label again, with the messages of `ringsim validate`).
  std::set<std::string> families;
  if (std::any_of(specs.begin(), specs.end(), [](const PythonDetectorSpec& s) { return s.family.empty(); })) {
    for (const std::string& path : ListFrameLabels(dataset_dir)) {
      for (const TruthMarker& m : LoadFrameTruth(path).markers) families.insert(m.family);
    }
    if (families.empty()) families.insert("");  // no markers: RunDatasetValidation says so
  }
  for (ExperimentDetector& d : PythonExperimentDetectors(specs, families)) all.push_back(std::move(d));
  RunDatasetValidation(dataset_dir, all, out_dir, options, input_files);
  return LoadJsonFile(SummaryPath(out_dir)).dump();
}

// An image file as stored: 8- or 16-bit grey.
py::object ReadImage(const std::string& path) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED | cv::IMREAD_IGNORE_ORIENTATION);
  if (m.empty()) throw Error(path, "", "cannot read image");
  if (m.channels() != 1) throw Error(path, "", "expected a grey image");
  if (m.depth() == CV_16U) {
    ImageU16 image(m.cols, m.rows);
    for (int y = 0; y < m.rows; ++y) std::memcpy(image.row(y), m.ptr<uint16_t>(y), m.cols * sizeof(uint16_t));
    return ToNumpy(std::move(image));
  }
  if (m.depth() != CV_8U) throw Error(path, "", "expected an 8- or 16-bit image");
  ImageU8 image(m.cols, m.rows);
  for (int y = 0; y < m.rows; ++y) std::memcpy(image.row(y), m.ptr<uint8_t>(y), m.cols);
  return ToNumpy(std::move(image));
}

// One frame of a labelled dataset through the C++ label reader (FrameTruthFromJson checks
// every key, as `ringsim validate` and the exports read it): (image as stored, label JSON).
py::tuple LoadDatasetFrame(const std::string& label_path) {
  const nlohmann::json j = LoadJsonFile(label_path);
  const FrameTruth truth = FrameTruthFromJson(j, label_path);
  if (truth.image.empty()) throw Error(label_path, "image", "missing required key");
  return py::make_tuple(ReadImage(ResolvePath(label_path, truth.image)), j.dump());
}

// `ringsim export --format bop|coco` (export/): the same files, the same checks.
py::dict Export(const std::string& format, const std::string& dataset_dir, const std::string& out_dir,
                const std::string& split, int scene_id) {
  py::dict out;
  if (format == "bop") {
    BopExportOptions options;
    options.split = split;
    options.scene_id = scene_id;
    BopExportCounters s;
    {
      py::gil_scoped_release release;
      s = ExportBop({dataset_dir}, out_dir, options);
    }
    out["images"] = s.images;
    out["annotations"] = s.annotations;
    out["objects"] = s.objects;
  } else if (format == "coco") {
    CocoExportCounters s;
    {
      py::gil_scoped_release release;
      s = ExportCoco({dataset_dir}, out_dir);
    }
    out["images"] = s.images;
    out["annotations"] = s.annotations;
    out["categories"] = s.categories;
  } else {
    throw Error("", "format", "expected bop or coco, got '" + format + "'");
  }
  return out;
}

}  // namespace
}  // namespace ringsim

PYBIND11_MODULE(_ringsim, m) {
  m.doc() = "ringsim's C++ libraries (use the ringsim package, not this module)";
  py::register_exception<ringsim::Error>(m, "Error", PyExc_ValueError);
  m.def("render", &ringsim::Render, py::arg("scene"), py::arg("is_path"), py::arg("seed"),
        py::arg("presets_dir"), py::arg("frame"), py::arg("exr"));
  py::class_<ringsim::PyDetector>(m, "Detector")
      .def(py::init<const std::string&, bool, const std::string&, double, const std::string&, const std::string&,
                    bool>(),
           py::arg("camera"), py::arg("camera_is_path"), py::arg("detector"), py::arg("size_mm"), py::arg("preset"),
           py::arg("options"), py::arg("options_is_path"))
      .def("detect", &ringsim::PyDetector::Detect, py::arg("image"));
  m.def("sweep", &ringsim::Sweep, py::arg("config"), py::arg("out"), py::arg("threads"));
  m.def("sweep_with_detectors", &ringsim::SweepWithDetectors, py::arg("config"), py::arg("out"),
        py::arg("threads"), py::arg("detectors"));
  m.def("validate", &ringsim::Validate, py::arg("dataset"), py::arg("out"), py::arg("names"),
        py::arg("detectors"), py::arg("detections"), py::arg("threads"));
  m.def("read_image", &ringsim::ReadImage, py::arg("path"));
  m.def("list_frame_labels", &ringsim::ListFrameLabels, py::arg("dir"));
  m.def("detector_names", &ringsim::DetectorNames);
  m.def("load_dataset_frame", &ringsim::LoadDatasetFrame, py::arg("label_path"));
  m.def("export", &ringsim::Export, py::arg("format"), py::arg("dataset"), py::arg("out"), py::arg("split"),
        py::arg("scene_id"));
  m.def("set_data_dir", &ringsim::SetInstalledDataDir, py::arg("dir"));
  m.attr("__version__") = RINGSIM_VERSION;
}
