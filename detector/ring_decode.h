// Step 6 of the Circular-ring detector (Yu et al. 2021, section 4.4): from ring centres to
// labelled markers A, B, C, D, E (+ F) with an id from the cross ratio R(A, E, F, C).
//
// Readings of the paper written down here:
//  - Step 6.1 (eq. 11) lists S_ABE + S_ACE + S_ADE + S_BCE, which cannot be meant literally
//    (S_ACE is not a part of ABCD); we use the sum over the four sides of the convex hull of
//    the four outer points: E is inside iff S_ABE + S_BCE + S_CDE + S_DAE = S_ABCD.
//  - Step 6.6 (eq. 16) is a pseudo-angle that increases counter-clockwise in a y-up frame. The
//    image is y-down, so we evaluate eq. 16 with P_y = -(y - y_F): beta then increases
//    counter-clockwise as seen on the screen, and A, B, C, D run counter-clockwise seen from
//    the front as DESIGN §3 requires.
//  - "Otherwise go back to step 6.1 / the next group": every group of five is tried (pruned by
//    geometry, so no C(N, 5) loop), and among the groups that pass, the best scoring ones are
//    kept, each ring used by at most one marker.
//
// Work is bounded on any input (clutter, text, lattices of blobs): the groups are enumerated
// as (E; A, C) triples and then (B, D) pairs, where B and D are only looked for around the
// stretch of line AC in which the code book's cross ratios put F (step 6.5 turned into a
// position), and, with the default preset's size rules, A and C only near E (a spatial grid,
// not all pairs). Over max_ring_centres candidates the best ones by `quality` are kept, and
// over max_group_tests tests the decode stops; both are counted in the stats (never a silent
// skip), and the best candidates (ascending quality) are the ones tried first.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

namespace ringsim {

struct RingCentre {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double outer_u_px = 0;  // semi-major axis of the outer ellipse
  double outer_v_px = 0;  // its semi-minor axis
  // Smaller is better (the ring pairing's centre distance over u): which candidates are kept
  // over max_ring_centres and which E are tried first.
  double quality = 0;
};

class OptionCheck;

struct RingDecodeOptions {
  double max_line_distance_px = 1.13;  // step 6.2: L, distance of E from line AC, px, (0, inf)
  // Step 6.2 in the default preset also accepts max_line_distance_ratio * |AC| (perspective-
  // correct centres are collinear to noise level; the ratio keeps big markers findable).
  double max_line_distance_ratio = 0.01;  // [0, 0.1]; paper preset: 0
  // Step 6.5. paper: |R - R_id| <= max_cross_ratio_error (Table 1: 0.33) for the nearest id.
  // default: |t - t_id| <= max_t_error, t from R by RingTForCrossRatio.
  // A reading between two ids is rejected, never rounded: CheckInto requires the tolerance
  // below half the smallest spacing of the ids decoded (2 max_t_error < spacing in t, or
  // 2 max_cross_ratio_error < spacing in R), so at most one id is ever within it.
  bool use_t_tolerance = true;  // paper preset: false
  double max_cross_ratio_error = 0.33;  // (0, inf)
  double max_t_error = 0.006;           // (0, 0.5), < RingCodeBookSpacing / 2; paper: 0.03
  // Ids 0 .. code_book_size - 1 of RingCodeBookT() are decoded (the detector passes them as
  // code_book_t). The book is nested: 5, 17 and 33 ids are 0.08, 0.02 and 0.01 apart in t;
  // the paper preset decodes the paper's one marker (1). [1, RingCodeBookT().size()]
  // The default: ids 0-16 of the nested code book, 0.02 apart in t. The id check on the
  // pose-corrected centres (step 8) accepts |t - t_id| <= 0.3 x the spacing = 0.006: a reading
  // 0.006-0.014 from its nearest id is dropped, so a wrong id needs an error of 0.014 (0.7 x
  // the spacing), and a marker printed between two ids (ids 17-32, or a foreign t) is dropped
  // unless its reading is 0.004 off. The decoder's candidates (conic-pencil centres, ~2.4x
  // noisier) are kept within 0.03 of the nearest id. Why 17 ids and not all 33 (0.01 apart):
  // the t noise measured on the physical camera under tilt and distance
  // (configs/experiments/ring_code_book.yaml, docs/results/ring_code_book/report.md).
  int code_book_size = 17;  // paper preset: 1
  // With use_t_tolerance: step 6.5 keeps the nearest id when |t - t_id| <= this (0: the same as
  // max_t_error), for detectors that check the id again on better centres and reject there
  // (RingDetectorOptions::pose_corrected_centres, whose id check applies max_t_error). The
  // conic-pencil centres step 6.5 sees are ~2.4x noisier than the pose-corrected ones, so a
  // tolerance meant for those would drop true markers here. [0, 0.5)
  double candidate_t_error = 0.03;  // paper preset: 0
  // Geometry sanity (default preset; 0 disables): five outer radii within this ratio, [1, inf)
  double max_ring_size_ratio = 2.5;  // paper preset: 0
  // |AC| / mean outer semi-major axis in [min, max] (9.4 for a frontal marker), (0, inf)
  double min_diagonal_to_radius = 3;  // paper preset: 0
  double max_diagonal_to_radius = 16;  // paper preset: 0
  // The five rings are disjoint circles on the sheet, the nearest two (E and A at t = 0.5)
  // 2.36 outer radii apart: any two centres must be at least this times the mean outer
  // semi-major axis apart ([0, 2]; 0.5 keeps tilts up to ~75 deg along that pair). Rejects
  // groups that squeeze three points together, where the cross ratio says anything.
  // (Three centres squeezed together, one square tag's nested outlines taken for A and E,
  // decoded as a marker in the 5.7.4 frames: sec5_7_4_vertical, frame 14; ring_stages_test.)
  double min_centre_distance_to_radius = 0.5;  // paper preset: 0
  // Default preset (0 disables): A and C within this times E's outer u of E. Frontal
  // |EC| = (1 - t / 2) 9.4 r_o <= 7.05 r_o; tilt only shortens it; perspective (C up to 1.3x
  // nearer than E) and the pixel-level u (0.5 px short at 5 px) lengthen it to < 10 u. [0, inf)
  double max_partner_distance_to_radius = 11;  // paper preset: 0
  // Default preset (0 disables): F splits both diagonals in ratios |AF| / |FC| and
  // |BF| / |FD| within [1 / this, this]; D is then looked up only where B and F put it. A
  // 90 mm marker at 0.3 m tilted 76 deg: 1.5. [0, inf), else >= 1.
  double max_diagonal_split_ratio = 2;  // paper preset: 0
  // Default preset (0 disables): |BD| / |AC| and |AC| / |BD| at most this. The diagonals of
  // the square are equal; a tilt of 76 deg along one shortens it to cos 76 deg = 0.24 of the
  // other (ratio 4.1). B is then looked up only that near F. [0, inf), else >= 1.
  double max_diagonal_ratio = 4.2;  // paper preset: 0
  // Default preset: no other ring centre may lie inside the quadrilateral ABCD (farther than
  // min_centre_distance_to_radius u from the five), checked first on the diagonal AC: the
  // marker is five rings on a blank sheet, while a lattice of blobs holds many groups that
  // are markers by every other rule (a 20 x 16 lattice of annuli gave 57 markers without this
  // and the bounds above).
  bool reject_interior_centres = true;  // paper preset: false
  int max_markers = 64;          // most markers reported per image, [1, inf)
  // More candidates than this: the best ones by quality are decoded, the rest counted in
  // RingDecodeCounters::centres_dropped. [5, inf)
  int max_ring_centres = 4096;
  // Most group tests (E, A, C triples plus (B, D) pairs) per call; then the decode stops with
  // what it found and RingDecodeCounters::budget_exhausted set. [1, inf)
  long max_group_tests = 4000000;
  void CheckInto(OptionCheck* check) const;
};

struct DecodedMarker {
  int id = -1;
  std::array<int, 5> rings{};  // indices into the centres, order A, B, C, D, E
  Eigen::Vector2d f_px = Eigen::Vector2d::Zero();  // intersection of AC and BD
  double cross_ratio = 0;      // R(A, E, F, C), eq. 15
  double t = 0;                // E = A + t (F - A) recovered from R
  double score = 0;            // smaller is better: code error plus line-distance ratio
};

struct RingDecodeCounters {
  double decode_ms = 0;
  int triples_tested = 0;       // (E, A, C) candidates
  int rejected_line = 0;        // step 6.2
  int rejected_intersection = 0;  // step 6.3 (eq. 14) or step 6.4
  int rejected_geometry = 0;    // sizes, spacing, step 6.1
  int rejected_cross_ratio = 0; // step 6.5
  int rejected_order = 0;       // step 6.6: A, C not opposite in beta order
  int rejected_duplicate = 0;   // a ring already used by a better marker
  int rejected_interior = 0;    // another centre inside ABCD (reject_interior_centres)
  int centres_dropped = 0;      // candidates over max_ring_centres (the worst by quality)
  long group_tests = 0;         // tests spent, against max_group_tests
  int budget_exhausted = 0;     // 1 when max_group_tests stopped the decode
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
                                             RingDecodeCounters* stats = nullptr);

}  // namespace ringsim
