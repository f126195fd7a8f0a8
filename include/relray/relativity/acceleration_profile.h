// A camera worldline from a profile of proper (rest-frame) accelerations: the integration
// behind `relray worldline` (docs/worldlines.md, "Generating a worldline"; docs/physics.md
// section 5; the paper's appendix, eq. 14-16). c = 1, scene units.
//
// A segment holds a proper acceleration for a proper time `duration`, constant or linear in
// tau, given in one of two sets of axes:
//  - Ship: the camera's body axes, Fermi-Walker transported (a gyroscope-stabilised ship).
//    A constant ship-frame acceleration is exact hyperbolic motion: with a = |a|, N the
//    unit four-acceleration direction (spacelike, orthogonal to U0) and phi = a s,
//      U(s) = U0 cosh(phi) + N sinh(phi),  X(s) = X0 + [U0 sinh(phi) + N 2 sinh^2(phi/2)] / a,
//    and the triad is boosted in the (U0, N) plane, the other axes fixed. Every row of
//    such a segment is evaluated from the segment's start, so rounding does not pile up.
//  - World: the boost-aligned images of the world axes in the instantaneous rest frame
//    (the axes of S', docs/camera.md). These turn against the Fermi-Walker triad (Thomas
//    precession), so such a segment is integrated, except when the acceleration is parallel
//    to the velocity (or the ship is at rest) at the segment's start: then it is the exact
//    hyperbolic motion above.
// Linear segments, and world-frame segments across the velocity, are integrated with an
// adaptive Dormand-Prince 5(4) method on (t, x, u, q):
//   dt/dtau = gamma, dx/dtau = u, du/dtau = a' + (u.a' / (gamma + 1)) u,
//   dq/dtau = 1/2 (0, Omega) q,  Omega = -(u x a') / (gamma + 1),
// a' the acceleration in S' axes (q a_body q* for ship-frame segments), q the orientation
// (body axes -> S' axes), gamma = sqrt(1 + u.u) so u stays on the hyperboloid by
// construction. Omega is the Fermi-Walker (Thomas) rotation rate of the body axes
// against the boost-aligned axes; it is the small-step limit of wigner_rotation.
#pragma once

#include "relray/relativity/worldline.h"

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace relray::relativity {

enum class AccelerationFrame { Ship, World };

struct AccelerationSegment {
  double duration = 0.0; // proper time, > 0 (scene units / c)
  glm::dvec3 from{0.0};  // proper acceleration at the segment's start (1 / scene unit; c = 1)
  glm::dvec3 to{0.0};    // ... at its end; used only when linear
  bool linear = false;   // false: constant `from`
  AccelerationFrame frame = AccelerationFrame::Ship;
};

struct AccelerationProfile {
  double tau0 = 0.0, t0 = 0.0;
  glm::dvec3 x0{0.0};
  glm::dvec3 u0{0.0};                // spatial four-velocity at the start, gamma beta
  glm::dquat q0{1.0, 0.0, 0.0, 0.0}; // body axes -> S' axes at the start, unit
  std::vector<AccelerationSegment> segments;
  double row_step = 0.0;    // proper time between rows; 0: rows at segment ends only
  double tolerance = 1e-10; // relative error tolerance of the integrator
};

// The estimated error of one row: the event relative to max(|t|, |x|_inf), the spatial
// four-velocity relative to gamma, and the orientation in radians.
struct RowError {
  double event = 0.0, velocity = 0.0, orientation = 0.0;
};

struct GeneratedWorldline {
  std::vector<WorldlineRow> rows;  // every row has an orientation
  std::vector<RowError> errors;    // one per row
  std::vector<int> segment_of_row; // the segment whose end (or inside) the row is; -1 for the start
  RowError max_error;              // the maximum of `errors` per component
  long exact_segments = 0, integrated_segments = 0;
  long steps = 0; // accepted integrator steps (the first run)
};

// A profile that cannot be integrated: `segment` (0-based, or -1 for the profile as a
// whole) and what went wrong (rapidity beyond 700, overflow, too many steps, ...).
class AccelerationProfileError : public std::invalid_argument {
public:
  AccelerationProfileError(int segment, const std::string& what)
      : std::invalid_argument(what), segment(segment) {}
  int segment;
};

// Rows: the start, every `row_step` of proper time from tau0, every segment end and, in
// integrated segments, wherever the velocity has turned by rapidity 0.2 since the last
// row (so that every step between rows passes worldline_step_problem, which the generator
// checks). The error estimate of a row is the larger of (a) the sum of the integrator's
// local error estimates and of the rounding of every evaluation, carried forward (a
// velocity error moves later events by it times dt), and (b) twice the difference to a
// second run at tolerance / 32 at the same rows.
GeneratedWorldline generate_worldline(const AccelerationProfile& profile);

// Rapidity cap of a generated worldline, as everywhere in relray (physics.md section 1).
inline constexpr double kMaxProfileRapidity = 700.0;
// At most this many rows: what a worldline file relray reads can hold. The reader takes
// files of at most 256 MiB (scene/limits.h, kMaxInputFileBytes), and a generated row is at
// most 300 bytes (12 doubles of at most 24 characters, 11 commas, a newline), so these
// rows with 4 KiB of header and comments always fit (scene/worldline_writer.cpp asserts
// it). Counted before any work where the profile fixes them (its row grid, and the rows of
// linear segments, at least one per 0.2 of rapidity along the path), and during it for
// the rest, so that a profile the reader could not take fails at once, not after minutes
// and gigabytes.
inline constexpr long kMaxProfileRows = ((256L << 20) - 4096) / 300;
// At most this many accepted integrator steps per run.
inline constexpr long kMaxProfileSteps = 20'000'000;

} // namespace relray::relativity
