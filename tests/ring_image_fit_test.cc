// FitEllipseToImage (detector/ring_ellipse.h), the image-domain ellipse fit behind the default
// preset's ring centres: on rings drawn here (two ellipses of one centre, box-filtered by
// supersampling, 8-bit) it recovers the drawn centre noise-free, and under Gaussian noise its
// centre scatter is near the information bound 2 sigma_edge / sqrt(L) of one curve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/image.h"
#include "core/rng.h"
#include "detector/ring_ellipse.h"

namespace ringsim {
namespace {

// Ring between ellipses `outer` and `inner` (same centre), ink 0.05 on paper 0.9, n x n
// samples per pixel, then 255 x, noise, rounding.
ImageU8 DrawRing(int size, const Ellipse& outer, const Ellipse& inner, int n, double noise, Rng* rng) {
  const Eigen::Matrix3d co = ConicFromEllipse(outer), ci = ConicFromEllipse(inner);
  ImageU8 img(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      double sum = 0;
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          const Eigen::Vector3d p(x - 0.5 + (sx + 0.5) / n, y - 0.5 + (sy + 0.5) / n, 1);
          const bool ink = p.dot(co * p) <= 0 && p.dot(ci * p) > 0;
          sum += ink ? 0.05 : 0.9;
        }
      }
      double v = 255.0 * sum / (n * n);
      if (noise > 0) v += rng->Normal(0, noise);
      img(x, y) = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return img;
}

double Perimeter(const Ellipse& e) {
  double l = 0;
  Eigen::Vector2d prev;
  for (int i = 0; i <= 720; ++i) {
    const double t = 2 * M_PI * i / 720;
    const Eigen::Vector2d p(e.u_px * std::cos(t), e.v_px * std::sin(t));
    if (i > 0) l += (p - prev).norm();
    prev = p;
  }
  return l;
}

struct Case {
  Ellipse outer, inner;
};

Case RandomCase(Rng* rng, double r_o, int size) {
  Case c;
  c.outer.centre_px = Eigen::Vector2d(size / 2.0 + rng->Uniform(-1, 1), size / 2.0 + rng->Uniform(-1, 1));
  c.outer.u_px = r_o;
  c.outer.v_px = r_o * rng->Uniform(0.5, 1.0);
  c.outer.phi_rad = rng->Uniform(0, M_PI);
  c.inner = c.outer;
  c.inner.u_px = c.outer.u_px / 2;
  c.inner.v_px = c.outer.v_px / 2;
  return c;
}

TEST(RingImageFit, NoiseFreeCentre) {
  Rng rng(7);
  std::vector<double> err;
  for (int t = 0; t < 40; ++t) {
    const Case c = RandomCase(&rng, rng.Uniform(6, 30), 80);
    const ImageU8 img = DrawRing(80, c.outer, c.inner, 16, 0, &rng);
    Case start = c;  // a start off by ~0.2 px, as the direct fit of sub-pixel points gives
    for (Ellipse* e : {&start.outer, &start.inner}) {
      e->centre_px += Eigen::Vector2d(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2));
      e->u_px += rng.Uniform(-0.2, 0.2);
      e->v_px += rng.Uniform(-0.2, 0.2);
    }
    std::vector<EdgeSample> so, si;
    CollectRingSamples(img, Eigen::Vector2i::Zero(), start.outer, start.inner, 2.5, &so, &si);
    const auto fo = FitEllipseToImage(so, start.outer, 6);
    const auto fi = FitEllipseToImage(si, start.inner, 6);
    ASSERT_TRUE(fo && fi) << t;
    err.push_back((fo->ellipse.centre_px - c.outer.centre_px).norm());
    err.push_back((fi->ellipse.centre_px - c.inner.centre_px).norm());
    EXPECT_NEAR(fo->ellipse.u_px, c.outer.u_px, 0.05) << t;
    EXPECT_NEAR(fi->ellipse.u_px, c.inner.u_px, 0.05) << t;
  }
  std::sort(err.begin(), err.end());
  std::printf("[image fit] noise-free centre error median %.4f px, max %.4f px (n=%zu)\n",
              err[err.size() / 2], err.back(), err.size());
  EXPECT_LT(err[err.size() / 2], 0.005);
  EXPECT_LT(err.back(), 0.03);
}

TEST(RingImageFit, NoiseNearInformationBound) {
  Rng rng(11);
  const double sigma = 6;
  const double gradient = 0.85 * 255;
  double sum_ratio = 0;
  int n_ratio = 0;
  for (int shape = 0; shape < 4; ++shape) {
    const Case c = RandomCase(&rng, 12 + 4 * shape, 64);
    const ImageU8 clean = DrawRing(64, c.outer, c.inner, 8, 0, &rng);
    std::vector<EdgeSample> so, si;
    CollectRingSamples(clean, Eigen::Vector2i::Zero(), c.outer, c.inner, 2.5, &so, &si);
    const auto ref = FitEllipseToImage(so, c.outer, 6);
    ASSERT_TRUE(ref);
    double sum_sq = 0;
    const int trials = 60;
    for (int t = 0; t < trials; ++t) {
      // Noise on the drawn image (redraw is slow: add noise to the clean one).
      ImageU8 img = clean;
      for (int y = 0; y < img.height(); ++y) {
        for (int x = 0; x < img.width(); ++x) {
          img(x, y) = static_cast<uint8_t>(std::clamp(std::lround(clean(x, y) + rng.Normal(0, sigma)), 0L, 255L));
        }
      }
      CollectRingSamples(img, Eigen::Vector2i::Zero(), c.outer, c.inner, 2.5, &so, &si);
      const auto f = FitEllipseToImage(so, c.outer, 6);
      ASSERT_TRUE(f);
      sum_sq += (f->ellipse.centre_px - ref->ellipse.centre_px).squaredNorm();
    }
    const double rms = std::sqrt(sum_sq / trials);
    const double bound = 2 * (sigma / gradient) / std::sqrt(Perimeter(c.outer));
    std::printf("[image fit] outer r %.0f, v/u %.2f: scatter %.4f px, bound %.4f px, ratio %.2f\n",
                c.outer.u_px, c.outer.v_px / c.outer.u_px, rms, bound, rms / bound);
    sum_ratio += rms / bound;
    ++n_ratio;
  }
  EXPECT_LT(sum_ratio / n_ratio, 1.3);
}

}  // namespace
}  // namespace ringsim
