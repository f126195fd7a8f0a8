// The sampler's contract: deterministic counter-based numbers, and correlated
// multi-jittered points stratified in y over n strata and in x over m*k substrata.
#include "relray/render/sampler.h"

#include <cmath>
#include <gtest/gtest.h>
#include <set>
#include <vector>

namespace relray::render {
namespace {

TEST(Sampler, CmjIsStratifiedForAnyCount) {
  for (std::uint32_t n : {1u, 2u, 3u, 4u, 5u, 7u, 16u, 17u, 63u, 64u, 100u}) {
    const std::uint32_t m = std::max<std::uint32_t>(1, std::uint32_t(std::sqrt(double(n))));
    const std::uint32_t k = (n + m - 1) / m;
    for (std::uint32_t pattern : {0u, 1u, 12345u}) {
      std::set<std::uint32_t> ys, xs;
      for (std::uint32_t s = 0; s < n; ++s) {
        const glm::dvec2 p = cmj_sample(s, n, pattern);
        ASSERT_GE(p.x, 0.0);
        ASSERT_LT(p.x, 1.0);
        ASSERT_GE(p.y, 0.0);
        ASSERT_LT(p.y, 1.0);
        ys.insert(std::uint32_t(p.y * n));
        xs.insert(std::uint32_t(p.x * m * k));
      }
      EXPECT_EQ(ys.size(), n) << "y strata, n = " << n;    // one sample in each of n rows
      EXPECT_EQ(xs.size(), n) << "x substrata, n = " << n; // never two in one column
    }
  }
}

TEST(Sampler, PatternsDiffer) {
  const glm::dvec2 a = cmj_sample(0, 16, 1), b = cmj_sample(0, 16, 2);
  EXPECT_TRUE(a.x != b.x || a.y != b.y);
}

// render.replicas: K = the largest divisor of spp up to the request (spp itself where none
// is in [2, request]), 1 for one sample or one replica.
TEST(Sampler, ReplicaCountDividesTheSamples) {
  EXPECT_EQ(replica_count(1, 4), 1u);
  EXPECT_EQ(replica_count(16, 1), 1u);
  EXPECT_EQ(replica_count(2, 4), 2u);
  EXPECT_EQ(replica_count(4, 4), 4u);
  EXPECT_EQ(replica_count(16, 4), 4u);
  EXPECT_EQ(replica_count(6, 4), 3u);
  EXPECT_EQ(replica_count(10, 4), 2u);
  EXPECT_EQ(replica_count(7, 4), 7u); // a prime above the request: independent samples
  EXPECT_EQ(replica_count(64, 1024), 64u);
  for (std::uint32_t spp = 1; spp <= 200; ++spp)
    for (std::uint32_t k : {1u, 2u, 3u, 4u, 8u}) {
      const std::uint32_t r = replica_count(spp, k);
      EXPECT_EQ(spp % r, 0u) << spp << " " << k;
      EXPECT_TRUE(r <= k || r == spp) << spp << " " << k;
    }
}

// Each replica is a whole CMJ pattern of spp / K points (stratified on its own), replica 0
// is the pixel's plain pattern, and the replicas' scrambles differ.
TEST(Sampler, ReplicasAreStratifiedPatternsOfTheirOwn) {
  const std::uint32_t spp = 64;
  const int width = 10, x = 3, y = 2;
  PixelSampler ps(spp, 4, 7, width);
  ASSERT_EQ(ps.replicas(), 4u);
  ASSERT_EQ(ps.replica_size(), 16u);
  ASSERT_EQ(ps.spp(), spp);
  ps.start_pixel(x, y);
  const std::uint32_t pattern = ps.pattern();
  EXPECT_EQ(pattern, pixel_pattern(7, std::uint64_t(y * width + x)));
  std::set<std::uint32_t> scrambles;
  for (std::uint32_t r = 0; r < 4; ++r) {
    scrambles.insert(replica_pattern(pattern, r));
    std::set<std::uint32_t> ys;
    for (std::uint32_t j = 0; j < 16; ++j) {
      const glm::dvec2 p = cmj_sample(j, 16, replica_pattern(pattern, r));
      EXPECT_EQ(ps.film_point(r * 16 + j), glm::dvec2(x, y) + p);
      EXPECT_EQ(ps.replica_end(r * 16 + j), j == 15);
      ys.insert(std::uint32_t(p.y * 16));
    }
    EXPECT_EQ(ys.size(), 16u) << "replica " << r;
  }
  EXPECT_EQ(scrambles.size(), 4u);
  EXPECT_EQ(replica_pattern(pattern, 0), pattern);
  // One replica is the plain pattern of all spp points.
  PixelSampler one(spp, 1, 7, width);
  one.start_pixel(x, y);
  for (std::uint32_t s = 0; s < spp; ++s)
    EXPECT_EQ(one.film_point(s), glm::dvec2(x, y) + cmj_sample(s, spp, pattern));
}

// A film point is a function of (seed, pixel, sample) alone: taken in any order, after any
// other pixel, it is the same point.
TEST(Sampler, FilmPointsDoNotDependOnTheOrderAsked) {
  PixelSampler in_order(24, 4, 11, 8), shuffled(24, 4, 11, 8);
  in_order.start_pixel(5, 1);
  std::vector<glm::dvec2> points;
  for (std::uint32_t s = 0; s < 24; ++s)
    points.push_back(in_order.film_point(s));
  shuffled.start_pixel(2, 0);
  (void)shuffled.film_point(17);
  shuffled.start_pixel(5, 1);
  for (std::uint32_t s : {23u, 0u, 7u, 6u, 12u, 5u, 18u, 1u})
    EXPECT_EQ(shuffled.film_point(s), points[s]) << s;
}

// The replica means of a pixel are independent: over many pixels the correlation of
// replica 0's and replica 1's means of a function with an edge is near 0 (replicas that
// reused one scramble would correlate perfectly).
TEST(Sampler, ReplicaMeansAreUncorrelated) {
  const int pixels = 20000;
  PixelSampler ps(16, 4, 7, pixels);
  const auto f = [](glm::dvec2 p) { return p.x + p.y * p.y > 0.7 ? 1.0 : 0.0; }; // an edge
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  for (int px = 0; px < pixels; ++px) {
    ps.start_pixel(px, 0);
    double m[2] = {0, 0};
    for (std::uint32_t r = 0; r < 2; ++r)
      for (std::uint32_t j = 0; j < 4; ++j)
        m[r] += f(ps.film_point(r * 4 + j) - glm::dvec2(px, 0)) / 4.0;
    sa += m[0], sb += m[1], saa += m[0] * m[0], sbb += m[1] * m[1], sab += m[0] * m[1];
  }
  const double n = pixels, cov = sab / n - sa / n * sb / n;
  const double corr = cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
  EXPECT_NEAR(corr, 0.0, 0.03); // 1/sqrt(20000) = 0.007: over 4 sigma
}

} // namespace
} // namespace relray::render
