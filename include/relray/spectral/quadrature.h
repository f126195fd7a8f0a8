// Quadrature over observer-frame wavelengths for tristimulus values.
//
// XYZ' = K_m * integral cmf(lambda') L'(lambda') d lambda' (Y in cd/m^2 for L' in
// W sr^-1 m^-3; docs/physics.md section 4). The integrand's spectral factor L' is replaced by
// its piecewise-linear interpolant through N uniformly spaced nodes over the CMF's
// support (360-830 nm); the interpolant is integrated exactly against the piecewise
// linear 1 nm CMF table. So XYZ' = sum_j W_j L'(lambda'_j) with precomputed weights W_j,
// exact for spectra linear between nodes, with error O(h^2 max|L''|) otherwise.
#pragma once

#include "relray/spectral/cmf.h"

#include <glm/vec3.hpp>
#include <memory>
#include <vector>

namespace relray::spectral {

class PlanckTable;

class SpectralQuadrature {
public:
  // `nodes` >= 2 observer wavelengths spanning [cmf.first_nm, cmf.last_nm].
  SpectralQuadrature(const ColorMatchingFunctions& cmf, int nodes);

  int size() const { return int(lambda_m_.size()); }
  const std::vector<double>& wavelengths_m() const { return lambda_m_; }
  // Weights include K_m = 683 lm/W and d lambda in metres.
  const std::vector<glm::dvec3>& weights() const { return weights_; }
  double spacing_nm() const { return spacing_nm_; }
  // The blackbody table over these nodes (planck_table.h), built on first use (thread-safe)
  // and shared by every Planck term observed with this quadrature.
  const PlanckTable& planck_table() const;
  // The part of it over t = ln T' in [t_a, t_b] (planck_table.h), built on first use for
  // that range (thread-safe) and shared by the Planck terms that need the same part (the
  // terms of one light's temperature in a sequence job). `own_bound`: the part states the
  // bound measured on its intervals (PlanckTable's part constructor).
  const PlanckTable& planck_table_part(double t_a, double t_b, bool own_bound = false) const;

private:
  struct Lazy; // quadrature.cpp; shared by copies (same nodes, same table)
  std::shared_ptr<Lazy> lazy_;
  std::vector<double> lambda_m_;
  std::vector<glm::dvec3> weights_;
  double spacing_nm_ = 0.0;
};

} // namespace relray::spectral
