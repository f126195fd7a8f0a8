// Four-vectors and the pure Lorentz boost between the world frame S and the observer
// frame S' (docs/physics.md section 1; the paper's eq. 1-5). Signature (-+++): a four-vector
// is (ct, x, y, z) and u.u = -1 for a four-velocity.
#pragma once

#include "relray/relativity/velocity.h"

#include <glm/vec3.hpp>

namespace relray::relativity {

struct FourVector {
  double t = 0.0;    // time component (ct, same unit as lengths)
  glm::dvec3 x{0.0}; // spatial part
};

// Minkowski product with signature (-+++).
double minkowski_dot(const FourVector& a, const FourVector& b);

// Components in S' of a four-vector given in S, where S' moves with velocity v in S:
// t' = cosh(eta) t - sinh(eta) (n.x),  x'_par = cosh(eta) x_par - sinh(eta) t,
// x'_perp = x_perp. Written with cosh/sinh so that large eta keeps full precision.
FourVector boost_to_observer(const Velocity& v, const FourVector& world);
// The inverse: components in S of a four-vector given in S'.
FourVector boost_to_world(const Velocity& v, const FourVector& observer);

// The observer's four-velocity in S: (cosh eta, sinh eta n).
FourVector four_velocity(const Velocity& v);

} // namespace relray::relativity
