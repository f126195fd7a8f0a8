#include "plane_geometry.h"

#include <cmath>
#include <glm/geometric.hpp>

namespace relray::geometry {

namespace {

void plane_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* p = static_cast<const SceneGeometry::PlaneData*>(args->geometryUserPtr);
  // Half-extent of a disc of radius R with normal n along axis i: R * sqrt(1 - n_i^2).
  glm::dvec3 half;
  for (int i = 0; i < 3; ++i)
    half[i] = kPlaneExtent * std::sqrt(std::max(0.0, 1.0 - p->normal[i] * p->normal[i]));
  // A little thickness so that axis-aligned planes do not have zero-width bounds.
  half += glm::dvec3(1e-3);
  RTCBounds* b = args->bounds_o;
  b->lower_x = float(p->center.x - half.x);
  b->lower_y = float(p->center.y - half.y);
  b->lower_z = float(p->center.z - half.z);
  b->upper_x = float(p->center.x + half.x);
  b->upper_y = float(p->center.y + half.y);
  b->upper_z = float(p->center.z + half.z);
}

// Ray parameter of the plane hit in double, or NaN when there is none.
double plane_t(const SceneGeometry::PlaneData& p, const glm::dvec3& o, const glm::dvec3& d) {
  const double denom = glm::dot(p.normal, d);
  if (denom == 0.0) return std::nan("");
  const double t = glm::dot(p.center - o, p.normal) / denom;
  // Only the disc of radius kPlaneExtent is the plane (see plane_geometry.h).
  const glm::dvec3 q = o + t * d - p.center;
  return glm::dot(q, q) <= kPlaneExtent * kPlaneExtent ? t : std::nan("");
}

void plane_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto* p = static_cast<const SceneGeometry::PlaneData*>(args->geometryUserPtr);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const glm::dvec3 o(RTCRayN_org_x(ray, args->N, i), RTCRayN_org_y(ray, args->N, i),
                       RTCRayN_org_z(ray, args->N, i));
    const glm::dvec3 d(RTCRayN_dir_x(ray, args->N, i), RTCRayN_dir_y(ray, args->N, i),
                       RTCRayN_dir_z(ray, args->N, i));
    const double t = plane_t(*p, o, d);
    if (!(t >= RTCRayN_tnear(ray, args->N, i) && t <= RTCRayN_tfar(ray, args->N, i))) continue;
    RTCRayN_tfar(ray, args->N, i) = float(t);
    RTCHitN_Ng_x(hit, args->N, i) = float(p->normal.x);
    RTCHitN_Ng_y(hit, args->N, i) = float(p->normal.y);
    RTCHitN_Ng_z(hit, args->N, i) = float(p->normal.z);
    RTCHitN_u(hit, args->N, i) = 0.0f;
    RTCHitN_v(hit, args->N, i) = 0.0f;
    RTCHitN_primID(hit, args->N, i) = args->primID;
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
  }
}

void plane_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto* p = static_cast<const SceneGeometry::PlaneData*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const glm::dvec3 o(RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                       RTCRayN_org_z(args->ray, args->N, i));
    const glm::dvec3 d(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                       RTCRayN_dir_z(args->ray, args->N, i));
    const double t = plane_t(*p, o, d);
    if (t >= RTCRayN_tnear(args->ray, args->N, i) && t <= RTCRayN_tfar(args->ray, args->N, i))
      RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity(); // occluded
  }
}

} // namespace

RTCGeometry make_plane_geometry(RTCDevice device, SceneGeometry::PlaneData* data) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, 1);
  rtcSetGeometryUserData(g, data);
  rtcSetGeometryBoundsFunction(g, plane_bounds, data);
  rtcSetGeometryIntersectFunction(g, plane_intersect);
  rtcSetGeometryOccludedFunction(g, plane_occluded);
  return g;
}

} // namespace relray::geometry
