// A computed bound on the wavelength quadrature's error (docs/physics.md section 4), per
// prepared spectrum, over the Doppler factors a render can produce.
//
// The N-node quadrature (quadrature.h) replaces L'(lambda') by its piecewise-linear
// interpolant, so its error falls as h^2 where L' is smooth on the scale h and much
// faster than that before (steep Wien tails, where the interpolant is far off). With a
// second quadrature of M = (N + 1) / 2 nodes (spacing ratio r ~ 2), the difference
// |Q_N - Q_M| = (r^2 - 1) |e_N| ~ 3 |e_N| in the h^2 regime (Richardson), and larger still
// where the error grows faster than h^2, so |Q_N - Q_M| bounds |e_N| with a margin of ~3.
// The tests check this bound against the actual error (an independent fine quadrature,
// tests/support/spectral_oracle.h).
#pragma once

#include "relray/relativity/effects.h"
#include "relray/spectral/quadrature.h"
#include "relray/spectral/spectrum.h"

#include <vector>

namespace relray::spectral {

// Doppler factors at which a spectrum's observation is checked: D = 1 and, when the
// Doppler switch is on and the observer moves (rapidity eta > 0), `count` values evenly
// spaced in ln D over [-eta, eta], every D an observer at rapidity eta sees
// (docs/physics.md section 2). Without the Doppler switch the spectrum's shape never
// changes (only a power of D scales it), so D = 1 alone decides the relative error.
std::vector<double> doppler_probes(double rapidity, const relativity::Effects& fx, int count = 33);
// The same over [d_lo, d_hi] (0 < d_lo <= d_hi), spaced in ln D, with D = 1 included.
std::vector<double> doppler_probes(double d_lo, double d_hi, const relativity::Effects& fx, int count = 33);

struct QuadratureError {
  // max over the probes of max_c |Q_N - Q_M|_c / max_c |Q_N|_c (c = X, Y, Z): relative to
  // the largest tristimulus component. 0 where no probe sees a non-zero value.
  double relative = 0.0;
  double at_doppler = 1.0; // the probe where the maximum was found
};

// The bound for `s` observed under `fx` with quadrature `q` (N nodes) against `half`
// (M = (N + 1) / 2 nodes), by direct quadrature at every probe. Where the observation's
// largest component is below 1e-250 or beyond 1e300 (a cold light's Wien tail per unit
// scale, an overflowing view of one) the same difference is taken from the logarithms
// (observed_log_xyz); probes where it is 0 everywhere or not finite are skipped (nothing
// to be relative to).
QuadratureError quadrature_error(const SmoothSpectrum& s, const SpectralQuadrature& q,
                                 const SpectralQuadrature& half, const std::vector<double>& probes,
                                 const relativity::Effects& fx);

} // namespace relray::spectral
