// SceneGeometry::intersect_lean: the primary rays of a batch from one origin, as
// intersect_from (scene_geometry.cpp) traces them, with each hit written into arrays rather
// than a geometry::Hit: on a scene without glTF instances a hit is its distance, point,
// normal and object, and the batch shading reads nothing else. The lanes are prepared and
// read back with intersect_from's and end_intersect's operations in their order (the same
// bits); what those do only for instances (culled faces, shading normals, surfaces) cannot
// arise here.
#include "relray/geometry/embree_scene.h"

#include "relray/geometry/fp_mode.h"

#include <algorithm>
#include <cmath>
#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <limits>

namespace relray::geometry {

namespace {

constexpr double kNear = 1e12; // traceable(): origins within it are traced as they are
constexpr size_t kPlanes = 16; // intersect_from's numerators kept on the stack

// As scene_geometry.cpp's: every test evaluated, no branch taken.
bool any_of3(bool a, bool b, bool c) { return (int(a) | int(b) | int(c)) != 0; }
bool all_of3(bool a, bool b, bool c) { return (int(a) & int(b) & int(c)) != 0; }

template <int N>
void embree_intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RTCRayHitNt<N>* rh) {
  if constexpr (N == 4) rtcIntersect4(valid, s, c, reinterpret_cast<RTCRayHit4*>(rh));
  if constexpr (N == 8) rtcIntersect8(valid, s, c, reinterpret_cast<RTCRayHit8*>(rh));
  if constexpr (N == 16) rtcIntersect16(valid, s, c, reinterpret_cast<RTCRayHit16*>(rh));
}

} // namespace

bool SceneGeometry::lean_from(const glm::dvec3& origin) const {
  return instance_of_geom_.empty() && packet_width_ > 1 && planes_.size() <= kPlanes &&
         std::abs(origin.x) <= kNear && std::abs(origin.y) <= kNear && std::abs(origin.z) <= kNear;
}

void SceneGeometry::intersect_lean(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                                   const HitArrays& out) const {
  switch (packet_width_) {
  case 16:
    return intersect_lean_n<16>(origin, directions, out);
  case 8:
    return intersect_lean_n<8>(origin, directions, out);
  default:
    return intersect_lean_n<4>(origin, directions, out);
  }
}

template <int N>
void SceneGeometry::intersect_lean_n(const glm::dvec3& origin, std::span<const glm::dvec3> dirs,
                                     const HitArrays& out) const {
  // nearest_plane()'s origin, and its numerators dot(point - o, normal).
  const bool in_float = glm::dot(origin, origin) < 1e60;
  const glm::dvec3 o = in_float ? glm::dvec3(glm::vec3(origin)) : origin;
  double num[kPlanes];
  for (size_t j = 0; j < planes_.size(); ++j)
    num[j] = glm::dot(planes_[j].point - o, planes_[j].normal);
  const float ox = float(origin.x), oy = float(origin.y), oz = float(origin.z); // to_embree's
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(64) RTCRayHitNt<N> rh;
  alignas(64) int valid[N];
  for (int k = 0; k < N; ++k) {
    rh.ray.org_x[k] = ox;
    rh.ray.org_y[k] = oy;
    rh.ray.org_z[k] = oz;
    rh.ray.tnear[k] = 0.0f;
    rh.ray.time[k] = 0.0f;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = 0;
    rh.ray.flags[k] = 0;
  }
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
  for (size_t base = 0; base < dirs.size(); base += N) {
    const int m = int(std::min<size_t>(N, dirs.size() - base));
    bool any = false;
    for (int k = 0; k < N; ++k) {
      valid[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      rh.ray.dir_x[k] = 0.0f; // (an idle lane: a harmless ray)
      rh.ray.dir_y[k] = 0.0f;
      rh.ray.dir_z[k] = 1.0f;
      rh.ray.tfar[k] = 0.0f;
      if (k >= m) continue;
      const size_t i = base + size_t(k);
      const glm::dvec3& dir = dirs[i];
      out.object[i] = -1;
      const double ax = std::abs(dir.x), ay = std::abs(dir.y), az = std::abs(dir.z);
      double tfar = std::numeric_limits<double>::infinity();
      if (!planes_.empty()) { // intersect_from's nearest plane, then plane_hit's record
        constexpr double fmin = double(std::numeric_limits<float>::min());
        const bool small = any_of3(ax < fmin, ay < fmin, az < fmin);
        const bool tiny =
            small && ((ax < fmin && ax != 0.0) || (ay < fmin && ay != 0.0) || (az < fmin && az != 0.0));
        const glm::dvec3 d = tiny ? dir : glm::dvec3(glm::vec3(dir));
        double best_t = tfar;
        const Plane* best = nullptr;
        for (size_t j = 0; j < planes_.size(); ++j) {
          const double denom = glm::dot(planes_[j].normal, d);
          if (denom == 0.0) continue;
          const double t = num[j] / denom;
          if (t >= 0.0 && t <= best_t) {
            best_t = t;
            best = &planes_[j];
          }
        }
        if (best) {
          const double tf =
              best_t < double(std::numeric_limits<float>::max()) ? double(float(best_t)) : best_t;
          const glm::dvec3 n = glm::dot(best->normal, dir) > 0.0 ? -best->normal : best->normal;
          put(i, tf, origin + tf * dir, n, best->object);
          tfar = tf;
        }
      }
      if (bvh_empty_) continue;
      constexpr double dmax = std::numeric_limits<double>::max();
      if (!all_of3(ax <= dmax, ay <= dmax, az <= dmax)) // NaN fails the test too
        (void)intersect(Ray{origin, dir});              // throws, with check_ray's message
      rh.ray.dir_x[k] = float(dir.x);
      rh.ray.dir_y[k] = float(dir.y);
      rh.ray.dir_z[k] = float(dir.z);
      rh.ray.tfar[k] = tfar >= double(std::numeric_limits<float>::max())
                           ? std::numeric_limits<float>::infinity()
                           : float(tfar);
      valid[k] = -1;
      any = true;
    }
    if (!any) continue;
    {
      const ScopedTraceFpMode fp;
      embree_intersect<N>(valid, static_cast<RTCScene>(scene_), &ctx, &rh);
    }
    // end_intersect's record of an Embree hit (no instance: shift 0, the top geometry the
    // hit's own, never culled).
    for (int k = 0; k < m; ++k) {
      const unsigned g = rh.hit.geomID[k];
      if (!valid[k] || g == RTC_INVALID_GEOMETRY_ID) continue;
      const size_t i = base + size_t(k);
      const glm::dvec3& dir = dirs[i];
      const double t = double(rh.ray.tfar[k]) + 0.0;
      const glm::dvec3 p = origin + t * dir;
      glm::dvec3 n =
          is_sphere_[g] ? p - sphere_center_[g] : glm::dvec3(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]);
      const double len = glm::length(n);
      n = len > 0.0 ? n / len : -dir;
      if (glm::dot(n, dir) > 0.0) n = -n;
      put(i, t, p, n, object_of_geom_[g]);
    }
  }
}

} // namespace relray::geometry
