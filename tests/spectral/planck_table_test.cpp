// The Planck table (spectral/planck_table.h) against direct quadrature over the same
// nodes (observed_xyz, itself checked against independent oracles in observed_test.cpp):
// its stated bound must hold everywhere, over D from 1e-6 to 1e6 and T from 1 K to 1e9 K
// under every effect-switch setting, be at most 1e-5 at the default step, and not be
// vacuous (a coarse table's bound is reached within a factor of 10 by its actual error).
#include "relray/spectral/observation.h"
#include "relray/spectral/observed.h"
#include "relray/spectral/planck_table.h"
#include "support/spectral_fixtures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

namespace {

using namespace relray::spectral;
using relray::relativity::Effects;
namespace f = relray_test::spectral;

const Effects kSwitches[] = {f::fx(true, true), f::fx(true, false), f::fx(false, true), f::fx(false, false)};

// max over components of |fast / direct - 1| where direct is an ordinary number (zero
// and subnormal results only need to agree on being negligible).
double relative_gap(const glm::dvec3& fast, const glm::dvec3& direct, bool& ok) {
  double e = 0.0;
  for (int c = 0; c < 3; ++c) {
    if (std::isnan(fast[c])) ok = false;
    if (!(direct[c] >= 1e-280 && direct[c] <= 1e300)) {
      if (direct[c] < 1e-280 && !(fast[c] <= 1e-270)) ok = false;
      continue;
    }
    e = std::max(e, std::abs(fast[c] / direct[c] - 1.0));
  }
  return e;
}

TEST(PlanckTable, WithinItsBoundOverTheDopplerAndTemperatureSweep) {
  for (int nodes : {96, 128, 191}) {
    const SpectralQuadrature q(f::cmf(), nodes);
    const double bound = q.planck_table().relative_error_bound();
    EXPECT_LE(bound, 1e-5) << nodes;
    EXPECT_GT(bound, 0.0);
    double worst = 0.0;
    int compared = 0;
    for (const Effects& fx : kSwitches) {
      for (double lt = 0.0; lt <= 9.0 + 1e-9; lt += 0.25) { // T = 1 K .. 1e9 K
        // Scale 1 and the scale of a cold light normalised to 1000 lux (~e^690).
        for (double scale : {1.0, 3.7e-4, lt < 1.5 ? 1e299 : 1.0}) {
          const auto s = std::make_shared<PlanckSpectrum>(std::pow(10.0, lt), scale);
          const auto fast = make_observation(s, q, fx, true);
          ASSERT_EQ(fast->method().rfind("planck table", 0), 0u) << fast->method();
          // The table's bound, plus the rounding of ln s (a few ulps of |ln s|:
          // observation.cpp, PlanckTableObservation::error_bound) and the batch's own
          // exp and log (PlanckTable::batch_rounding_bound, |p'| <= 5).
          ASSERT_GE(fast->error_bound(), bound);
          ASSERT_LE(fast->error_bound(),
                    bound + 2e-15 * std::abs(std::log(scale)) + q.planck_table().batch_rounding_bound(5));
          for (double ld = -6.0; ld <= 6.0 + 1e-9; ld += 0.1) { // D = 1e-6 .. 1e6
            const double D = std::pow(10.0, ld);
            bool ok = true;
            const double e = relative_gap(fast->xyz(D), observed_xyz(*s, D, fx, q), ok);
            ASSERT_TRUE(ok) << s->describe() << " D " << D << " fx " << fx.to_string();
            ASSERT_LE(e, bound) << s->describe() << " D " << D << " fx " << fx.to_string();
            worst = std::max(worst, e);
            ++compared;
          }
        }
      }
    }
    EXPECT_GT(compared, 10000);
    std::printf("%d nodes: table bound %.3g, worst actual %.3g over %d observations\n", nodes, bound, worst,
                compared);
  }
}

// Across both ends of the table (the Wien and Rayleigh-Jeans asymptotes take over there)
// and at the extremes of double, in fine steps of ln T'.
TEST(PlanckTable, AsymptotesBeyondItsEndsAndExtremeDopplerFactors) {
  const SpectralQuadrature& q = f::q128();
  const PlanckTable& table = q.planck_table();
  const double bound = table.relative_error_bound();
  const Effects fx = f::fx(false, false); // F(T') itself: T' = T, no power of D
  for (double edge : {table.log_t_lo(), table.log_t_hi()})
    for (double dt = -2.0; dt <= 2.0; dt += 1.0 / 128.0) {
      const PlanckSpectrum s(std::exp(edge + dt), 1.0);
      const auto fast = s.closed_form(q, fx);
      bool ok = true;
      EXPECT_LE(relative_gap(fast->xyz(1.0), observed_xyz(s, 1.0, fx, q), ok), bound) << s.describe();
      EXPECT_TRUE(ok);
    }
  // Far beyond any scene: both paths work in logarithms, so exp() of an exponent up to
  // ~700 rounds to ~1e-13 relative on either side.
  for (double D : {1e-300, 1e-80, 1e-20, 1e20, 1e80, 1e300})
    for (double T : {3.0, 2800.0, 1e6}) {
      const auto s = std::make_shared<PlanckSpectrum>(T, 1.0);
      for (const Effects& e : kSwitches) {
        bool ok = true;
        const double gap =
            relative_gap(make_observation(s, q, e, true)->xyz(D), observed_xyz(*s, D, e, q), ok);
        EXPECT_TRUE(ok) << s->describe() << " D " << D;
        EXPECT_LE(gap, bound + 1e-9) << s->describe() << " D " << D << " fx " << e.to_string();
      }
    }
}

// A coarse table has a measurable error: its bound must cover it and be within 10x of it.
TEST(PlanckTable, CoarseTableBoundIsReachedByItsActualError) {
  const SpectralQuadrature& q = f::q128();
  const PlanckTable coarse(q, 0.5);
  const Effects fx = f::fx(false, false);
  double worst = 0.0;
  for (double t = coarse.log_t_lo() - 1.0; t <= coarse.log_t_hi() + 1.0; t += 1.0 / 64.0) {
    const PlanckSpectrum s(std::exp(t), 1.0);
    const glm::dvec3 direct = observed_xyz(s, 1.0, fx, q);
    const glm::dvec3 lf = coarse.log_xyz(t, std::exp(-t));
    const glm::dvec3 fast(std::exp(lf.x), std::exp(lf.y), std::exp(lf.z));
    bool ok = true;
    worst = std::max(worst, relative_gap(fast, direct, ok));
    EXPECT_TRUE(ok);
  }
  EXPECT_LE(worst, coarse.relative_error_bound());
  EXPECT_GE(worst, 0.1 * coarse.relative_error_bound());
  EXPECT_GT(worst, 1e-8); // the coarse table really is coarse
  std::printf("coarse table (step 0.5): bound %.3g, worst actual %.3g\n", coarse.relative_error_bound(),
              worst);
}

// A part of the table (a sequence job's: issue 27 item 1) gives the whole table's bits
// wherever it holds nodes, the direct value within the bound beyond them, and states
// kStatedBound, which is above the whole tables' computed bounds on the node ladders of
// both observers.
TEST(PlanckTable, APartGivesTheWholeTablesBitsAndStatesTheCommonBound) {
  const SpectralQuadrature& q = f::q128();
  const PlanckTable& whole = q.planck_table();
  const double t_a = std::log(5800.0) - 0.87, t_b = std::log(5800.0) + 0.87; // beta 0.7 at 5800 K
  const PlanckTable part(q, t_a, t_b);
  EXPECT_EQ(part.log_t_lo(), whole.log_t_lo());
  EXPECT_EQ(part.size(), whole.size());
  EXPECT_GT(part.built_first(), 0);
  EXPECT_LT(part.built_last(), whole.size() - 1);
  EXPECT_LT(part.built_last() - part.built_first(), whole.size() / 5); // a few dozen of ~550 nodes
  EXPECT_EQ(part.relative_error_bound(), PlanckTable::kStatedBound);
  EXPECT_LE(whole.relative_error_bound(), PlanckTable::kStatedBound);
  int same = 0;
  for (double t = t_a - 0.05; t <= t_b + 0.05; t += 1.0 / 512.0) {
    const glm::dvec3 a = part.log_xyz(t, std::exp(-t)), b = whole.log_xyz(t, std::exp(-t));
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(a[c], b[c]) << "t " << t;
    ++same;
  }
  EXPECT_GT(same, 800);
  // Beyond its nodes (a lookup no frame of the job makes): direct, within the bound.
  const Effects fx = f::fx(false, false);
  for (double t : {t_a - 3.0, t_b + 3.0, whole.log_t_lo() + 0.3}) {
    const glm::dvec3 lf = part.log_xyz(t, std::exp(-t));
    bool ok = true;
    const double gap = relative_gap(glm::dvec3(std::exp(lf.x), std::exp(lf.y), std::exp(lf.z)),
                                    observed_xyz(PlanckSpectrum(std::exp(t), 1.0), 1.0, fx, q), ok);
    EXPECT_TRUE(ok);
    EXPECT_LE(gap, 1e-12) << "t " << t;
  }
  // Parts beyond either end of the table (all in an asymptote) hold one interval and give
  // the whole table's values there too.
  for (const auto& [a, b] : {std::pair{whole.log_t_hi() + 1.0, whole.log_t_hi() + 2.0},
                             std::pair{whole.log_t_lo() - 2.0, whole.log_t_lo() - 1.0}}) {
    const PlanckTable beyond(q, a, b);
    EXPECT_LT(beyond.built_first(), beyond.built_last());
    EXPECT_LE(beyond.built_last(), beyond.size() - 1);
    for (double t = a; t <= b; t += 0.25)
      EXPECT_EQ(beyond.log_xyz(t, std::exp(-t)), whole.log_xyz(t, std::exp(-t))) << t;
  }
  // The stated bound against whole tables: node counts of the ladders from 96 and 128 (the
  // scene defaults) and some others, both observers (measured 7.9e-7 to 1.4e-5).
  const relray::spectral::ColorMatchingFunctions ten =
      relray::spectral::ColorMatchingFunctions::load_cie1964();
  for (const ColorMatchingFunctions* c : {&f::cmf(), &ten})
    for (int n : {16, 61, 96, 121, 128, 191, 249, 255, 381, 509, 761})
      EXPECT_LE(PlanckTable(SpectralQuadrature(*c, n)).relative_error_bound(), PlanckTable::kStatedBound)
          << n;
}

} // namespace
