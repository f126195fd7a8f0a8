#include "hyperbolic_step.h"

#include "relray/relativity/velocity.h"
#include "relray/relativity/worldline.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace relray::relativity::detail {

namespace {

double norm(const glm::dvec3& v) {
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (m == 0.0 || !std::isfinite(m)) return m;
  return m * glm::length(v / m);
}

double sinhc(double x) { return x == 0.0 ? 1.0 : std::sinh(x) / x; }

// w cosh(x) and w sinh(x) for a weight 0 <= w <= 1, finite whenever the product is: above
// |x| = 700 cosh and sinh are e^|x| / 2 to double precision, and the weight goes into the
// exponent (a small w times cosh(1000) is finite, cosh(1000) is not).
double wcosh(double x, double w) {
  if (w == 0.0) return 0.0;
  if (std::abs(x) < 700.0) return w * std::cosh(x);
  return std::exp(std::abs(x) + std::log(w) - std::log(2.0));
}
double wsinh(double x, double w) {
  if (w == 0.0) return 0.0;
  if (std::abs(x) < 700.0) return w * std::sinh(x);
  return std::copysign(std::exp(std::abs(x) + std::log(w) - std::log(2.0)), x);
}

} // namespace

double event_size(const FourVector& X) {
  return std::max({std::abs(X.t), std::abs(X.x.x), std::abs(X.x.y), std::abs(X.x.z)});
}

double gamma_of(const glm::dvec3& u) { return std::hypot(1.0, norm(u)); }

HyperbolicStep::HyperbolicStep(const MotionState& start, const glm::dvec3& a_prime) : start_(start) {
  a_ = norm(a_prime);
  const Velocity v0 = Velocity::from_proper_velocity_vector(start.u);
  eta0_ = v0.rapidity();
  if (a_ > 0.0) ahat_ = a_prime / a_;
  n0_ = v0.at_rest() ? ahat_ : v0.direction();
  if (a_ == 0.0) ahat_ = n0_;
  // The parallel and antiparallel weights from half-angle forms: no cancellation near
  // either direction.
  wp_ = 0.25 * glm::dot(n0_ + ahat_, n0_ + ahat_);
  wm_ = 0.25 * glm::dot(n0_ - ahat_, n0_ - ahat_);
  perp_ = ahat_ - glm::dot(n0_, ahat_) * n0_;
}

MotionState HyperbolicStep::at(double s) const {
  // With c = n0.ahat and phi = a s, the closed form U0 cosh(phi) + N sinh(phi) (N = the
  // boost of (0, ahat) by U0) has the components
  //   gamma  = cosh(eta0) cosh(phi) + c sinh(eta0) sinh(phi) = wp cosh(eta0 + phi) + wm cosh(eta0 - phi)
  //   u.n0   = sinh(eta0) cosh(phi) + c cosh(eta0) sinh(phi) = wp sinh(eta0 + phi) + wm sinh(eta0 - phi)
  //   u_perp = sinh(phi) (ahat - c n0)
  // with wp = (1 + c) / 2, wm = (1 - c) / 2: sums of terms each at most gamma, so the
  // rounding stays a few ulp of gamma (no cancellation when decelerating); gamma itself
  // follows from u (the file stores u). The event is their integral, from
  // sinh(A) - sinh(B) = 2 cosh((A + B) / 2) sinh((A - B) / 2) and cosh(phi) - 1 =
  // 2 sinh^2(phi / 2) (never cosh - 1):
  //   dt     = (2 sinh(phi/2) / a) [wp cosh(eta0 + phi/2) + wm cosh(eta0 - phi/2)]
  //   dx.n0  = (2 sinh(phi/2) / a) [wp sinh(eta0 + phi/2) + wm sinh(eta0 - phi/2)]
  //   dx_perp = (2 sinh(phi/2) / a) sinh(phi/2) (ahat - c n0)
  // where 2 sinh(phi/2) / a = s sinhc(phi/2) is s at a -> 0 (inertial motion).
  const double phi = a_ * s;
  const double h = 0.5 * phi;
  const double ss = s * sinhc(h); // 2 sinh(phi / 2) / a
  MotionState out;
  out.tau = start_.tau + s;
  const double upar = wsinh(eta0_ + phi, wp_) + wsinh(eta0_ - phi, wm_);
  out.u = upar * n0_ + std::sinh(phi) * perp_;
  const double dt = ss * (wcosh(eta0_ + h, wp_) + wcosh(eta0_ - h, wm_));
  const double dpar = ss * (wsinh(eta0_ + h, wp_) + wsinh(eta0_ - h, wm_));
  const double dperp = ss * std::sinh(h);
  out.X.t = start_.X.t + dt;
  out.X.x = start_.X.x + (dpar * n0_ + dperp * perp_);
  // Fermi-Walker transport along hyperbolic motion is the pure boost by phi along ahat in
  // the rest frame of U0 (worldline.h): the body axes turn by its Thomas-Wigner rotation.
  out.q = glm::normalize(wigner_rotation(eta0_, n0_, phi, ahat_) * start_.q);
  return out;
}

} // namespace relray::relativity::detail
