// The shape of a printed checkerboard: where its corners really are, against the nominal flat
// grid of square_m squares that the detector and the calibration assume. `ringsim camera fit`
// estimates it from the photographs' corners (calib/board_shape_fit.h) and writes it to the
// camera model file as `board_shape:`; `ringsim twin` renders the board with it.
//
// A printed point at nominal board coordinates (x, y) (m, marker frame, the board's centre at
// the origin) sits at
//   P(x, y) = (x + dx(u, v), y + dy(u, v), h(u, v)),   u = x / half_extent_m, v = y / half_extent_m
// with, in mm,
//   h      = sum_{d=2..height_degree} sum_{i=0..d} height_mm[k++] u^(d-i) v^i
//            (the sheet's height toward the camera: a bow, a twist, a wave; the terms of degree
//            0 and 1 are a shift and a tilt of the whole board, which the pose takes)
//   dx, dy = inplane_mm[0] (u, -v) + inplane_mm[1] (v, u)           (degree 1: the x and y
//            scales differing, and shear; a uniform scale and a rotation are the pose's)
//          + sum_{d=2..inplane_degree} sum_{i=0..d} (inplane_mm[k], inplane_mm[k+1]) u^(d-i) v^i,
//            k += 2  (a print that is not uniformly scaled: paper feed, stretch, mounting)
// (so height_mm holds sum_{d=2..D} (d + 1) entries, inplane_mm 2 + sum_{d=2..D} 2 (d + 1)).
// Both degrees 0: the nominal flat board. A uniform print scale error does not appear: seen
// by a calibrated camera, a planar board scaled by s is the board at s times the distance,
// so corners cannot tell it (docs/camera_model.md).
//
// File (top-level key of a camera model file, beside camera_model:):
//   board_shape: {half_extent_m: 0.1, height_degree: 2, inplane_degree: 1,
//                 height_mm: [0.0, 0.0, -0.4], inplane_mm: [0.01, -0.07]}
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "scene/marker_model.h"

namespace ringsim {

struct BoardShape {
  double half_extent_m = 0.1;     // normalisation of (x, y), m, > 0 (the fit: half the corner grid's width)
  int height_degree = 0;          // [0, 6]; 0 and 1: flat
  int inplane_degree = 0;         // [0, 6]; 0: no in-plane term
  std::vector<double> height_mm;  // BoardShapeHeightTerms(height_degree) entries, mm, |.| <= 50
  std::vector<double> inplane_mm; // BoardShapeInplaneTerms(inplane_degree) entries, mm, |.| <= 50

  bool IsFlat() const;  // every coefficient 0 (or no terms)
  // Throws Error(file, "board_shape.<key>", ...) on a value out of range or a wrong count.
  void Check(const std::string& file = "") const;
};

int BoardShapeHeightTerms(int degree);   // sum_{d=2..degree} (d + 1)
int BoardShapeInplaneTerms(int degree);  // 0 for degree 0, else 2 + sum_{d=2..degree} 2 (d + 1)

// P(x, y) above, m.
Eigen::Vector3d BoardShapePoint(const BoardShape& shape, const Eigen::Vector2d& printed_m);

// The same with the coefficients as arrays (any scalar type: Ceres' Jets in the fit).
template <typename T>
void BoardShapePointT(double half_extent_m, int height_degree, int inplane_degree,
                      const T* height_mm, const T* inplane_mm, const Eigen::Vector2d& printed_m,
                      T* point_m) {
  const T u = T(printed_m.x() / half_extent_m), v = T(printed_m.y() / half_extent_m);
  auto monomial = [&](int a, int b) {
    T m = T(1.0);
    for (int i = 0; i < a; ++i) m = m * u;
    for (int i = 0; i < b; ++i) m = m * v;
    return m;
  };
  T h = T(0.0), dx = T(0.0), dy = T(0.0);
  int k = 0;
  for (int d = 2; d <= height_degree; ++d) {
    for (int i = 0; i <= d; ++i) h = h + height_mm[k++] * monomial(d - i, i);
  }
  if (inplane_degree >= 1) {
    dx = inplane_mm[0] * u + inplane_mm[1] * v;
    dy = -inplane_mm[0] * v + inplane_mm[1] * u;
    k = 2;
    for (int d = 2; d <= inplane_degree; ++d) {
      for (int i = 0; i <= d; ++i) {
        const T m = monomial(d - i, i);
        dx = dx + inplane_mm[k++] * m;
        dy = dy + inplane_mm[k++] * m;
      }
    }
  }
  point_m[0] = T(printed_m.x()) + 1e-3 * dx;
  point_m[1] = T(printed_m.y()) + 1e-3 * dy;
  point_m[2] = 1e-3 * h;
}

// `node` is the board_shape map; unknown keys throw.
BoardShape ParseBoardShapeSection(const ConfigNode& node);
// The `board_shape:` section of a camera model file; flat when the file has none.
BoardShape LoadBoardShapeFile(const std::string& path);
// `board_shape:` as YAML text (two-space indent), values at full precision.
std::string BoardShapeToYaml(const BoardShape& shape);

// `base` (a flat marker) printed with `shape`, as seen from `camera_in_marker_m` (the camera
// centre in the marker frame, z > 0). The renderer hits the plane z = 0 at p; the ray from the
// camera through p meets the shaped sheet at the printed point X with
//   P(X)_xy = p - h(X) / c_z (p - c_xy),  solved by fixed-point iteration from X = p,
// and shows the ink printed at X. Keypoints are P of the base's. Returns `base` when flat.
std::shared_ptr<const MarkerModel> MakeShapedMarker(std::shared_ptr<const MarkerModel> base,
                                                    const BoardShape& shape,
                                                    const Eigen::Vector3d& camera_in_marker_m);

}  // namespace ringsim
