// A smooth term without a closed form (a tabulated or RGB-upsampled reflectance times a
// light, say) observed through a table over u = ln D, built at prepare time for the
// Doppler range the render can produce (spectral method "auto"; docs/physics.md section 4).
//
// Direct quadrature (observed.h) costs N spectrum evaluations per sample, N = 96-385
// nodes. But for one term under fixed effect switches the observed XYZ is a function of
// D alone, X_c(D) = D^p sum_j W_jc L(lambda_j a(D)) (docs/physics.md section 3, the
// paper's eq. 7-10), smooth in u = ln D for a smooth L, and its logarithm is slowly
// varying (a power of D is a straight line in u; a Wien cut-off is exp(-k e^u), whose
// logarithm is still smooth). The table holds ln X_c on pieces of u as cubic Hermite
// polynomials (end values and derivatives); a lookup is a binary search over the nodes,
// a cubic and an exp per component.
//
// The error is measured, not assumed: the cubic Hermite error is f''''(xi)/24
// (u-u_0)^2 (u-u_1)^2, so the build evaluates direct quadrature at every piece's
// midpoint and quarter points and halves each piece that misses by more than kTarget
// (1e-6 relative per component), until all pass. Halving is per piece, not global,
// because the hard parts are local. A tabulated spectrum is linear between its rows: the
// node sum has a kink wherever a node's lambda'/D crosses a row, which check points
// between kinks cannot see (measured: a 10 nm table under Planck light misses its bound
// 5x without them). So pieces start at every such D (SmoothSpectrum::breakpoints_m), and
// a spectrum that cannot name its breakpoints is not tabulated; a 128-node quadrature
// times a 41-row table makes ~5200 pieces, hence the cap of 16384 nodes (1.8 MB). The stated bound is twice
// the largest measured error plus a rounding allowance: <= 2e-6 + 1e-12 <= 1e-5, the default
// (tests/spectral/log_doppler_table_test.cpp checks it against dense sweeps).
//
// Where the table does not apply, the term is observed by direct quadrature, bit for bit:
//   - D outside the tabulated range [D_a, D_b], which lies within the prepared range
//     [D_lo, D_hi] (a sequence observer beyond the prepared rapidity stays correct);
//   - parts of the prepared range where a component is not a normal positive number
//     (the Wien cut-off of a blue-shifted light underflows, a spectrum table's zero
//     extrapolation): the table covers the longest run of the range where every
//     component is >= 1e-250, and the rest stays direct;
//   - a degenerate range D_lo = D_hi: the one value is computed once and returned for
//     that D exactly (the same computation, so the same bits).
// build() returns nullptr, leaving the whole term to direct quadrature, when a component
// is nowhere positive, when the spectrum's breakpoints are unknown, when the pieces would need more than
// kMaxNodes nodes, or when the build would cost more direct quadratures than its budget (make_observation's
// rule: the samples the render is expected to take of the term).
#pragma once

#include "relray/spectral/observation.h"

#include <array>
#include <memory>
#include <vector>

namespace relray::spectral {

class LogDopplerTable final : public Observation {
public:
  static constexpr double kTarget = 1e-6;    // measured interpolation error to reach
  static constexpr int kMaxNodes = 16384;    // the table size cap
  static constexpr double kTiny = 1e-250;    // the least component value tabulated
  static constexpr double kRounding = 1e-12; // the allowance for exp of |ln X| ~ 1e3

  // A table of `s` observed under `fx` with quadrature `q` for D in [d_lo, d_hi]
  // (0 < d_lo <= d_hi), or nullptr (see above). `max_evaluations`: the most direct
  // quadratures the build may spend. The quadrature must outlive the table.
  static std::unique_ptr<const LogDopplerTable> build(const SpectrumPtr& s, const SpectralQuadrature& q,
                                                      const relativity::Effects& fx, double d_lo, double d_hi,
                                                      double max_evaluations);

  glm::dvec3 xyz(double D) const override;
  // The table's own ln X_c; direct quadrature's logarithms outside it.
  glm::dvec3 log_xyz(double D) const override;
  // "ln D table (N nodes over D in [a, b])".
  std::string method() const override;
  double error_bound() const override { return bound_; }

  // The tabulated range (within the prepared one), the node count, the largest error
  // measured at the build's check points and the direct quadratures the build took.
  double d_a() const { return d_a_; }
  double d_b() const { return d_b_; }
  int nodes() const { return int(u_.size()); }
  double measured_error() const { return measured_; }
  long evaluations() const { return evaluations_; }

private:
  LogDopplerTable(const SpectrumPtr& s, const SpectralQuadrature& q, const relativity::Effects& fx)
      : s_(s), q_(q), fx_(fx) {}
  glm::dvec3 direct(double D) const;

  SpectrumPtr s_;
  const SpectralQuadrature& q_;
  relativity::Effects fx_;
  double d_a_ = 0.0, d_b_ = 0.0, u_a_ = 0.0, u_b_ = 0.0;
  std::vector<double> u_, inv_h_;            // the nodes in ln D, 1 / (u_i+1 - u_i)
  std::vector<std::array<glm::dvec3, 4>> c_; // ln X_c on piece i: c0 + s (c1 + s (c2 + s c3))
  glm::dvec3 single_{0.0};                   // the value at d_a_ for a degenerate range
  double bound_ = 0.0, measured_ = 0.0;
  long evaluations_ = 0;
};

} // namespace relray::spectral
