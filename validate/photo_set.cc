#include "validate/photo_set.h"

#include "validate/image_read.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/config.h"
#include "core/error.h"

namespace ringsim {

namespace fs = std::filesystem;

ImageU8 ReadImageAsGrey(const std::string& path) {
  return ReadGreyImageFile(path);  // validate/image_read.h: headers checked before decoding
}

CameraIntrinsics UncalibratedPinhole(int width, int height) {
  CameraIntrinsics camera;
  camera.width = width;
  camera.height = height;
  camera.fx = width;
  camera.fy = width;
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  return camera;
}

bool IsPngOrJpegName(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

namespace {

// The file's first bytes are a PNG signature or a JPEG start of image (the only formats
// DecodeGreyImage reads; cv::haveImageReader asked the same of OpenCV's decoders).
bool StartsLikePngOrJpeg(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[8] = {};
  in.read(reinterpret_cast<char*>(b), sizeof b);
  const std::streamsize n = in.gcount();
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (n == 8 && std::equal(b, b + 8, kPng)) return true;
  return n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
}

// The PNG/JPEG files of a folder, sorted by name.
std::vector<std::string> FolderImages(const std::string& folder) {
  std::vector<std::string> out;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.is_regular_file() && IsPngOrJpegName(entry.path().string())) {
      out.push_back((fs::path(folder) / entry.path().filename()).string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string Canonical(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec);
  return ec ? fs::path(path).lexically_normal().string() : p.string();
}

}  // namespace

std::vector<std::string> ExpandImagePaths(const std::vector<std::string>& files_or_folders) {
  std::vector<std::string> out;
  for (const auto& path : files_or_folders) {
    if (fs::is_directory(path)) {
      const std::vector<std::string> files = FolderImages(path);
      if (files.empty()) throw Error(path, "", "folder has no PNG or JPEG file");
      out.insert(out.end(), files.begin(), files.end());
    } else if (fs::exists(path)) {
      if (!StartsLikePngOrJpeg(path)) throw Error(path, "", "not a PNG or JPEG image");
      out.push_back(path);
    } else {
      throw Error(path, "", "image file or folder not found");
    }
  }
  return out;
}

const std::vector<std::string>& MarkerFamilies() {
  static const std::vector<std::string> families = {"ring", "apriltag", "aruco", "checkerboard"};
  return families;
}

PhotoManifest LoadPhotoManifest(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  if (!root.IsMap()) throw Error(path, "", "expected a map with the key `images`");
  root.CheckKeys({"images"});
  const ConfigNode images = root.Child("images");
  if (!images.IsSequence()) throw root.MakeError("images", "expected a list of entries");
  PhotoManifest manifest;
  manifest.file = path;
  for (const ConfigNode& node : images.Elements()) {
    if (!node.IsMap()) throw Error(path, node.key_path(), "expected a map with `path` and `shows`");
    node.CheckKeys({"path", "package", "shows"});
    PhotoEntry entry;
    const std::string given = node.String("path");
    if (given.empty()) throw node.MakeError("path", "must not be empty");
    entry.path = ResolvePath(path, given);
    entry.package = node.String("package", std::string());
    const ConfigNode shows = node.Child("shows");
    if (!shows.IsSequence()) throw node.MakeError("shows", "expected a list of families ([] for none)");
    for (const ConfigNode& family_node : shows.Elements()) {
      const std::string family = family_node.Text("a marker family name");
      const auto& known = MarkerFamilies();
      if (std::find(known.begin(), known.end(), family) == known.end()) {
        throw Error(path, family_node.key_path(),
                    "unknown family '" + family + "' (ring, apriltag, aruco, checkerboard)");
      }
      entry.shows.push_back(family);
    }
    manifest.entries.push_back(std::move(entry));
  }
  return manifest;
}

PhotoSet BuildPhotoSet(const std::vector<std::string>& images,
                       const std::optional<PhotoManifest>& manifest, bool no_markers) {
  PhotoSet set;
  std::set<std::string> listed;
  auto add = [&](const std::string& path) {
    if (listed.insert(Canonical(path)).second) set.images.push_back({path, "", std::nullopt});
  };
  for (const auto& path : ExpandImagePaths(images)) add(path);
  if (manifest) {
    for (const PhotoEntry& entry : manifest->entries) {
      if (!fs::exists(entry.path)) {
        set.missing.push_back(entry);
        continue;
      }
      for (const auto& path : ExpandImagePaths({entry.path})) add(path);
    }
  }
  for (PhotoImage& image : set.images) {
    if (no_markers) image.shows = std::vector<std::string>();
    if (!manifest) continue;
    const std::string file = Canonical(image.path);
    const std::string folder = fs::path(file).parent_path().string();
    for (const PhotoEntry& entry : manifest->entries) {
      const std::string covered = Canonical(entry.path);
      if (covered != file && covered != folder) continue;
      image.shows = entry.shows;
      image.package = entry.package;
    }
  }
  return set;
}

}  // namespace ringsim
