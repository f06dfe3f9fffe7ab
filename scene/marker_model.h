// Printed marker models: what a marker looks like on its plane, and its named 3D points.
//
// Marker frame (DESIGN §2): origin at the centre, x right, y up, z toward the viewer; the
// printed face is the plane z = 0, seen from +z. Units: metres.
//
// Family conventions (tested in tests/marker_*_test.cc against the libraries themselves):
//  - ring: DESIGN §3. Sheet = the white square of side size_m (no extra margin). Keypoints
//    A, B, C, D, E (ring centres) then F (0, 0); A..D counter-clockwise seen from the front.
//    Ids 0-32 (core/marker_geometry.h RingCodeBookT, nested: ids 0-4 t = 0.50-0.82 every
//    0.08, 0-16 every 0.02, 0-32 every 0.01) all render and print; the default detector
//    decodes ids 0-16 (RingDecodeOptions::code_book_size, docs/results/ring_code_book/).
//  - apriltag: the module grid is exactly libapriltag 3.3's apriltag_to_image() (whole
//    total_width grid, including data outside the detection square for tagStandard*,
//    tagCircle*, tagCustom*; cells that are neither data nor white ring are black).
//    size_m = width_at_border modules = the square libapriltag detects: the outer edge of
//    the black border for classic families, the outer edge of the white ring for
//    reversed-border ones (libapriltag's own tag-size rule). Quiet zone: >= 2 white modules
//    beyond the outermost ink.
//  - aruco: OpenCV 4.6 bits (getBitsFromByteList, as drawMarker draws them) in a one-module
//    black border; size_m = outer edge of the black border; 2 white modules beyond it.
//  - apriltag / aruco keypoints: "top_left" (-h, h), "top_right" (h, h), "bottom_right"
//    (h, -h), "bottom_left" (-h, -h), "center" (0, 0), h = size_m / 2; top = +y, as the
//    library draws the tag (image row 0 at the top). cv::aruco corners 0..3 are these four
//    in this order; libapriltag's det->p[0..3] are bottom_left, bottom_right, top_right,
//    top_left (and its pixel centres sit at +0.5, see tests/marker_decode_test.cc).
//  - checkerboard: squares (row, col), row 0 at the top (largest y), col 0 at the left;
//    square (row, col) is BLACK when row + col is even, so the top-left square is black.
//    With that choice cv::findChessboardCorners(pattern = (squares_x - 1, squares_y - 1))
//    returns the inner corners in Keypoints() order ("corner_<row>_<col>", row-major from
//    the top-left inner corner, +x along a row) also when the view is rotated in plane by
//    90, 180 or 270 degrees (tested),
//    for boards with one odd and one even side (7 x 6 default); boards with both sides odd
//    or both even are 180-degree symmetric and their order is ambiguous. Sheet = board plus
//    one white square on every side. size_m = square size x squares_x.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/marker_geometry.h"

namespace ringsim {

class MarkerModel {
 public:
  virtual ~MarkerModel() = default;

  virtual std::string family() const = 0;  // "ring", "apriltag", "aruco", "checkerboard"
  virtual int id() const = 0;
  virtual double size_m() const = 0;       // the family's size rule (DESIGN §3)
  // Which code book within the family: the AprilTag family ("tag36h11"), the ArUco
  // dictionary ("DICT_4X4_50"), the checkerboard's squares ("7x6"); "" for the ring.
  virtual std::string variant() const { return ""; }

  // Half extents (x, y) of the printed sheet, quiet zone included: the sheet is
  // [-hx, hx] x [-hy, hy] in the marker plane, paper white outside the pattern.
  virtual Eigen::Vector2d HalfExtent_m() const = 0;

  // True where black ink is printed at marker-plane point p (metres). Outside the sheet
  // the answer is false; the renderer never asks there.
  virtual bool IsInk(const Eigen::Vector2d& p_marker_m) const = 0;

  // Named keypoints in the marker frame (ring: A..F; tags: four corners and centre;
  // checkerboard: inner corners).
  virtual std::vector<NamedPoint3d> Keypoints() const = 0;

  // SVG elements (no <svg> wrapper) drawing the ink, in millimetres, with the sheet's
  // top-left corner at (0, 0) and y down (SVG's frame), filled black.
  virtual std::string SvgInk_mm() const = 0;
};

// Builds a model from a scene's marker entry (family, id, size_mm, and per-family keys:
// `dictionary` for aruco, `tag_family` for apriltag, `squares` for checkerboard).
// Throws Error naming the file and key on bad values. `allowed_extra_keys` are keys the
// caller handles itself (e.g. cam_from_marker) and must not be reported as unknown.
std::shared_ptr<const MarkerModel> CreateMarkerModel(const ConfigNode& node,
                                                     const std::vector<std::string>& allowed_extra_keys);

// ---------------------------------------------------------------------------------------
// Typed construction (the command line and tests use this; the ConfigNode overload parses
// into a MarkerSpec and calls it).
struct MarkerSpec {
  std::string family = "ring";            // ring | apriltag | aruco | checkerboard
  int id = 0;                             // >= 0, within the family's code book
  double size_m = 0.09;                   // > 0, the family's size rule (DESIGN §3)
  std::string dictionary = "DICT_4X4_50";  // aruco: OpenCV's predefined dictionary name
  std::string tag_family = "tag36h11";    // apriltag: libapriltag family name
  int squares_x = 7;                      // checkerboard squares across (x), >= 2
  int squares_y = 6;                      // checkerboard squares down (y), >= 2
};

// Builds the model. Bad values throw Error(file, key_prefix + key, what), key one of
// "family", "id", "size_mm", "dictionary", "tag_family", "squares" (the scene passes the
// marker's key path plus ".", the command line passes "--" and then gets flag names:
// "--size-mm", "--tag-family").
std::shared_ptr<const MarkerModel> CreateMarkerModel(const MarkerSpec& spec,
                                                     const std::string& file,
                                                     const std::string& key_prefix = "");

// A complete SVG document of the sheet at exact millimetres: width="..mm" height="..mm",
// viewBox in mm, a white rectangle for the sheet, SvgInk_mm() on top, and `comment` (no
// "--" inside) as an XML comment. Print at 100 %.
std::string MarkerSvgDocument(const MarkerModel& model, const std::string& comment);
// A length in mm as written into SVG: fixed point, 6 decimals (1 nm), trailing zeros removed.
std::string FormatSvgMm(double value_mm);

// Names accepted for `tag_family` (libapriltag 3.3) and `dictionary` (OpenCV 4.6 aruco).
const std::vector<std::string>& AprilTagFamilyNames();
const std::vector<std::string>& ArucoDictionaryNames();
// Number of ids in a family's code book (ring: RingCodeBookT().size(), checkerboard: 1).
// Throws like CreateMarkerModel on an unknown family / dictionary / tag family.
int MarkerIdCount(const MarkerSpec& spec, const std::string& file,
                  const std::string& key_prefix = "");

}  // namespace ringsim
