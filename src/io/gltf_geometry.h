// Internal to src/io (gltf_export.cpp): relray's analytic objects as triangle meshes for
// the glTF exporter (docs/export.md): spheres by a chord tolerance, boxes with flat faces,
// planes as large squares, checker planes as grids of squares of two materials.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace relray::io::detail {

// One primitive: positions (x, y, z), normals (empty: flat, the glTF loader then shades
// with the geometric normal) and triangles, counter-clockwise seen from the outside.
struct TriMesh {
  std::vector<float> positions, normals;
  std::vector<std::uint32_t> indices;
  std::size_t vertex_count() const { return positions.size() / 3; }
};

// The UV sphere whose triangles deviate from the sphere by at most tolerance x radius:
// `segments` around (even), segments / 2 bands from pole to pole, smooth normals.
int sphere_segments(double tolerance);
TriMesh sphere_mesh(const glm::dvec3& centre, double radius, int segments);

// The axis-aligned box: 24 vertices (4 per face) with flat normals, 12 triangles.
TriMesh box_mesh(const glm::dvec3& lo, const glm::dvec3& hi);

// A plane as squares: the cell basis (u, v) of render's checker (the world axes other than
// the normal's dominant one, Gram-Schmidt in the plane), cells measured from `point`.
struct PlaneGrid {
  glm::dvec3 point, normal, u, v;
};
PlaneGrid plane_grid(const glm::dvec3& point, const glm::dvec3& normal);

// Two primitives (materials `first`: cells of even parity, `second`: odd) covering the
// square of half-size >= `half_size` centred near `centre` (a point on the plane): exact
// cells of `size` within `exact_cells` cells of the centre, then rings of doubling cell
// size. Both index the vertices of `first` (second.positions stays empty: one vertex
// accessor for both). Without a checker, `size` <= 0: one square (first), second empty.
struct PlaneMeshes {
  TriMesh first, second;
  double half_size = 0.0; // of the square actually covered
  int rings = 0;
};
PlaneMeshes plane_meshes(const PlaneGrid& g, const glm::dvec3& centre, double half_size, double size,
                         int exact_cells);

} // namespace relray::io::detail
