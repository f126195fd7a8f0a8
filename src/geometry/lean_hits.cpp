// SceneGeometry::intersect_lean: the primary rays of a batch from one origin, as
// intersect_from (packets.cpp) traces them, with each hit written into arrays rather
// than a geometry::Hit: on a scene without glTF instances a hit is its distance, point,
// normal and object, and the batch shading reads nothing else. The lanes are prepared and
// read back with intersect_from's and end_intersect's operations in their order (the same
// bits); what those do only for instances (culled faces, shading normals, surfaces) cannot
// arise here.
#include "packet_lanes.h"
#include "relray/geometry/embree_scene.h"

#include "relray/geometry/fp_mode.h"

#include <algorithm>
#include <cmath>
#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <limits>

namespace relray::geometry {

using packet::all_of3;
using packet::embree_intersect;
using packet::embree_occluded;
using packet::kNear;
using packet::kPlanes;

namespace {

constexpr size_t kChunk = 64; // rays per plane pass

// intersect_from's nearest plane for m rays (directions dx, dy, dz), in SIMD lanes: per
// ray the direction rounded to float as nearest_plane() rounds it (not where a component
// is below float's normal range), then per plane (unit normals pn[3 j..], numerators
// num[j]) t = num / dot(normal, d), kept where it is in [0, best] (denominator 0: none):
// best_t[i] that t (infinity for none), best_j[i] the plane (-1 for none). The same
// operations as the per-ray loop, the selects branch-free. Compiled for x86-64's baseline
// and AVX2, chosen at load time (no FMA in either: the same bits).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void nearest_planes(size_t m, size_t np, const double* pn, const double* num, const double* __restrict dx,
                    const double* __restrict dy, const double* __restrict dz, double* __restrict best_t,
                    double* __restrict best_j) {
  constexpr double fmin = double(std::numeric_limits<float>::min());
  double rx[kChunk], ry[kChunk], rz[kChunk], small[kChunk];
  // (Three loops, each in SIMD lanes: a select of the float rounding, or a store
  // conditional on a lane, keeps GCC from vectorising one.)
  for (size_t i = 0; i < m; ++i) {
    rx[i] = double(float(dx[i]));
    ry[i] = double(float(dy[i]));
    rz[i] = double(float(dz[i]));
    best_t[i] = std::numeric_limits<double>::infinity();
    best_j[i] = -1.0;
  }
  // small[i] > 0: some |component| in (0, fmin) (NaN is not below fmin, as in nearest_plane()).
  for (size_t i = 0; i < m; ++i) {
    const double ax = std::abs(dx[i]), ay = std::abs(dy[i]), az = std::abs(dz[i]);
    const double sx = ax < fmin ? ax : 0.0, sy = ay < fmin ? ay : 0.0, sz = az < fmin ? az : 0.0;
    small[i] = (sx + sy) + sz;
  }
  for (size_t i = 0; i < m; ++i)
    if (small[i] > 0.0) [[unlikely]] { // such a direction stays in double
      rx[i] = dx[i];
      ry[i] = dy[i];
      rz[i] = dz[i];
    }
  for (size_t j = 0; j < np; ++j) {
    const double nx = pn[3 * j], ny = pn[3 * j + 1], nz = pn[3 * j + 2], nj = num[j], jj = double(j);
    for (size_t i = 0; i < m; ++i) {
      const double denom = (nx * rx[i] + ny * ry[i]) + nz * rz[i];
      const double t = nj / denom;
      const bool ok = (denom != 0.0) & (t >= 0.0) & (t <= best_t[i]);
      best_t[i] = ok ? t : best_t[i];
      best_j[i] = ok ? jj : best_j[i];
    }
  }
}

// occluded_along's plane test for m shadow-ray origins (ox, oy, oz) along one direction
// (planes' points pp[3 j..], unit normals pn[3 j..], denominators denom[j]), in SIMD lanes:
// per origin its rounding to float (not beyond |o| = 1e30, as nearest_plane() rounds it),
// then hit[i] = 1 where some plane has t = dot(point - o, normal) / denom in [0, inf]
// (denominator 0: none), else 0. The same operations as the per-ray loop.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void shadow_planes(size_t m, size_t np, const double* pp, const double* pn, const double* denom,
                   const double* __restrict ox, const double* __restrict oy, const double* __restrict oz,
                   double* __restrict hit) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  double rx[kChunk], ry[kChunk], rz[kChunk], mag[kChunk];
  for (size_t i = 0; i < m; ++i) {
    rx[i] = double(float(ox[i]));
    ry[i] = double(float(oy[i]));
    rz[i] = double(float(oz[i]));
    mag[i] = (ox[i] * ox[i] + oy[i] * oy[i]) + oz[i] * oz[i]; // glm::dot(o, o)
    hit[i] = 0.0;
  }
  for (size_t i = 0; i < m; ++i)
    if (!(mag[i] < 1e60)) [[unlikely]] { // such an origin stays in double
      rx[i] = ox[i];
      ry[i] = oy[i];
      rz[i] = oz[i];
    }
  for (size_t j = 0; j < np; ++j) {
    const double px = pp[3 * j], py = pp[3 * j + 1], pz = pp[3 * j + 2];
    const double nx = pn[3 * j], ny = pn[3 * j + 1], nz = pn[3 * j + 2], dj = denom[j];
    for (size_t i = 0; i < m; ++i) {
      const double t = (((px - rx[i]) * nx + (py - ry[i]) * ny) + (pz - rz[i]) * nz) / dj;
      const bool h = (dj != 0.0) & (t >= 0.0) & (t <= inf);
      hit[i] = h ? 1.0 : hit[i];
    }
  }
}

} // namespace

bool SceneGeometry::lean_from(const glm::dvec3& origin) const {
  return instance_of_geom_.empty() && packet_width_ > 1 && planes_.size() <= kPlanes &&
         std::abs(origin.x) <= kNear && std::abs(origin.y) <= kNear && std::abs(origin.z) <= kNear;
}

void SceneGeometry::intersect_lean(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                                   const HitArrays& out) const {
  // (lean_from excludes single rays; were it called on them, packets of 4 still trace)
  packet::with_packet_width(packet_width_,
                            [&](auto n) { intersect_lean_n<n == 1 ? 4 : int(n)>(origin, directions, out); });
}

void SceneGeometry::occluded_lean(const glm::dvec3& direction, std::span<const glm::dvec3> origins,
                                  std::span<char> blocked) const {
  packet::with_packet_width(
      packet_width_, [&](auto n) { occluded_lean_n<n == 1 ? 4 : int(n)>(direction, origins, blocked); });
}

template <int N>
void SceneGeometry::occluded_lean_n(const glm::dvec3& direction, std::span<const glm::dvec3> origins,
                                    std::span<char> blocked) const {
  // (A direction that is not finite, or an origin traceable() would move: occluded_along,
  // which throws or moves it.)
  bool general = planes_.size() > kPlanes ||
                 !(std::isfinite(direction.x) && std::isfinite(direction.y) && std::isfinite(direction.z));
  for (const glm::dvec3& o : origins)
    general |= !all_of3(std::abs(o.x) <= kNear, std::abs(o.y) <= kNear, std::abs(o.z) <= kNear);
  if (general) return occluded(direction, origins, blocked);
  const size_t np = planes_.size();
  double denom[kPlanes], pp[3 * kPlanes], pn[3 * kPlanes];
  plane_denominators(direction, denom);
  for (size_t j = 0; j < np; ++j) {
    for (int a = 0; a < 3; ++a) {
      pp[3 * j + size_t(a)] = planes_[j].point[a];
      pn[3 * j + size_t(a)] = planes_[j].normal[a];
    }
  }
  const float fdx = float(direction.x), fdy = float(direction.y), fdz = float(direction.z); // to_embree's
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  constexpr size_t kPackets = kChunk / size_t(N);
  alignas(64) RTCRayNt<N> r[kPackets];
  alignas(64) int valid[kPackets][N];
  for (size_t q = 0; q < kPackets; ++q)
    packet::set_fixed_lanes<N>(r[q]);
  alignas(64) double ox[kChunk], oy[kChunk], oz[kChunk], hit[kChunk];
  for (size_t chunk = 0; chunk < origins.size(); chunk += kChunk) {
    const size_t cm = std::min(kChunk, origins.size() - chunk);
    for (size_t i = 0; i < cm; ++i) {
      ox[i] = origins[chunk + i].x;
      oy[i] = origins[chunk + i].y;
      oz[i] = origins[chunk + i].z;
      hit[i] = 0.0;
    }
    if (np > 0) shadow_planes(cm, np, pp, pn, denom, ox, oy, oz, hit);
    if (bvh_empty_) {
      for (size_t i = 0; i < cm; ++i)
        blocked[chunk + i] = hit[i] != 0.0 ? 1 : 0;
      continue;
    }
    const size_t packets = (cm + size_t(N) - 1) / size_t(N);
    bool any[kPackets];
    for (size_t q = 0; q < packets; ++q) {
      any[q] = false;
      for (int k = 0; k < N; ++k) {
        const size_t i = q * size_t(N) + size_t(k);
        RTCRayNt<N>& rq = r[q];
        if (i >= cm ||
            hit[i] != 0.0) { // (an idle lane: a harmless ray; its mask 0 passes through everything)
          valid[q][k] = 0;
          rq.org_x[k] = rq.org_y[k] = rq.org_z[k] = 0.0f;
          rq.dir_x[k] = rq.dir_y[k] = 0.0f;
          rq.dir_z[k] = 1.0f;
          rq.tfar[k] = 0.0f;
          rq.mask[k] = 0;
          continue;
        }
        rq.org_x[k] = float(ox[i]);
        rq.org_y[k] = float(oy[i]);
        rq.org_z[k] = float(oz[i]);
        rq.dir_x[k] = fdx;
        rq.dir_y[k] = fdy;
        rq.dir_z[k] = fdz;
        rq.tfar[k] = std::numeric_limits<float>::infinity();
        rq.mask[k] = 0xFFFFFFFFu;
        valid[q][k] = -1;
        any[q] = true;
      }
    }
    {
      const ScopedTraceFpMode fp;
      for (size_t q = 0; q < packets; ++q)
        if (any[q]) embree_occluded<N>(valid[q], static_cast<RTCScene>(scene_), &ctx, &r[q]);
    }
    for (size_t i = 0; i < cm; ++i) {
      const size_t q = i / size_t(N);
      const int k = int(i % size_t(N));
      blocked[chunk + i] = hit[i] != 0.0 ? 1 : (r[q].tfar[k] < 0.0f ? 1 : 0);
    }
  }
}

template <int N>
void SceneGeometry::intersect_lean_n(const glm::dvec3& origin, std::span<const glm::dvec3> dirs,
                                     const HitArrays& out) const {
  double num[kPlanes];
  plane_numerators(origin, num);
  const float ox = float(origin.x), oy = float(origin.y), oz = float(origin.z); // to_embree's
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  // A chunk's packets, traced one after another within one FTZ/DAZ scope (MXCSR writes
  // stall the pipeline: one pair per chunk, not per packet), read back after it.
  constexpr size_t kPackets = kChunk / size_t(N);
  alignas(64) RTCRayHitNt<N> rh[kPackets];
  alignas(64) int valid[kPackets][N];
  for (size_t q = 0; q < kPackets; ++q)
    packet::set_shared_origin_lanes<N>(rh[q].ray, ox, oy, oz);
  const auto put = [&](size_t i, double t, const glm::dvec3& p, const glm::dvec3& n, int object) {
    out.t[i] = t;
    out.px[i] = p.x;
    out.py[i] = p.y;
    out.pz[i] = p.z;
    out.nx[i] = n.x;
    out.ny[i] = n.y;
    out.nz[i] = n.z;
    out.object[i] = object;
  };
  const size_t np = planes_.size();
  double pn[3 * kPlanes];
  for (size_t j = 0; j < np; ++j)
    for (int a = 0; a < 3; ++a)
      pn[3 * j + size_t(a)] = planes_[j].normal[a];
  // Per chunk of rays: the planes' pass over all of them, then the packets.
  alignas(64) double dx[kChunk], dy[kChunk], dz[kChunk], best_t[kChunk], best_j[kChunk];
  float tfar[kChunk];
  for (size_t chunk = 0; chunk < dirs.size(); chunk += kChunk) {
    const size_t cm = std::min(kChunk, dirs.size() - chunk);
    for (size_t i = 0; i < cm; ++i) {
      const glm::dvec3& dir = dirs[chunk + i];
      dx[i] = dir.x;
      dy[i] = dir.y;
      dz[i] = dir.z;
    }
    if (np > 0) nearest_planes(cm, np, pn, num, dx, dy, dz, best_t, best_j);
    for (size_t i = 0; i < cm; ++i) {
      const size_t r = chunk + i;
      const glm::dvec3& dir = dirs[r];
      out.object[r] = -1;
      tfar[i] = std::numeric_limits<float>::infinity();
      if (np == 0 || best_j[i] < 0.0) continue;
      // plane_hit's record
      const Plane& pl = planes_[size_t(best_j[i])];
      const double bt = best_t[i];
      const double tf = bt < double(std::numeric_limits<float>::max()) ? double(float(bt)) : bt;
      const glm::dvec3 n = glm::dot(pl.normal, dir) > 0.0 ? -pl.normal : pl.normal;
      put(r, tf, origin + tf * dir, n, pl.object);
      tfar[i] = tf >= double(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity()
                                                                : float(tf);
    }
    if (bvh_empty_) continue;
    for (size_t i = 0; i < cm; ++i) {
      constexpr double dmax = std::numeric_limits<double>::max();
      if (!all_of3(std::abs(dx[i]) <= dmax, std::abs(dy[i]) <= dmax,
                   std::abs(dz[i]) <= dmax))           // NaN fails too
        (void)intersect(Ray{origin, dirs[chunk + i]}); // throws, with check_ray's message
    }
    // Every ray of the chunk is traced (intersect_from makes every lane of a non-empty BVH
    // valid); the last packet's idle lanes carry a harmless ray.
    const size_t packets = (cm + size_t(N) - 1) / size_t(N);
    for (size_t q = 0; q < packets; ++q)
      for (int k = 0; k < N; ++k) {
        const size_t i = q * size_t(N) + size_t(k);
        RTCRayHitNt<N>& r = rh[q];
        r.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        r.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        if (i >= cm) [[unlikely]] {
          valid[q][k] = 0;
          r.ray.dir_x[k] = 0.0f;
          r.ray.dir_y[k] = 0.0f;
          r.ray.dir_z[k] = 1.0f;
          r.ray.tfar[k] = 0.0f;
          continue;
        }
        r.ray.dir_x[k] = float(dx[i]);
        r.ray.dir_y[k] = float(dy[i]);
        r.ray.dir_z[k] = float(dz[i]);
        r.ray.tfar[k] = tfar[i];
        valid[q][k] = -1;
      }
    {
      const ScopedTraceFpMode fp;
      for (size_t q = 0; q < packets; ++q)
        embree_intersect<N>(valid[q], static_cast<RTCScene>(scene_), &ctx, &rh[q]);
    }
    // end_intersect's record of an Embree hit (no instance: shift 0, the top geometry the
    // hit's own, never culled).
    for (size_t i = 0; i < cm; ++i) {
      const RTCRayHitNt<N>& r = rh[i / size_t(N)];
      const int k = int(i % size_t(N));
      const unsigned g = r.hit.geomID[k];
      if (g == RTC_INVALID_GEOMETRY_ID) continue;
      const glm::dvec3& dir = dirs[chunk + i];
      const double t = double(r.ray.tfar[k]) + 0.0;
      const glm::dvec3 p = origin + t * dir;
      glm::dvec3 n =
          is_sphere_[g] ? p - sphere_center_[g] : glm::dvec3(r.hit.Ng_x[k], r.hit.Ng_y[k], r.hit.Ng_z[k]);
      const double len = glm::length(n);
      n = len > 0.0 ? n / len : -dir;
      if (glm::dot(n, dir) > 0.0) n = -n;
      put(chunk + i, t, p, n, object_of_geom_[g]);
    }
  }
}

} // namespace relray::geometry
