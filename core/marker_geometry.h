// Marker geometry as data, shared by the scene (to render) and the detector (to pose).
// The detector links core only (DESIGN §1), so the layouts live here, not in scene/.
//
// Marker frame (every family, DESIGN §2): origin at the marker centre, x right, y up,
// z out of the printed face toward the viewer. Units: metres.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace ringsim {

struct NamedPoint3d {
  std::string name;
  Eigen::Vector3d marker_m;
};

// ---------------------------------------------------------------------------------------
// Circular-ring marker (DESIGN §3). Five identical rings on a white square of side S.
struct RingLayout {
  double size_m = 0.09;          // S: side of the white square, m
  double outer_radius_m = 0.009;  // r_o, default S / 10
  double inner_radius_m = 0.0045; // r_i = r_o / 2 (the paper's 1:2)
  double t = 0.5;                 // E = A + t (F - A), from the code book

  // s = S / 3: A = (-s, -s), B = (s, -s), C = (s, s), D = (-s, s), F = (0, 0).
  double half_spacing_m() const { return size_m / 3.0; }
  // Ring centres A, B, C, D, E in that order (z = 0).
  std::vector<Eigen::Vector3d> RingCentres() const;
  // Keypoints A..E then F, named.
  std::vector<NamedPoint3d> Keypoints() const;
};

// Cross ratio R(A, E, F, C) = |AF| |EC| / (|EF| |AC|) = (2 - t) / (2 (1 - t)) (paper eq. 15).
double RingCrossRatioForT(double t);
double RingTForCrossRatio(double cross_ratio);

// The code book: id -> t. Id 0 is the paper's marker (t = 0.5, R = 1.5). Nested (DESIGN §3):
// ids 0-4 are t = 0.50-0.82 in steps of 0.08, ids 0-16 in steps of 0.02, ids 0-32 of 0.01.
const std::vector<double>& RingCodeBookT();
// The smallest distance in t between two of ids 0 .. code_book_size - 1 (HUGE_VAL for one
// id). code_book_size in [1, RingCodeBookT().size()].
double RingCodeBookSpacing(int code_book_size);
// Layout for (id, size). nullopt for an id outside the code book.
std::optional<RingLayout> MakeRingLayout(int id, double size_m);

// ---------------------------------------------------------------------------------------
// Square tags (AprilTag, ArUco): `size_m` is the outer edge of the black border.
// Keypoints: the four border corners in OpenCV's order (top-left, top-right, bottom-right,
// bottom-left as seen from the front, i.e. (-h, h), (h, h), (h, -h), (-h, -h)) and the centre.
std::vector<NamedPoint3d> SquareTagKeypoints(double size_m);

// ---------------------------------------------------------------------------------------
// Checkerboard of squares_x by squares_y squares of side square_m; the marker is centred
// on the board. Inner corners are (squares_x - 1) x (squares_y - 1), named "corner_<row>_<col>",
// row 0 at the top (largest y), column 0 at the left (smallest x), in row-major order.
struct CheckerboardLayout {
  int squares_x = 7;
  int squares_y = 6;
  double square_m = 0.09 / 7;

  std::vector<NamedPoint3d> InnerCorners() const;
};

}  // namespace ringsim
