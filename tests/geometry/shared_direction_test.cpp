// The shadow-ray batch (SceneGeometry::occluded along one direction, a directional light's
// rays) answers as the ray-span form does (the same rays, tnear 0, tfar infinite), ray for
// ray: the fast path works out the direction's rounding and the planes' denominators once,
// and fills Embree's lanes itself, and must not change an answer. Cases: origins in front
// of, behind and on spheres, boxes, a mesh and planes; batch sizes that are not a multiple
// of the packet width; directions with components below float's normal range; origins
// beyond 1e12 (traceable(), the general path); more planes than the fast path keeps. The
// lean form (SceneGeometry::occluded_lean) answers the same.
#include "relray/geometry/embree_scene.h"
#include "support/object_scene.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace relray::geometry {
namespace {

scene::Scene load(const std::string& objects) {
  return relray_test::object_scene(objects, "shared_direction_test.json");
}

std::vector<glm::dvec3> origins(unsigned seed, size_t n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(-6.0, 6.0), y(-1.0, 4.0), z(-2.0, 12.0);
  std::vector<glm::dvec3> o;
  for (size_t i = 0; i < n; ++i)
    o.push_back({x(rng), y(rng), z(rng)});
  o.push_back({0.0, 0.0, 0.0});  // on the floor plane
  o.push_back({0.0, 2.0, 7.0});  // on the sphere's top
  o.push_back({3.0, 1.0, 6.0});  // inside the box
  o.push_back({-3.0, 1.0, 1.0}); // in front of the triangle
  return o;
}

// Returns how many rays were blocked, having checked each answer against the ray-span form.
size_t check(const SceneGeometry& g, const glm::dvec3& direction, const std::vector<glm::dvec3>& orgs) {
  std::vector<Ray> rays;
  for (const glm::dvec3& o : orgs)
    rays.push_back(Ray{o, direction, 0.0, std::numeric_limits<double>::infinity()});
  size_t blocked = 0;
  // Every batch length up to a few packets, then the whole set: the partial last packet.
  for (size_t n : {size_t(1), size_t(3), size_t(7), size_t(8), size_t(9), size_t(17), orgs.size()}) {
    n = std::min(n, orgs.size());
    std::vector<char> along(n, 7), span(n, 7);
    g.occluded(direction, std::span<const glm::dvec3>(orgs.data(), n), along);
    g.occluded(std::span<const Ray>(rays.data(), n), span);
    std::vector<char> lean(n, 7); // the lean form's (SceneGeometry::occluded_lean)
    g.occluded_lean(direction, std::span<const glm::dvec3>(orgs.data(), n), lean);
    for (size_t i = 0; i < n; ++i) {
      EXPECT_EQ(int(along[i]), int(span[i])) << "origin " << i << " direction (" << direction.x << ", "
                                             << direction.y << ", " << direction.z << ")";
      EXPECT_TRUE(along[i] == 0 || along[i] == 1) << "origin " << i;
      EXPECT_EQ(int(lean[i]), int(span[i])) << "origin " << i << " (lean)";
    }
    if (n == orgs.size())
      for (char b : span)
        blocked += b ? 1 : 0;
  }
  return blocked;
}

constexpr const char* kObjects = relray_test::kMixedObjects;

// Upward (the floor does not block them from above it) and with 0.1 x - z rising (away
// from the tilted plane at z = 30): rays blocked there met the sphere, box or triangle,
// Embree's lanes rather than the planes' test. Then the planes' cases.
std::vector<glm::dvec3> light_directions() {
  return {glm::normalize(glm::dvec3(0.3, 1.0, -0.6)),
          glm::normalize(glm::dvec3(-0.2, 0.4, -1.0)),
          glm::normalize(glm::dvec3(0.0, 0.3, -1.0)),
          glm::normalize(glm::dvec3(1e-300, 0.5, -1.0)), // components below float's range
          glm::normalize(glm::dvec3(0.0, 1e-39, -1.0)),
          glm::normalize(glm::dvec3(0.3, 1.0, 0.6)), // towards the tilted plane
          {0.0, 0.0, -1.0},                          // parallel to the floor
          {0.0, -1.0, 0.0}};                         // into the floor
}

TEST(SharedDirection, BatchEqualsTheRaySpanForm) {
  const Device dev;
  const SceneGeometry g(dev, load(kObjects));
  ASSERT_GT(g.packet_width(), 0);
  const std::vector<glm::dvec3> orgs = origins(1, 600);
  std::vector<glm::dvec3> above; // off the floor: only the BVH's objects can block them
  for (const glm::dvec3& o : orgs)
    if (o.y > 1e-3) above.push_back(o);
  size_t blocked = 0, total = 0;
  for (const glm::dvec3& d : light_directions()) {
    blocked += check(g, d, orgs);
    total += orgs.size();
  }
  EXPECT_GT(blocked, 0u);
  EXPECT_LT(blocked, total);
  for (int i = 0; i < 5; ++i) {
    const size_t b = check(g, light_directions()[size_t(i)], above);
    EXPECT_GT(b, 0u) << "direction " << i;
    EXPECT_LT(b, above.size()) << "direction " << i;
  }
}

TEST(SharedDirection, FarOriginsAndManyPlanesTakeTheGeneralPath) {
  const Device dev;
  {
    const SceneGeometry g(dev, load(kObjects));
    // 2e12 back along the direction from points around the sphere and the box: traceable()
    // moves each origin to the BVH's bounds; one near origin shares their packet.
    const glm::dvec3 d = glm::normalize(glm::dvec3(-1.0, 0.0, -0.2));
    std::vector<glm::dvec3> far;
    for (int i = 0; i < 40; ++i)
      far.push_back(glm::dvec3(-1.0 + 0.15 * i, 1.0 + 0.02 * i, 6.5) - 2e12 * d);
    far.push_back({0.0, 1.0, 0.0});
    const size_t b = check(g, d, far);
    EXPECT_GT(b, 0u);
    EXPECT_LT(b, far.size());
  }
  std::string objects = "[";
  for (int i = 0; i < 20; ++i)
    objects += R"({ "type": "plane", "point": [0, 0, )" + std::to_string(10 + i) + R"(], "normal": [0, )" +
               std::to_string(0.05 * i) + R"(, -1], "material": "m" }, )";
  objects += R"({ "type": "sphere", "center": [0, 1, 7], "radius": 1, "material": "m" }])";
  const SceneGeometry g(dev, load(objects));
  const size_t blocked = check(g, glm::normalize(glm::dvec3(0.1, 0.2, 1.0)), origins(2, 300));
  EXPECT_GT(blocked, 0u);
}

TEST(SharedDirection, ANonFiniteDirectionIsAnError) {
  const Device dev;
  const SceneGeometry g(dev, load(kObjects));
  const glm::dvec3 bad(std::numeric_limits<double>::quiet_NaN(), 1.0, 0.0);
  const std::vector<glm::dvec3> orgs = {{0.0, 1.0, 0.0}, {1.0, 1.0, 1.0}};
  std::vector<char> out(orgs.size());
  EXPECT_THROW(g.occluded(bad, orgs, out), GeometryError);
  EXPECT_THROW(g.occluded_lean(bad, orgs, out), GeometryError);
}

} // namespace
} // namespace relray::geometry
