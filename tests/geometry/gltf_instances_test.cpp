// glTF meshes in Embree: one Embree geometry per mesh, instanced per node; hits carry the
// object, the primitive, the triangle and its barycentric coordinates, checked against the
// closed-form ray-triangle intersection of the placed triangle.
#include "relray/geometry/embree_scene.h"
#include "relray/scene/scene_loader.h"
#include "support/gltf_builder.h"

#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace relray::geometry {
namespace {

scene::Scene load_with(const relray::test::GltfBuilder& g, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(RELRAY_TEST_TMP) / "geometry";
  std::filesystem::create_directories(dir);
  relray::test::write_bytes(dir / name, g.json().dump());
  nlohmann::json s = {{"format", "relray-scene/1"},
                      {"camera", {{"resolution", {4, 4}}}},
                      {"materials", {{"m", {{"type", "lambert"}, {"reflectance", 0.5}}}}},
                      {"objects",
                       {{{"type", "sphere"}, {"center", {0, 0, -50}}, {"radius", 1}, {"material", "m"}},
                        {{"type", "gltf"}, {"file", name}}}}};
  return scene::load_scene_string(s.dump(), "gltf_geometry_test.json", dir);
}

Ray ray(glm::dvec3 o, glm::dvec3 d) { return Ray{o, glm::normalize(d), 0.0, INFINITY}; }

// Counter-clockwise seen from +z, so its front faces +z; double-sided unless `single`.
relray::test::GltfBuilder triangle(bool single = false) {
  relray::test::GltfBuilder g;
  g.positions = {0, 0, 0, 2, 0, 0, 0, 2, 0};
  g.uvs = {0, 0, 1, 0, 0, 1};
  g.indices = {0, 1, 2};
  if (!single) g.material = {{"doubleSided", true}};
  return g;
}

TEST(GltfGeometry, InstancesShareOneMeshAndHitsCarryTriangleAndBarycentrics) {
  relray::test::GltfBuilder g = triangle();
  // Three nodes place the mesh at z = 5, 10 and 15, the last one also scaled by 3 in x.
  g.nodes = {{{"mesh", 0}, {"translation", {0, 0, 5}}},
             {{"mesh", 0}, {"translation", {10, 0, 10}}},
             {{"mesh", 0}, {"translation", {20, 0, 15}}, {"scale", {3, 1, 1}}}};
  const scene::Scene sc = load_with(g, "inst.gltf");
  const Device dev;
  const SceneGeometry geo(dev, sc);
  EXPECT_EQ(geo.stats().instances, 3);
  EXPECT_EQ(geo.stats().stored_triangles, 1);
  EXPECT_EQ(geo.stats().instanced_triangles, 3);
  // The ray through (0.5, 0.25) at z = 5 from z = 0: t = 5, barycentrics u = x/2, v = y/2.
  const Hit h = geo.intersect(ray({0.5, 0.25, 0}, {0, 0, 1}));
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.object, 1);
  EXPECT_NEAR(h.t, 5.0, 1e-6);
  ASSERT_NE(h.surface, nullptr);
  EXPECT_EQ(h.surface, &sc.meshes[0]->primitives[0]);
  EXPECT_EQ(h.primitive, 0u);
  EXPECT_NEAR(h.u, 0.25, 1e-6);
  EXPECT_NEAR(h.v, 0.125, 1e-6);
  EXPECT_NEAR(h.normal.z, -1.0, 1e-9);
  // The scaled instance: x in [20, 26]; a ray at x = 23 hits it at u = (23 - 20) / 6.
  const Hit s = geo.intersect(ray({23, 0.5, 0}, {0, 0, 1}));
  ASSERT_TRUE(s.hit);
  EXPECT_NEAR(s.t, 15.0, 1e-5);
  EXPECT_NEAR(s.u, 0.5, 1e-6);
  EXPECT_NEAR(s.v, 0.25, 1e-6);
  // Beside every instance: the sphere behind, not a triangle.
  const Hit m = geo.intersect(ray({0, 0, 0}, {0, 0, -1}));
  ASSERT_TRUE(m.hit);
  EXPECT_EQ(m.object, 0);
  EXPECT_EQ(m.surface, nullptr);
  EXPECT_TRUE(geo.occluded(ray({10.5, 0.5, 0}, {0, 0, 1})));
  EXPECT_FALSE(geo.occluded(ray({12.5, 0.5, 0}, {0, 0, 1})));
}

TEST(GltfGeometry, ObliqueRayMatchesTheClosedFormOnARotatedMirroredInstance) {
  relray::test::GltfBuilder g = triangle();
  // A node with a negative determinant (mirrored in x) and a rotation about y.
  const double a = 0.4;
  g.nodes = {{{"mesh", 0},
              {"translation", {1, -0.5, 8}},
              {"rotation", {0, std::sin(a / 2), 0, std::cos(a / 2)}},
              {"scale", {-1.5, 1, 1}}}};
  const scene::Scene sc = load_with(g, "mirror.gltf");
  ASSERT_LT(glm::determinant(glm::dmat3(sc.objects[1].instances[0].transform)), 0.0);
  const Device dev;
  const SceneGeometry geo(dev, sc);
  // Closed form (Moller-Trumbore) on the placed vertices, in double.
  const glm::dmat4& M = sc.objects[1].instances[0].transform;
  auto place = [&](double x, double y) { return glm::dvec3(M * glm::dvec4(x, y, 0, 1)); };
  const glm::dvec3 p0 = place(0, 0), p1 = place(2, 0), p2 = place(0, 2);
  const glm::dvec3 target = (p0 + p1 + p2) / 3.0 + 0.1 * (p1 - p0);
  const glm::dvec3 o(0.3, 0.2, 0.0), d = glm::normalize(target - o);
  const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
  const double det = glm::dot(e1, pv), inv = 1.0 / det;
  const glm::dvec3 tv = o - p0, qv = glm::cross(tv, e1);
  const double u = glm::dot(tv, pv) * inv, v = glm::dot(d, qv) * inv, t = glm::dot(e2, qv) * inv;
  const Hit h = geo.intersect(Ray{o, d, 0.0, INFINITY});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.t, t, 1e-5 * t);
  EXPECT_NEAR(h.u, u, 1e-5);
  EXPECT_NEAR(h.v, v, 1e-5);
  // The world normal of the placed triangle, facing the ray.
  glm::dvec3 n = glm::normalize(glm::cross(e1, e2));
  if (glm::dot(n, d) > 0) n = -n;
  EXPECT_NEAR(glm::dot(h.normal, n), 1.0, 1e-6);
  EXPECT_NEAR(glm::dot(h.shading_normal, n), 1.0, 1e-6); // no NORMAL: geometric
}

TEST(GltfGeometry, SingleSidedFacesAreSeenFromTheirFrontOnlyMirroredOrNot) {
  // glTF 2.0 section 3.9.5 (doubleSided false: back faces culled) and 3.7.4 (a negative
  // determinant reverses the winding). The triangle's front faces +z in its own
  // coordinates; a node mirroring x keeps that side its front (the placed triangle is
  // clockwise from +z, and reversed winding makes that the front).
  for (const bool mirrored : {false, true}) {
    SCOPED_TRACE(mirrored);
    relray::test::GltfBuilder g = triangle(true);
    g.nodes = {
        {{"mesh", 0}, {"translation", {mirrored ? 1 : 0, 0, 5}}, {"scale", {mirrored ? -1 : 1, 1, 1}}}};
    const scene::Scene sc = load_with(g, mirrored ? "single_mirrored.gltf" : "single.gltf");
    const Device dev;
    const SceneGeometry geo(dev, sc);
    const double x = 0.5; // inside the placed triangle either way (x in [0, 2], or [-1, 1] mirrored)
    // From +z, looking at its front: seen.
    const Hit front = geo.intersect(ray({x, 0.25, 10}, {0, 0, -1}));
    ASSERT_TRUE(front.hit);
    EXPECT_NEAR(front.t, 5.0, 1e-6);
    // From -z, at its back: camera rays pass it, and reach the sphere of load_with behind
    // the origin only if aimed there; this one meets nothing.
    EXPECT_FALSE(geo.intersect(ray({x, 0.25, 0}, {0, 0, 1})).hit);
    // The same rays as packets of the primary-ray path give the same answers.
    std::vector<glm::dvec3> dirs = {glm::dvec3(0, 0, 1)};
    std::vector<Hit> hits(1);
    geo.intersect(glm::dvec3(x, 0.25, 0), dirs, hits);
    EXPECT_FALSE(hits[0].hit);
    // Shadow rays: toward a light at +z (the light sees the front), a point behind is
    // shadowed; toward a light at -z (the light sees the back), a point in front is not.
    EXPECT_TRUE(geo.occluded(ray({x, 0.25, 0}, {0, 0, 1})));
    // (Up to z = 2: beyond lies load_with's sphere at z = -50.)
    EXPECT_FALSE(geo.occluded(Ray{{x, 0.25, 10}, {0, 0, -1}, 0.0, 8.0}));
  }
}

} // namespace
} // namespace relray::geometry
