// Internal to the relativity module: exact hyperbolic motion (constant proper acceleration
// along a Fermi-Walker transported direction) from a start state, evaluated at any proper
// time offset without cancellation or spurious overflow (docs/physics.md section 5).
#pragma once

#include "relray/relativity/lorentz.h"

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace relray::relativity::detail {

// A point of a worldline with its orientation (body axes -> S' axes).
struct MotionState {
  double tau = 0.0;
  FourVector X;
  glm::dvec3 u{0.0}; // spatial four-velocity, gamma beta
  glm::dquat q{1.0, 0.0, 0.0, 0.0};
};

// max(|t|, |x|_inf): the size events are measured against.
double event_size(const FourVector& X);
double gamma_of(const glm::dvec3& u);

class HyperbolicStep {
public:
  // `a_prime`: the proper acceleration in the S' (boost-aligned) axes of `start`.
  HyperbolicStep(const MotionState& start, const glm::dvec3& a_prime);
  // The state at proper time start.tau + s (s >= 0), tau set to start.tau + s.
  MotionState at(double s) const;
  double magnitude() const { return a_; }

private:
  MotionState start_;
  double a_ = 0.0;               // |a'|
  double eta0_ = 0.0;            // rapidity of u0
  glm::dvec3 n0_{0.0, 0.0, 1.0}; // direction of u0 (of a' at rest)
  glm::dvec3 ahat_{0.0, 0.0, 1.0};
  glm::dvec3 perp_{0.0};       // ahat - (n0.ahat) n0: across the motion, length sin(angle)
  double wp_ = 1.0, wm_ = 0.0; // (1 + cos angle) / 2, (1 - cos angle) / 2
};

} // namespace relray::relativity::detail
