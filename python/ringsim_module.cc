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
#include <cstring>
#include <memory>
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
#include "core/image.h"
#include "core/json_io.h"
#include "core/json_reader.h"
#include "core/rng.h"
#include "detector/detection_json.h"
#include "detector/detector.h"
#include "render/frame_job.h"
#include "render/frame_truth.h"
#include "scene/scene.h"
#include "validate/experiment.h"
#include "validate/frame_label.h"
#include "validate/pipeline.h"
#include "validate/sweep_runner.h"

namespace py = pybind11;

namespace ringsim {
namespace {

template <typename T>
py::array_t<T> ToNumpy(const Image<T>& image) {
  py::array_t<T> out({image.height(), image.width()});
  std::memcpy(out.mutable_data(), image.data(), image.size() * sizeof(T));
  return out;
}

// Any 2-D uint8 or uint16 array (any strides) -> 8-bit grey as ringsim reads images: 16-bit
// through Grey16To8, as `ringsim detect` converts a 16-bit PNG.
ImageU8 GreyFromNumpy(const py::array& array) {
  if (array.ndim() != 2) {
    throw Error("", "image", "expected a 2-D (grey) array, got " + std::to_string(array.ndim()) + " dimensions");
  }
  const int height = static_cast<int>(array.shape(0)), width = static_cast<int>(array.shape(1));
  if (array.dtype().is(py::dtype::of<uint8_t>())) {
    const auto a = py::array_t<uint8_t>::ensure(array).unchecked<2>();
    ImageU8 image(width, height);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) image(x, y) = a(y, x);
    }
    return image;
  }
  if (array.dtype().is(py::dtype::of<uint16_t>())) {
    const auto a = py::array_t<uint16_t>::ensure(array).unchecked<2>();
    ImageU16 image(width, height);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) image(x, y) = a(y, x);
    }
    return Grey16To8(image);
  }
  throw Error("", "image", "expected dtype uint8 or uint16, got " + std::string(py::str(array.dtype())));
}

ConfigNode ParseDocument(const std::string& text, bool is_path, const std::string& name) {
  return is_path ? ConfigNode::LoadFile(text) : ConfigNode::FromString(text, name);
}

// (image, label JSON) of frame 0 of a scene, as `ringsim render --scene S --seed SEED` writes
// it (seed < 0: the scene's seed).
py::tuple Render(const std::string& scene_text, bool is_path, int64_t seed, const std::string& presets_dir) {
  FrameInMemory frame;
  {
    py::gil_scoped_release release;
    const Scene scene = LoadScene(ParseDocument(scene_text, is_path, "<scene>"), presets_dir);
    const uint64_t sweep_seed = seed >= 0 ? static_cast<uint64_t>(seed) : scene.seed;
    frame = RenderFrameToMemory(scene, 0, DeriveSeed(sweep_seed, 0), FrameJobOptions{});
  }
  py::object image = frame.sixteen_bit() ? py::object(ToNumpy(frame.camera.grey16))
                                         : py::object(ToNumpy(frame.camera.grey8));
  return py::make_tuple(image, FrameTruthToJson(frame.truth).dump());
}

std::string Detect(const py::array& array, const std::string& camera_text, bool camera_is_path,
                   const std::string& detector, double size_mm, const std::string& preset,
                   const std::string& options_text, bool options_is_path) {
  const ImageU8 image = GreyFromNumpy(array);
  const CameraIntrinsics camera =
      camera_is_path ? LoadCameraFile(camera_text)
                     : CameraFromJson(nlohmann::json::parse(camera_text), "<camera>");
  const std::string camera_name = camera_is_path ? camera_text : "<camera>";
  camera.Check(camera_name);
  if (image.width() != camera.width || image.height() != camera.height) {
    throw Error(camera_name, "", "image is " + std::to_string(image.width()) + "x" +
                                     std::to_string(image.height()) + " but the camera is " +
                                     std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  if (!(size_mm > 0)) throw Error("", "size_mm", "must be > 0, got " + std::to_string(size_mm));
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
      throw Error(options_text, "detector", "the file is for '" + file.detector + "' but detector is '" + detector + "'");
    }
    request.options = file.options;
  } else if (!options_text.empty()) {
    request.options = ConfigNode::FromString(options_text, "<options>");
  }
  std::vector<MarkerDetection> detections;
  {
    py::gil_scoped_release release;
    detections = CreateDetector(request)->Detect(image, camera);
  }
  nlohmann::json list = nlohmann::json::array();
  for (const auto& d : detections) list.push_back(DetectionToJson(d));
  return list.dump();
}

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
        last_time_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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
std::string Validate(const std::string& dataset_dir, const std::string& out_dir,
                     const std::vector<std::string>& names, const std::vector<PythonDetectorTuple>& detectors,
                     int threads) {
  const std::vector<PythonDetectorSpec> specs = PythonSpecs(detectors);
  py::gil_scoped_release release;
  if (names.empty() && specs.empty()) throw Error("", "detectors", "give at least one detector");
  std::vector<ExperimentDetector> all;
  for (const auto& n : names) all.push_back(DatasetDetector(ParseDetectorSpec(n, "", "detectors", nullptr).label));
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
  RunDatasetValidation(dataset_dir, all, out_dir, options);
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
    return ToNumpy(image);
  }
  if (m.depth() != CV_8U) throw Error(path, "", "expected an 8- or 16-bit image");
  ImageU8 image(m.cols, m.rows);
  for (int y = 0; y < m.rows; ++y) std::memcpy(image.row(y), m.ptr<uint8_t>(y), m.cols);
  return ToNumpy(image);
}

}  // namespace
}  // namespace ringsim

PYBIND11_MODULE(_ringsim, m) {
  m.doc() = "ringsim's C++ libraries (use the ringsim package, not this module)";
  py::register_exception<ringsim::Error>(m, "Error", PyExc_ValueError);
  m.def("render", &ringsim::Render, py::arg("scene"), py::arg("is_path"), py::arg("seed"),
        py::arg("presets_dir"));
  m.def("detect", &ringsim::Detect, py::arg("image"), py::arg("camera"), py::arg("camera_is_path"),
        py::arg("detector"), py::arg("size_mm"), py::arg("preset"), py::arg("options"),
        py::arg("options_is_path"));
  m.def("sweep", &ringsim::Sweep, py::arg("config"), py::arg("out"), py::arg("threads"));
  m.def("sweep_with_detectors", &ringsim::SweepWithDetectors, py::arg("config"), py::arg("out"),
        py::arg("threads"), py::arg("detectors"));
  m.def("validate", &ringsim::Validate, py::arg("dataset"), py::arg("out"), py::arg("names"),
        py::arg("detectors"), py::arg("threads"));
  m.def("read_image", &ringsim::ReadImage, py::arg("path"));
  m.def("list_frame_labels", &ringsim::ListFrameLabels, py::arg("dir"));
  m.def("detector_names", &ringsim::DetectorNames);
}
