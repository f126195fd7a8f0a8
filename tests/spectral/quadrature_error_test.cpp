// The computed quadrature error bound (spectral/quadrature_error.h) against the actual
// error: the node quadrature's XYZ against an independent fine integral of the same
// integrand (tests/support/spectral_oracle.h: the CMF interpolated linearly, L resolved by
// Simpson with 64 pieces per nm). The bound must never be below the actual error and
// must not overstate it by more than a factor of 10 where the error is measurable.
#include "relray/spectral/observed.h"
#include "relray/spectral/quadrature_error.h"
#include "support/spectral_fixtures.h"
#include "support/spectral_oracle.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

namespace {

using namespace relray::spectral;
namespace o = relray_test::spectral;

// max_c |q_c - ref_c| / max_c |ref_c|, the measure the bound states.
double actual_error(const glm::dvec3& q, const std::array<long double, 3>& ref) {
  const double scale = double(std::max({std::abs(ref[0]), std::abs(ref[1]), std::abs(ref[2])}));
  double e = 0.0;
  for (int c = 0; c < 3; ++c)
    e = std::max(e, std::abs(q[c] - double(ref[size_t(c)])) / scale);
  return e;
}

// Planck at T observed at D (all effects on): B(lambda', T/D) (docs/physics.md section 3).
std::array<long double, 3> oracle_planck(long double T, long double D) {
  auto xyz = o::CieTable::get().fine_xyz([&](long double l) { return o::planck(l, T / D); }, 64);
  for (long double& v : xyz)
    v *= o::kKm;
  return xyz;
}

TEST(QuadratureError, BoundsTheActualErrorOfPlanckSpectraAtEveryNodeCount) {
  const auto& cmf = relray_test::spectral::cmf();
  const relray::relativity::Effects fx = relray_test::spectral::fx(true, true);
  int measured = 0;
  double worst_ratio = 0.0, least_ratio = 1e300;
  // T/D from 30 K (steep Wien tail, 0.75 e-folds per nm at 800 nm) to 1e6 K (Rayleigh-Jeans).
  for (double T : {30.0, 100.0, 200.0, 300.0, 1000.0, 2800.0, 6500.0, 1e6}) {
    const PlanckSpectrum s(T, 1.0);
    const auto ref = oracle_planck(T, 1.0);
    for (int n : {128, 255, 509, 1017, 2033, 4065}) {
      const SpectralQuadrature q(cmf, n), half(cmf, (n + 1) / 2);
      const QuadratureError b = quadrature_error(s, q, half, {1.0}, fx);
      const double actual = actual_error(observed_xyz(s, 1.0, fx, q), ref);
      // The bound is never below the actual error...
      EXPECT_GE(b.relative, actual) << "T " << T << " nodes " << n;
      // ...and overstates it at most 10x where the error is above the oracle's own
      // accuracy (~1e-8 here).
      if (actual > 1e-7) {
        EXPECT_LE(b.relative, 10.0 * actual) << "T " << T << " nodes " << n;
        worst_ratio = std::max(worst_ratio, b.relative / actual);
        least_ratio = std::min(least_ratio, b.relative / actual);
        ++measured;
      }
    }
  }
  EXPECT_GT(measured, 20);
  std::printf("bound / actual over %d cases: %.3g .. %.3g\n", measured, least_ratio, worst_ratio);
}

TEST(QuadratureError, RedshiftedAndBlueshiftedProbesBoundTheErrorThere) {
  const auto& cmf = relray_test::spectral::cmf();
  const relray::relativity::Effects fx = relray_test::spectral::fx(true, true);
  // 2800 K seen at D = 14 is a 200 K blackbody; at D = 1/14, 39200 K.
  const PlanckSpectrum s(2800.0, 1.0);
  for (double D : {14.0, 1.0 / 14.0, 3.0}) {
    const auto ref = oracle_planck(2800.0, D);
    for (int n : {128, 509, 2033}) {
      const SpectralQuadrature q(cmf, n), half(cmf, (n + 1) / 2);
      const QuadratureError b = quadrature_error(s, q, half, {1.0, D}, fx);
      const double actual = actual_error(observed_xyz(s, D, fx, q), ref);
      EXPECT_GE(b.relative, actual) << "D " << D << " nodes " << n;
    }
  }
}

TEST(QuadratureError, ProbesSpanTheObserversDopplerRange) {
  const relray::relativity::Effects on = relray_test::spectral::fx(true, true);
  const std::vector<double> p = doppler_probes(2.0, on, 5);
  ASSERT_EQ(p.size(), 6u);
  EXPECT_EQ(p[0], 1.0);
  EXPECT_NEAR(p[1], std::exp(-2.0), 1e-15);
  EXPECT_NEAR(p[5], std::exp(2.0), 1e-12);
  // Without the Doppler switch only D = 1 matters (a power of D scales every node alike).
  EXPECT_EQ(doppler_probes(2.0, relray_test::spectral::fx(false, true), 5).size(), 1u);
  EXPECT_EQ(doppler_probes(0.0, on, 5).size(), 1u);
}

} // namespace

namespace {

// The other kinds a render binds: a reflectance times a light (a product, by direct
// quadrature) and Rayleigh-Jeans. The bound holds for them too.
class Ramp final : public SmoothSpectrum {
public:
  double value(double l) const override { return std::clamp((l - 400e-9) / 300e-9, 0.05, 0.95); }
  std::string describe() const override { return "ramp (test)"; }
};

TEST(QuadratureError, BoundsProductsAndRayleighJeans) {
  const auto& cmf = relray_test::spectral::cmf();
  const relray::relativity::Effects fx = relray_test::spectral::fx(true, true);
  const auto ramp = std::make_shared<Ramp>();
  for (double T : {100.0, 2800.0}) {
    const ProductSpectrum lit(ramp, std::make_shared<PlanckSpectrum>(T, 1.0), 1.0);
    const RayleighJeansSpectrum rj(T, 1.0);
    for (double D : {0.5, 1.0, 2.0}) {
      const long double Dl = D;
      auto ref_lit = o::CieTable::get().fine_xyz(
          [&](long double l) {
            return std::pow(Dl, -5.0L) * ramp->value(double(l / Dl)) * o::planck(l / Dl, T);
          },
          64);
      auto ref_rj = o::CieTable::get().fine_xyz(
          [&](long double l) { return std::pow(Dl, -5.0L) * o::rayleigh_jeans(l / Dl, T); }, 64);
      for (auto* r : {&ref_lit, &ref_rj})
        for (long double& v : *r)
          v *= o::kKm;
      for (int n : {128, 509}) {
        const SpectralQuadrature q(cmf, n), half(cmf, (n + 1) / 2);
        const double a_lit = actual_error(observed_xyz(lit, D, fx, q), ref_lit);
        const double a_rj = actual_error(observed_xyz(rj, D, fx, q), ref_rj);
        EXPECT_GE(quadrature_error(lit, q, half, {D}, fx).relative, a_lit) << T << " " << D << " " << n;
        // Rayleigh-Jeans is smooth: its error is ~1e-6 and the oracle's own ~1e-9.
        EXPECT_GE(quadrature_error(rj, q, half, {D}, fx).relative, a_rj) << T << " " << D << " " << n;
      }
    }
  }
}

} // namespace
