// Real Embree scenes built from scene descriptions: hit distances, normals and object
// ids against closed-form ray-primitive intersections, and occlusion.
#include "relray/geometry/embree_scene.h"
#include "support/object_scene.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace relray::geometry {
namespace {

scene::Scene load(const std::string& objects) {
  return relray_test::object_scene(objects, "geometry_test.json");
}

Ray ray(glm::dvec3 o, glm::dvec3 d) {
  return Ray{o, glm::normalize(d), 0.0, std::numeric_limits<double>::infinity()};
}

TEST(EmbreeScene, SphereHitDistanceAndNormal) {
  const Device dev;
  const auto sc = load(R"([{ "type": "sphere", "center": [1, 2, 10], "radius": 2, "material": "m" }])");
  const SceneGeometry g(dev, sc);
  const Hit h = g.intersect(ray({1, 2, 0}, {0, 0, 1}));
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.t, 8.0, 1e-5);
  EXPECT_EQ(h.object, 0);
  EXPECT_NEAR(h.normal.z, -1.0, 1e-6);
  // An oblique ray: |o + t d - c| = r solved in closed form.
  const glm::dvec3 o(0, 0, 0), d = glm::normalize(glm::dvec3(0.1, 0.2, 1.0)), c(1, 2, 10);
  const double b = glm::dot(d, o - c), cc = glm::dot(o - c, o - c) - 4.0;
  const double t = -b - std::sqrt(b * b - cc);
  const Hit h2 = g.intersect(ray(o, d));
  ASSERT_TRUE(h2.hit);
  EXPECT_NEAR(h2.t, t, 1e-4);
  EXPECT_NEAR(glm::length(h2.position - c), 2.0, 1e-4);
  EXPECT_FALSE(g.intersect(ray({1, 2, 0}, {0, 1, 0})).hit);
}

TEST(EmbreeScene, PlaneIsInfiniteAndTwoSided) {
  const Device dev;
  const auto sc = load(R"([{ "type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "m" }])");
  const SceneGeometry g(dev, sc);
  // Grazing ray that meets the plane 10 km away: t = 1 / sin(angle).
  const double a = 1e-4;
  const Hit far = g.intersect(ray({0, 0, 0}, {0, -std::sin(a), std::cos(a)}));
  ASSERT_TRUE(far.hit);
  EXPECT_NEAR(far.t, 1.0 / std::sin(a), 1e-3 / std::sin(a));
  // From below, the normal faces the viewer.
  const Hit below = g.intersect(ray({0, -3, 0}, {0, 1, 0}));
  ASSERT_TRUE(below.hit);
  EXPECT_NEAR(below.t, 2.0, 1e-6);
  EXPECT_NEAR(below.normal.y, -1.0, 1e-6);
  EXPECT_FALSE(g.intersect(ray({0, 0, 0}, {0, 1, 0})).hit);
}

TEST(EmbreeScene, BoxFacesAndMeshIds) {
  const Device dev;
  const auto sc = load(R"([
    { "type": "box", "min": [-1, -1, 4], "max": [1, 1, 6], "material": "m" },
    { "type": "mesh", "vertices": [[-5, -5, 20], [5, -5, 20], [0, 5, 20]], "triangles": [[0, 1, 2]], "material": "m" }])");
  const SceneGeometry g(dev, sc);
  EXPECT_EQ(g.stats().triangles, 13);
  const Hit front = g.intersect(ray({0.3, 0.2, 0}, {0, 0, 1}));
  ASSERT_TRUE(front.hit);
  EXPECT_EQ(front.object, 0);
  EXPECT_NEAR(front.t, 4.0, 1e-5);
  EXPECT_NEAR(front.normal.z, -1.0, 1e-6);
  const Hit side = g.intersect(ray({-10, 0, 5}, {1, 0, 0}));
  ASSERT_TRUE(side.hit);
  EXPECT_NEAR(side.t, 9.0, 1e-5);
  EXPECT_NEAR(side.normal.x, -1.0, 1e-6);
  const Hit tri = g.intersect(ray({3, -2, 0}, {0, 0, 1}));
  ASSERT_TRUE(tri.hit);
  EXPECT_EQ(tri.object, 1);
  EXPECT_NEAR(tri.t, 20.0, 1e-4);
}

TEST(EmbreeScene, OcclusionRespectsTfar) {
  const Device dev;
  const auto sc = load(R"([{ "type": "sphere", "center": [0, 0, 5], "radius": 1, "material": "m" }])");
  const SceneGeometry g(dev, sc);
  EXPECT_TRUE(g.occluded(ray({0, 0, 0}, {0, 0, 1})));
  EXPECT_FALSE(g.occluded(ray({0, 0, 0}, {0, 0, -1})));
  Ray shortray = ray({0, 0, 0}, {0, 0, 1});
  shortray.tfar = 3.0;
  EXPECT_FALSE(g.occluded(shortray));
}

TEST(EmbreeScene, EmptySceneMissesEverything) {
  const Device dev;
  const auto sc = load("[]");
  const SceneGeometry g(dev, sc);
  EXPECT_TRUE(g.empty());
  EXPECT_FALSE(g.intersect(ray({0, 0, 0}, {0, 0, 1})).hit);
  EXPECT_FALSE(g.occluded(ray({0, 0, 0}, {0, 0, 1})));
}

TEST(EmbreeDevice, BadConfigIsAnException) {
  // Embree refuses a device for a malformed configuration value (it ignores unknown
  // keys); the wrapper must turn that into an exception, not crash later.
  EXPECT_THROW(Device("hugepages=maybe"), GeometryError);
}

} // namespace
} // namespace relray::geometry
