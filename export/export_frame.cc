#include "export/export_frame.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <system_error>

#include "core/error.h"
#include "core/file_io.h"
#include "render/image_io.h"

namespace ringsim {
namespace fs = std::filesystem;

ExportFrame LoadExportFrame(const std::string& label_path) {
  ExportFrame frame;
  frame.label_path = label_path;
  frame.label = LoadFrameTruth(label_path);
  const fs::path path(label_path);
  frame.image_id = FrameNumberOf(label_path);
  frame.image_path = (path.parent_path() / frame.label.image).string();
  if (!FileExists(frame.image_path)) {
    throw Error(label_path, "image", "image file not found: " + frame.image_path);
  }
  const std::string exr_path = (path.parent_path() / (path.stem().string() + ".exr")).string();
  if (!FileExists(exr_path)) {
    throw Error(exr_path, "", "missing: the exports take masks and depth from the EXR (ringsim "
                               "render --exr)");
  }
  frame.marker_index = ReadExrChannel(exr_path, "marker_index");
  frame.depth_m = ReadExrChannel(exr_path, "Z");
  const CameraIntrinsics& camera = frame.label.camera;
  if (frame.marker_index.width() != camera.width || frame.marker_index.height() != camera.height) {
    throw Error(exr_path, "", "size differs from the label's camera (" +
                                  std::to_string(camera.width) + "x" + std::to_string(camera.height) + ")");
  }
  for (size_t m = 0; m < frame.label.markers.size(); ++m) {
    if (!frame.label.markers[m].sheet_half_extent_m) {
      throw Error(label_path, "markers[" + std::to_string(m) + "].sheet_half_extent_m",
                  "missing (a label from before ringsim wrote it?)");
    }
  }
  return frame;
}

std::string DatasetFolder(const std::string& dir) {
  const fs::path root(dir);
  std::error_code ec;
  if (!fs::exists(root / "sweep.json", ec)) return dir;
  const fs::path images = root / "images";
  if (!fs::is_directory(images, ec)) {
    throw Error((root / "sweep.json").string(), "save_images",
                "this sweep kept no images: run it with save_images: true and save_exr: true");
  }
  return images.string();
}

int FrameNumberOf(const std::string& label_path) {
  const std::string stem = fs::path(label_path).stem().string();
  if (stem.empty() || stem.size() > 9) throw Error(label_path, "", "frame number above 999999999");
  return std::stoi(stem);  // ListFrameLabels: digits only
}

std::vector<std::string> ListDatasetLabels(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw Error("", "--dataset", "no dataset folder given");
  std::map<int, std::string> by_frame;
  for (const std::string& dir : dirs) {
    for (const std::string& label : ListFrameLabels(DatasetFolder(dir))) {
      const auto [it, inserted] = by_frame.emplace(FrameNumberOf(label), label);
      if (!inserted) {
        throw Error(label, "", "frame number " + std::to_string(it->first) + " is also " + it->second +
                                   ": the exports' image ids are frame numbers and must be unique");
      }
    }
  }
  std::vector<std::string> labels;
  for (const auto& [frame, label] : by_frame) labels.push_back(label);
  return labels;
}

std::vector<ExportFrame> LoadExportFrames(const std::string& dataset_dir) {
  std::vector<ExportFrame> frames;
  for (const std::string& label : ListFrameLabels(dataset_dir)) frames.push_back(LoadExportFrame(label));
  return frames;
}

ImageU8 VisibleMask(const ExportFrame& frame, int m) {
  ImageU8 mask(frame.marker_index.width(), frame.marker_index.height(), 0);
  for (size_t i = 0; i < mask.size(); ++i) {
    if (frame.marker_index.data()[i] == static_cast<float>(m)) mask.data()[i] = 255;
  }
  return mask;
}

std::vector<ImageU8> SheetMasks(const ExportFrame& frame) {
  const CameraIntrinsics& camera = frame.label.camera;
  const double valid_radius = camera.ValidRadius();
  // One ray per pixel centre, shared by every marker (Unproject runs Newton with distortion).
  std::vector<Eigen::Vector3d> rays(static_cast<size_t>(camera.width) * camera.height,
                                    Eigen::Vector3d::Zero());
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      if (const auto ray = camera.UnprojectRay(Eigen::Vector2d(x, y), valid_radius)) {
        rays[static_cast<size_t>(y) * camera.width + x] = *ray;
      }
    }
  }
  std::vector<ImageU8> masks;
  for (const TruthMarker& marker : frame.label.markers) {
    const Eigen::Vector2d h = *marker.sheet_half_extent_m;
    const Rigid3d marker_from_cam = marker.cam_from_marker.ToRigid().Inverse();
    const Eigen::Matrix3d rotation = marker_from_cam.RotationMatrix();
    const Eigen::Vector3d centre = marker_from_cam.translation;  // the camera, marker frame
    ImageU8 mask(camera.width, camera.height, 0);
    for (size_t i = 0; i < rays.size(); ++i) {
      const Eigen::Vector3d ray = rotation * rays[i];
      if (!(std::abs(ray.z()) > 1e-15)) continue;  // no ray, or parallel to the sheet
      const double s = -centre.z() / ray.z();
      if (!(s > 0)) continue;
      const Eigen::Vector3d p = centre + s * ray;
      if (std::abs(p.x()) <= h.x() && std::abs(p.y()) <= h.y()) mask.data()[i] = 255;
    }
    masks.push_back(std::move(mask));
  }
  return masks;
}

MaskBox BoxOfMask(const ImageU8& mask) {
  MaskBox box;
  box.x0 = mask.width();
  box.y0 = mask.height();
  for (int y = 0; y < mask.height(); ++y) {
    for (int x = 0; x < mask.width(); ++x) {
      if (!mask(x, y)) continue;
      ++box.count;
      box.x0 = std::min(box.x0, x);
      box.y0 = std::min(box.y0, y);
      box.x1 = std::max(box.x1, x);
      box.y1 = std::max(box.y1, y);
    }
  }
  if (box.count == 0) box = MaskBox();
  return box;
}

namespace {
// `out_dir` without a trailing slash ("out/" -> "out"), so that the staging folder is its
// sibling "out.partial", never a folder inside it.
std::string WithoutTrailingSlash(const std::string& out_dir) {
  fs::path p = fs::path(out_dir).lexically_normal();
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p.string();
}
}  // namespace

StagedDir::StagedDir(const std::string& out_dir)
    : out_dir_(WithoutTrailingSlash(out_dir)), staging_(out_dir_ + ".partial") {
  std::error_code ec;
  if (fs::exists(out_dir_, ec) && !(fs::is_directory(out_dir_, ec) && fs::is_empty(out_dir_, ec))) {
    throw Error(out_dir, "", "exists and is not an empty folder (an export never mixes with an older one)");
  }
  // The staging folder's lock first: a second export into the same folder is refused while
  // this one runs, instead of removing its files. What a killed export left is removed then.
  EnsureWritableDirectory(staging_);
  lock_ = std::make_unique<FolderLock>(staging_);
  for (const auto& entry : fs::directory_iterator(staging_, ec)) fs::remove_all(entry.path(), ec);
}

StagedDir::~StagedDir() {
  std::error_code ec;
  if (!committed_) fs::remove_all(staging_, ec);
}

void StagedDir::Commit() {
  std::error_code ec;
  fs::remove(out_dir_, ec);  // an empty folder, if any (checked in the constructor)
  fs::rename(staging_, out_dir_, ec);
  if (ec) throw Error(out_dir_, "", "cannot move the export into place: " + ec.message());
  committed_ = true;
}

void CopyFileTo(const std::string& from, const std::string& to) {
  std::error_code ec;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw Error(to, "", "cannot copy " + from + ": " + ec.message());
}

}  // namespace ringsim
