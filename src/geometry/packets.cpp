// SceneGeometry's packet tracers: many rays at once through Embree's ray packets
// (rtcIntersect4/8/16, rtcOccluded4/8/16), each lane prepared and finished exactly as a
// single ray is (scene_geometry.cpp's begin_intersect and traceable, hit_normals.cpp's
// gather_hit and finish_hits), and the forms for rays that share an origin (primary
// rays) or a direction (a directional light's shadow rays), which work out what depends
// only on what is shared once per call. The lean forms of the latter two are in
// lean_hits.cpp.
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
using packet::any_of3;
using packet::check_ray;
using packet::embree_intersect;
using packet::embree_occluded;
using packet::kNear;
using packet::kPlanes;
using packet::to_embree;
using packet::with_packet_width;

namespace {

template <int N> void set_lane(RTCRayNt<N>& p, int k, const RTCRay& e) {
  p.org_x[k] = e.org_x;
  p.org_y[k] = e.org_y;
  p.org_z[k] = e.org_z;
  p.tnear[k] = e.tnear;
  p.dir_x[k] = e.dir_x;
  p.dir_y[k] = e.dir_y;
  p.dir_z[k] = e.dir_z;
  p.time[k] = e.time;
  p.tfar[k] = e.tfar;
  p.mask[k] = e.mask;
  p.id[k] = e.id;
  p.flags[k] = e.flags;
}

// Traces a shadow packet's valid lanes (none: no call) in the trace FP mode and writes
// their answers to out (the packet's first out.size() lanes; the others are left alone).
template <int N>
void occlude_lanes(RTCScene s, RTCIntersectContext* c, const int* valid, bool any, RTCRayNt<N>& r,
                   std::span<char> out) {
  if (!any) return;
  {
    const ScopedTraceFpMode fp;
    embree_occluded<N>(valid, s, c, &r);
  }
  for (size_t k = 0; k < out.size(); ++k)
    if (valid[k]) out[k] = r.tfar[k] < 0.0f ? 1 : 0;
}

} // namespace

template <class P> SceneGeometry::EmbreeHit SceneGeometry::lane_hit(const P& rh, int k) {
  return EmbreeHit{rh.hit.geomID[k],
                   rh.hit.instID[0][k],
                   rh.hit.primID[k],
                   rh.ray.tfar[k],
                   rh.hit.u[k],
                   rh.hit.v[k],
                   {rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]}};
}

void SceneGeometry::plane_numerators(const glm::dvec3& origin, double* num) const {
  const bool in_float = glm::dot(origin, origin) < 1e60; // nearest_plane()'s rounding of o
  const glm::dvec3 o = in_float ? glm::dvec3(glm::vec3(origin)) : origin;
  for (size_t j = 0; j < planes_.size(); ++j)
    num[j] = glm::dot(planes_[j].point - o, planes_[j].normal);
}

void SceneGeometry::plane_denominators(const glm::dvec3& direction, double* denom) const {
  // nearest_plane()'s rounding of d: to float, but not where a component is below float's
  // normal range.
  constexpr double fmin = double(std::numeric_limits<float>::min());
  const auto tiny = [](double c) { return c != 0.0 && std::abs(c) < fmin; };
  const bool dir_in_float = !(tiny(direction.x) || tiny(direction.y) || tiny(direction.z));
  const glm::dvec3 d = dir_in_float ? glm::dvec3(glm::vec3(direction)) : direction;
  for (size_t j = 0; j < planes_.size(); ++j)
    denom[j] = glm::dot(planes_[j].normal, d);
}

// Each lane is prepared and finished exactly as a single ray is (begin/end_intersect);
// only Embree's traversal runs N rays at once (invalid lanes: rays that miss the BVH).
template <int N> void SceneGeometry::intersect_packets(std::span<const Ray> rays, std::span<Hit> hits) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (size_t base = 0; base < rays.size(); base += N) {
    const int m = int(std::min<size_t>(N, rays.size() - base));
    alignas(64) RTCRayHitNt<N> rh;
    alignas(64) int valid[N];
    Ray traced;
    double shift[N];
    bool any = false;
    for (int k = 0; k < N; ++k) {
      valid[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      if (k >= m || !begin_intersect(rays[base + size_t(k)], hits[base + size_t(k)], traced, shift[k])) {
        set_lane(rh.ray, k, RTCRay{0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0});
        continue;
      }
      set_lane(rh.ray, k, to_embree(traced));
      valid[k] = -1;
      any = true;
    }
    if (!any) continue;
    {
      const ScopedTraceFpMode fp;
      embree_intersect<N>(valid, static_cast<RTCScene>(scene_), &ctx, &rh);
    }
    static_assert(N <= HitLanes::kMax);
    HitLanes lanes;
    int lane_of[N];
    for (int k = 0; k < m; ++k) {
      const Ray& ray = rays[base + size_t(k)];
      if (valid[k] &&
          gather_hit(ray.origin, ray.direction, shift[k], lane_hit(rh, k), hits[base + size_t(k)], lanes))
        lane_of[lanes.count - 1] = k;
    }
    finish_hits(lanes);
    for (int j = 0; j < lanes.count; ++j)
      if (lanes.culled[j]) {
        const size_t i = base + size_t(lane_of[j]);
        hits[i] = past_culled(rays[i], hits[i].t);
      }
  }
}

// intersect_packets for rays from one origin: the same lanes, with the origin's rounding,
// range checks and each plane's numerator (nearest_plane's) computed once per call.
template <int N>
void SceneGeometry::intersect_from(const glm::dvec3& origin, std::span<const glm::dvec3> dirs,
                                   std::span<Hit> hits) const {
  const bool general =
      !(std::abs(origin.x) <= kNear && std::abs(origin.y) <= kNear && std::abs(origin.z) <= kNear) ||
      planes_.size() > kPlanes;
  if (general) { // (a far origin moved by traceable(), or many planes): the general path
    Ray rs[N];
    for (size_t base = 0; base < dirs.size(); base += N) {
      const size_t m = std::min<size_t>(N, dirs.size() - base);
      for (size_t k = 0; k < m; ++k)
        rs[k] = Ray{origin, dirs[base + k], 0.0, std::numeric_limits<double>::infinity()};
      intersect_packets<N>(std::span<const Ray>(rs, m), hits.subspan(base, m));
    }
    return;
  }
  double num[kPlanes];
  plane_numerators(origin, num);
  const float ox = float(origin.x), oy = float(origin.y), oz = float(origin.z); // to_embree's
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  // The lanes' fields that are the same for every ray, set once: Embree writes only tfar
  // and the hit.
  alignas(64) RTCRayHitNt<N> rh;
  alignas(64) int valid[N];
  packet::set_shared_origin_lanes<N>(rh.ray, ox, oy, oz);
  for (size_t base = 0; base < dirs.size(); base += N) {
    const int m = int(std::min<size_t>(N, dirs.size() - base));
    bool any = false;
    for (int k = 0; k < N; ++k) {
      valid[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      rh.ray.dir_x[k] = 0.0f; // (an idle lane: a harmless ray)
      rh.ray.dir_y[k] = 0.0f;
      rh.ray.dir_z[k] = 1.0f;
      rh.ray.tfar[k] = 0.0f;
      if (k >= m) continue;
      const glm::dvec3& dir = dirs[base + size_t(k)];
      Hit& h = hits[base + size_t(k)];
      h = Hit{};
      // The direction's checks: its components' magnitudes against float's normal range
      // (nearest_plane()'s rounding rule) and double's largest value.
      const double ax = std::abs(dir.x), ay = std::abs(dir.y), az = std::abs(dir.z);
      double tfar = std::numeric_limits<double>::infinity();
      if (!planes_.empty()) { // nearest_plane() with tnear 0, tfar infinite
        constexpr double fmin = double(std::numeric_limits<float>::min());
        // (Any |c| < fmin at all is rare: one branch-free test, and the zero checks only then.)
        const bool small = any_of3(ax < fmin, ay < fmin, az < fmin);
        const bool tiny =
            small && ((ax < fmin && ax != 0.0) || (ay < fmin && ay != 0.0) || (az < fmin && az != 0.0));
        const glm::dvec3 d = tiny ? dir : glm::dvec3(glm::vec3(dir));
        PlaneHit best{tfar, nullptr};
        for (size_t j = 0; j < planes_.size(); ++j) {
          const double denom = glm::dot(planes_[j].normal, d);
          if (denom == 0.0) continue;
          const double t = num[j] / denom;
          if (t >= 0.0 && t <= best.t) best = {t, &planes_[j]};
        }
        if (best.plane) tfar = plane_hit(origin, dir, best, h);
      }
      if (bvh_empty_) continue; // h is the answer
      constexpr double dmax = std::numeric_limits<double>::max();
      if (!all_of3(ax <= dmax, ay <= dmax, az <= dmax)) // NaN fails the test too
        check_ray(Ray{origin, dir});                    // throws, with check_ray's message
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
    // (A lane Embree found nothing on keeps its plane hit or none: end_intersect would
    // return at once, so the lane's hit record is not even gathered.)
    static_assert(N <= HitLanes::kMax);
    HitLanes lanes;
    int lane_of[N];
    for (int k = 0; k < m; ++k)
      if (valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) {
        lane_of[lanes.count] = k;
        gather_hit(origin, dirs[base + size_t(k)], 0.0, lane_hit(rh, k), hits[base + size_t(k)], lanes);
      }
    finish_hits(lanes);
    for (int j = 0; j < lanes.count; ++j)
      if (lanes.culled[j]) {
        const size_t i = base + size_t(lane_of[j]);
        hits[i] = past_culled(Ray{origin, dirs[i], 0.0, std::numeric_limits<double>::infinity()}, hits[i].t);
      }
  }
}

template <int N>
void SceneGeometry::occluded_packets(std::span<const Ray> rays, std::span<char> blocked) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (size_t base = 0; base < rays.size(); base += N) {
    const int m = int(std::min<size_t>(N, rays.size() - base));
    alignas(64) RTCRayNt<N> r;
    alignas(64) int valid[N];
    bool any = false;
    for (int k = 0; k < N; ++k) {
      valid[k] = 0;
      set_lane(r, k, RTCRay{0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0});
      if (k >= m) continue;
      const Ray& ray = rays[base + size_t(k)];
      char& out = blocked[base + size_t(k)];
      if (!planes_.empty() && nearest_plane(ray).plane) {
        out = 1;
        continue;
      }
      bool misses_bvh = false;
      const Ray t = traceable(ray, misses_bvh);
      out = 0;
      if (misses_bvh) continue;
      set_lane(r, k, to_embree(t));
      valid[k] = -1;
      any = true;
    }
    occlude_lanes<N>(static_cast<RTCScene>(scene_), &ctx, valid, any, r, blocked.subspan(base, size_t(m)));
  }
}

// occluded_packets for rays along one direction (a directional light's shadow rays), tnear
// 0 and tfar infinite: the same answers, with the direction's rounding to float, its range
// check and each plane's denominator (nearest_plane's) worked out once per call.
template <int N>
void SceneGeometry::occluded_along(const glm::dvec3& direction, std::span<const glm::dvec3> origins,
                                   std::span<char> blocked) const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (planes_.size() > kPlanes) { // many planes: the general path
    Ray rs[N];
    for (size_t base = 0; base < origins.size(); base += N) {
      const size_t m = std::min<size_t>(N, origins.size() - base);
      for (size_t k = 0; k < m; ++k)
        rs[k] = Ray{origins[base + k], direction, 0.0, inf};
      occluded_packets<N>(std::span<const Ray>(rs, m), blocked.subspan(base, m));
    }
    return;
  }
  double denom[kPlanes];
  plane_denominators(direction, denom);
  const bool dir_finite =
      std::isfinite(direction.x) && std::isfinite(direction.y) && std::isfinite(direction.z);
  const float dx = float(direction.x), dy = float(direction.y), dz = float(direction.z); // to_embree's
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  // The fields no lane changes, set once (Embree writes only tfar); the others per packet.
  alignas(64) RTCRayNt<N> r;
  alignas(64) int valid[N];
  packet::set_fixed_lanes<N>(r); // (tnear too, though each lane below sets its own)
  for (size_t base = 0; base < origins.size(); base += N) {
    const int m = int(std::min<size_t>(N, origins.size() - base));
    bool any = false;
    for (int k = 0; k < N; ++k) {
      valid[k] = 0;
      // (an idle lane: a harmless ray; its mask 0 would pass through everything)
      r.org_x[k] = r.org_y[k] = r.org_z[k] = 0.0f;
      r.dir_x[k] = r.dir_y[k] = 0.0f;
      r.dir_z[k] = 1.0f;
      r.tnear[k] = r.tfar[k] = 0.0f;
      r.mask[k] = 0;
      if (k >= m) continue;
      const glm::dvec3& org = origins[base + size_t(k)];
      char& out = blocked[base + size_t(k)];
      out = 0;
      if (!planes_.empty()) { // nearest_plane() with tnear 0, tfar infinite: any plane hit blocks
        const glm::dvec3 o = glm::dot(org, org) < 1e60 ? glm::dvec3(glm::vec3(org)) : org;
        bool hit = false;
        for (size_t j = 0; j < planes_.size(); ++j) {
          if (denom[j] == 0.0) continue;
          const double t = glm::dot(planes_[j].point - o, planes_[j].normal) / denom[j];
          hit = hit || (t >= 0.0 && t <= inf);
        }
        if (hit) {
          out = 1;
          continue;
        }
      }
      if (bvh_empty_) continue;
      if (!all_of3(std::abs(org.x) <= kNear, std::abs(org.y) <= kNear, std::abs(org.z) <= kNear)) {
        // (a far origin on a far plane hit: traceable() moves it, as occluded_packets does)
        bool misses_bvh = false;
        const Ray t = traceable(Ray{org, direction, 0.0, inf}, misses_bvh);
        if (misses_bvh) continue;
        set_lane(r, k, to_embree(t));
      } else {
        if (!dir_finite) check_ray(Ray{org, direction}); // throws, with check_ray's message
        r.org_x[k] = float(org.x);
        r.org_y[k] = float(org.y);
        r.org_z[k] = float(org.z);
        r.dir_x[k] = dx;
        r.dir_y[k] = dy;
        r.dir_z[k] = dz;
        r.tfar[k] = std::numeric_limits<float>::infinity();
        r.mask[k] = 0xFFFFFFFFu; // (the idle lane's mask is 0: it would pass through everything)
      }
      valid[k] = -1;
      any = true;
    }
    occlude_lanes<N>(static_cast<RTCScene>(scene_), &ctx, valid, any, r, blocked.subspan(base, size_t(m)));
  }
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

} // namespace

void SceneGeometry::intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
  with_packet_width(packet_width_, [&](auto n) {
    if constexpr (n == 1)
      for (size_t i = 0; i < rays.size(); ++i)
        hits[i] = intersect(rays[i]);
    else
      intersect_packets<n>(rays, hits);
  });
}

void SceneGeometry::intersect(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                              std::span<Hit> hits) const {
  with_packet_width(packet_width_, [&](auto n) {
    if constexpr (n == 1)
      for (size_t i = 0; i < directions.size(); ++i)
        hits[i] = intersect(Ray{origin, directions[i], 0.0, kInf});
    else
      intersect_from<n>(origin, directions, hits);
  });
}

void SceneGeometry::occluded(std::span<const Ray> rays, std::span<char> blocked) const {
  with_packet_width(packet_width_, [&](auto n) {
    if constexpr (n == 1)
      for (size_t i = 0; i < rays.size(); ++i)
        blocked[i] = occluded(rays[i]) ? 1 : 0;
    else
      occluded_packets<n>(rays, blocked);
  });
}

void SceneGeometry::occluded(const glm::dvec3& direction, std::span<const glm::dvec3> origins,
                             std::span<char> blocked) const {
  with_packet_width(packet_width_, [&](auto n) {
    if constexpr (n == 1)
      for (size_t i = 0; i < origins.size(); ++i)
        blocked[i] = occluded(Ray{origins[i], direction, 0.0, kInf}) ? 1 : 0;
    else
      occluded_along<n>(direction, origins, blocked);
  });
}

} // namespace relray::geometry
