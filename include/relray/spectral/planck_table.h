// The observed XYZ of a unit-scale blackbody as a table over ln T', built once per
// wavelength quadrature (spectral method "auto"; docs/physics.md sections 3-4).
//
// D^-5 B(lambda'/D, T) = B(lambda', T') with T' = T/D, so the node quadrature of a Planck
// spectrum of scale s is s F(T'), F_c(T') = sum_j A_jc / expm1(k_j / T'), with
// A_jc = W_jc 2hc^2 lambda_j^-5 and k_j = hc / (lambda_j k_B): one function of one
// variable per quadrature, whatever the temperature, scale and Doppler factor. Per
// component c let m be the longest node with W_mc > 0 (the smallest k_j: the one that
// dominates as T' -> 0). Then
//   ln F_c(T') = ln A_mc - k_m / T' + ln G_c(t),   t = ln T',
//   G_c(t) = sum_j (A_jc / A_mc) e^-(x_j - x_m) / (1 - e^-x_j),   x_j = k_j / T',
// and ln G_c is smooth and bounded in slope: -> 0 (Wien: the dominant node alone) as
// t -> -inf, -> t + const (Rayleigh-Jeans) as t -> +inf. The table holds ln G_c and its
// exact derivative at steps of h in t and interpolates by cubic Hermite. Beyond its ends:
//   below T'_lo: ln G_c = 0 (the Wien asymptote; G_c(T'_lo) - 1 <= 1e-15 there, and
//                G_c decreases to 1 as T' falls);
//   above T'_hi: F_c = K1_c T' - K0_c / 2 + Km1_c / (12 T') (the Rayleigh-Jeans series of
//                1/expm1(x); the next term is x^3/720, relative x_max^4/720 <= 1e-15).
// The interpolation error bound is computed at build time: the cubic Hermite error is
// f''''(xi)/24 (t-t0)^2 (t-t1)^2, largest at the interval's midpoint, so bound =
// 2 x max over intervals of |ln G(mid) - H(mid)| + rounding. It bounds the relative error of
// each component against direct quadrature (tests/spectral/planck_table_test.cpp).
#pragma once

#include "relray/spectral/quadrature.h"
#include "relray/util/simd.h"

#include <array>
#include <cmath>
#include <glm/vec3.hpp>
#include <limits>
#include <span>
#include <vector>

namespace relray::spectral {

class PlanckTable {
public:
  // The bound every part-table states (below): above the computed bound of every whole
  // table measured, 8e-7 to 1.4e-5 for node counts 16..4000 on the ladders from 16, 32,
  // 64, 96, 128 and 256 of both observers (tests/spectral/planck_table_test.cpp checks a
  // set of them). A part's own bound is at most its whole table's (fewer intervals).
  static constexpr double kStatedBound = 2e-5;

  // `step`: the table spacing in ln T'. The whole table, over every T'.
  explicit PlanckTable(const SpectralQuadrature& q, double step = 1.0 / 32.0);
  // Part of it: only the nodes that interpolate t = ln T' in [t_a, t_b], two more either
  // side, on the whole table's grid, so that a lookup there gives the whole table's bits
  // (a sequence job builds the part its frames' Doppler factors need; issue 27 item 1). A
  // lookup beyond them computes ln G directly. Its bound is kStatedBound, checked on the
  // built intervals as the whole table's is computed, so that parts for different ranges
  // state the same bound (a part that measures more states its own). With `own_bound`, the
  // part states the bound measured on its own intervals instead (a single process that
  // reports its own accuracy, such as `relray trace`, and need not agree with other jobs).
  PlanckTable(const SpectralQuadrature& q, double t_a, double t_b, double step = 1.0 / 32.0,
              bool own_bound = false);
  // ln F_c(T') for t = ln T' and inv_t = 1 / T' (-inf where the component has no weight).
  glm::dvec3 log_xyz(double log_t, double inv_t) const;
  // A Planck light of scale s and temperature T as its observation sees it
  // (spectral/observation.cpp): XYZ_c = s F_c(T') D^p', T' = T / D with the Doppler switch
  // (T otherwise), p' the power of D the effect switches leave.
  struct Light {
    double log_s = 0.0, log_t = 0.0, inv_t = 1.0; // ln s, ln T, 1 / T
    bool doppler = true;
    int power = 0;
  };
  // ln XYZ_c = ln s + ln F_c(T') + p' ln D, given ld = ln D (-inf for a zero component):
  // finite where XYZ overflows double.
  glm::dvec3 observed_log_xyz(const Light& light, double D, double ld) const;
  // XYZ at each D[i] into out[i]: exp of observed_log_xyz with ln D and the exps taken by
  // util/simd_math.h, in SIMD lanes of the given level's compilation (every level gives the
  // same bits; planck_table_batch.cpp). The per-sample cost of a Planck term in the render.
  void observed_xyz(const Light& light, std::span<const double> D, std::span<glm::dvec3> out,
                    util::SimdLevel level = util::simd_best()) const;
  // The batch's own rounding beyond observed_log_xyz's, relative, for the power p': ln D
  // from util/simd_math.h is within 1 ulp of glibc's, so off by at most 2 ulps of |ln D| <=
  // 745.2 (D within double, subnormals included); that error moves ln T' (so ln G, by its
  // slope, at most twice max_slope(): a margin for the Hermite's slope between nodes) and
  // p' ln D; exp adds 2 ulps.
  double batch_rounding_bound(int power) const {
    constexpr double eps = std::numeric_limits<double>::epsilon();
    return (2.0 * max_slope_ + std::abs(double(power))) * (2.0 * 745.2 * eps) + 2.0 * eps;
  }
  // A bound on |d ln G_c / dt|, the same for every table and part (planck_table.cpp).
  double max_slope() const { return max_slope_; }
  // The stated bound on |F_table / F_direct - 1| per component (interpolation, asymptotes
  // and the rounding of combining logarithms up to |ln F| ~ 1e3).
  double relative_error_bound() const { return bound_; }
  double log_t_lo() const { return t_lo_; }
  double log_t_hi() const { return t_hi_; }
  int size() const { return int(t_.size()); }
  // The nodes built: all of them (0 and size() - 1) for the whole table.
  int built_first() const { return int(built_a_); }
  int built_last() const { return int(built_b_); }

private:
  struct Component {
    bool zero = true;
    double log_a_m = 0.0, k_m = 0.0;
    double k1 = 0.0, k0 = 0.0, km1 = 0.0, log_k1 = 0.0; // the Rayleigh-Jeans series
    std::vector<double> g, dg;                          // ln G and d ln G / dt at t_i
  };
  void init(const SpectralQuadrature& q);
  double build(size_t ia, size_t ib); // returns the computed bound over those nodes
  // ln G_c and d ln G_c / dt, computed directly.
  void exact(const Component& c, int comp, double t, double& g, double& dg) const;
  std::vector<double> lambda_, k_;
  std::vector<glm::dvec3> log_a_; // ln A_jc (-inf for zero weights)
  std::array<Component, 3> comp_;
  std::vector<double> t_;
  double t_lo_ = 0.0, t_hi_ = 0.0, h_ = 0.0, inv_h_ = 0.0, bound_ = 0.0, max_slope_ = 0.0;
  size_t built_a_ = 0, built_b_ = 0;
};

} // namespace relray::spectral
