// The primary-ray batch (SceneGeometry::intersect from one origin) gives the hits of the
// ray-span form (the same packets of the same rays), field for field: the fast path computes the origin's
// rounding and each plane's numerator once, and must not change a bit. Cases: planes hit, missed and grazed,
// spheres, boxes and a mesh, directions with components below float's normal range, an
// origin beyond 1e12 (the general path, traceable()) and more planes than the fast path
// keeps (the general path again). The lean form (SceneGeometry::intersect_lean) gives the same
// hits where it applies.
#include "relray/geometry/embree_scene.h"
#include "support/object_scene.h"

#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace relray::geometry {
namespace {

scene::Scene load(const std::string& objects) {
  return relray_test::object_scene(objects, "shared_origin_test.json");
}

bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same(const glm::dvec3& a, const glm::dvec3& b) {
  return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z);
}

void expect_same_hit(const Hit& a, const Hit& b, size_t i) {
  EXPECT_EQ(a.hit, b.hit) << "ray " << i;
  EXPECT_TRUE(same(a.t, b.t)) << "ray " << i << ": " << a.t << " vs " << b.t;
  EXPECT_TRUE(same(a.position, b.position)) << "ray " << i;
  EXPECT_TRUE(same(a.normal, b.normal)) << "ray " << i;
  EXPECT_TRUE(same(a.shading_normal, b.shading_normal)) << "ray " << i;
  EXPECT_EQ(a.object, b.object) << "ray " << i;
  EXPECT_EQ(a.surface, b.surface) << "ray " << i;
  EXPECT_EQ(a.primitive, b.primitive) << "ray " << i;
  EXPECT_TRUE(same(a.u, b.u) && same(a.v, b.v)) << "ray " << i;
}

std::vector<glm::dvec3> directions(unsigned seed, size_t n) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<glm::dvec3> d;
  for (size_t i = 0; i < n; ++i)
    d.push_back(glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))));
  // Parallel to the floor, straight down, and with components far below float's range
  // (a world ray at rapidity > 87 looking against the motion).
  d.push_back({1, 0, 0});
  d.push_back({0, -1, 0});
  d.push_back(glm::normalize(glm::dvec3(0.0, -1e-45, 1.0)));
  d.push_back(glm::normalize(glm::dvec3(1e-300, -1e-39, 1.0)));
  return d;
}

void check(const SceneGeometry& g, const glm::dvec3& origin, const std::vector<glm::dvec3>& dirs) {
  std::vector<Hit> batch(dirs.size()), packets(dirs.size());
  g.intersect(origin, dirs, batch);
  std::vector<Ray> rays;
  for (const glm::dvec3& d : dirs)
    rays.push_back(Ray{origin, d, 0.0, std::numeric_limits<double>::infinity()});
  g.intersect(rays, packets);
  size_t hits = 0;
  for (size_t i = 0; i < dirs.size(); ++i) {
    expect_same_hit(batch[i], packets[i], i);
    hits += packets[i].hit ? 1 : 0;
  }
  // The cases are not all misses (or all hits): both branches are compared.
  EXPECT_GT(hits, 0u);
  EXPECT_LT(hits, dirs.size());
  // The lean form (the batch shading's, where it applies): the same hits in arrays.
  if (!g.lean_from(origin)) return;
  const size_t n = dirs.size();
  std::vector<double> t(n), px(n), py(n), pz(n), nx(n), ny(n), nz(n);
  std::vector<int> object(n, 7);
  g.intersect_lean(
      origin, dirs,
      {t.data(), px.data(), py.data(), pz.data(), nx.data(), ny.data(), nz.data(), object.data()});
  for (size_t i = 0; i < n; ++i) {
    const Hit& h = packets[i];
    EXPECT_EQ(object[i], h.hit ? h.object : -1) << "ray " << i;
    if (!h.hit) continue;
    EXPECT_TRUE(same(t[i], h.t)) << "ray " << i;
    EXPECT_TRUE(same(glm::dvec3(px[i], py[i], pz[i]), h.position)) << "ray " << i;
    EXPECT_TRUE(same(glm::dvec3(nx[i], ny[i], nz[i]), h.normal)) << "ray " << i;
    EXPECT_TRUE(same(h.shading_normal, h.normal) && h.surface == nullptr) << "ray " << i;
  }
}

constexpr const char* kObjects = relray_test::kMixedObjects;

TEST(SharedOrigin, BatchEqualsOneRayAtATime) {
  const Device dev;
  const SceneGeometry g(dev, load(kObjects));
  ASSERT_GT(g.packet_width(), 0);
  check(g, {0.1, 1.2, -0.3}, directions(1, 1000));
  check(g, {0.0, 0.0, 0.0}, directions(2, 300)); // on the floor plane itself
  // Beyond 1e12 along x, looking back (traceable() moves the origin): the general path.
  std::vector<glm::dvec3> back = directions(3, 300);
  for (int i = 0; i < 64; ++i)
    back.push_back(glm::normalize(glm::dvec3(-1.0, -1e-12 * i, 1e-13 * i)));
  check(g, {2e12, 0.5, 0.0}, back);
}

TEST(SharedOrigin, ANonFiniteDirectionIsAnErrorInTheLeanFormToo) {
  const Device dev;
  const SceneGeometry g(dev, load(kObjects));
  const glm::dvec3 origin(0.1, 1.2, -0.3);
  ASSERT_TRUE(g.lean_from(origin));
  const std::vector<glm::dvec3> dirs = {{0.0, 0.0, 1.0},
                                        {std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0}};
  std::vector<Hit> hits(dirs.size());
  EXPECT_THROW(g.intersect(origin, dirs, hits), GeometryError);
  std::vector<double> a(2 * 7);
  std::vector<int> object(2);
  EXPECT_THROW(g.intersect_lean(origin, dirs,
                                {a.data(), a.data() + 2, a.data() + 4, a.data() + 6, a.data() + 8,
                                 a.data() + 10, a.data() + 12, object.data()}),
               GeometryError);
}

TEST(SharedOrigin, ManyPlanesTakeTheGeneralPath) {
  std::string objects = "[";
  for (int i = 0; i < 20; ++i)
    objects += R"({ "type": "plane", "point": [0, 0, )" + std::to_string(10 + i) + R"(], "normal": [0, )" +
               std::to_string(0.05 * i) + R"(, -1], "material": "m" }, )";
  objects += R"({ "type": "sphere", "center": [0, 1, 7], "radius": 1, "material": "m" }])";
  const Device dev;
  const SceneGeometry g(dev, load(objects));
  check(g, {0.1, 1.2, -0.3}, directions(4, 500));
}

} // namespace
} // namespace relray::geometry
