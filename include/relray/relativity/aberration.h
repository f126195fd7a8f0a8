// Relativistic aberration of light and the Doppler factor (docs/physics.md section 2; the
// paper's eq. 1-4).
//
// A viewing direction d points from the eye into the scene; the photon travels along
// -d. D is the wavelength Doppler factor, lambda_observed = D * lambda_world:
//   D = gamma (1 - beta d'.n) = 1 / (gamma (1 + beta d.n)).
// D < 1 is a blueshift (looking along the motion), D > 1 a redshift.
#pragma once

#include "relray/relativity/velocity.h"

#include <cmath>
#include <glm/vec3.hpp>
#include <span>

namespace relray::relativity {

struct AberratedDirection {
  glm::dvec3 direction; // unit viewing direction in the other frame
  double doppler;       // D of this ray (the same number whichever frame it came from)
};

// The aberration map of one velocity, with the boost's constants computed once: the
// per-ray form used by the renderer.
class Aberration {
public:
  explicit Aberration(const Velocity& v);
  // Inverse aberration, observer -> world (the primary-ray step); see observer_to_world.
  AberratedDirection to_world(const glm::dvec3& d_observer) const;
  // The same for many directions: direction[i], doppler[i] = to_world(d_observer[i]), bit
  // for bit (the render loop's batches). A tight loop over the batch, so that the rays'
  // square roots and divisions overlap; a direction outside the fast path's range (within
  // 1e-140 of n, or D of 1e150 or more, at eta >~ 345) takes to_world's own branch.
  // The spans have the same size.
  void to_world(std::span<const glm::dvec3> d_observer, std::span<glm::dvec3> direction,
                std::span<double> doppler) const;
  // Three orthonormal axes of S' (a camera's right, up and forward).
  struct Axes {
    glm::dvec3 right, up, forward;
    // A direction (x, y, z) in these axes (any length, non-zero) as a unit S' direction:
    // normalize((forward z + right x) + up y), one rounding per operation in this order
    // (the one definition of the rotation: camera::Observer::to_frame and to_world below).
    void to_frame(double x, double y, double z, double& ox, double& oy, double& oz) const {
      const double a = (forward.x * z + right.x * x) + up.x * y;
      const double b = (forward.y * z + right.y * x) + up.y * y;
      const double c = (forward.z * z + right.z * x) + up.z * y;
      const double inv = 1.0 / std::sqrt((a * a + b * b) + c * c);
      ox = a * inv;
      oy = b * inv;
      oz = c * inv;
    }
  };
  // The same from directions in the axes' coordinates: each is first made a unit S'
  // direction (Axes::to_frame), then aberrated; the same numbers as Axes::to_frame followed
  // by the batch above, in one pass.
  void to_world(std::span<const glm::dvec3> local, const Axes& axes, std::span<glm::dvec3> direction,
                std::span<double> doppler) const;
  // Forward aberration, world -> observer; see world_to_observer.
  AberratedDirection to_observer(const glm::dvec3& d_world) const;
  double doppler_from_observer(const glm::dvec3& d_observer) const;
  double doppler_from_world(const glm::dvec3& d_world) const;

private:
  void batch(std::span<const glm::dvec3> in, const Axes* axes, std::span<glm::dvec3> direction,
             std::span<double> doppler) const;
  // The aberration kernel with boost direction m (n or -n): direction and k (D or 1/D).
  AberratedDirection kernel(const glm::dvec3& m, const glm::dvec3& d) const;
  double k_only(const glm::dvec3& m, const glm::dvec3& d) const;
  bool rest_;
  glm::dvec3 n_;
  // exp(-eta), sinh(eta), cosh(eta), and their square roots for the scaled kernel
  // (beyond eta ~ 345, where the fast kernel's squares leave its range).
  double e_, sinh_, cosh_, sqrt_sinh_, sqrt_cosh_;
};

// Inverse aberration, observer -> world: the primary-ray step. `d_observer` must be unit.
// Uses D = exp(-eta) + sinh(eta) (1 - mu') with 1 - mu' = |d' - n|^2 / 2 and
// d = [(d' - mu' n) + (exp(-eta) - cosh(eta) (1 - mu')) n] / D, which are exact
// rewrites of the textbook formulas that never form 1 - beta and stay finite up to
// eta ~ 700.
AberratedDirection observer_to_world(const Velocity& v, const glm::dvec3& d_observer);

// Forward aberration, world -> observer: the same formulas with n -> -n. It returns the
// same D as observer_to_world would for the resulting observer direction.
AberratedDirection world_to_observer(const Velocity& v, const glm::dvec3& d_world);

// D of an observer-frame viewing direction without computing the world direction.
double doppler_from_observer(const Velocity& v, const glm::dvec3& d_observer);
// D of a world-frame viewing direction.
double doppler_from_world(const Velocity& v, const glm::dvec3& d_world);

} // namespace relray::relativity
