#include "relray/spectral/quadrature.h"

#include "relray/spectral/constants.h"
#include "relray/spectral/planck_table.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <tuple>

namespace relray::spectral {

struct SpectralQuadrature::Lazy {
  std::once_flag once;
  std::unique_ptr<const PlanckTable> planck;
  std::mutex parts_mutex;
  std::map<std::tuple<double, double, bool>, std::unique_ptr<const PlanckTable>> parts; // by (t_a, t_b, own)
};

SpectralQuadrature::SpectralQuadrature(const ColorMatchingFunctions& cmf, int nodes)
    : lazy_(std::make_shared<Lazy>()) {
  if (nodes < 2) throw std::invalid_argument("spectral samples must be >= 2, got " + std::to_string(nodes));
  const double a = cmf.first_nm();
  const double b = cmf.last_nm();
  const double h = (b - a) / double(nodes - 1);
  spacing_nm_ = h;
  lambda_m_.resize(size_t(nodes));
  weights_.assign(size_t(nodes), glm::dvec3(0.0));
  for (int j = 0; j < nodes; ++j)
    lambda_m_[size_t(j)] = (a + h * j) * kNanometre;

  // W_j = integral cmf(l) hat_j(l) dl. Both factors are linear on every piece between
  // consecutive breakpoints of either grid, so Simpson's rule on each piece is exact.
  std::vector<double> breaks;
  for (int j = 0; j < nodes; ++j)
    breaks.push_back(a + h * j);
  for (size_t i = 0; i < cmf.samples().size(); ++i)
    breaks.push_back(cmf.first_nm() + cmf.step_nm() * double(i));
  std::sort(breaks.begin(), breaks.end());
  const double scale = kLuminousEfficacy * kNanometre; // lm/W and d lambda in metres
  for (size_t p = 0; p + 1 < breaks.size(); ++p) {
    const double l0 = breaks[p], l1 = breaks[p + 1];
    if (l1 - l0 <= 1e-12) continue;
    const double lm = 0.5 * (l0 + l1);
    // The interval lies inside one node interval [j, j+1].
    const int j = std::clamp(int(std::floor((lm - a) / h)), 0, nodes - 2);
    const double x0 = a + h * j;
    auto hat_right = [&](double l) { return (l - x0) / h; }; // hat_{j+1} on this interval
    const double w = (l1 - l0) / 6.0;
    const glm::dvec3 c0 = cmf.at_nm(l0), cm = cmf.at_nm(lm), c1 = cmf.at_nm(l1);
    const glm::dvec3 right = w * (c0 * hat_right(l0) + 4.0 * cm * hat_right(lm) + c1 * hat_right(l1));
    const glm::dvec3 left =
        w * (c0 * (1.0 - hat_right(l0)) + 4.0 * cm * (1.0 - hat_right(lm)) + c1 * (1.0 - hat_right(l1)));
    weights_[size_t(j)] += scale * left;
    weights_[size_t(j + 1)] += scale * right;
  }
}

const PlanckTable& SpectralQuadrature::planck_table_part(double t_a, double t_b, bool own_bound) const {
  const std::lock_guard<std::mutex> lock(lazy_->parts_mutex);
  std::unique_ptr<const PlanckTable>& p = lazy_->parts[{t_a, t_b, own_bound}];
  if (!p) p = std::make_unique<const PlanckTable>(*this, t_a, t_b, 1.0 / 32.0, own_bound);
  return *p;
}

const PlanckTable& SpectralQuadrature::planck_table() const {
  std::call_once(lazy_->once, [&] { lazy_->planck = std::make_unique<const PlanckTable>(*this); });
  return *lazy_->planck;
}

} // namespace relray::spectral
