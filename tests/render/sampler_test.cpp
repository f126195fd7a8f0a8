// The sampler's contract (render/sampler.h): film points that are a pure function of
// (seed, pixel, sample), each replica a correlated multi-jittered pattern of its own
// (stratified in y over n strata, in x over m k substrata, one point per cell of the m x k
// grid where n = m k), replicas independent and unbiased, and the batched film_points
// equal to film_point bit for bit.
#include "relray/render/sampler.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <set>
#include <stdexcept>
#include <vector>

namespace relray::render {
namespace {

// Columns and rows of a replica of n points (Kensler's arbitrary-n CMJ).
std::uint32_t columns(std::uint32_t n) {
  return std::max<std::uint32_t>(1, std::uint32_t(std::sqrt(double(n))));
}
std::uint32_t rows(std::uint32_t n) { return (n + columns(n) - 1) / columns(n); }

TEST(Sampler, EveryReplicaIsStratifiedForAnyCount) {
  for (std::uint32_t spp : {1u, 2u, 3u, 4u, 5u, 7u, 16u, 17u, 34u, 63u, 64u, 100u, 256u, 1024u})
    for (std::uint32_t requested : {1u, 4u})
      for (std::uint64_t seed : {0ull, 7ull}) {
        const int width = 9, x = 4, y = 3;
        PixelSampler ps(spp, requested, seed, width);
        const std::uint32_t n = ps.replica_size(), m = columns(n), k = rows(n);
        ASSERT_EQ(ps.replicas() * n, spp);
        ps.start_pixel(x, y);
        for (std::uint32_t r = 0; r < ps.replicas(); ++r) {
          std::set<std::uint32_t> ys, xs, cells;
          for (std::uint32_t j = 0; j < n; ++j) {
            const glm::dvec2 f = ps.film_point(r * n + j);
            ASSERT_GE(f.x, x);
            ASSERT_LT(f.x, x + 1);
            ASSERT_GE(f.y, y);
            ASSERT_LT(f.y, y + 1);
            const double u = f.x - x, v = f.y - y;
            EXPECT_EQ(std::uint32_t(v * n), j) << "y stratum j holds point j";
            ys.insert(std::uint32_t(v * n));
            xs.insert(std::uint32_t(u * m * k));
            cells.insert(std::uint32_t(u * m) * k + std::uint32_t(v * k));
          }
          EXPECT_EQ(ys.size(), n) << "y strata, spp " << spp << " replica " << r;
          EXPECT_EQ(xs.size(), n) << "x substrata, spp " << spp << " replica " << r;
          if (n == m * k) {
            EXPECT_EQ(cells.size(), n) << "grid cells, spp " << spp << " replica " << r;
          }
        }
      }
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

TEST(Sampler, ReplicaEndsCloseEachReplica) {
  PixelSampler ps(24, 4, 3, 8);
  ASSERT_EQ(ps.replica_size(), 6u);
  for (std::uint32_t s = 0; s < 24; ++s)
    EXPECT_EQ(ps.replica_end(s), s % 6 == 5) << s;
}

// film_points(s, count) is film_point(s + i), bit for bit, for any split of a pixel's
// samples into calls (across replicas, rows and pixels), small replicas (listed cells)
// and large ones (rows of the grid).
TEST(Sampler, BatchedPointsEqualSinglePoints) {
  // (Every path of film_points: one-point replicas, replicas of 2 and 3 whole or not, the
  // pair loops over listed pairs, laid-out cells and grid rows above 4096 points, batches
  // of fewer than 8 points and more, even and odd.)
  for (std::uint32_t spp : {1u, 2u, 3u, 5u, 8u, 12u, 16u, 17u, 24u, 34u, 64u, 100u, 300u, 5000u})
    for (std::uint32_t requested : {1u, 4u}) {
      PixelSampler one(spp, requested, 5, 7), batched(spp, requested, 5, 7);
      for (int px : {0, 6, 3}) {
        one.start_pixel(px, 2);
        std::vector<glm::dvec2> want;
        for (std::uint32_t s = 0; s < spp; ++s)
          want.push_back(one.film_point(s));
        for (std::uint32_t chunk : {1u, 2u, 3u, 7u, 8u, 9u, 128u}) {
          batched.start_pixel(px, 2);
          std::vector<double> fx(spp), fy(spp);
          for (std::uint32_t s = 0; s < spp; s += chunk)
            batched.film_points(s, std::min(chunk, spp - s), fx.data() + s, fy.data() + s);
          for (std::uint32_t s = 0; s < spp; ++s) {
            ASSERT_EQ(fx[s], want[s].x) << spp << " " << requested << " " << chunk << " " << s;
            ASSERT_EQ(fy[s], want[s].y) << spp << " " << requested << " " << chunk << " " << s;
          }
        }
      }
    }
}

// pixel_row_points(x, y, pixels) is start_pixel(x + q, y) and film_point(s) for every pixel
// and sample, bit for bit, on every path (one-point replicas, listed replicas of 2 to 16
// points, laid-out replicas up to 4096, grid rows above), for rows of any length, and
// leaves film_point correct after a start_pixel.
TEST(Sampler, RowPointsEqualSinglePoints) {
  std::vector<std::uint32_t> spps;
  for (std::uint32_t spp = 1; spp <= 40; ++spp)
    spps.push_back(spp);
  for (std::uint32_t spp : {48u, 64u, 100u, 128u, 300u, 5000u})
    spps.push_back(spp);
  for (std::uint32_t spp : spps)
    for (std::uint32_t requested : {1u, 3u, 4u}) {
      const int width = 23, y = 5;
      PixelSampler one(spp, requested, 17, width), rows(spp, requested, 17, width);
      for (std::uint32_t pixels : {1u, 2u, 7u}) {
        const int x = 3 + int(pixels);
        std::vector<double> fx(std::size_t(spp) * pixels), fy(fx.size());
        rows.pixel_row_points(x, y, pixels, fx.data(), fy.data());
        for (std::uint32_t q = 0; q < pixels; ++q) {
          one.start_pixel(x + int(q), y);
          for (std::uint32_t s = 0; s < spp; ++s) {
            const glm::dvec2 f = one.film_point(s);
            ASSERT_EQ(fx[q * spp + s], f.x)
                << spp << " " << requested << " " << pixels << " " << q << " " << s;
            ASSERT_EQ(fy[q * spp + s], f.y)
                << spp << " " << requested << " " << pixels << " " << q << " " << s;
          }
        }
      }
      rows.start_pixel(2, 1);
      one.start_pixel(2, 1);
      for (std::uint32_t s = 0; s < spp; s += 1 + spp / 7)
        ASSERT_EQ(rows.film_point(s), one.film_point(s)) << spp << " " << requested << " " << s;
    }
}

// The points against the formula of render/sampler.h, computed here from its parts: sample
// s of pixel p has the hash h = wymix(mix64(seed) + (p 2^24 + s + 1) kWyIncrement); its y
// is y + (j 2^27 + (h mod 2^27)) fl(2^-27 / n), j = s mod n; its x is x + (c 2^27 + h / 2^37)
// fl(2^-27 / (m k)) with c = X[j mod m] k + Y[j / m] for permutations X of [0, m) and Y of
// [0, k) of its replica (c found among all m k, then X and Y checked to be permutations).
// Through pixel_row_points, for square, non-square, one-point and laid-out replicas.
TEST(Sampler, RowPointsFollowTheFormula) {
  for (std::uint32_t spp : {1u, 2u, 3u, 5u, 6u, 7u, 8u, 12u, 16u, 17u, 20u, 34u, 100u})
    for (std::uint32_t requested : {1u, 4u}) {
      const std::uint64_t seed = 23;
      const int width = 11, x0 = 4, y = 6, pixels = 5;
      PixelSampler ps(spp, requested, seed, width);
      const std::uint32_t n = ps.replica_size(), m = columns(n), k = rows(n);
      const double xs = std::ldexp(1.0 / double(m * k), -27), ys = std::ldexp(1.0 / double(n), -27);
      std::vector<double> fx(std::size_t(spp) * pixels), fy(fx.size());
      ps.pixel_row_points(x0, y, pixels, fx.data(), fy.data());
      for (int q = 0; q < pixels; ++q) {
        const std::uint64_t p = std::uint64_t(y) * width + std::uint64_t(x0 + q);
        for (std::uint32_t r = 0; r < ps.replicas(); ++r) {
          std::vector<int> column(m, -1), row(k, -1); // X[c] and Y[r] as found
          for (std::uint32_t j = 0; j < n; ++j) {
            const std::uint32_t s = r * n + j;
            const std::uint64_t h = wymix(mix64(seed) + ((p << 24) + s + 1) * kWyIncrement);
            const std::uint64_t fixed_y = (std::uint64_t(j) << 27) | (h & ((1u << 27) - 1));
            const double want_y = double(y) + double(std::int64_t(fixed_y)) * ys;
            ASSERT_EQ(fy[q * spp + s], want_y) << spp << " " << requested << " " << s;
            int cell = -1;
            for (std::uint32_t c = 0; c < m * k; ++c) {
              const std::uint64_t fixed_x = (std::uint64_t(c) << 27) | (h >> 37);
              if (double(x0 + q) + double(std::int64_t(fixed_x)) * xs == fx[q * spp + s]) cell = int(c);
            }
            ASSERT_GE(cell, 0) << "x jitter is h / 2^37: spp " << spp << " " << requested << " " << s;
            const int X = cell / int(k), Y = cell % int(k);
            const std::uint32_t c = j % m, rr = j / m;
            if (column[c] < 0) column[c] = X;
            if (row[rr] < 0) row[rr] = Y;
            EXPECT_EQ(column[c], X) << "one X per column: spp " << spp << " " << s;
            EXPECT_EQ(row[rr], Y) << "one Y per row: spp " << spp << " " << s;
          }
          std::vector<int> xs_seen(column), ys_seen;
          for (std::uint32_t i = 0; i < k; ++i)
            if (row[i] >= 0) ys_seen.push_back(row[i]);
          std::sort(xs_seen.begin(), xs_seen.end());
          std::sort(ys_seen.begin(), ys_seen.end());
          for (std::uint32_t i = 0; i < xs_seen.size(); ++i)
            EXPECT_EQ(xs_seen[i], int(i)) << "X a permutation: spp " << spp;
          for (std::uint32_t i = 0; i + 1 < ys_seen.size(); ++i)
            EXPECT_LT(ys_seen[i], ys_seen[i + 1]) << "Y distinct: spp " << spp;
        }
      }
    }
}

// A film point is a function of (seed, pixel, sample) alone: taken in any order, after any
// other pixel, it is the same point; another seed or pixel gives other points.
TEST(Sampler, FilmPointsArePureFunctionsOfSeedPixelAndSample) {
  PixelSampler in_order(24, 4, 11, 8), shuffled(24, 4, 11, 8), other_seed(24, 4, 12, 8);
  in_order.start_pixel(5, 1);
  std::vector<glm::dvec2> points;
  for (std::uint32_t s = 0; s < 24; ++s)
    points.push_back(in_order.film_point(s));
  shuffled.start_pixel(2, 0);
  (void)shuffled.film_point(17);
  shuffled.start_pixel(5, 1);
  for (std::uint32_t s : {23u, 0u, 7u, 6u, 12u, 5u, 18u, 1u})
    EXPECT_EQ(shuffled.film_point(s), points[s]) << s;
  other_seed.start_pixel(5, 1);
  in_order.start_pixel(4, 1);
  for (std::uint32_t s = 0; s < 24; ++s) {
    EXPECT_NE(other_seed.film_point(s), points[s]) << s;
    EXPECT_NE(in_order.film_point(s) + glm::dvec2(1, 0), points[s]) << s;
  }
}

// Each replica's mean is an unbiased estimate: over many pixels, the mean of replica r's
// means of a function with an edge is its integral within 4 standard errors, for square,
// non-square and one-point replicas.
TEST(Sampler, ReplicaMeansAreUnbiased) {
  const auto f = [](glm::dvec2 p) { return (p.x + p.y * p.y > 0.7 ? 1.0 : 0.0) + p.x * p.y; };
  // Integral over the unit square: area where x > 0.7 - y^2, plus 1/4.
  double area = 0.0;
  const int steps = 200000;
  for (int i = 0; i < steps; ++i) {
    const double y = (i + 0.5) / steps;
    area += std::clamp(1.0 - (0.7 - y * y), 0.0, 1.0) / steps;
  }
  const double integral = area + 0.25;
  const int pixels = 20000;
  for (auto [spp, requested] : {std::pair{16u, 4u}, {5u, 1u}, {34u, 4u}, {5u, 4u}, {1u, 1u}}) {
    PixelSampler ps(spp, requested, 9, pixels);
    const std::uint32_t n = ps.replica_size();
    for (std::uint32_t r = 0; r < std::min(ps.replicas(), 2u); ++r) {
      double sum = 0, sum2 = 0;
      for (int px = 0; px < pixels; ++px) {
        ps.start_pixel(px, 0);
        double mean = 0;
        for (std::uint32_t j = 0; j < n; ++j)
          mean += f(ps.film_point(r * n + j) - glm::dvec2(px, 0)) / n;
        sum += mean;
        sum2 += mean * mean;
      }
      const double mean = sum / pixels, se = std::sqrt((sum2 / pixels - mean * mean) / pixels);
      EXPECT_NEAR(mean, integral, 4 * se + 1e-12) << "spp " << spp << " replica " << r;
    }
  }
}

// The replica means of a pixel are independent: over many pixels the correlation of
// replica 0's and replica 1's means of a function with an edge is near 0 (replicas that
// reused one scramble would correlate perfectly).
TEST(Sampler, ReplicaMeansAreUncorrelated) {
  const int pixels = 20000;
  for (auto [spp, requested] : {std::pair{16u, 4u}, {64u, 4u}, {5u, 4u}}) {
    PixelSampler ps(spp, requested, 7, pixels);
    const std::uint32_t n = ps.replica_size();
    const auto f = [](glm::dvec2 p) { return p.x + p.y * p.y > 0.7 ? 1.0 : 0.0; }; // an edge
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    for (int px = 0; px < pixels; ++px) {
      ps.start_pixel(px, 0);
      double m[2] = {0, 0};
      for (std::uint32_t r = 0; r < 2; ++r)
        for (std::uint32_t j = 0; j < n; ++j)
          m[r] += f(ps.film_point(r * n + j) - glm::dvec2(px, 0)) / n;
      sa += m[0], sb += m[1], saa += m[0] * m[0], sbb += m[1] * m[1], sab += m[0] * m[1];
    }
    const double N = pixels, cov = sab / N - sa / N * sb / N;
    const double corr = cov / std::sqrt((saa / N - sa * sa / N / N) * (sbb / N - sb * sb / N / N));
    EXPECT_NEAR(corr, 0.0, 0.03) << "spp " << spp; // 1/sqrt(20000) = 0.007: over 4 sigma
  }
}

// The largest spp (scene::kMaxSpp = 2^24) in one replica and in four: no overflow in the
// hash index, the grid or the fixed-point jitter (points stay in their y stratum and in
// the pixel); one more is refused.
TEST(Sampler, HugeSampleCountsStayInTheirStrata) {
  const std::uint32_t spp = 1u << 24;
  for (std::uint32_t requested : {1u, 4u}) {
    PixelSampler ps(spp, requested, 1, 4000);
    const std::uint32_t n = ps.replica_size();
    ps.start_pixel(3999, 2999);
    std::vector<double> fx(64), fy(64);
    ps.film_points(spp - 64, 64, fx.data(), fy.data());
    for (std::uint32_t i = 0; i < 64; ++i) {
      const std::uint32_t s = spp - 64 + i;
      const glm::dvec2 f = ps.film_point(s);
      EXPECT_EQ(f.x, fx[i]);
      EXPECT_EQ(f.y, fy[i]);
      ASSERT_GE(f.x, 3999.0);
      ASSERT_LT(f.x, 4000.0);
      ASSERT_GE(f.y, 2999.0);
      ASSERT_LT(f.y, 3000.0);
      EXPECT_EQ(std::uint32_t((f.y - 2999.0) * n), s % n) << s;
    }
    EXPECT_TRUE(ps.replica_end(spp - 1));
  }
  EXPECT_THROW(PixelSampler(spp + 1, 4, 1, 10), std::invalid_argument);
}

} // namespace
} // namespace relray::render
