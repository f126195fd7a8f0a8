#include "relray/spectral/planck_table.h"

#include "relray/spectral/constants.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace relray::spectral {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Rounding allowance of the stated bound: the result is exp(V) with |V| up to ~1.5e3 (a
// cold light's scale ~e^690 against its Wien tail), each step rounding V by ~eps |V|.
constexpr double kRounding = 1e-12;
// Where the asymptotes take over: Wien below G - 1 <= 1e-15, Rayleigh-Jeans above
// x_max <= 9e-4 (the series' next term, x^4/720 relative, is then below 1e-15).
constexpr double kWienResidual = 1e-15;
constexpr double kRayleighJeansX = 9e-4;
// The stated bound on |d ln G_c / dt| (max_slope(), which batch_rounding_bound and so every
// Planck term's error bound use): above the largest measured at the nodes of whole tables,
// 7.9 (16 nodes) to 8.29 (1000 nodes); one value for every table and part, so that a
// sequence job's part table states the whole table's bound (its frames' metadata the same
// however the sequence is split). A table measuring more states its own (tested).
constexpr double kStatedSlope = 10.0;
} // namespace

// The nodes, weights, asymptotes and the grid t_lo_ + i h, all of which depend on the
// quadrature and the step alone (not on the part of the table that is built).
void PlanckTable::init(const SpectralQuadrature& q) {
  lambda_ = q.wavelengths_m();
  const double two_hc2 = 2.0 * kPlanck * kLightSpeed * kLightSpeed;
  double k_max = 0.0;
  for (size_t j = 0; j < lambda_.size(); ++j) {
    k_.push_back(kPlanck * kLightSpeed / (lambda_[j] * kBoltzmann));
    k_max = std::max(k_max, k_.back());
    glm::dvec3 la;
    for (int c = 0; c < 3; ++c) {
      const double w = q.weights()[j][c];
      la[c] = w > 0.0 ? std::log(w) + std::log(two_hc2) - 5.0 * std::log(lambda_[j]) : -kInf;
    }
    log_a_.push_back(la);
  }
  // The dominant node per component (longest wavelength with weight) and the series sums.
  double gap = kInf; // the least k_j - k_m over weighted nodes j != m
  for (int c = 0; c < 3; ++c) {
    Component& cp = comp_[size_t(c)];
    for (size_t j = lambda_.size(); j-- > 0;)
      if (log_a_[j][c] > -kInf) {
        cp.zero = false;
        cp.log_a_m = log_a_[j][c];
        cp.k_m = k_[j];
        break;
      }
    if (cp.zero) continue;
    for (size_t j = 0; j < lambda_.size(); ++j) {
      if (!(log_a_[j][c] > -kInf)) continue;
      const double a = std::exp(log_a_[j][c]);
      cp.k1 += a / k_[j];
      cp.k0 += a;
      cp.km1 += a * k_[j];
      if (k_[j] > cp.k_m) gap = std::min(gap, k_[j] - cp.k_m);
    }
    cp.log_k1 = std::log(cp.k1);
  }
  // Low end: step down from T' = gap / 40 until every G_c - 1 is within kWienResidual.
  double t_lo = std::log(std::isfinite(gap) ? gap / 40.0 : 1.0);
  for (int it = 0; it < 200; ++it) {
    double worst = 0.0;
    for (int c = 0; c < 3; ++c) {
      if (comp_[size_t(c)].zero) continue;
      double g, dg;
      exact(comp_[size_t(c)], c, t_lo, g, dg);
      worst = std::max(worst, std::expm1(g));
    }
    if (worst <= kWienResidual) break;
    t_lo -= 0.5;
  }
  const double t_hi_min = std::log(k_max / kRayleighJeansX);
  const int n = std::max(1, int(std::ceil((t_hi_min - t_lo) * inv_h_)));
  t_lo_ = t_lo;
  t_hi_ = t_lo + double(n) * h_;
  for (int i = 0; i <= n; ++i)
    t_.push_back(t_lo_ + double(i) * h_);
}

// Fills ln G and its derivative at the nodes ia..ib and returns the bound from the
// intervals between them: twice the largest midpoint error (where the Hermite error term
// peaks).
double PlanckTable::build(size_t ia, size_t ib) {
  built_a_ = ia;
  built_b_ = ib;
  for (int c = 0; c < 3; ++c) {
    Component& cp = comp_[size_t(c)];
    if (cp.zero) continue;
    cp.g.assign(t_.size(), 0.0);
    cp.dg.assign(t_.size(), 0.0);
    for (size_t i = ia; i <= ib; ++i) {
      exact(cp, c, t_[i], cp.g[i], cp.dg[i]);
      max_slope_ = std::max(max_slope_, std::abs(cp.dg[i]));
    }
  }
  double worst = 0.0;
  for (int c = 0; c < 3; ++c) {
    const Component& cp = comp_[size_t(c)];
    if (cp.zero) continue;
    for (size_t i = ia; i < ib; ++i) {
      const double mid = t_lo_ + (double(i) + 0.5) * h_;
      double g, dg;
      exact(cp, c, mid, g, dg);
      const double hermite = 0.5 * (cp.g[i] + cp.g[i + 1]) + 0.125 * h_ * (cp.dg[i] - cp.dg[i + 1]);
      worst = std::max(worst, std::abs(g - hermite));
    }
  }
  max_slope_ = std::max(kStatedSlope, max_slope_);
  // |ln error| = d gives a relative error e^d - 1 <= 1.01 d for d << 1.
  return 2.02 * worst + kWienResidual + kRounding;
}

PlanckTable::PlanckTable(const SpectralQuadrature& q, double step) : h_(step), inv_h_(1.0 / step) {
  if (!(step > 0.0)) throw std::invalid_argument("PlanckTable: step must be positive");
  init(q);
  bound_ = build(0, t_.size() - 1);
}

PlanckTable::PlanckTable(const SpectralQuadrature& q, double t_a, double t_b, double step, bool own_bound)
    : h_(step), inv_h_(1.0 / step) {
  if (!(step > 0.0)) throw std::invalid_argument("PlanckTable: step must be positive");
  if (!(t_a <= t_b)) throw std::invalid_argument("PlanckTable: expected t_a <= t_b");
  init(q);
  // The nodes of the intervals that hold [t_a, t_b], two more either side (a lookup whose
  // ln D rounds a little beyond the range still interpolates), clamped to the table.
  // A range beyond either end (a part all in an asymptote) still holds one interval.
  const double n = double(t_.size() - 1); // >= 1 (init)
  const double ia = std::clamp(std::floor((t_a - t_lo_) * inv_h_) - 2.0, 0.0, n - 1.0);
  const double ib = std::clamp(std::ceil((t_b - t_lo_) * inv_h_) + 2.0, ia + 1.0, n);
  const double measured = build(size_t(ia), size_t(ib));
  // The stated bound, the same for every part of every table on the node ladder (tested on
  // whole tables), so that tables built for different ranges report the same bound; a part
  // above it (never met) reports its own.
  bound_ = own_bound ? measured : std::max(kStatedBound, measured);
}

void PlanckTable::exact(const Component& cp, int c, double t, double& g, double& dg) const {
  const double inv = std::exp(-t); // 1 / T'
  double sum = 0.0, dsum = 0.0;
  for (size_t j = 0; j < k_.size(); ++j) {
    if (!(log_a_[j][c] > -kInf)) continue;
    const double x = k_[j] * inv;
    const double dx = (k_[j] - cp.k_m) * inv; // x_j - x_m >= 0, without cancellation
    // A_j / expm1(x_j) over A_m e^-x_m = (A_j / A_m) e^-(x_j - x_m) / (1 - e^-x_j).
    const double term = std::exp(log_a_[j][c] - cp.log_a_m - dx) / -std::expm1(-x);
    if (term == 0.0) continue;
    sum += term;
    // d ln term / dt = (x_j - x_m) + x_j / expm1(x_j)   (dx_j/dt = -x_j)
    const double e = std::expm1(x);
    dsum += term * (dx + (std::isfinite(e) ? x / e : 0.0));
  }
  g = std::log(sum);
  dg = dsum / sum;
}

glm::dvec3 PlanckTable::log_xyz(double t, double inv_t) const {
  glm::dvec3 r;
  if (t >= t_lo_ && t <= t_hi_) { // cubic Hermite between nodes a and a + 1
    const size_t a = size_t(std::min(int((t - t_lo_) * inv_h_), int(t_.size()) - 2)), b = a + 1;
    if (a < built_a_ || b > built_b_) {
      // Beyond the nodes a part of the table holds: ln G computed directly (direct
      // quadrature's value to rounding, so within any bound).
      for (int c = 0; c < 3; ++c) {
        const Component& cp = comp_[size_t(c)];
        double g = 0.0, dg = 0.0;
        if (!cp.zero) exact(cp, c, t, g, dg);
        r[c] = cp.zero ? -kInf : cp.log_a_m + g - cp.k_m * inv_t;
      }
      return r;
    }
    const double s = (t - t_[a]) * inv_h_;
    const double s2 = s * s, u = 1.0 - s, u2 = u * u;
    const double h00 = (1.0 + 2.0 * s) * u2, h10 = s * u2 * h_, h01 = s2 * (3.0 - 2.0 * s),
                 h11 = -s2 * u * h_;
    for (int c = 0; c < 3; ++c) {
      const Component& cp = comp_[size_t(c)];
      r[c] = cp.zero ? -kInf
                     : cp.log_a_m + (h00 * cp.g[a] + h10 * cp.dg[a] + h01 * cp.g[b] + h11 * cp.dg[b]) -
                           cp.k_m * inv_t;
    }
    return r;
  }
  // Outside the table: its asymptotes.
  for (int c = 0; c < 3; ++c) {
    const Component& cp = comp_[size_t(c)];
    if (cp.zero) {
      r[c] = -kInf;
    } else if (t < t_lo_) {
      r[c] = cp.log_a_m - cp.k_m * inv_t; // Wien: the dominant node alone
    } else {
      // Rayleigh-Jeans: ln(K1 T' - K0/2 + Km1 / (12 T')) without forming K1 T'.
      const double corr = (-0.5 * cp.k0 / cp.k1) * inv_t + (cp.km1 / (12.0 * cp.k1)) * inv_t * inv_t;
      r[c] = cp.log_k1 + t + std::log1p(corr);
    }
  }
  return r;
}

} // namespace relray::spectral
