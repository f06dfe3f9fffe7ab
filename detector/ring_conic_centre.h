// Perspective-correct image of the common centre of two concentric circles.
//
// Under a homography H, circles C_k = diag(1, 1, -r_k^2) map to conics C'_k = H^-T C_k H^-1
// (up to scale). The pencil C'_1 - lambda C'_2 holds three degenerate members, the roots of
// det(C'_1 - lambda C'_2) = 0, i.e. the eigenvalues of C'_2^-1 C'_1. For concentric circles
// these are (up to the conics' scales) {1, 1, r_1^2 / r_2^2}: the double root gives the line
// at infinity counted twice (l l^T, l the vanishing line), the single root a pair of complex
// lines through the centre, whose vertex (null vector) is the image of the centre. It is the
// pole of the vanishing line as well, but the null vector needs no extra solve and does not
// require the double root to stay real under noise (it splits into a complex pair), so we take
// the eigenvalue farthest from the other two, then the null vector of C'_1 - lambda C'_2.
//
// The ellipse centres themselves are not the image of the circle centre (a perspective
// projection does not keep centres); their mean, the paper's ring centre, is biased by
// O(r^2 tilt / depth) px.
#pragma once

#include <optional>

#include <Eigen/Core>

namespace ringsim {

// Conics in any common image frame (pixels or normalised coordinates); the result is in the
// same frame. nullopt when the pencil is degenerate (not two conics of one concentric pair).
std::optional<Eigen::Vector2d> ConcentricConicsCentre(const Eigen::Matrix3d& conic_a,
                                                      const Eigen::Matrix3d& conic_b);

}  // namespace ringsim
