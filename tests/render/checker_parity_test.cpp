// The checker's square parity (ObjectShading::material_at) against an independent
// computation: the parity of floor(u) + floor(v) by std::fmod, on random points from tiny
// to beyond 2^53 square sizes, negative coordinates, cell edges, zeros and non-finite
// coordinates (even by convention).
#include "relray/render/prepared_scene.h"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <vector>

namespace relray::render {
namespace {

int oracle(const ObjectShading& o, const glm::dvec3& p) {
  auto odd = [](double x) { return std::isfinite(x) && std::fmod(std::floor(x), 2.0) != 0.0; };
  const glm::dvec3 q = p - o.origin;
  const bool a = odd((q.x * o.u.x + q.y * o.u.y + q.z * o.u.z) / o.checker_size);
  const bool b = odd((q.x * o.v.x + q.y * o.v.y + q.z * o.v.z) / o.checker_size);
  return a != b ? o.checker_material : o.material;
}

TEST(CheckerParity, MatchesFmodEverywhere) {
  ObjectShading o;
  o.material = 3;
  o.checker_material = 7;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), expo(-30.0, 70.0);
  std::vector<glm::dvec3> points;
  for (int i = 0; i < 20000; ++i) // coordinates from 1e-30 to 1e70 cells, both signs
    points.push_back(
        glm::dvec3(unit(rng) * std::pow(10.0, expo(rng)), 0.0, unit(rng) * std::pow(10.0, expo(rng))));
  for (double e : {-3.0,
                   -2.0,
                   -1.0,
                   -0.5,
                   -0.0,
                   0.0,
                   0.5,
                   1.0,
                   2.0,
                   3.0,
                   9007199254740991.0,
                   9007199254740992.0,
                   9007199254740993.0,
                   18014398509481986.0,
                   -9007199254740991.0,
                   1e300,
                   4503599627370497.0,
                   -4503599627370497.0,
                   4503599627370495.5,
                   -4503599627370495.5,
                   -1e-300})
    points.push_back({e, 0.0, e + 1.0});
  points.push_back({std::numeric_limits<double>::infinity(), 0.0, 1.0});
  points.push_back({std::nan(""), 0.0, 0.0});
  int odd = 0;
  // Powers of two multiply by the exact inverse (checker_inverse); the others divide.
  for (const double size : {1.0, 0.3, 1e-6, 0.25, 8.0, 0x1.0p-1000, 0x1.0p1000, 0x1.0p-1074})
    for (const glm::dvec3& p : points) {
      o.set_checker_size(size);
      ASSERT_EQ(o.checker_inverse > 0.0, size != 0.3 && size != 1e-6 && size != 0x1.0p-1074) << size;
      const int want = oracle(o, p);
      ASSERT_EQ(o.material_at(p), want) << "size " << size << " at " << p.x << ", " << p.z;
      odd += want == 7;
    }
  // Both parities occur (the comparison is not of one constant).
  EXPECT_GT(odd, 1000);
  EXPECT_GT(int(8 * points.size()) - odd, 1000);
}

} // namespace
} // namespace relray::render
