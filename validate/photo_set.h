// Real photographs as detector input: reading any image file as grey, listing the PNG/JPEG
// files of folders, and the photo-set manifest that says which marker families each
// photograph shows (so that every other detection on it is known to be false).
//
// Used by `ringsim detect` and `ringsim bench --images` (tools/) and by the photo tests
// (tests/ring_photo_test.cc, on the set of tests/photos/manifest.yaml).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"

namespace ringsim {

// Any PNG/JPEG (grey, colour, palette, with alpha; 8 or 16 bit) as 8-bit grey, the way
// `ringsim detect` reads it: colour by OpenCV's luma (0.299 R + 0.587 G + 0.114 B), 16 bit
// by Grey16To8 (core/image.h), in the sensor's own orientation (EXIF rotation ignored: a
// rotated image would no longer match its calibration). Unlike ReadGreyImage
// (validate/pipeline.h), which reads ringsim's own grey frames and rejects colour, this takes
// photographs. Throws Error(path, "", ...) when the file cannot be read.
ImageU8 ReadImageAsGrey(const std::string& path);

// The camera of a photograph without calibration: a pinhole with f = image width (px), the
// principal point at the image centre and no distortion. Poses from it are not judged; it
// only lets a detector that needs a camera run (`ringsim bench --images` without --camera).
CameraIntrinsics UncalibratedPinhole(int width, int height);

// True for a name ending in .png, .jpg or .jpeg (any case): the files a folder stands for.
bool IsPngOrJpegName(const std::string& path);

// Each entry a file (kept as given) or a folder (its PNG/JPEG files, not recursive, sorted
// by name), in the order given. Throws Error(entry, "", ...) for a path that does not exist,
// a folder with no PNG/JPEG file, or a file OpenCV has no reader for.
std::vector<std::string> ExpandImagePaths(const std::vector<std::string>& files_or_folders);

// The marker families a detection can have (detector/detection.h): ring, apriltag, aruco,
// checkerboard.
const std::vector<std::string>& MarkerFamilies();

// A photo-set manifest (tests/photos/manifest.yaml):
//   images:
//     - path: /usr/share/doc/opencv-doc/examples/data   # a file or a folder (its PNG/JPEGs)
//       package: opencv-doc     # the Debian package that installs it; optional, for messages
//       shows: []               # marker families the image(s) show; [] = none
//     - path: /usr/share/doc/opencv-doc/examples/data/left01.jpg
//       shows: [checkerboard]   # a later entry overrides an earlier one for its files
// A relative path is taken from the manifest's folder.
struct PhotoEntry {
  std::string path;
  std::string package;             // "" when not given
  std::vector<std::string> shows;  // families from MarkerFamilies()
};
struct PhotoManifest {
  std::string file;
  std::vector<PhotoEntry> entries;
};
// Throws Error(file, key, ...) for a missing file, an unknown key, a family not in
// MarkerFamilies() or an entry without a path. Does not look at the entries' paths.
PhotoManifest LoadPhotoManifest(const std::string& path);

struct PhotoImage {
  std::string path;
  std::string package;  // of the entry that listed or labelled it ("" when none)
  // The families the image shows, when known: every detection of another family is false.
  std::optional<std::vector<std::string>> shows;
};
struct PhotoSet {
  std::vector<PhotoImage> images;
  std::vector<PhotoEntry> missing;  // manifest entries whose path is not installed here
};
// The images of `--images` (ExpandImagePaths, so a missing one throws) followed by those of
// the manifest's entries not already listed; a manifest entry whose path does not exist goes
// to `missing` instead of throwing, since a package may not be installed. Each image is
// labelled by the last manifest entry that covers it (its own file, or its folder); an image
// no entry covers shows nothing when `no_markers`, and is not judged otherwise.
PhotoSet BuildPhotoSet(const std::vector<std::string>& images,
                       const std::optional<PhotoManifest>& manifest, bool no_markers);

}  // namespace ringsim
