// What the packet tracers share (packets.cpp's general and shared-origin/direction forms,
// lean_hits.cpp's lean forms, scene_geometry.cpp's single rays): the range bounds of the
// fast forms, the branch-free tests of their prefilters, the ray checks and conversion to
// Embree, the lanes no ray changes, and the dispatch to Embree's rtcIntersect4/8/16 and
// rtcOccluded4/8/16 by packet width. Private to src/geometry (only geometry includes
// Embree).
#pragma once

#include "relray/geometry/ray.h"

#include <cstddef>
#include <embree3/rtcore.h>
#include <type_traits>

namespace relray::geometry::packet {

// traceable(): origins within kNear of 0 are traced as they are (farther ones are moved
// along the ray first), so the fast forms take only those.
inline constexpr double kNear = 1e12;
// The fast forms keep one number per plane (a numerator or a denominator) on the stack.
inline constexpr std::size_t kPlanes = 16;

// Any / all of three tests, every one evaluated and no branch taken (the arguments are
// computed before the call): cheaper than || and && for the rarely true range prefilters
// of the packet loops.
inline bool any_of3(bool a, bool b, bool c) { return (int(a) | int(b) | int(c)) != 0; }
inline bool all_of3(bool a, bool b, bool c) { return (int(a) & int(b) & int(c)) != 0; }

// Embree aborts (an assertion, even in release builds) on rays it considers invalid:
// non-finite components or origins beyond ~1.8e19. The scene loader bounds coordinates
// far below that; this guard turns any ray that still gets here into a GeometryError.
void check_ray(const Ray& r);
// The ray in Embree's float form (after check_ray): tfar beyond float's range is +inf.
RTCRay to_embree(const Ray& r);

// The lanes' fields that no ray of relray's sets otherwise and Embree never writes (tnear
// 0, time 0, id 0, flags 0), set once per packet buffer rather than per ray.
template <int N> void set_fixed_lanes(RTCRayNt<N>& r) {
  for (int k = 0; k < N; ++k) {
    r.tnear[k] = 0.0f;
    r.time[k] = 0.0f;
    r.id[k] = 0;
    r.flags[k] = 0;
  }
}

// Primary rays from one origin (already rounded to float, as to_embree rounds it): every
// lane's origin and its full mask, besides the fixed fields.
template <int N> void set_shared_origin_lanes(RTCRayNt<N>& r, float ox, float oy, float oz) {
  set_fixed_lanes<N>(r);
  for (int k = 0; k < N; ++k) {
    r.org_x[k] = ox;
    r.org_y[k] = oy;
    r.org_z[k] = oz;
    r.mask[k] = 0xFFFFFFFFu;
  }
}

template <int N>
void embree_intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RTCRayHitNt<N>* rh) {
  if constexpr (N == 4) rtcIntersect4(valid, s, c, reinterpret_cast<RTCRayHit4*>(rh));
  if constexpr (N == 8) rtcIntersect8(valid, s, c, reinterpret_cast<RTCRayHit8*>(rh));
  if constexpr (N == 16) rtcIntersect16(valid, s, c, reinterpret_cast<RTCRayHit16*>(rh));
}

template <int N> void embree_occluded(const int* valid, RTCScene s, RTCIntersectContext* c, RTCRayNt<N>* r) {
  if constexpr (N == 4) rtcOccluded4(valid, s, c, reinterpret_cast<RTCRay4*>(r));
  if constexpr (N == 8) rtcOccluded8(valid, s, c, reinterpret_cast<RTCRay8*>(r));
  if constexpr (N == 16) rtcOccluded16(valid, s, c, reinterpret_cast<RTCRay16*>(r));
}

// Calls f with the packet width as a constant (std::integral_constant), 1 for single rays:
// the one place the device's width picks a template.
template <class F> void with_packet_width(int width, F&& f) {
  switch (width) {
  case 16:
    return f(std::integral_constant<int, 16>{});
  case 8:
    return f(std::integral_constant<int, 8>{});
  case 4:
    return f(std::integral_constant<int, 4>{});
  default:
    return f(std::integral_constant<int, 1>{});
  }
}

} // namespace relray::geometry::packet
