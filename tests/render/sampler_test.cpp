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

} // namespace
} // namespace relray::render
