// A camera worldline: rows (tau, event, four-velocity, optional orientation) and the
// sample at any proper time between them (docs/worldlines.md; docs/physics.md section 5;
// the paper's eq. 14-16).
//
// Each step between two rows is modelled as a step of constant proper acceleration: the
// four-velocity moves along the geodesic of the velocity hyperboloid from u_a to u_b
// (boost interpolation, rapidity linear in tau), which is hyperbolic motion. With d the
// rapidity of u_b seen from u_a and s = (tau - tau_a) / (tau_b - tau_a):
//   u(s) = [sinh((1 - s) d) u_a + sinh(s d) u_b] / sinh(d)
//   x(s) = x_a + dtau [A(s) u_a + B(s) u_b] + h(s) delta
//   A(s) = 2 sinh((2 - s) d / 2) sinh(s d / 2) / (d sinh d),  B(s) = 2 sinh^2(s d / 2) / (d sinh d)
// where A, B are the exact integrals of u(s) and delta is what the row x_b differs from the
// end of that integral; h(s) = s^2 (3 - 2 s) spreads it with zero slope at both rows, so
// x(s) is a Hermite-type interpolation whose tangents at the rows are the four-velocities.
// For a step of hyperbolic motion delta is rounding only and x(s) is the closed form.
// Nothing forms beta or 1 - beta; every quantity is a sinh or cosh of a rapidity.
//
// Orientation is a unit quaternion q that maps the camera's body axes to the axes of S'
// (the boost-aligned images of the world axes; at rest the world axes): a camera looking
// along f and up u in its body frame looks along q f and up q u in S'. From the rows when
// they give it (slerp, shortest arc), else Fermi-Walker transported from an initial q:
// along each step the transport is the pure boost from u_a to u(s), so q(s) = W q_a with W
// the Thomas-Wigner rotation of that boost composed with the boost of u_a.
#pragma once

#include "relray/relativity/lorentz.h"
#include "relray/relativity/velocity.h"

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace relray::relativity {

// Thrown for rows that do not make a worldline; the message names the row (0-based) and
// what was expected. The file reader (scene/formats/worldline_file.h) reports file and line instead.
class WorldlineError : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

struct WorldlineRow {
  double tau = 0.0;                      // proper time (scene units / c)
  FourVector event;                      // (t, x) in S (c = 1: t in scene units / c, lengths in scene units)
  glm::dvec3 u{0.0};                     // spatial part of the four-velocity, gamma beta (c = 1)
  std::optional<glm::dquat> orientation; // body axes -> S' axes, unit
};

struct WorldlineSample {
  double tau = 0.0;
  FourVector event;
  Velocity velocity;
  glm::dquat orientation{1.0, 0.0, 0.0, 0.0}; // body axes -> S' axes
};

// The four-velocity's consistency with the rows' events: the end of a step's constant-
// proper-acceleration integral must match the next row's event to this fraction of
// dtau * max(gamma_a, gamma_b), per component, beyond the rounding of the written values.
// A path whose acceleration turns (a circle) misses a single constant-acceleration step by
// about d^2 / 12, d the rapidity by which the velocity turns in the step: rows with d up to
// about 0.3 pass.
inline constexpr double kWorldlineConsistencyTolerance = 1e-2;

// What is wrong with the step from row a to row b (the first problem found), or nothing:
// tau not strictly increasing, t not increasing, a spacelike step (|dx| >= dt beyond
// rounding), a four-velocity inconsistent with the events (kWorldlineConsistencyTolerance),
// or a rapidity step above 700. Rows must already have finite values.
std::optional<std::string> worldline_step_problem(const WorldlineRow& a, const WorldlineRow& b);

class Worldline {
public:
  // At least two rows, each with finite values and a four-velocity of rapidity <= 700,
  // every step free of worldline_step_problem, and either every row or no row with an
  // orientation; `initial_orientation` (unit) is the Fermi-Walker start at the first row
  // when the rows have none (ignored otherwise). Throws WorldlineError naming the row.
  explicit Worldline(std::vector<WorldlineRow> rows,
                     const glm::dquat& initial_orientation = glm::dquat(1.0, 0.0, 0.0, 0.0));

  double tau_begin() const { return rows_.front().tau; }
  double tau_end() const { return rows_.back().tau; }
  const std::vector<WorldlineRow>& rows() const { return rows_; }
  bool orientation_from_rows() const { return from_rows_; }
  // The orientation at each row: the rows' own, or the Fermi-Walker transported one.
  const std::vector<glm::dquat>& row_orientations() const { return q_; }

  // The sample at proper time tau in [tau_begin, tau_end]; exactly the row at a row's tau.
  // Throws std::out_of_range outside (no extrapolation).
  WorldlineSample sample(double tau) const;

private:
  struct Segment {
    double d = 0.0;                // rapidity of u_b seen from u_a
    double eta_a = 0.0;            // rapidity of u_a
    glm::dvec3 n_a{0.0, 0.0, 1.0}; // direction of u_a
    glm::dvec3 n_w{0.0, 0.0, 1.0}; // direction of u_b seen from u_a (boost-aligned axes)
    FourVector delta;              // x_b minus the end of the constant-acceleration integral
  };
  std::vector<WorldlineRow> rows_;
  std::vector<Segment> seg_;
  std::vector<glm::dquat> q_;
  bool from_rows_ = false;
};

// The Thomas-Wigner rotation W of a composition of pure boosts: B(eta1, n1) B(eta2, n2) =
// B(eta3, n3) W, with B(eta, n) the boost that takes rest to rapidity eta along n and n2
// given in the boost-aligned axes of the first. W turns by -2 atan(sin th / (coth(eta1/2)
// coth(eta2/2) + cos th)) about n1 x n2, th the angle between n1 and n2 (identity when
// collinear or either is at rest).
glm::dquat wigner_rotation(double eta1, const glm::dvec3& n1, double eta2, const glm::dvec3& n2);

} // namespace relray::relativity
