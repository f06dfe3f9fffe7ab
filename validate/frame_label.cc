#include "validate/frame_label.h"

#include <algorithm>
#include <filesystem>

#include "core/error.h"

namespace ringsim {

std::vector<std::string> ListFrameLabels(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir, "", "not a folder");
  std::vector<std::string> labels;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.size() > 5 &&
        name.compare(name.size() - 5, 5, ".json") == 0 &&
        std::all_of(name.begin(), name.end() - 5, [](char c) { return c >= '0' && c <= '9'; })) {
      labels.push_back(entry.path().string());
    }
  }
  if (labels.empty()) throw Error(dir, "", "no frame labels (NNNNNN.json) in this folder");
  std::sort(labels.begin(), labels.end());
  return labels;
}

std::optional<Eigen::Vector2d> TruthCentrePx(const TruthMarker& marker,
                                             const CameraIntrinsics& camera) {
  if (auto c = camera.Project(marker.cam_from_marker.translation_m)) return c;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& kp : marker.keypoints) {
    if (kp.image_px) {
      sum += *kp.image_px;
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

}  // namespace ringsim
