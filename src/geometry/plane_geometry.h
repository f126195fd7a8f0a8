// Infinite planes as Embree user geometry (private to src/geometry).
#pragma once

#include "relray/geometry/embree_scene.h"

#include <embree3/rtcore.h>

namespace relray::geometry {

// Planes are intersected analytically in double. Their BVH bounds are a box around a
// disc of radius kPlaneExtent about `point`: beyond that distance the plane subtends
// less than height / kPlaneExtent radians, far below a pixel for any practical camera.
inline constexpr double kPlaneExtent = 1e6;

struct SceneGeometry::PlaneData {
  glm::dvec3 point;
  glm::dvec3 normal; // unit
};

RTCGeometry make_plane_geometry(RTCDevice device, SceneGeometry::PlaneData* data);

} // namespace relray::geometry
