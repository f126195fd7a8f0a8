// A smooth world-frame spectrum bound to a quadrature, observed at any Doppler factor.
//
// Direct quadrature (observed_xyz in observed.h) evaluates D^p L(lambda' arg) at every
// node for every sample. For the closed-form spectra the same sum can be rearranged
// exactly, with the per-node constants computed once:
//   Planck:          D^-5 B(lambda'/D, T) = B(lambda', T/D)        (docs/physics.md section 3)
//                    so XYZ = s F(T/D), one function of T' = T/D per quadrature, read
//                    from a table over ln T' (planck_table.h) within its stated bound;
//                    (the per-node form sum_j A_j / expm1(c_j D), A_j = W_j s 2hc^2
//                    lambda_j^-5, c_j = hc / (lambda_j k T), serves T or s <= 0);
//   Rayleigh-Jeans:  D^-5 RJ(lambda'/D) = D^-1 RJ(lambda')           (eq. 8)
//                    so XYZ = D^-1 K with one constant vector K: no wavelength loop;
//   constant:        D^-5 c, a constant vector times a power of D.
// The power laws are the same quadrature (same nodes and weights), not approximations:
// they agree with direct quadrature to rounding; the Planck table agrees within
// error_bound(). The tests check both. Each spectrum kind
// offers its closed form through SmoothSpectrum::closed_form (spectrum.h); the others
// (such as a coloured reflectance times a light) use a table over ln D for the render's
// Doppler range where it pays (log_doppler_table.h, within its stated bound), else
// direct quadrature.
#pragma once

#include "relray/relativity/effects.h"
#include "relray/spectral/quadrature.h"
#include "relray/spectral/spectrum.h"

#include <glm/vec3.hpp>
#include <memory>
#include <span>
#include <string>

namespace relray::spectral {

class Observation {
public:
  virtual ~Observation() = default;
  // XYZ (Y in cd/m^2) seen at Doppler factor D under the effect switches.
  virtual glm::dvec3 xyz(double D) const = 0;
  // xyz(D[i]) into out[i] for every i, with the same bits (D and out of one size). The
  // Planck table's runs in SIMD lanes (planck_table.h); the default calls xyz per sample.
  virtual void xyz_batch(std::span<const double> D, std::span<glm::dvec3> out) const;
  // ln X, ln Y, ln Z at D (-inf for a zero component), finite where xyz(D) overflows
  // double: what a sample beyond double keeps of its colour (render/integrator.cpp). The
  // default takes the logarithms of xyz(D); the forms that can work in logarithms do.
  virtual glm::dvec3 log_xyz(double D) const;
  // "planck table F(T/D)", "rayleigh-jeans: ...", "constant: ...", "ln D table (...)",
  // "direct quadrature".
  virtual std::string method() const = 0;
  // A bound on |xyz_c / direct_c - 1| per component against direct quadrature over the
  // same nodes: 0 for the exact rearrangements (to rounding), the table's stated bound
  // for the Planck table (planck_table.h) and the ln D table (log_doppler_table.h).
  virtual double error_bound() const { return 0.0; }
  // Whether this is direct quadrature itself (no closed form or table was found).
  virtual bool is_direct_quadrature() const { return false; }
};

// The spectrum's closed form when it has one and `closed_forms` is true (method "auto"),
// else direct quadrature: `closed_forms` false forces it for every spectrum ("exact").
// The quadrature must outlive the observation.
std::unique_ptr<const Observation> make_observation(const SpectrumPtr& spectrum, const SpectralQuadrature& q,
                                                    const relativity::Effects& fx, bool closed_forms);

// What the render will ask of a term: the Doppler factors it can produce and how many
// samples it is expected to take (pixels x spp of a frame; 0: unknown).
struct ObservationRange {
  double d_lo = 0.0, d_hi = 0.0; // 0 < d_lo <= d_hi, or d_hi = 0 for unknown
  double expected_samples = 0.0;
  // The Doppler factors this process will render, within [d_lo, d_hi] (a job of a frame
  // sequence: its own frames'), or part_d_hi = 0 for all of [d_lo, d_hi]. A Planck term
  // then builds only the part of its table over T / D for these D (planck_table.h), whose
  // lookups give the whole table's bits: jobs that split a sequence differently render
  // the same frames the same.
  double part_d_lo = 0.0, part_d_hi = 0.0;
  // The part states the bound measured on its own intervals, not the bound every part
  // states (planck_table.h): for a process whose figures need not agree with other jobs'.
  bool part_own_bound = false;
};

// As above; a smooth term without a closed form (method "auto") is tabulated over ln D
// for [d_lo, d_hi] (log_doppler_table.h) where that pays: the quadrature has at least
// kMinTableNodes nodes (fewer, and a table lookup is not cheaper than the sum) and the
// build takes at most a quarter of the direct quadratures the render is expected to
// take (expected_samples), so that build plus lookups stay below direct quadrature.
inline constexpr int kMinTableNodes = 16;
std::unique_ptr<const Observation> make_observation(const SpectrumPtr& spectrum, const SpectralQuadrature& q,
                                                    const relativity::Effects& fx, bool closed_forms,
                                                    const ObservationRange& range);

} // namespace relray::spectral
