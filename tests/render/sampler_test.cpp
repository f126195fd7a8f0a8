// The sampler's contract: deterministic counter-based numbers, and correlated
// multi-jittered points stratified in y over n strata and in x over m*k substrata.
#include "relray/render/sampler.h"

#include <cmath>
#include <gtest/gtest.h>
#include <set>
#include <vector>

namespace relray::render {
namespace {

TEST(Sampler, UniformIsDeterministicAndInRange) {
  EXPECT_EQ(uniform(1, 2, 3, 4), uniform(1, 2, 3, 4));
  EXPECT_NE(uniform(1, 2, 3, 4), uniform(2, 2, 3, 4));
  double mean = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = uniform(9, std::uint64_t(i), 0, 0);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    mean += u;
  }
  // Mean of n uniforms: 0.5 with standard deviation 1/sqrt(12 n) ~ 0.0009; 5 sigma.
  EXPECT_NEAR(mean / n, 0.5, 0.0046);
}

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
  const std::uint32_t spp = 64, pattern = 0xabcdef;
  const ReplicatedPattern rp(spp, 4);
  ASSERT_EQ(rp.replicas(), 4u);
  ASSERT_EQ(rp.size(), 16u);
  std::set<std::uint32_t> scrambles;
  for (std::uint32_t r = 0; r < 4; ++r) {
    scrambles.insert(replica_pattern(pattern, r));
    std::set<std::uint32_t> ys;
    for (std::uint32_t j = 0; j < 16; ++j) {
      const glm::dvec2 p = rp.sample(r, j, pattern);
      EXPECT_EQ(p, rp.sample(r * 16 + j, pattern));
      EXPECT_EQ(p, cmj_sample(j, 16, replica_pattern(pattern, r)));
      EXPECT_EQ(p, rp.sample_scrambled(j, replica_pattern(pattern, r)));
      ys.insert(std::uint32_t(p.y * 16));
    }
    EXPECT_EQ(ys.size(), 16u) << "replica " << r;
  }
  EXPECT_EQ(scrambles.size(), 4u);
  EXPECT_EQ(replica_pattern(pattern, 0), pattern);
  // One replica is the plain pattern of all spp points.
  const ReplicatedPattern one(spp, 1);
  for (std::uint32_t s = 0; s < spp; ++s)
    EXPECT_EQ(one.sample(s, pattern), cmj_sample(s, spp, pattern));
}

// The replica means of a pixel are independent: over many pixels the correlation of
// replica 0's and replica 1's means of a function with an edge is near 0 (replicas that
// reused one scramble would correlate perfectly).
TEST(Sampler, ReplicaMeansAreUncorrelated) {
  const ReplicatedPattern rp(16, 4);
  const auto f = [](glm::dvec2 p) { return p.x + p.y * p.y > 0.7 ? 1.0 : 0.0; }; // an edge
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  const int pixels = 20000;
  for (int px = 0; px < pixels; ++px) {
    const std::uint32_t pattern = pixel_pattern(7, std::uint64_t(px));
    double m[2] = {0, 0};
    for (std::uint32_t r = 0; r < 2; ++r)
      for (std::uint32_t j = 0; j < 4; ++j)
        m[r] += f(rp.sample(r, j, pattern)) / 4.0;
    sa += m[0], sb += m[1], saa += m[0] * m[0], sbb += m[1] * m[1], sab += m[0] * m[1];
  }
  const double n = pixels, cov = sab / n - sa / n * sb / n;
  const double corr = cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
  EXPECT_NEAR(corr, 0.0, 0.03); // 1/sqrt(20000) = 0.007: over 4 sigma
}

} // namespace
} // namespace relray::render
