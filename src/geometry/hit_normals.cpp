// SceneGeometry::end_intersect and its packet form: Embree's answer made a Hit. Split in
// a scalar gather per lane and one pass over all lanes for the normalisations, whose
// square roots and divisions (the expensive part) then run in SIMD lanes.
#include "relray/geometry/embree_scene.h"

#include <cmath>
#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <limits>

namespace relray::geometry {

namespace {

// In place, per lane i < m: n = normalize(n) (or -d when |n| is 0), turned against d;
// p = p / |p| on n's side where |p| is positive and finite (ok), flip: it was turned. The
// operations of the scalar code they replace in their order (glm::length is
// sqrt((x*x + y*y) + z*z), glm::dot likewise; -a / b is -(a / b) exactly), selects for its
// branches. Compiled for x86-64's baseline (SSE2, two double lanes) and AVX2 (four), chosen
// at load time: the same bits either way, as square roots and divisions are correctly
// rounded and no product is fused (neither clone enables FMA; -ffp-contract=off).
// (This file is compiled with -fno-trapping-math, CMakeLists.txt: GCC then lets the loop
// compare and divide in every lane and select, where it would otherwise keep the branches
// for the floating-point exceptions they might raise, which relray never reads; every
// result keeps its IEEE value.)
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void normalise_lanes(int m, double* __restrict nx, double* __restrict ny, double* __restrict nz,
                     const double* __restrict dx, const double* __restrict dy, const double* __restrict dz,
                     double* __restrict px, double* __restrict py, double* __restrict pz, char* __restrict ok,
                     char* __restrict flip) {
  constexpr double dmax = std::numeric_limits<double>::max();
  for (int i = 0; i < m; ++i) {
    const double x = nx[i], y = ny[i], z = nz[i];
    const double len = std::sqrt((x * x + y * y) + z * z);
    const bool pos = len > 0.0;
    // (Every lane divides, used or not: selects, not branches, which the loop needs to
    // run in SIMD lanes.)
    const double qx = x / len, qy = y / len, qz = z / len;
    double ux = pos ? qx : -dx[i], uy = pos ? qy : -dy[i], uz = pos ? qz : -dz[i];
    const bool back = (ux * dx[i] + uy * dy[i]) + uz * dz[i] > 0.0; // face the viewer
    ux = back ? -ux : ux;
    uy = back ? -uy : uy;
    uz = back ? -uz : uz;
    nx[i] = ux;
    ny[i] = uy;
    nz[i] = uz;
    const double a = px[i], b = py[i], c = pz[i];
    const double sl = std::sqrt((a * a + b * b) + c * c);
    const bool good = (sl > 0.0) & (sl <= dmax); // (sl >= 0 or NaN: positive and finite)
    const bool f = (a * ux + b * uy) + c * uz < 0.0;
    const double sa = a / sl, sb = b / sl, sc = c / sl;
    px[i] = f ? -sa : sa;
    py[i] = f ? -sb : sb;
    pz[i] = f ? -sc : sc;
    ok[i] = good ? 1 : 0;
    flip[i] = f ? 1 : 0;
  }
}

} // namespace

bool SceneGeometry::end_intersect(const glm::dvec3& origin, const glm::dvec3& direction, double shift,
                                  const EmbreeHit& e, Hit& h) const {
  HitLanes lanes;
  if (!gather_hit(origin, direction, shift, e, h, lanes)) return false;
  finish_hits(lanes);
  return lanes.culled[0];
}

bool SceneGeometry::gather_hit(const glm::dvec3& origin, const glm::dvec3& direction, double shift,
                               const EmbreeHit& e, Hit& h, HitLanes& lanes) const {
  if (e.geom_id == RTC_INVALID_GEOMETRY_ID) return false;
  const int j = lanes.count++;
  h.hit = true;
  h.t = double(e.tfar) + shift;
  h.position = origin + h.t * direction;
  const unsigned top = e.inst_id != RTC_INVALID_GEOMETRY_ID ? e.inst_id : e.geom_id;
  h.object = object_of_geom_[top];
  // Spheres: the exact normal in double from the centre; others: Embree's Ng (in the
  // instanced mesh's own coordinates for glTF: placed by the normal matrix).
  glm::dvec3 n = is_sphere_[top] ? h.position - sphere_center_[top] : glm::dvec3(e.ng[0], e.ng[1], e.ng[2]);
  const Instance* inst =
      top < instance_of_geom_.size() && instance_of_geom_[top].mesh ? &instance_of_geom_[top] : nullptr;
  if (inst) n = inst->normal_matrix * n;
  // A single-sided primitive's back: Embree's Ng faces the side from which the triangle
  // is counter-clockwise, glTF's front (a test triangle seen from behind checks the sign:
  // tests/e2e/gltf_shading_test.cpp); the normal matrix (inverse transpose) keeps the
  // front of a mirrored instance, whose winding glTF reverses.
  lanes.culled[j] = inst && !inst->mesh->primitives[e.geom_id].double_sided && glm::dot(n, direction) > 0.0;
  lanes.hit[j] = &h;
  lanes.inst[j] = inst;
  lanes.smooth[j] = false;
  lanes.nx[j] = n.x;
  lanes.ny[j] = n.y;
  lanes.nz[j] = n.z;
  lanes.dx[j] = direction.x;
  lanes.dy[j] = direction.y;
  lanes.dz[j] = direction.z;
  glm::dvec3 placed(0.0); // (none: |placed| is 0, not ok)
  if (inst) {
    const scene::MeshPrimitive& prim = inst->mesh->primitives[e.geom_id];
    h.surface = &prim;
    h.primitive = e.prim_id;
    h.u = e.u;
    h.v = e.v;
    if (!prim.normals.empty()) {
      glm::dvec3 s(0.0);
      double* w = lanes.w[j];
      w[0] = 1.0 - h.u - h.v;
      w[1] = h.u;
      w[2] = h.v;
      std::size_t* vi = lanes.vi[j];
      for (int k = 0; k < 3; ++k) {
        vi[k] = prim.indices[3 * std::size_t(h.primitive) + std::size_t(k)];
        s += w[k] *
             glm::dvec3(prim.normals[3 * vi[k]], prim.normals[3 * vi[k] + 1], prim.normals[3 * vi[k] + 2]);
      }
      placed = inst->normal_matrix * s;
      lanes.smooth[j] = true;
    }
  }
  lanes.px[j] = placed.x;
  lanes.py[j] = placed.y;
  lanes.pz[j] = placed.z;
  return true;
}

void SceneGeometry::finish_hits(HitLanes& lanes) const {
  normalise_lanes(lanes.count, lanes.nx, lanes.ny, lanes.nz, lanes.dx, lanes.dy, lanes.dz, lanes.px, lanes.py,
                  lanes.pz, lanes.ok, lanes.flip);
  for (int j = 0; j < lanes.count; ++j) {
    Hit& h = *lanes.hit[j];
    const glm::dvec3 n(lanes.nx[j], lanes.ny[j], lanes.nz[j]);
    h.normal = n;
    h.shading_normal = n;
    if (!lanes.smooth[j] || !lanes.ok[j]) continue;
    h.shading_normal = glm::dvec3(lanes.px[j], lanes.py[j], lanes.pz[j]);
    // Hanika's smooth point (Hit::smooth_offset), in the mesh's own coordinates: the hit
    // p lifted along each vertex normal n_k by the depth of p below that vertex's tangent
    // plane, max(0, -(p - p_k).n_k), weighted by its barycentric coordinate; the normals on
    // the viewer's side, as the shading normal is. On a flat region (normals equal to the
    // face's) every depth is 0 and the hit stays where it is.
    const scene::MeshPrimitive& prim = *h.surface;
    const double* w = lanes.w[j];
    const std::size_t* vi = lanes.vi[j];
    const bool flip = lanes.flip[j] != 0;
    glm::dvec3 p(0.0), lift(0.0);
    for (int k = 0; k < 3; ++k)
      p += w[k] * glm::dvec3(prim.positions[3 * vi[k]], prim.positions[3 * vi[k] + 1],
                             prim.positions[3 * vi[k] + 2]);
    for (int k = 0; k < 3; ++k) {
      glm::dvec3 nk(prim.normals[3 * vi[k]], prim.normals[3 * vi[k] + 1], prim.normals[3 * vi[k] + 2]);
      if (flip) nk = -nk;
      const glm::dvec3 pk(prim.positions[3 * vi[k]], prim.positions[3 * vi[k] + 1],
                          prim.positions[3 * vi[k] + 2]);
      const double depth = glm::dot(p - pk, nk);
      if (depth < 0.0) lift -= (w[k] * depth) * nk;
    }
    h.smooth_offset = lanes.inst[j]->linear * lift;
  }
}

} // namespace relray::geometry
