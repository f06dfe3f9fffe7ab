// Detections recorded by another program, read back and scored like a built-in detector
// (`ringsim validate --detections FILE --name NAME`, DESIGN §6).
//
// Three formats, told apart by their content unless given:
//  - ringsim: JSON lines exactly as `ringsim detect` prints them (docs/detection.schema.json):
//    one object per image, {image, detector, detections, time_ms, over_budget, steps_ms};
//    `image` and `detections` are required. The image is matched to the dataset's label by
//    file name (the label's `image`; the path `ringsim detect` was given works, its folder is
//    ignored). When the lines name more than one `detector`, only those naming NAME are read.
//  - bop: BOP's results CSV `scene_id,im_id,obj_id,score,R,t,time` (the header line
//    optional; R row-major, 9 numbers separated by spaces; t in mm; time in s, -1 unknown)
//    against a `ringsim export --format bop` folder: im_id is the dataset's frame number
//    (the label's NNNNNN), obj_id a key of the export's objects.json, scene_id a scene folder
//    (NNNNNN/ in the export or in a split folder such as test/). A row gives a pose,
//    scored as given; its centre is the projection of the marker origin, and it has no
//    keypoints (keypoint error not applicable). R must be orthonormal within 1e-4 (a
//    rotation printed with 6 decimals passes) with determinant +1; it is then replaced by
//    the nearest rotation.
//  - coco: COCO keypoint results `[{image_id, category_id, keypoints: [x, y, v, ...], score}]`
//    against a `ringsim export --format coco` folder: image_id an `images[]` id (its frame is
//    `ringsim_frame`, else the stem of `file_name`), category_id a `categories[]` id (its
//    `keypoints` name the points, its family is the family of the dataset whose name it is or
//    starts with + "_"). x and y are COCO's pixel-corner coordinates (ringsim's + 0.5) and are
//    shifted back; points with v = 0 are dropped. COCO results carry no marker id: a row's
//    optional `marker_id` gives it, else it is the id of the frame's one marker of that family
//    (a frame showing two needs `marker_id`). Keypoints are posed by the built-ins' PnP
//    backend (PoseFromKeypoints). `bbox` is allowed and ignored.
//
// Every detection of one file must be of one family (the family it is scored on), or the
// family is given (`--family`) and every detection must be of it. An image of the dataset
// with no row is a miss (no detections, time unknown). Time: the line's `time_ms`, BOP's
// time x 1000; unknown (BOP -1, COCO) is NaN. BOP's and COCO's `score` (any confidence) is
// clamped to ringsim's [0, 1]; it is carried, not scored.
//
// Everything is checked when the file is read, before any output exists: an image not in the
// dataset, a duplicate row, a missing or unknown key, a non-finite number, a rotation that is
// not one, an unknown obj_id or category, an export whose frames are not the dataset's. Each
// defect is one line `file:line: what` (COCO, one JSON array: `file:[index].key: what`); up
// to kMaxDefects are collected and thrown as one Error whose message has a line per defect.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "detector/detection.h"
#include "render/frame_truth.h"
#include "validate/experiment.h"

namespace ringsim {

constexpr int kMaxDefects = 50;

struct DetectionsRequest {
  std::string file;        // --detections
  std::string name;        // --name: the detector's label in frames.csv, summary and report
  std::string format;      // --detections-format: "" (from the content), ringsim, bop, coco
  std::string family;      // --family: "" takes the family of the detections
  std::string export_dir;  // --export: the BOP or COCO export of the dataset (bop, coco)
};

// A frame of the dataset as the readers match rows to it.
struct DatasetFrame {
  int64_t frame = 0;       // the label's NNNNNN
  std::string label_file;  // its path
  FrameTruth label;
};

// The frames of a labelled folder (ListFrameLabels, LoadFrameTruth), by frame number.
std::vector<DatasetFrame> LoadDatasetFrames(const std::string& dataset_dir);

struct RecordedFrame {
  std::vector<MarkerDetection> detections;
  double time_ms = NAN;  // NaN: unknown
  bool over_budget = false;
};

struct RecordedDetections {
  std::string name;    // the label
  std::string family;  // the family it is scored on
  std::string format;  // ringsim, bop or coco
  std::string source;  // for the summary and report: "file: dets.jsonl (ringsim detection lines)"
  std::map<int64_t, RecordedFrame> frames;  // by frame number; absent: a miss
  std::set<std::string> files;  // every file read (the fingerprint hashes their bytes)
  int64_t detections = 0;       // total, for the console
};

// Reads and checks `request.file` against the dataset's frames; throws Error with one line
// per defect (at most kMaxDefects) when anything is wrong.
RecordedDetections ReadRecordedDetections(const DetectionsRequest& request,
                                          const std::vector<DatasetFrame>& frames);

// A detector of the validation that returns the recorded detections of each frame (looked up
// by FrameInput::frame) with their recorded time.
ExperimentDetector RecordedDetector(std::shared_ptr<const RecordedDetections> recorded);

}  // namespace ringsim
