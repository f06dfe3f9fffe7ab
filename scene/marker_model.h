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
//  - charuco: OpenCV 4.6's cv::aruco::CharucoBoard (squares_x, squares_y, square, marker
//    side = marker_ratio x square, dictionary), drawn as CharucoBoard::draw draws it: the
//    chessboard of the checkerboard family (top-left square black), and in the white squares,
//    in row-major order from the top-left, the dictionary's markers 0, 1, 2, ... centred in
//    their square, each with its one-module black border, upright (its top at +y). OpenCV's
//    board frame is x right, y down from the board's top-left corner: board (X, Y) is marker
//    (X - W / 2, H / 2 - Y). Keypoints: the inner corners as the checkerboard's
//    ("corner_<row>_<col>"), which is OpenCV's chessboardCorners order: corner id
//    row * (squares_x - 1) + col. Sheet = board plus one white square on every side;
//    size_m = square size x squares_x.
//  - image: a user's grey or black-and-white PNG of w x h pixels printed size_m wide and
//    size_m h / w high; the sheet is the image (its own quiet zone, if any, included). Pixel
//    (u, v) of the file (centres at integers, DESIGN §2) is marker point
//    ((u + 0.5) p - size_m / 2, size_m h / (2 w) - (v + 0.5) p), p = size_m / w. Grey g in
//    [0, 1] prints as ink coverage 1 - g; the renderer box-filters it over each sample's
//    footprint (scene/image_texture.h). Keypoints: the user's, in the file's pixel coordinates.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/marker_geometry.h"
#include "scene/image_texture.h"

namespace ringsim {

class MarkerModel {
 public:
  virtual ~MarkerModel() = default;

  // "ring", "apriltag", "aruco", "checkerboard", "charuco", "image"
  virtual std::string family() const = 0;
  virtual int id() const = 0;
  virtual double size_m() const = 0;       // the family's size rule (DESIGN §3)
  // Which code book within the family: the AprilTag family ("tag36h11"), the ArUco
  // dictionary ("DICT_4X4_50"), the checkerboard's squares ("7x6"), the ChArUco board's
  // squares, dictionary and marker ratio ("7x6_DICT_4X4_50_0.75"), the image's path; "" for
  // the ring.
  virtual std::string variant() const { return ""; }

  // Half extents (x, y) of the printed sheet, quiet zone included: the sheet is
  // [-hx, hx] x [-hy, hy] in the marker plane, paper white outside the pattern.
  virtual Eigen::Vector2d HalfExtent_m() const = 0;

  // True where black ink is printed at marker-plane point p (metres). Outside the sheet
  // the answer is false; the renderer never asks there.
  virtual bool IsInk(const Eigen::Vector2d& p_marker_m) const = 0;

  // True when the print has grey levels (family image): the renderer then shades each sample
  // with InkCoverage over its footprint instead of IsInk at its hit.
  virtual bool Textured() const { return false; }
  // Mean ink coverage in [0, 1] (0 paper, 1 ink) over the box p +- half_box_m (marker plane,
  // metres). Binary prints answer IsInk(p): their edges are resolved by the renderer's edge
  // pass, which samples them finely, so filtering them here would only blur the edges.
  virtual double InkCoverage(const Eigen::Vector2d& p_marker_m,
                             const Eigen::Vector2d& half_box_m) const {
    (void)half_box_m;
    return IsInk(p_marker_m) ? 1.0 : 0.0;
  }

  // Named keypoints in the marker frame (ring: A..F; tags: four corners and centre;
  // checkerboard: inner corners).
  virtual std::vector<NamedPoint3d> Keypoints() const = 0;

  // SVG elements (no <svg> wrapper) drawing the ink, in millimetres, with the sheet's
  // top-left corner at (0, 0) and y down (SVG's frame), filled black.
  virtual std::string SvgInk_mm() const = 0;
};

// ---------------------------------------------------------------------------------------
// Typed construction (the command line and tests use this; the ConfigNode overload parses
// into a MarkerSpec and calls it).

// A keypoint of an image marker in the image file's pixel coordinates (DESIGN §2).
struct ImageKeypoint {
  std::string name;
  Eigen::Vector2d image_px = Eigen::Vector2d::Zero();
};

struct MarkerSpec {
  std::string family = "ring";            // ring | apriltag | aruco | checkerboard | charuco | image
  int id = 0;                             // >= 0, within the family's code book (image: any)
  double size_m = 0.09;                   // > 0, the family's size rule (DESIGN §3)
  std::string dictionary = "DICT_4X4_50";  // aruco, charuco: OpenCV's predefined dictionary name
  std::string tag_family = "tag36h11";    // apriltag: libapriltag family name
  int squares_x = 7;                      // checkerboard, charuco: squares across (x), >= 2
  int squares_y = 6;                      // checkerboard, charuco: squares down (y), >= 2
  double marker_ratio = 0.75;             // charuco: marker side / square side, (0, 1)
  // image: the PNG's path (as the label records it), its texture (read once, shared by every
  // model built from the spec; ReadGreyPngTexture) and the keypoints in its pixel coordinates.
  std::string image_path;
  std::shared_ptr<const ImageTexture> image;
  std::vector<ImageKeypoint> image_keypoints;
};

// Reads a scene's or experiment's marker entry into a spec. Keys: family, id, size_mm, and per
// family `dictionary` (aruco), `tag_family` (apriltag), `squares` (checkerboard), `squares`,
// `square_mm`, `marker_mm`, `dictionary` (charuco: no size_mm; size = square_mm x squares_x),
// `image`, `keypoints: [{name, image_px: [x, y]}]`, `allow_outside_folder` (image: the PNG's
// path is relative to the file holding the entry and must stay inside that file's folder,
// symbolic links resolved, unless allow_outside_folder is true). The image is read here.
// Throws Error naming the file and key on bad values (CreateMarkerModel's checks included).
// `allowed_extra_keys` are keys the caller handles itself (e.g. cam_from_marker) and must not
// be reported as unknown.
MarkerSpec ParseMarkerSpec(const ConfigNode& node,
                           const std::vector<std::string>& allowed_extra_keys);

// ParseMarkerSpec then CreateMarkerModel.
std::shared_ptr<const MarkerModel> CreateMarkerModel(const ConfigNode& node,
                                                     const std::vector<std::string>& allowed_extra_keys);

// Builds the model. Bad values throw Error(file, key_prefix + key, what), key one of
// "family", "id", "size_mm", "dictionary", "tag_family", "squares", "marker_mm", "image",
// "keypoints" (the scene passes the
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
// Number of ids in a family's code book (ring: RingCodeBookT().size(), checkerboard, charuco
// and image: 1).
// Throws like CreateMarkerModel on an unknown family / dictionary / tag family.
int MarkerIdCount(const MarkerSpec& spec, const std::string& file,
                  const std::string& key_prefix = "");

}  // namespace ringsim
