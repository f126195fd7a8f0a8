// A per-hit reflectance rho (an RGB-upsampled sigmoid polynomial: a glTF texture, vertex
// colour or RGB factor) times a lit term, observed without evaluating the light per hit
// (docs/physics.md section 4, "Per-hit reflectances").
//
// Direct quadrature of rho(lambda) L(lambda) at D is X_c(D) = sum_j P_cj(D) rho(lambda_j a(D)),
// with the kernel P_cj(D) = D^p W_cj L(lambda_j a(D)) (a = 1/D with Doppler, else 1;
// observed.h). The kernel does not depend on the hit: only rho does. So its light part
// L'_j(D) = D^p L(lambda_j a(D)) (P_cj = W_cj L'_j) is tabulated once per term over u = ln D
// for the render's Doppler range, on a uniform grid, and a hit evaluates rho at the N nodes
// (the sigmoid, no hypot), L'_j by cubic Lagrange interpolation in u through the four rows
// around u, and the products with the weights W_cj: no light spectrum (Planck: expm1) per
// hit. The same nodes and weights as direct quadrature, so the only new error is
// the kernel's interpolation in u.
//
// The error is measured, not assumed: the build compares the interpolated kernel with the
// exact one at the midpoint and quarter points of every grid interval, per node and
// component, relative to the node's own value (floored at kFloor times the largest node of
// that component there, so that nodes which contribute nothing cannot demand a finer
// grid), and halves the grid step until the largest error is within kTarget. As every
// P_cj >= 0 and 0 <= rho <= 1, |dX_c| <= e sum_j max(P_cj, floor) rho_j: the relative error
// of the observed XYZ is at most the per-node one for any rho that is not below kFloor of
// its largest value at every significant node. The stated bound is twice the largest
// measured error plus a rounding allowance (as log_doppler_table.h states its own).
//
// build() returns nullptr (the term stays on direct quadrature, bit for bit as before) when
// the spectrum is not analytic (a tabulated spectrum's rows make kinks in u, which check
// points between them cannot see), when the range leaves moderate_doppler, when a kernel
// value is not finite, or when the grid would exceed kMaxValues values or the build its
// evaluation budget. Outside the tabulated range (a sequence observer beyond the prepared
// rapidity) covers() is false and the caller uses direct quadrature.
#pragma once

#include "relray/relativity/effects.h"
#include "relray/spectral/quadrature.h"
#include "relray/spectral/rgb_upsampling.h"
#include "relray/spectral/spectrum.h"

#include <glm/vec3.hpp>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace relray::spectral {

class ReflectedKernel {
public:
  static constexpr double kTarget = 1e-6;      // measured interpolation error to reach
  static constexpr double kFloor = 1e-30;      // node values below this fraction of the largest
  static constexpr double kRounding = 1e-12;   // allowance for the sums' rounding
  static constexpr long kMaxValues = 1L << 19; // the table size cap (rows x nodes, 4 MB)

  // The kernel of `s` under `fx` with quadrature `q` for D in [d_lo, d_hi], or nullptr (see
  // above). `max_evaluations`: the most spectrum evaluations the build may spend.
  static std::unique_ptr<const ReflectedKernel> build(const SpectrumPtr& s, const SpectralQuadrature& q,
                                                      const relativity::Effects& fx, double d_lo, double d_hi,
                                                      double max_evaluations);

  bool covers(double D) const { return D >= d_lo_ && D <= d_hi_; }
  // XYZ of rho x the term at D, for D that covers() accepts.
  glm::dvec3 xyz(const SigmoidPolynomial& rho, double D) const;
  // xyz(rho[i], D[i]) into out[i], with the same bits, for every i whose D[i] covers()
  // accepts (NaN for the others): the interpolation weights of a run of hits first (their
  // logarithms and divisions independent of one another, not each a chain ahead of its
  // sum), then each hit's sum.
  void xyz(std::span<const SigmoidPolynomial> rho, std::span<const double> D,
           std::span<glm::dvec3> out) const;
  // The kernel at D by the table's interpolation (tests and the build's checks).
  void kernel(double D, std::vector<glm::dvec3>& out) const;
  // "per-hit reflectance: ln D kernel table (M rows over D in [a, b])".
  std::string method() const;
  double error_bound() const { return bound_; }
  double measured_error() const { return measured_; }
  int rows() const { return rows_; }

private:
  ReflectedKernel() = default;
  // The row index k and the four Lagrange weights for u.
  int weights(double D, double w[4]) const;
  // The sum of xyz at D from weights(D)'s k and w.
  glm::dvec3 sum(const SigmoidPolynomial& rho, double D, int k, const double w[4]) const;

  int n_ = 0;    // nodes
  int rows_ = 0; // rows, two of them padding beyond the range
  double d_lo_ = 0.0, d_hi_ = 0.0;
  double u0_ = 0.0, inv_du_ = 0.0; // u of row 1 (= ln d_lo), 1 / step
  bool doppler_ = true;            // rho at lambda_j / D (else at lambda_j)
  std::vector<double> lambda_nm_;  // the nodes in nm
  std::vector<double> p_;          // L'_j = D^p L(lambda_j a(D)): [row][node]
  std::vector<double> w_;          // the quadrature weights W_cj: [component][node]
  double bound_ = 0.0, measured_ = 0.0;
};

} // namespace relray::spectral
