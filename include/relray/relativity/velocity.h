// Velocity of the observer frame S' relative to the world frame S, stored as rapidity.
//
// docs/physics.md section 1: every velocity input (beta, gamma, rapidity, proper velocity)
// is converted once to (eta, n) with eta >= 0 and |n| = 1. Everything downstream uses
// eta, so that quantities like 1 - beta stay accurate when beta rounds to 1 in double
// (already at eta ~ 19).
#pragma once

#include <glm/vec3.hpp>
#include <stdexcept>
#include <string>

namespace relray::relativity {

// Thrown for a physically impossible or numerically invalid velocity input. The message
// says what was wrong; callers (the scene loader) prefix the file and JSON path.
class VelocityError : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

class Velocity {
public:
  // At rest; the direction is +z by convention and never used.
  Velocity() = default;

  // |beta| in [0, 1). beta = 1, beta > 1, NaN or inf are errors.
  static Velocity from_beta(double beta, const glm::dvec3& direction);
  // gamma >= 1.
  static Velocity from_gamma(double gamma, const glm::dvec3& direction);
  // eta >= 0, finite. Also accepts eta = 0.
  static Velocity from_rapidity(double eta, const glm::dvec3& direction);
  // |u| = gamma * beta >= 0 (the spatial part of the four-velocity), finite.
  static Velocity from_proper_velocity(double u, const glm::dvec3& direction);
  // The spatial four-velocity vector u = gamma * beta * n; zero means at rest.
  static Velocity from_proper_velocity_vector(const glm::dvec3& u);

  double rapidity() const { return eta_; }
  const glm::dvec3& direction() const { return n_; }
  bool at_rest() const { return eta_ == 0.0; }

  double beta() const;                // tanh(eta)
  double gamma() const;               // cosh(eta)
  double gamma_beta() const;          // sinh(eta)
  double one_minus_beta() const;      // exp(-eta) / cosh(eta), never by subtraction
  glm::dvec3 beta_vector() const;     // beta * n
  glm::dvec3 proper_velocity() const; // sinh(eta) * n

private:
  Velocity(double eta, const glm::dvec3& n) : eta_(eta), n_(n) {}
  double eta_ = 0.0;
  glm::dvec3 n_{0.0, 0.0, 1.0};
};

// Unit vector of a direction input; throws VelocityError for zero length, NaN or inf.
glm::dvec3 unit_direction(const glm::dvec3& v, const std::string& what);

} // namespace relray::relativity
