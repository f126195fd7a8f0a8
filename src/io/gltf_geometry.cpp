#include "gltf_geometry.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace relray::io::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;

void add_vertex(TriMesh& m, const glm::dvec3& p, const glm::dvec3* n) {
  for (int k = 0; k < 3; ++k)
    m.positions.push_back(float(p[k]));
  if (n)
    for (int k = 0; k < 3; ++k)
      m.normals.push_back(float((*n)[k]));
}

glm::dvec3 position(const TriMesh& m, std::uint32_t i) {
  return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
}

// A triangle wound counter-clockwise as seen from the side `outward` points to.
void add_triangle(TriMesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c, const glm::dvec3& outward) {
  const glm::dvec3 pa = position(m, a), pb = position(m, b), pc = position(m, c);
  if (glm::dot(glm::cross(pb - pa, pc - pa), outward) < 0.0) std::swap(b, c);
  m.indices.insert(m.indices.end(), {a, b, c});
}

} // namespace

int sphere_segments(double tolerance) {
  // A band's quad spans theta = 2 pi / segments both ways (at the equator); its longest
  // edge, the diagonal, spans about sqrt(2) theta, and the sagitta of a chord spanning
  // phi is r (1 - cos(phi / 2)): so 1 - cos(theta / sqrt(2)) <= tolerance.
  const double t = std::clamp(tolerance, 1e-9, 0.5);
  const double theta = std::sqrt(2.0) * std::acos(1.0 - t);
  int n = int(std::ceil(2.0 * kPi / theta));
  n = std::clamp(n + (n & 1), 8, 4096);
  return n;
}

TriMesh sphere_mesh(const glm::dvec3& centre, double radius, int segments) {
  TriMesh m;
  const int bands = segments / 2;
  // Poles on the world y axis; ring r (1 .. bands - 1) at polar angle pi r / bands.
  const glm::dvec3 north(0, 1, 0), south(0, -1, 0);
  add_vertex(m, centre + radius * north, &north);
  for (int r = 1; r < bands; ++r) {
    const double th = kPi * r / bands;
    for (int s = 0; s < segments; ++s) {
      const double ph = 2.0 * kPi * s / segments;
      const glm::dvec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      add_vertex(m, centre + radius * n, &n);
    }
  }
  add_vertex(m, centre + radius * south, &south);
  const auto ring = [&](int r, int s) { return std::uint32_t(1 + (r - 1) * segments + (s % segments)); };
  const std::uint32_t last = std::uint32_t(m.vertex_count() - 1);
  const auto out = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    add_triangle(m, a, b, c, (position(m, a) + position(m, b) + position(m, c)) / 3.0 - centre);
  };
  for (int s = 0; s < segments; ++s) {
    out(0, ring(1, s), ring(1, s + 1));
    for (int r = 1; r + 1 < bands; ++r) {
      out(ring(r, s), ring(r + 1, s), ring(r + 1, s + 1));
      out(ring(r, s), ring(r + 1, s + 1), ring(r, s + 1));
    }
    out(last, ring(bands - 1, s + 1), ring(bands - 1, s));
  }
  return m;
}

TriMesh box_mesh(const glm::dvec3& lo, const glm::dvec3& hi) {
  TriMesh m;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      glm::dvec3 n(0.0);
      n[axis] = side ? 1.0 : -1.0;
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const std::uint32_t base = std::uint32_t(m.vertex_count());
      for (int k = 0; k < 4; ++k) {
        glm::dvec3 p;
        p[axis] = side ? hi[axis] : lo[axis];
        p[a] = (k == 1 || k == 2) ? hi[a] : lo[a];
        p[b] = (k >= 2) ? hi[b] : lo[b];
        add_vertex(m, p, &n);
      }
      add_triangle(m, base, base + 1, base + 2, n);
      add_triangle(m, base, base + 2, base + 3, n);
    }
  return m;
}

PlaneGrid plane_grid(const glm::dvec3& point, const glm::dvec3& normal) {
  // As render/prepared_scene.cpp lays a checker's squares (docs/scene-format.md).
  PlaneGrid g;
  g.point = point;
  g.normal = glm::normalize(normal);
  const glm::dvec3 an = glm::abs(g.normal);
  const int dominant = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
  glm::dvec3 e[2];
  for (int i = 0, k = 0; i < 3; ++i)
    if (i != dominant) e[k++] = glm::dvec3(i == 0, i == 1, i == 2);
  g.u = glm::normalize(e[0] - glm::dot(e[0], g.normal) * g.normal);
  g.v = glm::normalize(e[1] - glm::dot(e[1], g.normal) * g.normal - glm::dot(e[1], g.u) * g.u);
  return g;
}

namespace {

// Cells [i0, i1) x [j0, j1) of size `cell` (cell (i, j) spans [i cell, (i + 1) cell) along u
// from the plane's point, likewise j along v), but those in the hole [hi0, hi1) x [hj0, hj1),
// on one vertex grid per mesh, each cell into the mesh of its parity.
struct Cells {
  double cell;
  long long i0, i1, j0, j1;
  long long hi0 = 0, hi1 = 0, hj0 = 0, hj1 = 0;
};

void add_cells(PlaneMeshes& out, const PlaneGrid& g, const Cells& c) {
  const bool ccw = glm::dot(glm::cross(g.u, g.v), g.normal) > 0.0;
  const long long ni = c.i1 - c.i0, nj = c.j1 - c.j0;
  // The vertices go into `first` only; `second` indexes them too (PlaneMeshes).
  const std::uint32_t base = std::uint32_t(out.first.vertex_count());
  for (long long j = 0; j <= nj; ++j)
    for (long long i = 0; i <= ni; ++i)
      add_vertex(out.first, g.point + double(c.i0 + i) * c.cell * g.u + double(c.j0 + j) * c.cell * g.v,
                 nullptr);
  for (long long j = 0; j < nj; ++j)
    for (long long i = 0; i < ni; ++i) {
      const long long ci = c.i0 + i, cj = c.j0 + j;
      if (ci >= c.hi0 && ci < c.hi1 && cj >= c.hj0 && cj < c.hj1) continue;
      // Floor parities that differ: the checker's material.
      std::vector<std::uint32_t>& idx = ((ci + cj) & 1) != 0 ? out.second.indices : out.first.indices;
      const auto at = [&](long long a, long long b) { return base + std::uint32_t(b * (ni + 1) + a); };
      // Counter-clockwise seen from the normal's side.
      const std::uint32_t v[4] = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
      if (ccw)
        idx.insert(idx.end(), {v[0], v[1], v[2], v[0], v[2], v[3]});
      else
        idx.insert(idx.end(), {v[0], v[2], v[1], v[0], v[3], v[2]});
    }
}

} // namespace

PlaneMeshes plane_meshes(const PlaneGrid& g, const glm::dvec3& centre, double half_size, double size,
                         int exact_cells) {
  PlaneMeshes out;
  const double cu = glm::dot(centre - g.point, g.u), cv = glm::dot(centre - g.point, g.v);
  if (!(size > 0.0)) {
    // One square around the centre.
    const glm::dvec3 c = g.point + cu * g.u + cv * g.v;
    TriMesh& m = out.first;
    for (int k = 0; k < 4; ++k) {
      const double a = (k == 1 || k == 2) ? 1.0 : -1.0, b = k >= 2 ? 1.0 : -1.0;
      add_vertex(m, c + a * half_size * g.u + b * half_size * g.v, nullptr);
    }
    add_triangle(m, 0, 1, 2, g.normal);
    add_triangle(m, 0, 2, 3, g.normal);
    out.half_size = half_size;
    return out;
  }
  const long long e = std::max(2, exact_cells + (exact_cells & 1)); // even: ring r - 1 is half of ring r
  int rings = 0;
  while (double(e) * size * std::ldexp(1.0, rings) < half_size && rings < 30)
    ++rings;
  // The centre snapped to the coarsest cells, so that every ring's cells line up with the
  // plane's own grid (a ring-r cell is 2^r squares, starting at a multiple of 2^r).
  const long long su = std::llround(cu / (size * std::ldexp(1.0, rings)));
  const long long sv = std::llround(cv / (size * std::ldexp(1.0, rings)));
  for (int r = 0; r <= rings; ++r) {
    const long long ou = su << (rings - r), ov = sv << (rings - r); // the centre in ring-r cells
    Cells c{size * std::ldexp(1.0, r), ou - e, ou + e, ov - e, ov + e};
    if (r > 0) // ring r - 1 covers [-e, e)^2 of its cells: [-e/2, e/2)^2 of these
      c.hi0 = ou - e / 2, c.hi1 = ou + e / 2, c.hj0 = ov - e / 2, c.hj1 = ov + e / 2;
    add_cells(out, g, c);
  }
  out.rings = rings;
  out.half_size = double(e) * size * std::ldexp(1.0, rings);
  return out;
}

} // namespace relray::io::detail
