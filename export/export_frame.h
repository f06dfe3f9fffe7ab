// One frame of a labelled dataset as the exporters need it: the label, where its image is,
// and the EXR's marker-index and depth channels (render/frame_job.h), plus the masks derived
// from them. Shared by the BOP and COCO exporters (export/bop.h, export/coco.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/file_io.h"
#include "core/image.h"
#include "validate/frame_label.h"

namespace ringsim {

struct ExportFrame {
  int image_id = 0;         // the label's file name as a number (000042.json -> 42)
  std::string label_path;
  std::string image_path;   // the label's "image", beside the label
  FrameTruth label;
  ImageF marker_index;      // EXR "marker_index": index into label.markers, -1: none
  ImageF depth_m;           // EXR "Z": camera-frame z of the pixel-centre hit, m; 0: none
};

// Reads the label, checks that its image exists, reads the EXR beside it (<stem>.exr, which
// `ringsim render --exr` writes) and checks that its size is the camera's. Every marker
// needs "sheet_half_extent_m". Throws Error(file, key, ...) on anything missing or malformed.
ExportFrame LoadExportFrame(const std::string& label_path);

// Every frame of a dataset folder (ListFrameLabels order).
std::vector<ExportFrame> LoadExportFrames(const std::string& dataset_dir);

// The folder of labelled frames that `dir` names: a sweep's output folder (it holds
// sweep.json) gives its images/ (written with `save_images: true`), any other folder itself.
// Throws Error(dir, "save_images", ...) for a sweep that kept no images.
std::string DatasetFolder(const std::string& dir);

// The labels of one dataset made of several folders (a sweep's shards, or render folders),
// each resolved by DatasetFolder, ordered by frame number (the label's NNNNNN). Frame numbers
// are the image ids of the exports, so two labels with one number are refused, naming both
// files: a sweep's shards hold disjoint frames (i mod N = K), separate renders need not.
std::vector<std::string> ListDatasetLabels(const std::vector<std::string>& dirs);

// The frame number of a label path (000042.json -> 42); Error when above 999999999.
int FrameNumberOf(const std::string& label_path);

// Pixels whose centre sees marker m first (the EXR's marker_index == m): 255, else 0.
ImageU8 VisibleMask(const ExportFrame& frame, int m);

// The whole printed sheet of each marker, as if nothing were in front of it: a pixel is set
// when its pixel-centre ray (exact, with distortion) meets the sheet rectangle
// [-hx, hx] x [-hy, hy] of the marker plane, from either side. The EXR's marker_index uses
// the same pixel-centre ray, so VisibleMask(frame, m) is a subset of SheetMasks(frame)[m].
std::vector<ImageU8> SheetMasks(const ExportFrame& frame);

// Pixel box of a mask's set pixels; count = 0 (and the box empty) when none is set.
struct MaskBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive pixel indices
  int64_t count = 0;
  int width() const { return x1 - x0 + 1; }
  int height() const { return y1 - y0 + 1; }
};
MaskBox BoxOfMask(const ImageU8& mask);

// An export's output folder, written all or nothing: files go into `<out_dir>.partial`, which
// Commit() renames to `out_dir`; destroyed uncommitted (an error), it removes what it wrote.
// Refuses an `out_dir` that holds files, so an export never mixes with an older one, and a
// second export into the same folder while this one runs (the staging folder's FolderLock).
class StagedDir {
 public:
  explicit StagedDir(const std::string& out_dir);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;
  const std::string& path() const { return staging_; }  // where to write
  void Commit();

 private:
  std::string out_dir_, staging_;
  std::unique_ptr<FolderLock> lock_;  // on staging_, held until destruction (after Commit too)
  bool committed_ = false;
};

// Copies a file (images); throws Error(to, "", ...) on failure.
void CopyFileTo(const std::string& from, const std::string& to);

}  // namespace ringsim
