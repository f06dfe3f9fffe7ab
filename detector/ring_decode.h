// Step 6 of the Circular-ring detector (Yu et al. 2021, section 4.4): from ring centres to
// labelled markers A, B, C, D, E (+ F) with an id from the cross ratio R(A, E, F, C).
//
// Readings of the paper written down here:
//  - Step 1 (eq. 11) lists S_ABE + S_ACE + S_ADE + S_BCE, which cannot be meant literally
//    (S_ACE is not a part of ABCD); we use the sum over the four sides of the convex hull of
//    the four outer points: E is inside iff S_ABE + S_BCE + S_CDE + S_DAE = S_ABCD.
//  - Step 6 (eq. 16) is a pseudo-angle that increases counter-clockwise in a y-up frame. The
//    image is y-down, so we evaluate eq. 16 with P_y = -(y - y_F): beta then increases
//    counter-clockwise as seen on the screen, and A, B, C, D run counter-clockwise seen from
//    the front as DESIGN §3 requires.
//  - "Otherwise go back to step 1 / the next group": every group of five is tried (pruned by
//    geometry, so no C(N, 5) loop), and among the groups that pass, the best scoring ones are
//    kept, each ring used by at most one marker.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

namespace ringsim {

struct RingCentre {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double outer_u_px = 0;  // semi-major axis of the outer ellipse
};

struct RingDecodeOptions {
  double max_line_distance_px = 1.13;  // step 2: L, distance of E from line AC, px, (0, inf)
  // Step 2 in the default preset also accepts max_line_distance_ratio * |AC| (perspective-
  // correct centres are collinear to noise level; the ratio keeps big markers findable).
  double max_line_distance_ratio = 0;  // [0, 0.1]
  // Step 5. paper: |R - R_id| <= max_cross_ratio_error (Table 1: 0.33) for the nearest id.
  // default: |t - t_id| <= max_t_error, t from R by RingTForCrossRatio.
  bool use_t_tolerance = false;
  double max_cross_ratio_error = 0.33;  // (0, inf)
  double max_t_error = 0.03;            // (0, 0.5)
  // Geometry sanity (default preset; 0 disables): five outer radii within this ratio, [1, inf)
  double max_ring_size_ratio = 0;
  // |AC| / mean outer semi-major axis in [min, max] (9.4 for a frontal marker), (0, inf)
  double min_diagonal_to_radius = 0;
  double max_diagonal_to_radius = 0;
  // The five rings are disjoint circles on the sheet, the nearest two (E and A at t = 0.5)
  // 2.36 outer radii apart: any two centres must be at least this times the mean outer
  // semi-major axis apart ([0, 2]; 0.5 keeps tilts up to ~75 deg along that pair). Rejects
  // groups that squeeze three points together, where the cross ratio says anything.
  double min_centre_distance_to_radius = 0;
  int max_markers = 64;      // most markers reported per image, [1, inf)
  int max_ring_centres = 400;  // more candidates than this: the image is skipped, counted
  bool Check() const;
};

struct DecodedMarker {
  int id = -1;
  std::array<int, 5> rings{};  // indices into the centres, order A, B, C, D, E
  Eigen::Vector2d f_px = Eigen::Vector2d::Zero();  // intersection of AC and BD
  double cross_ratio = 0;      // R(A, E, F, C), eq. 15
  double t = 0;                // E = A + t (F - A) recovered from R
  double score = 0;            // smaller is better: code error plus line-distance ratio
};

struct RingDecodeStats {
  double decode_ms = 0;
  int triples_tested = 0;       // (E, A, C) candidates
  int rejected_line = 0;        // step 2
  int rejected_intersection = 0;  // step 3 (eq. 14) or step 4
  int rejected_geometry = 0;    // sizes, spacing, step 1
  int rejected_cross_ratio = 0; // step 5
  int rejected_order = 0;       // step 6: A, C not opposite in beta order
  int rejected_duplicate = 0;   // a ring already used by a better marker
  int skipped_too_many = 0;     // more than max_ring_centres
  int markers = 0;
};

// Eq. 16 on the offset p = point - F given in a y-up frame (see above).
double PaperBeta(const Eigen::Vector2d& offset_y_up);

// Cross ratio of eq. 15 on four image points.
double CrossRatioAEFC(const Eigen::Vector2d& a, const Eigen::Vector2d& e,
                      const Eigen::Vector2d& f, const Eigen::Vector2d& c);

// `code_book_t` maps id -> t (core/marker_geometry.h's RingCodeBookT()).
std::vector<DecodedMarker> DecodeRingMarkers(const std::vector<RingCentre>& centres,
                                             const std::vector<double>& code_book_t,
                                             const RingDecodeOptions& options,
                                             RingDecodeStats* stats = nullptr);

}  // namespace ringsim
