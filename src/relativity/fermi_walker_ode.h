// Internal to the relativity module: the adaptive Dormand-Prince 5(4) integration of one
// acceleration segment on (t, x, u, q) with Fermi-Walker transport of the body axes
// (acceleration_profile.h has the equations; docs/physics.md section 5).
#pragma once

#include "hyperbolic_step.h"
#include "relray/relativity/acceleration_profile.h"

#include <vector>

namespace relray::relativity::detail {

// Accumulated error estimate: the event in scene units (absolute), the spatial
// four-velocity relative to gamma, the orientation in radians.
struct ErrorBudget {
  double event = 0.0, velocity = 0.0, orientation = 0.0;
};

// The proper acceleration of `seg` at offset s (0 <= s <= duration), in the segment's own axes.
glm::dvec3 acceleration_at(const AccelerationSegment& seg, double s);

struct IntegratedPoint {
  MotionState state;
  ErrorBudget error;
};

// Integrates `seg` (index `index`, for messages) from `start` (whose error so far is
// `error0`), with relative tolerance `tol`. Returns the states at every tau in `taus`
// (sorted, in (start.tau, start.tau + duration], the last one the segment's end, whose
// tau is taken as given) and, with `arc_rows`, also wherever the velocity has turned by
// `kRowArc` of rapidity since the previous returned point. `steps` counts accepted steps.
// Throws AccelerationProfileError for a rapidity beyond 700, non-finite values, a step
// size that underflows, more than kMaxProfileSteps steps, or more than `max_points`
// points (the rows the profile has left, checked as they come: not after the segment).
std::vector<IntegratedPoint> integrate_segment(const AccelerationSegment& seg, int index,
                                               const MotionState& start, const ErrorBudget& error0,
                                               double tol, const std::vector<double>& taus, bool arc_rows,
                                               std::size_t max_points, long& steps);

// Rapidity along the path (the integral of |a|) after which an integrated segment gets a row.
inline constexpr double kRowArc = 0.2;

} // namespace relray::relativity::detail
