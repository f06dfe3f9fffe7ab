// Image statistics of a checkerboard view, measured the same way on a photograph and on its
// twin (so that a bias of the measurement cancels in their ratio): levels and noise of the
// squares' interiors, and the edge-spread width of the edges between squares.
//
// Every pixel centre is mapped to the board through BoardView::u_m, v_m (the ray from the
// pixel centre to the board plane at the view's pose). With a = column coordinate and
// b = row coordinate in squares, a square's interior is its pixels with both fractional
// coordinates in [interior_margin, 1 - interior_margin]; an edge's band is the pixels within
// edge_window_px of the line between two squares, away from its ends by edge_end_margin of
// the side. Distances in px are |a - k| / |grad a| (grad a by central differences).
//
//  - level of a square: the median DN of its interior;
//  - noise of a square: the rms residual of a least-squares plane through its interior
//    (sqrt(SS / (n - 3))), so that light fall-off across the square is not counted as noise;
//  - width of an edge: its 10-90 % rise in px, from p = (DN - ink) / (paper - ink) with the
//    levels of the two squares beside it: 2 w (number of band pixels with 0.1 < p < 0.9) / n,
//    for band half width w, n pixels (band pixels are spread uniformly across the edge). No
//    sub-pixel edge position is needed, and noise of a few DN does not cross 0.1 or 0.9;
//  - the edge profile: (d, p) of every band pixel, d the signed distance toward the white
//    square minus the edge's median d over 0.25 < p < 0.75 (pose errors of a fraction of a
//    pixel shift edges by different amounts; a tone curve shifts them all alike).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "calib/board_view.h"
#include "calib/noise_spectrum.h"
#include "core/option_check.h"

namespace ringsim {

struct BoardStatsOptions {
  double edge_window_px = 4;      // half width of an edge's band, px, (0, 16]; > 10-90 width
  double edge_end_margin = 0.2;   // share of the side dropped at each end of an edge, [0, 0.45]
  double interior_margin = 0.25;  // share of the side between an interior and its square's edges, [0, 0.45]
  int min_pixels = 30;            // squares and edges with fewer pixels are skipped, >= 4

  void CheckInto(OptionCheck* c) const;
};

struct SquareStats {
  int row = 0, col = 0;
  bool black = false;
  double radius = 0;     // normalised radius of its centroid (CameraModelRadius)
  double median_dn = 0;
  double mean_dn = 0;
  double noise_dn = 0;   // plane-fit residual rms
  NoiseBands band_dn{};  // band-k residual rms (calib/noise_spectrum.h)
  int pixels = 0;
};

struct EdgeStats {
  double radius = 0;     // normalised radius of the band's centroid
  double width_px = 0;   // 10-90 % rise
  int pixels = 0;
};

struct BoardImageStats {
  std::vector<SquareStats> squares;
  std::vector<EdgeStats> edges;
  std::vector<Eigen::Vector2d> profile;  // (d px, p) pooled over edges, re-centred per edge
  // Medians over squares (levels, noise) and edges (width); NaN when there is none.
  double paper_dn = 0, ink_dn = 0;
  double noise_paper_dn = 0, noise_ink_dn = 0;
  double edge_width_px = 0;
  NoiseSpectrum noise;  // by spatial band and grey level (calib/noise_spectrum.h)
};

BoardImageStats MeasureBoardImage(const ImageU8& image, const BoardView& view,
                                  const CheckerboardLayout& layout,
                                  const BoardStatsOptions& options = {});

// Median of values (NaN for none); the vector is reordered.
double MedianOf(std::vector<double> values);

}  // namespace ringsim
