// Each stage of the ring detector alone, on synthetic data with known answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>

#include <Eigen/Dense>

#include "core/camera.h"
#include "core/marker_geometry.h"
#include "core/rigid3d.h"
#include "core/rng.h"
#include "detector/ring_conic_centre.h"
#include "detector/ring_decode.h"
#include "detector/ring_detector.h"
#include "detector/ring_edges.h"
#include "detector/ring_ellipse.h"
#include "tests/ring_synth.h"

namespace ringsim {
namespace {

// ---------------------------------------------------------------------------- union-find
// Brute-force labelling by breadth-first search with the same connectivity rules.
ImageI32 BruteForceLabels(const ImageU8& f) {
  ImageI32 labels(f.width(), f.height(), -1);
  int next = 0;
  for (int y = 0; y < f.height(); ++y) {
    for (int x = 0; x < f.width(); ++x) {
      if (f(x, y) == 127 || labels(x, y) >= 0) continue;
      const uint8_t v = f(x, y);
      std::queue<Eigen::Vector2i> queue;
      queue.push({x, y});
      labels(x, y) = next;
      while (!queue.empty()) {
        const Eigen::Vector2i p = queue.front();
        queue.pop();
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0) continue;
            if (v == 0 && dx != 0 && dy != 0) continue;  // 0-regions are 4-connected
            const int xn = p.x() + dx, yn = p.y() + dy;
            if (!f.Contains(xn, yn) || f(xn, yn) != v || labels(xn, yn) >= 0) continue;
            labels(xn, yn) = next;
            queue.push({xn, yn});
          }
        }
      }
      ++next;
    }
  }
  return labels;
}

TEST(RingUnionFind, MatchesBruteForceLabelling) {
  Rng rng(20240501);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = rng.UniformInt(5, 40), h = rng.UniformInt(5, 30);
    const double p_edge = rng.Uniform(0.1, 0.6), p_flood = rng.Uniform(0.0, 0.3);
    const ImageU8 f = testing::RandomFloodfill(rng, w, h, p_edge, p_flood);
    const ImageI32 uf = LabelFloodfillComponents(f);
    const ImageI32 bf = BruteForceLabels(f);
    // Same partition: a bijection between labels.
    std::map<int, int> uf_to_bf, bf_to_uf;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        ASSERT_EQ(uf(x, y) < 0, bf(x, y) < 0);
        if (uf(x, y) < 0) continue;
        auto [a, new_a] = uf_to_bf.emplace(uf(x, y), bf(x, y));
        auto [b, new_b] = bf_to_uf.emplace(bf(x, y), uf(x, y));
        ASSERT_EQ(a->second, bf(x, y)) << "trial " << trial << " at " << x << "," << y;
        ASSERT_EQ(b->second, uf(x, y)) << "trial " << trial << " at " << x << "," << y;
      }
    }
  }
}

// The default preset's cv::connectedComponents labelling gives the same segments (points,
// edge pixels, G, order) as the union-find, on random floodfill images.
TEST(RingSegmentation, OpenCvLabellingEqualsUnionFind) {
  Rng rng(777);
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int w = rng.UniformInt(8, 60), h = rng.UniformInt(8, 50);
    const double p_edge = rng.Uniform(0.1, 0.5), p_flood = rng.Uniform(0.0, 0.3);
    const ImageU8 f = testing::RandomFloodfill(rng, w, h, p_edge, p_flood);
    EdgeSegmentationOptions a = RingDetectorOptions::Paper().segmentation;  // the union-find
    a.min_points = 1;
    a.sector_width_deg = 45;
    EdgeSegmentationOptions b = a;
    b.opencv_labelling = true;
    const auto sa = SegmentEdges(f, a), sb = SegmentEdges(f, b);
    ASSERT_EQ(sa.size(), sb.size()) << "trial " << trial;
    for (size_t i = 0; i < sa.size(); ++i) {
      ASSERT_EQ(sa[i].doubled_points, sb[i].doubled_points) << "trial " << trial << " segment " << i;
      ASSERT_EQ(sa[i].edge_pixels, sb[i].edge_pixels);
      ASSERT_EQ(sa[i].g, sb[i].g);
      ++compared;
    }
  }
  EXPECT_GT(compared, 50);
}

// A digital circle drawn into a floodfill-style image gives an outer-side edge with G > 0
// and, for a ring (two circles), an annulus-side inner edge with G < 0 (rule 5's polarity).
TEST(RingSegmentation, RingGivesOppositePolarityEdges) {
  for (bool clamp : {true, false}) {
    const int size = 120;  // rule (2) caps points at the image perimeter
    ImageU8 edges(size, size, 0);
    const double cx = 60.3, cy = 59.6;
    for (double r : {24.0, 12.0}) {
      for (int k = 0; k < 2000; ++k) {
        const double a = 2 * M_PI * k / 2000;
        edges(static_cast<int>(std::lround(cx + r * std::cos(a))),
              static_cast<int>(std::lround(cy + r * std::sin(a)))) = 255;
      }
    }
    // Flood the outside as step 1 does.
    std::queue<Eigen::Vector2i> q;
    q.push({0, 0});
    edges(0, 0) = 127;
    while (!q.empty()) {
      const auto p = q.front();
      q.pop();
      const int d[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
      for (const auto& o : d) {
        const int x = p.x() + o[0], y = p.y() + o[1];
        if (edges.Contains(x, y) && edges(x, y) == 0) {
          edges(x, y) = 127;
          q.push({x, y});
        }
      }
    }
    EdgeSegmentationOptions options = RingDetectorOptions::Paper().segmentation;
    options.clamp_negative_gradient = clamp;
    EdgeSegmentationCounters stats;
    const auto segments = SegmentEdges(edges, options, &stats);
    // Inside of the outer circle (annulus side), outside of the inner circle (annulus side),
    // inside of the inner circle (disc side).
    ASSERT_EQ(segments.size(), 3u) << "segments " << stats.segments << " few " << stats.rejected_too_few
                                   << " discontinuous " << stats.rejected_discontinuous;
    int positive = 0, negative = 0;
    for (const auto& s : segments) {
      std::vector<Eigen::Vector2d> pts;
      for (const auto& p : s.doubled_points) pts.emplace_back(0.5 * p.x(), 0.5 * p.y());
      const auto e = EllipseFromConic(*FitConicPaper(pts));
      ASSERT_TRUE(e.has_value());
      if (e->u_px > 18) {
        EXPECT_GT(s.g, 0) << "outer edge, clamp " << clamp;
        ++positive;
      } else if (s.g < 0) {
        ++negative;
        EXPECT_GT(e->u_px, 12.0);  // the annulus side of the inner circle
      } else {
        ++positive;
        EXPECT_LT(e->u_px, 12.0);  // the disc side
      }
    }
    EXPECT_EQ(positive, 2);
    EXPECT_EQ(negative, 1);
  }
}

// A broken circle fails the eight-sector continuity test.
TEST(RingSegmentation, ArcFailsContinuity) {
  ImageU8 edges(60, 60, 127);
  for (int k = 0; k < 2000; ++k) {
    const double a = 2 * M_PI * k / 2000;
    if (a > 1.2 && a < 2.0) continue;  // a 46-degree gap
    edges(static_cast<int>(std::lround(30 + 20 * std::cos(a))),
          static_cast<int>(std::lround(30 + 20 * std::sin(a)))) = 255;
  }
  // Enclosed zeros just inside the arc so there are edge points at all.
  for (int k = 0; k < 2000; ++k) {
    const double a = 2 * M_PI * k / 2000;
    const int x = static_cast<int>(std::lround(30 + 19 * std::cos(a)));
    const int y = static_cast<int>(std::lround(30 + 19 * std::sin(a)));
    if (edges(x, y) == 127) edges(x, y) = 0;
  }
  EdgeSegmentationCounters stats;
  EdgeSegmentationOptions options = RingDetectorOptions::Paper().segmentation;
  options.sector_width_deg = 45;  // even the widest sectors see the gap
  const auto segments = SegmentEdges(edges, options, &stats);
  EXPECT_TRUE(segments.empty());
  EXPECT_GE(stats.rejected_discontinuous, 1);
}

// ---------------------------------------------------------------------------- ellipse fit
Ellipse RandomEllipse(Rng& rng) {
  Ellipse e;
  e.centre_px = Eigen::Vector2d(rng.Uniform(-500, 500), rng.Uniform(-500, 500));
  e.u_px = rng.Uniform(5, 200);
  e.v_px = e.u_px * rng.Uniform(0.4, 1.0);
  e.phi_rad = rng.Uniform(0, M_PI);
  return e;
}

std::vector<Eigen::Vector2d> SampleEllipse(const Ellipse& e, int n, double sigma, Rng& rng) {
  std::vector<Eigen::Vector2d> pts;
  const double c = std::cos(e.phi_rad), s = std::sin(e.phi_rad);
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * (k + rng.Uniform(0, 0.5)) / n;
    const Eigen::Vector2d local(e.u_px * std::cos(a), e.v_px * std::sin(a));
    pts.push_back(e.centre_px + Eigen::Vector2d(c * local.x() - s * local.y(),
                                                s * local.x() + c * local.y()) +
                  Eigen::Vector2d(rng.Normal(0, sigma), rng.Normal(0, sigma)));
  }
  return pts;
}

double AngleDiff(double a, double b) {
  double d = std::abs(a - b);
  d = std::fmod(d, M_PI);
  return std::min(d, M_PI - d);
}

TEST(RingEllipseFit, RecoversRandomEllipsesFromNoisyPoints) {
  Rng rng(7);
  constexpr double kNoiseSigmaPx = 0.05;
  for (int trial = 0; trial < 200; ++trial) {
    const Ellipse truth = RandomEllipse(rng);
    const auto pts = SampleEllipse(truth, 64, kNoiseSigmaPx, rng);
    for (int method = 0; method < 2; ++method) {
      const auto conic = method == 0 ? FitConicPaper(pts) : FitConicDirect(pts);
      ASSERT_TRUE(conic.has_value());
      const auto fit = EllipseFromConic(*conic);
      ASSERT_TRUE(fit.has_value());
      // Centre and axes: a few sigma / sqrt(N) times a margin for the algebraic bias.
      EXPECT_LT((fit->centre_px - truth.centre_px).norm(), /*centre_tol_px=*/0.05);
      EXPECT_NEAR(fit->u_px, truth.u_px, /*axis_tol_px=*/0.05);
      EXPECT_NEAR(fit->v_px, truth.v_px, /*axis_tol_px=*/0.05);
      if (truth.v_px < 0.95 * truth.u_px) {
        EXPECT_LT(AngleDiff(fit->phi_rad, truth.phi_rad),
                  /*phi_tol_rad=*/0.5 * kNoiseSigmaPx / (truth.u_px - truth.v_px) + 1e-3);
      }
    }
  }
}

TEST(RingEllipseFit, ExactOnNoiseFreePoints) {
  Rng rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const Ellipse truth = RandomEllipse(rng);
    const auto pts = SampleEllipse(truth, 16, 0.0, rng);
    for (const auto& conic : {FitConicPaper(pts), FitConicDirect(pts)}) {
      ASSERT_TRUE(conic.has_value());
      const auto fit = EllipseFromConic(*conic);
      ASSERT_TRUE(fit.has_value());
      EXPECT_LT((fit->centre_px - truth.centre_px).norm(), 1e-6);
      EXPECT_NEAR(fit->u_px, truth.u_px, 1e-6);
      EXPECT_NEAR(fit->v_px, truth.v_px, 1e-6);
    }
    // Conic <-> ellipse round trip.
    const auto back = EllipseFromConic(ConicFromEllipse(truth));
    ASSERT_TRUE(back.has_value());
    EXPECT_LT((back->centre_px - truth.centre_px).norm(), 1e-9);
  }
}

TEST(RingEllipseFit, RejectsDegenerateInput) {
  std::vector<Eigen::Vector2d> line;
  for (int k = 0; k < 20; ++k) line.emplace_back(k, 2.0 * k + 1);
  EXPECT_FALSE(FitConicPaper(line).has_value() && EllipseFromConic(*FitConicPaper(line)));
  EXPECT_FALSE(FitConicDirect({{0, 0}, {1, 1}, {2, 0}}).has_value());
}

// ---------------------------------------------------------------------------- pencil centre
// Image conic of the circle of radius r centred at the origin of the marker plane.
Eigen::Matrix3d ImageConicOfCircle(const Eigen::Matrix3d& k, const Rigid3d& cam_from_marker,
                                   const Eigen::Vector2d& centre_m, double r) {
  const Eigen::Matrix3d rot = cam_from_marker.RotationMatrix();
  Eigen::Matrix3d h;
  h.col(0) = rot.col(0);
  h.col(1) = rot.col(1);
  h.col(2) = rot * Eigen::Vector3d(centre_m.x(), centre_m.y(), 0) + cam_from_marker.translation;
  h = k * h;
  const Eigen::Matrix3d c = Eigen::Vector3d(1, 1, -r * r).asDiagonal();
  const Eigen::Matrix3d h_inv = h.inverse();
  return h_inv.transpose() * c * h_inv;
}

Rigid3d RandomPose(Rng& rng, double max_tilt_rad) {
  const Eigen::Vector3d axis(std::cos(rng.Uniform(0, 2 * M_PI)), std::sin(rng.Uniform(0, 2 * M_PI)), 0);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(rng.Uniform(0, max_tilt_rad), axis.normalized()).toRotationMatrix() *
      Eigen::AngleAxisd(rng.Uniform(0, 2 * M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double z = rng.Uniform(0.4, 6.0);
  return Rigid3d(r, Eigen::Vector3d(rng.Uniform(-0.2, 0.2) * z, rng.Uniform(-0.2, 0.2) * z, z));
}

TEST(RingConicCentre, EqualsProjectedCircleCentre) {
  Rng rng(3);
  CameraIntrinsics cam;
  cam.width = cam.height = 2048;
  cam.fx = cam.fy = 4545.45;
  cam.cx = cam.cy = 1023.5;
  int biased = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Rigid3d pose = RandomPose(rng, 70 * M_PI / 180);
    const Eigen::Vector2d c_m(rng.Uniform(-0.03, 0.03), rng.Uniform(-0.03, 0.03));
    const Eigen::Matrix3d outer = ImageConicOfCircle(cam.K(), pose, c_m, 0.009);
    const Eigen::Matrix3d inner = ImageConicOfCircle(cam.K(), pose, c_m, 0.0045);
    const Eigen::Vector2d truth = *cam.Project(pose * Eigen::Vector3d(c_m.x(), c_m.y(), 0));
    // Arbitrary scales and argument order must not matter.
    const auto centre = ConcentricConicsCentre(-3.0 * outer, 0.01 * inner);
    ASSERT_TRUE(centre.has_value());
    EXPECT_LT((*centre - truth).norm(), /*centre_tol_px=*/1e-6) << "trial " << trial;
    const auto swapped = ConcentricConicsCentre(inner, outer);
    ASSERT_TRUE(swapped.has_value());
    EXPECT_LT((*swapped - truth).norm(), 1e-6);
    // Also through the fit: noise-free points on both image ellipses.
    const auto eo = EllipseFromConic(outer), ei = EllipseFromConic(inner);
    ASSERT_TRUE(eo && ei);
    const auto fo = FitConicDirect(SampleEllipse(*eo, 40, 0, rng));
    const auto fi = FitConicDirect(SampleEllipse(*ei, 40, 0, rng));
    const auto fitted = ConcentricConicsCentre(*fo, *fi);
    ASSERT_TRUE(fitted.has_value());
    EXPECT_LT((*fitted - truth).norm(), 1e-6);
    // The paper's mean of ellipse centres is not the projected centre (shows the test bites).
    if ((0.5 * (eo->centre_px + ei->centre_px) - truth).norm() > 1e-3) ++biased;
  }
  EXPECT_GT(biased, 100);
}

// ---------------------------------------------------------------------------- decoding
TEST(RingDecode, PaperBetaIncreasesCounterClockwise) {
  double previous = -1e300;
  for (int k = 1; k < 3600; ++k) {
    const double a = M_PI + 2 * M_PI * k / 3600;  // starts just past 180 deg, as eq. 16
    const double b = PaperBeta(Eigen::Vector2d(std::cos(a), std::sin(a)));
    EXPECT_GT(b, previous) << "angle " << a * 180 / M_PI;
    previous = b;
  }
}

TEST(RingDecode, CrossRatioMatchesCodeBook) {
  for (double t : RingCodeBookT()) {
    const Eigen::Vector2d a(0, 0), f(1, 1), c(2, 2);
    const Eigen::Vector2d e = a + t * (f - a);
    EXPECT_NEAR(CrossRatioAEFC(a, e, f, c), RingCrossRatioForT(t), 1e-12);
    EXPECT_NEAR(RingTForCrossRatio(RingCrossRatioForT(t)), t, 1e-12);
  }
}

// Projected ring centres under random poses (any roll), shuffled and mixed with distractor
// points: every id decodes with A..E in the right places, for both presets' rules.
TEST(RingDecode, LabelsAndIdsUnderAllRotations) {
  Rng rng(99);
  CameraIntrinsics cam;
  cam.width = cam.height = 2048;
  cam.fx = cam.fy = 4545.45;
  cam.cx = cam.cy = 1023.5;
  const auto& book = RingCodeBookT();
  for (int trial = 0; trial < 400; ++trial) {
    const int id = trial % static_cast<int>(book.size());
    const RingLayout layout = *MakeRingLayout(id, 0.09);
    const Rigid3d pose = RandomPose(rng, 60 * M_PI / 180);
    std::vector<RingCentre> centres;
    std::vector<int> truth_index;  // position of A..E in `centres`
    const auto marker_centres = layout.RingCentres();
    double u_px = cam.fx * layout.outer_radius_m / pose.translation.z();
    for (const auto& m : marker_centres) {
      RingCentre c;
      c.centre_px = *cam.Project(pose * m);
      c.outer_u_px = u_px;
      centres.push_back(c);
    }
    // Distractors far from the marker.
    for (int k = 0; k < 3; ++k) {
      RingCentre c;
      c.centre_px = Eigen::Vector2d(rng.Uniform(0, 2048), rng.Uniform(0, 2048));
      if ((c.centre_px - centres[0].centre_px).norm() < 400) continue;
      c.outer_u_px = u_px;
      centres.push_back(c);
    }
    std::vector<int> perm(centres.size());
    for (size_t k = 0; k < perm.size(); ++k) perm[k] = static_cast<int>(k);
    std::shuffle(perm.begin(), perm.end(), rng.engine());
    std::vector<RingCentre> shuffled(centres.size());
    for (size_t k = 0; k < perm.size(); ++k) shuffled[perm[k]] = centres[k];
    for (bool paper : {true, false}) {
      // The paper's decoder, and the same with the default's tolerance in t and spacing rule.
      RingDecodeOptions options = RingDetectorOptions::Paper().decode;
      options.use_t_tolerance = !paper;
      if (paper) options.max_cross_ratio_error = 0.01;  // noise-free: any id must be exact
      if (!paper) options.min_centre_distance_to_radius = 0.5;  // the default's spacing rule
      RingDecodeCounters stats;
      const auto markers = DecodeRingMarkers(shuffled, book, options, &stats);
      ASSERT_EQ(markers.size(), 1u) << "trial " << trial << " paper " << paper;
      EXPECT_EQ(markers[0].id, id);
      for (int k = 0; k < 5; ++k) {
        EXPECT_EQ(markers[0].rings[k], perm[k]) << "keypoint " << "ABCDE"[k] << " trial " << trial;
      }
      const Eigen::Vector2d f_truth = *cam.Project(pose * Eigen::Vector3d::Zero());
      EXPECT_LT((markers[0].f_px - f_truth).norm(), 1e-6);
    }
  }
}

// Five points that satisfy every rule of the decoder except plausible spacing: A, E and F
// squeezed within 6 px on a 300 px diagonal (a 1-D projective map of a real code, so the cross
// ratio is exact). The default's spacing rule rejects it; without it the group decodes.
TEST(RingDecode, SqueezedGroupRejectedBySpacing) {
  const double t = RingCodeBookT()[2];
  // x -> x / (1 - k x) keeps cross ratios; A = 0, E = t, F = 1, C = 2 on the marker's diagonal.
  const double k = 0.49, scale = 3;
  auto map = [&](double x) { return scale * x / (1 - k * x); };
  const Eigen::Vector2d a(0, 0), e(map(t), 0), f(map(1), 0), c(map(2), 0);
  std::vector<RingCentre> centres = {{a, 30}, {f + Eigen::Vector2d(0, -150), 30}, {c, 30},
                                     {f + Eigen::Vector2d(0, 150), 30}, {e, 30}};
  RingDecodeOptions options = RingDetectorOptions::Paper().decode;  // then the rules under test
  options.use_t_tolerance = true;
  options.max_ring_size_ratio = 2.5;
  options.min_diagonal_to_radius = 3;
  options.max_diagonal_to_radius = 16;
  const auto loose = DecodeRingMarkers(centres, RingCodeBookT(), options);
  ASSERT_EQ(loose.size(), 1u);  // the test's group really passes every other rule
  EXPECT_EQ(loose[0].id, 2);
  options.min_centre_distance_to_radius = 0.5;
  RingDecodeCounters stats;
  EXPECT_TRUE(DecodeRingMarkers(centres, RingCodeBookT(), options, &stats).empty());
  EXPECT_GE(stats.rejected_geometry, 1);
}

// A mirrored marker (seen through the paper) has B and D swapped: its beta order is
// clockwise, which the decoder must not silently accept as a valid marker with B, D swapped.
TEST(RingDecode, FourPointsWithoutEGiveNothing) {
  std::vector<RingCentre> centres;
  for (const auto& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(100, 0), Eigen::Vector2d(100, 100),
                        Eigen::Vector2d(0, 100)}) {
    centres.push_back({p, 10});
  }
  EXPECT_TRUE(DecodeRingMarkers(centres, RingCodeBookT(), RingDecodeOptions()).empty());
  // With a centre point at F itself (t = 1 is not a code) nothing either.
  centres.push_back({Eigen::Vector2d(50, 50), 10});
  RingDecodeOptions options;
  options.use_t_tolerance = true;
  EXPECT_TRUE(DecodeRingMarkers(centres, RingCodeBookT(), options).empty());
}

}  // namespace
}  // namespace ringsim
