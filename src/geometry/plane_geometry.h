// Infinite planes as Embree user geometry (private to src/geometry).
#pragma once

#include "relray/geometry/embree_scene.h"

#include <embree3/rtcore.h>

namespace relray::geometry {

// Planes are intersected analytically in double, as the disc of radius kPlaneExtent
// centred below the camera (the camera position projected onto the plane): beyond that
// distance the plane subtends less than height / kPlaneExtent radians, far below a pixel
// for any practical camera, and hits stay where single-precision shadow rays can start.
// The BVH bounds are the box around that disc, so bounds and hits agree.
inline constexpr double kPlaneExtent = 1e6;

struct SceneGeometry::PlaneData {
  glm::dvec3 center; // on the plane, below the camera
  glm::dvec3 normal; // unit
};

RTCGeometry make_plane_geometry(RTCDevice device, SceneGeometry::PlaneData* data);

} // namespace relray::geometry
