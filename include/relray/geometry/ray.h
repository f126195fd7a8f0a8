// Rays and hits in the world frame S. The geometry module is the only code that talks to
// Embree; everything it returns is in double precision and Embree-free.
#pragma once

#include "relray/scene/mesh.h"

#include <glm/vec3.hpp>
#include <limits>

namespace relray::geometry {

struct Ray {
  glm::dvec3 origin{0.0};
  glm::dvec3 direction{0, 0, 1}; // unit
  double tnear = 0.0;
  double tfar = std::numeric_limits<double>::infinity();
};

struct Hit {
  bool hit = false;
  double t = 0.0;           // distance along the unit direction
  glm::dvec3 position{0.0}; // origin + t * direction, in double
  glm::dvec3 normal{0.0};   // unit geometric normal, facing against the ray
  int object = -1;          // index into scene::Scene::objects
  // Shading normal: NORMAL of a glTF primitive interpolated and placed (unit, on the side of
  // `normal`); equal to `normal` everywhere else.
  glm::dvec3 shading_normal{0.0};
  // From `position` to the point of the smooth surface that the shading normals describe
  // (zero without them): the hit lifted, per vertex, out of the tangent plane it lies
  // below, weighted barycentrically (J. Hanika, "Hacking the Shadow Terminator", Ray
  // Tracing Gems II, 2021, chapter 4). Shadow rays leave from there.
  glm::dvec3 smooth_offset{0.0};
  // Triangles of glTF primitives: the primitive hit (its UV 0 and material), the triangle's
  // index in it and Embree's barycentric coordinates (p = (1 - u - v) p0 + u p1 + v p2).
  const scene::MeshPrimitive* surface = nullptr;
  unsigned primitive = 0;
  double u = 0.0, v = 0.0;
};

} // namespace relray::geometry
