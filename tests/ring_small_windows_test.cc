// The small-marker pass's windows (SmallPassWindows, detector/ring_detector.h): each seed's
// window cut to where its partners' windows reach, against a brute-force check of every
// pair's intersection, on seeded random seed sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "detector/ring_detector.h"

namespace ringsim {
namespace {

// The window of half side `half` px around `centre`, clipped to a width x height image (as
// the pass builds them).
RingWindow Around(const Eigen::Vector2d& centre, double half, int width, int height) {
  RingWindow b{static_cast<int>(std::floor(centre.x() - half)), static_cast<int>(std::floor(centre.y() - half)),
               static_cast<int>(std::ceil(centre.x() + half)) + 1, static_cast<int>(std::ceil(centre.y() + half)) + 1};
  b.x0 = std::max(b.x0, 0);
  b.y0 = std::max(b.y0, 0);
  b.x1 = std::min(b.x1, width);
  b.y1 = std::min(b.y1, height);
  return b;
}

bool Contains(const RingWindow& outer, const RingWindow& inner) {
  return outer.x0 <= inner.x0 && outer.y0 <= inner.y0 && inner.x1 <= outer.x1 && inner.y1 <= outer.y1;
}

// Seeds in clusters (a marker's rings and the curves of its neighbours) and scattered alone,
// with reaches from a small ring's to a lone curve's r_o = 2 u.
std::vector<RingSeedWindow> RandomSeeds(Rng& rng, int width, int height) {
  std::vector<RingSeedWindow> seeds;
  const int clusters = static_cast<int>(rng.Uniform(0, 4));
  for (int c = 0; c <= clusters; ++c) {
    const Eigen::Vector2d at(rng.Uniform(-20, width + 20), rng.Uniform(-20, height + 20));
    const int n = 1 + static_cast<int>(rng.Uniform(0, 6));
    for (int k = 0; k < n; ++k) {
      const double r_o_px = rng.Uniform(2, 9);
      const Eigen::Vector2d centre = at + Eigen::Vector2d(rng.Uniform(-40, 40), rng.Uniform(-40, 40));
      seeds.push_back({centre, Around(centre, 10.5 * r_o_px + 4, width, height)});
    }
  }
  return seeds;
}

TEST(RingSmallWindows, HoldEveryPairsIntersectionAndNoMore) {
  constexpr int kTrials = 500;
  Rng rng(20261225);
  int pairs_checked = 0, cut = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const int width = 160 + static_cast<int>(rng.Uniform(0, 480));
    const int height = 120 + static_cast<int>(rng.Uniform(0, 360));
    const std::vector<RingSeedWindow> seeds = RandomSeeds(rng, width, height);
    const std::vector<RingWindow> windows = SmallPassWindows(seeds, /*min_seeds=*/2);
    // One window per seed with a partner, in seed order, inside that seed's own window.
    size_t next = 0;
    for (size_t i = 0; i < seeds.size(); ++i) {
      std::vector<size_t> partners;
      for (size_t j = 0; j < seeds.size(); ++j) {
        if (j != i && seeds[i].window.Holds(seeds[j].centre_px) && seeds[j].window.Holds(seeds[i].centre_px)) {
          partners.push_back(j);
        }
      }
      if (partners.empty()) continue;
      ASSERT_LT(next, windows.size()) << "trial " << trial;
      const RingWindow& w = windows[next++];
      EXPECT_TRUE(Contains(seeds[i].window, w)) << "trial " << trial << " seed " << i;
      cut += w.Area() < seeds[i].window.Area();
      // A marker with seeds i and j lies in both their windows: the window keeps all of that.
      for (size_t j : partners) {
        const RingWindow& a = seeds[i].window;
        const RingWindow& b = seeds[j].window;
        const RingWindow both{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1),
                              std::min(a.y1, b.y1)};
        EXPECT_TRUE(Contains(w, both)) << "trial " << trial << " seeds " << i << ", " << j;
        EXPECT_TRUE(w.Holds(seeds[i].centre_px) && w.Holds(seeds[j].centre_px));
        ++pairs_checked;
      }
    }
    EXPECT_EQ(next, windows.size()) << "trial " << trial;
  }
  // The sample exercises both: pairs to keep, and windows that the partners cut.
  EXPECT_GT(pairs_checked, 1000);
  EXPECT_GT(cut, 100);
}

TEST(RingSmallWindows, OneSeedPerWindowKeepsEverySeedsWindow) {
  Rng rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<RingSeedWindow> seeds = RandomSeeds(rng, 640, 480);
    const std::vector<RingWindow> windows = SmallPassWindows(seeds, /*min_seeds=*/1);
    ASSERT_EQ(windows.size(), seeds.size());
    for (size_t i = 0; i < seeds.size(); ++i) {
      EXPECT_TRUE(Contains(windows[i], seeds[i].window) && Contains(seeds[i].window, windows[i]));
    }
  }
}

}  // namespace
}  // namespace ringsim
