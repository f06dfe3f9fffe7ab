// A Canny curve with a gap: the segment of its (region, curve) pair holds both sides of the
// curve (EdgeSegmentationOptions::split_two_sided). Seen on the physical-camera frames of the
// section 5.1 sweeps (noisy edges of a saturated white sheet); reproduced here on hand-drawn
// edge images so that the gap is certain.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/rng.h"
#include "detector/ring_detector.h"
#include "detector/ring_edges.h"
#include "detector/ring_ellipse.h"

namespace ringsim {
namespace {

// Flood-fill image (255 edge, 127 flooded, 0 enclosed; size >= 280 px so that rule (2)
// keeps both sides of a 30 px curve in one segment) of one ring, centre c, curve radii
// r_outer and r_inner, inside a closed square (the sheet's edge) on a flooded background;
// `gap_px` pixels of the outer (or inner) curve removed at angle `gap_rad`.
ImageU8 RingEdgeImage(int size, const cv::Point& c, int r_outer, int r_inner, bool gap_outer,
                      double gap_rad, int gap_px) {
  cv::Mat m(size, size, CV_8UC1, cv::Scalar(127));
  cv::rectangle(m, cv::Rect(4, 4, size - 8, size - 8), cv::Scalar(0), cv::FILLED);
  cv::rectangle(m, cv::Rect(4, 4, size - 8, size - 8), cv::Scalar(255), 1, cv::LINE_8);
  cv::circle(m, c, r_outer, cv::Scalar(255), 1, cv::LINE_8);
  cv::circle(m, c, r_inner, cv::Scalar(255), 1, cv::LINE_8);
  const int r = gap_outer ? r_outer : r_inner;
  const cv::Point g(c.x + static_cast<int>(std::lround(r * std::cos(gap_rad))),
                    c.y + static_cast<int>(std::lround(r * std::sin(gap_rad))));
  // Clear every pixel of that curve within Chebyshev distance gap_px (>= 1) of the gap point:
  // a hole the 4-connected regions pass through.
  for (int y = g.y - gap_px; gap_px > 0 && y <= g.y + gap_px; ++y) {
    for (int x = g.x - gap_px; x <= g.x + gap_px; ++x) {
      if (std::abs(std::hypot(x - c.x, y - c.y) - r) < 1.5) m.at<uint8_t>(y, x) = 0;
    }
  }
  ImageU8 out(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) out(x, y) = m.at<uint8_t>(y, x);
  }
  return out;
}

// The ring's pair: the ellipse just inside the outer curve (G > 0) and just outside the inner
// curve (G < 0), as the ring detector pairs them.
int RingsFound(const ImageU8& f, bool split, int* split_count, std::vector<FittedEdge>* fitted_out) {
  EdgeSegmentationOptions so = RingDetectorOptions::Default().segmentation;
  so.opencv_labelling = false;
  so.split_two_sided = split;
  EdgeSegmentationCounters st;
  const auto segments = SegmentEdges(f, so, &st);
  if (split_count) *split_count = st.split_two_sided;
  const RingDetectorOptions d = RingDetectorOptions::Default();
  const auto fitted = FitAndScreenEllipses(segments, f.width(), f.height(), d.screen);
  if (fitted_out) *fitted_out = fitted;
  return static_cast<int>(PairRings(fitted, d.pairing).size());
}

TEST(RingGap, SplitRecoversTheRingBehindAGapInEitherCurve) {
  Rng rng(4401);
  int without_split = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int r_outer = rng.UniformInt(10, 30);
    const int r_inner = static_cast<int>(std::lround(r_outer / rng.Uniform(1.6, 2.1)));
    const cv::Point c(140 + rng.UniformInt(0, 3), 140 + rng.UniformInt(0, 3));
    const bool gap_outer = trial % 2 == 0;
    const double gap_rad = rng.Uniform(0, 2 * M_PI);
    const int gap_px = rng.UniformInt(1, 2);
    const ImageU8 f = RingEdgeImage(280, c, r_outer, r_inner, gap_outer, gap_rad, gap_px);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " r " << r_outer << "/" << r_inner
                                      << (gap_outer ? " outer" : " inner") << " gap at "
                                      << gap_rad << " rad, " << gap_px << " px");
    int splits = 0;
    std::vector<FittedEdge> fitted;
    EXPECT_EQ(RingsFound(f, true, &splits, &fitted), 1);
    EXPECT_EQ(splits, 1);
    // Every fitted ellipse is centred on the ring (no part of the split is lost elsewhere).
    for (const FittedEdge& e : fitted) {
      EXPECT_NEAR((e.ellipse.centre_px - Eigen::Vector2d(c.x, c.y)).norm(), 0, 0.5);
    }
    if (gap_outer) without_split += RingsFound(f, false, nullptr, nullptr);
  }
  // Without the split a gap in the outer curve leaves one two-sided segment whose ellipse
  // (the mean radius) does not pair: the ring is lost (the bug the option fixes). A gap in the
  // inner curve still pairs, on an ellipse 0.5 px off.
  EXPECT_EQ(without_split, 0);
}

// Closed curves are never split: the same rings without a gap give the same segments with
// and without the option.
TEST(RingGap, ClosedCurvesAreNotSplit) {
  Rng rng(4402);
  for (int trial = 0; trial < 20; ++trial) {
    const int r_outer = rng.UniformInt(10, 30);
    const int r_inner = static_cast<int>(std::lround(r_outer / rng.Uniform(1.6, 2.1)));
    const ImageU8 f = RingEdgeImage(280, cv::Point(141, 142), r_outer, r_inner, true, 0, 0);
    int splits = -1;
    EXPECT_EQ(RingsFound(f, true, &splits, nullptr), 1);
    EXPECT_EQ(splits, 0);
    EXPECT_EQ(RingsFound(f, false, nullptr, nullptr), 1);
  }
}


// CloseCurveGaps against a direct reading of its rule on random curve images: an end is an
// edge pixel (2 px inside the border) whose 1-3 edge neighbours form one run around it; it
// is bridged to the edge pixel 2 px away (Chebyshev) most nearly ahead of it, within
// acos(0.4) of its away direction (for to_sides = false: an end facing back), by setting
// the pixel between them.
ImageU8 ReferenceCloseGaps(const ImageU8& in, bool to_sides) {
  const int ring[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  const int w = in.width(), h = in.height();
  auto edge = [&](int x, int y) { return in(x, y) == 255; };
  // away[y][x]: the away direction of an end, or nothing.
  std::vector<std::vector<std::optional<Eigen::Vector2d>>> away(h, std::vector<std::optional<Eigen::Vector2d>>(w));
  for (int y = 2; y < h - 2; ++y) {
    for (int x = 2; x < w - 2; ++x) {
      if (!edge(x, y)) continue;
      std::vector<int> on;
      for (int k = 0; k < 8; ++k) {
        if (edge(x + ring[k][0], y + ring[k][1])) on.push_back(k);
      }
      if (on.empty() || on.size() > 3) continue;
      // One run: exactly one k on whose predecessor (cyclically) is off.
      int starts = 0;
      Eigen::Vector2d sum(0, 0);
      for (int k : on) {
        starts += !edge(x + ring[(k + 7) % 8][0], y + ring[(k + 7) % 8][1]);
        sum += Eigen::Vector2d(ring[k][0], ring[k][1]);
      }
      if (starts == 1) away[y][x] = -sum / static_cast<double>(on.size());
    }
  }
  ImageU8 out = in;
  for (int y = 2; y < h - 2; ++y) {
    for (int x = 2; x < w - 2; ++x) {
      if (!away[y][x]) continue;
      const Eigen::Vector2d a = *away[y][x];
      double best = 0.4;
      Eigen::Vector2i step(0, 0);
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          if (std::max(std::abs(dx), std::abs(dy)) != 2 || !edge(x + dx, y + dy)) continue;
          if (!to_sides) {
            const int xf = x + dx, yf = y + dy;
            if (xf < 2 || yf < 2 || xf >= w - 2 || yf >= h - 2 || !away[yf][xf]) continue;
            if (!(away[yf][xf]->dot(Eigen::Vector2d(-dx, -dy)) > 0)) continue;
          }
          const double c = a.dot(Eigen::Vector2d(dx, dy)) / (a.norm() * std::hypot(dx, dy));
          if (c > best) {
            best = c;
            step = Eigen::Vector2i(dx, dy);
          }
        }
      }
      if (step == Eigen::Vector2i(0, 0)) continue;
      out(x + (std::abs(step.x()) == 2 ? step.x() / 2 : 0), y + (std::abs(step.y()) == 2 ? step.y() / 2 : 0)) = 255;
    }
  }
  return out;
}

TEST(RingGap, CloseCurveGapsFollowsItsRule) {
  Rng rng(9120);
  int closed_total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int w = rng.UniformInt(5, 60), h = rng.UniformInt(5, 60);
    cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
    // Curves (lines and circles) with pixels knocked out, and a few stray pixels.
    for (int c = 0, n = rng.UniformInt(1, 6); c < n; ++c) {
      const cv::Point p(rng.UniformInt(0, w - 1), rng.UniformInt(0, h - 1));
      if (rng.Uniform() < 0.5) {
        cv::circle(m, p, rng.UniformInt(2, 20), cv::Scalar(255), 1, cv::LINE_8);
      } else {
        cv::line(m, p, cv::Point(rng.UniformInt(0, w - 1), rng.UniformInt(0, h - 1)), cv::Scalar(255), 1, cv::LINE_8);
      }
    }
    const double p_drop = rng.Uniform(0.0, 0.3), p_stray = rng.Uniform(0.0, 0.05);
    ImageU8 edges(w, h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const bool on = m.at<uint8_t>(y, x) == 255 ? rng.Uniform() >= p_drop : rng.Uniform() < p_stray;
        edges(x, y) = on ? 255 : 0;
      }
    }
    const bool to_sides = trial % 2 == 1;
    const ImageU8 expected = ReferenceCloseGaps(edges, to_sides);
    ImageU8 ours = edges;
    const int closed = CloseCurveGaps(ours, to_sides);
    ASSERT_EQ(ours.pixels(), expected.pixels()) << "trial " << trial;
    int set = 0;
    for (size_t i = 0; i < edges.size(); ++i) set += ours.data()[i] != edges.data()[i];
    EXPECT_EQ(closed, set);
    closed_total += closed;
  }
  EXPECT_GT(closed_total, 200);  // the rule fires often enough to be tested
}

// CloseCurveGaps: a gap of one pixel between two facing curve ends is closed (the flood fill
// then stays out of the ring); a closed curve 2 px away is never joined, and a gap of 5 curve pixels stays open
// unless a pixel left in it splits it into two 1 px gaps.
TEST(RingGap, CloseCurveGapsClosesOnePixelGapsOnly) {
  Rng rng(4403);
  for (int trial = 0; trial < 30; ++trial) {
    const int r = rng.UniformInt(6, 30);
    const double a = rng.Uniform(0, 2 * M_PI);
    const int gap = trial % 3 == 2 ? 5 : 1;  // pixels removed along the curve
    cv::Mat m(80, 80, CV_8UC1, cv::Scalar(0));
    cv::circle(m, cv::Point(40, 40), r, cv::Scalar(255), 1, cv::LINE_8);
    cv::circle(m, cv::Point(40, 40), r + 3, cv::Scalar(255), 1, cv::LINE_8);  // 2 px apart
    // Remove the `gap` curve pixels of radius r nearest to angle a.
    std::vector<std::pair<double, cv::Point>> on;
    for (int y = 0; y < 80; ++y) {
      for (int x = 0; x < 80; ++x) {
        if (m.at<uint8_t>(y, x) == 255 && std::abs(std::hypot(x - 40, y - 40) - r) < 0.8) {
          on.push_back({std::hypot(x - 40 - r * std::cos(a), y - 40 - r * std::sin(a)), cv::Point(x, y)});
        }
      }
    }
    std::sort(on.begin(), on.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
    for (int k = 0; k < gap; ++k) m.at<uint8_t>(on[k].second) = 0;
    ImageU8 edges(80, 80);
    for (int y = 0; y < 80; ++y) {
      for (int x = 0; x < 80; ++x) edges(x, y) = m.at<uint8_t>(y, x);
    }
    const int closed = CloseCurveGaps(edges, /*to_sides=*/false);
    // The inner disc is enclosed again iff the gap was closed: flood from the border.
    cv::Mat e(80, 80, CV_8UC1, edges.data());
    cv::floodFill(e, cv::Point(0, 0), cv::Scalar(127), nullptr, cv::Scalar(0), cv::Scalar(0), 4);
    // Between the two curves (r + 1.5): not reached when the outer curve is closed (always).
    const bool between_enclosed = e.at<uint8_t>(40, 40 + r + 1) == 0 || e.at<uint8_t>(40, 40 - r - 1) == 0;
    cv::Mat inside = e.clone();
    cv::floodFill(inside, cv::Point(40, 40), cv::Scalar(200), nullptr, cv::Scalar(0), cv::Scalar(0), 4);
    // Does the centre's region reach the ring between the curves (a gap left open)?
    bool leaks = false;
    for (int y = 0; y < 80 && !leaks; ++y) {
      for (int x = 0; x < 80 && !leaks; ++x) {
        const double d = std::hypot(x - 40, y - 40);
        leaks = inside.at<uint8_t>(y, x) == 200 && d > r + 1.2 && d < r + 1.8;
      }
    }
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " r " << r << " gap " << gap);
    EXPECT_TRUE(between_enclosed);
    if (gap == 1) {
      EXPECT_GE(closed, 1);
      EXPECT_LE(closed, 2);
      EXPECT_FALSE(leaks);
    } else {
      // Five removed pixels can leave one in the middle: at most its two 1 px gaps close.
      EXPECT_LE(closed, 2);
      if (closed == 0) {
        EXPECT_TRUE(leaks);
      }
    }
  }
}

}  // namespace
}  // namespace ringsim
