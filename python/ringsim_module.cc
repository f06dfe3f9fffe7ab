// ringsim._ringsim: the C++ libraries behind the Python module (python/ringsim/__init__.py).
//
// Structured data crosses as JSON text (labels, cameras, detections, summaries), images as
// numpy arrays (2-D, uint8 or uint16, rows = y). ringsim::Error becomes ringsim.Error (a
// ValueError) with the same one-line `file:key: what is wrong` message. Long calls release
// the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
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
#include "core/rng.h"
#include "detector/detection_json.h"
#include "detector/detector.h"
#include "render/frame_job.h"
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
  m.def("read_image", &ringsim::ReadImage, py::arg("path"));
  m.def("list_frame_labels", &ringsim::ListFrameLabels, py::arg("dir"));
  m.def("detector_names", &ringsim::DetectorNames);
}
