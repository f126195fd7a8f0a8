// The ln D table (spectral/log_doppler_table.h) against direct quadrature over the same
// nodes (observed_xyz, itself checked against independent oracles in observed_test.cpp):
// for smooth spectra without a closed form, dense sweeps of D over each prepared range
// and every Doppler/searchlight setting, the actual relative error per component is
// within the stated bound, the bound within the default 1e-5 and not loose by
// more than 50x (where interpolation, not the rounding allowance, makes it); outside the
// tabulated range the table is direct quadrature, bit for bit.
#include "relray/spectral/log_doppler_table.h"
#include "relray/spectral/observed.h"
#include "relray/spectral/rgb_upsampling.h"
#include "relray/spectral/tabulated.h"
#include "support/spectral_fixtures.h"

#include <cmath>
#include <gtest/gtest.h>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace relray::spectral;
using relray::relativity::Effects;
using relray_test::spectral::fx;
using relray_test::spectral::q128;

// A coloured reflectance table at 10 nm (a smooth curve sampled, linearly interpolated
// between rows as any measured reflectance file is), clamped beyond its ends.
SpectrumPtr tabulated_reflectance() {
  std::vector<double> l, v;
  for (int nm = 380; nm <= 780; nm += 10) {
    l.push_back(nm * 1e-9);
    v.push_back(0.15 + 0.6 * std::exp(-std::pow((nm - 610.0) / 70.0, 2)) +
                0.1 * std::exp(-std::pow((nm - 450.0) / 40.0, 2)));
  }
  return std::make_shared<TabulatedSpectrum>(l, v, Extrapolation::Clamp, "test reflectance");
}

SpectrumPtr rgb_reflectance() {
  const glm::dvec3 rgb(0.8, 0.3, 0.1);
  return std::make_shared<RgbReflectanceSpectrum>(fit_rgb_reflectance(rgb), rgb);
}

struct Case {
  std::string name;
  SpectrumPtr s;
};

std::vector<Case> cases() {
  return {
      {"tabulated x Planck 3000 K",
       std::make_shared<ProductSpectrum>(tabulated_reflectance(),
                                         std::make_shared<PlanckSpectrum>(3000.0, 1.0), 1.0)},
      {"tabulated x Planck 20000 K",
       std::make_shared<ProductSpectrum>(tabulated_reflectance(),
                                         std::make_shared<PlanckSpectrum>(20000.0, 1.0), 1.0)},
      {"rgb x Planck 5000 K", std::make_shared<ProductSpectrum>(
                                  rgb_reflectance(), std::make_shared<PlanckSpectrum>(5000.0, 1.0), 1.0)},
      {"rayleigh-jeans x rgb",
       std::make_shared<ProductSpectrum>(rgb_reflectance(),
                                         std::make_shared<RayleighJeansSpectrum>(6000.0, 1.0), 1.0)},
  };
}

const Effects kSwitches[] = {fx(true, true), fx(true, false), fx(false, true), fx(false, false)};
const double kRanges[][2] = {{0.5, 2.0}, {1e-3, 1e3}, {1e-6, 1e6}};
constexpr double kBudget = 1e12; // no build budget limit: the accuracy is under test here

bool same_bits(const glm::dvec3& a, const glm::dvec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

TEST(LogDopplerTable, WithinItsStatedBoundOverDenseSweeps) {
  const SpectralQuadrature& q = q128();
  for (const Case& c : cases())
    for (const Effects& e : kSwitches)
      for (const auto& r : kRanges) {
        const std::string what = c.name + " doppler=" + std::to_string(e.doppler) +
                                 " searchlight=" + std::to_string(e.searchlight) + " D in [" +
                                 std::to_string(r[0]) + ", " + std::to_string(r[1]) + "]";
        const auto t = LogDopplerTable::build(c.s, q, e, r[0], r[1], kBudget);
        ASSERT_TRUE(t) << what << ": no table";
        EXPECT_GE(t->d_a(), r[0]) << what;
        EXPECT_LE(t->d_b(), r[1]) << what;
        EXPECT_LE(t->nodes(), LogDopplerTable::kMaxNodes) << what;
        double actual = 0.0;
        int inside = 0;
        constexpr int kSweep = 10000;
        for (int i = 0; i < kSweep; ++i) {
          const double D = i == 0 ? r[0]
                           : i == kSweep - 1
                               ? r[1]
                               : std::exp(std::log(r[0]) + std::log(r[1] / r[0]) * i / (kSweep - 1));
          const glm::dvec3 got = t->xyz(D), want = observed_xyz(*c.s, D, e, q);
          if (D >= t->d_a() && D <= t->d_b()) {
            ++inside;
            for (int k = 0; k < 3; ++k) {
              ASSERT_GT(want[k], 0.0) << what << " D=" << D;
              actual = std::max(actual, std::abs(got[k] / want[k] - 1.0));
            }
          } else {
            ASSERT_TRUE(same_bits(got, want)) << what << " D=" << D << ": outside the table, not direct";
          }
        }
        // The table covers most of the range (a blue-shifted Wien tail may underflow
        // beyond it, and stays direct there).
        EXPECT_GT(inside, kSweep / 4) << what;
        EXPECT_LE(actual, t->error_bound()) << what;
        EXPECT_LE(t->error_bound(), 1e-5) << what;
        // Not absurdly loose where interpolation makes the bound (not the allowance alone).
        if (t->error_bound() > 100.0 * LogDopplerTable::kRounding) {
          EXPECT_LE(t->error_bound(), 50.0 * actual) << what << " measured " << t->measured_error();
        }
        std::printf("%s: %d nodes over [%.3g, %.3g], %ld evaluations, actual %.3g, bound %.3g\n",
                    what.c_str(), t->nodes(), t->d_a(), t->d_b(), t->evaluations(), actual, t->error_bound());
      }
}

TEST(LogDopplerTable, OutsideTheRangeIsDirectQuadratureBitForBit) {
  const SpectralQuadrature& q = q128();
  for (const Case& c : cases())
    for (const Effects& e : kSwitches) {
      const auto t = LogDopplerTable::build(c.s, q, e, 0.5, 2.0, kBudget);
      ASSERT_TRUE(t) << c.name;
      for (double D : {1e-300, 1e-6, 0.1, 0.4999, 2.0001, 7.0, 1e6, 1e300})
        EXPECT_TRUE(same_bits(t->xyz(D), observed_xyz(*c.s, D, e, q))) << c.name << " D=" << D;
    }
}

TEST(LogDopplerTable, ADegenerateRangeIsItsOneValue) {
  const SpectralQuadrature& q = q128();
  const Case c = cases()[2];
  const auto t = LogDopplerTable::build(c.s, q, fx(true, true), 1.0, 1.0, kBudget);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->error_bound(), 0.0);
  EXPECT_TRUE(same_bits(t->xyz(1.0), observed_xyz(*c.s, 1.0, fx(true, true), q)));
  EXPECT_TRUE(same_bits(t->xyz(1.5), observed_xyz(*c.s, 1.5, fx(true, true), q)));
}

TEST(LogDopplerTable, RefusesWhatItCannotTabulate) {
  const SpectralQuadrature& q = q128();
  // A zero spectrum: ln X does not exist anywhere.
  EXPECT_FALSE(
      LogDopplerTable::build(std::make_shared<ConstantSpectrum>(0.0), q, fx(true, true), 0.5, 2.0, kBudget));
  // A budget too small for even the scan.
  EXPECT_FALSE(LogDopplerTable::build(cases()[0].s, q, fx(true, true), 0.5, 2.0, 10.0));
  // Bad ranges.
  EXPECT_FALSE(LogDopplerTable::build(cases()[0].s, q, fx(true, true), 2.0, 0.5, kBudget));
  EXPECT_FALSE(LogDopplerTable::build(cases()[0].s, q, fx(true, true), 0.0, 2.0, kBudget));
  // A spectrum with jumps (zero extrapolation beyond a table: each node's value drops to
  // 0 where lambda'/D leaves it) within the range: the pieces holding a jump never pass
  // their check points, so there is no table.
  const SpectrumPtr cut = std::make_shared<ProductSpectrum>(
      std::make_shared<TabulatedSpectrum>(std::vector<double>{400e-9, 700e-9}, std::vector<double>{0.5, 0.5},
                                          Extrapolation::Zero, "cut"),
      std::make_shared<PlanckSpectrum>(5000.0, 1.0), 1.0);
  EXPECT_FALSE(LogDopplerTable::build(cut, q, fx(true, true), 0.5, 2.0, kBudget));
  // The same spectrum without Doppler shift does not move over the table's ends: smooth
  // (a power of D), so it is tabulated.
  EXPECT_TRUE(LogDopplerTable::build(cut, q, fx(false, true), 0.5, 2.0, kBudget));
}

TEST(LogDopplerTable, MakeObservationChoosesItOnlyWhereItPays) {
  const SpectralQuadrature& q = q128();
  const SpectrumPtr s = cases()[2].s;
  ObservationRange range{0.5, 2.0, 1e6};
  const auto table = make_observation(s, q, fx(true, true), true, range);
  EXPECT_EQ(table->method().rfind("ln D table (", 0), 0u) << table->method();
  EXPECT_GT(table->error_bound(), 0.0);
  // "exact" forces direct quadrature.
  EXPECT_EQ(make_observation(s, q, fx(true, true), false, range)->method(), "direct quadrature");
  // Too few samples to repay the build, or an unknown range: direct.
  EXPECT_EQ(make_observation(s, q, fx(true, true), true, ObservationRange{0.5, 2.0, 100.0})->method(),
            "direct quadrature");
  EXPECT_EQ(make_observation(s, q, fx(true, true), true, ObservationRange{})->method(), "direct quadrature");
  // A quadrature too small for a lookup to be cheaper than the sum.
  const SpectralQuadrature small(relray_test::spectral::cmf(), kMinTableNodes - 1);
  EXPECT_EQ(make_observation(s, small, fx(true, true), true, range)->method(), "direct quadrature");
  // Closed forms keep their own paths.
  EXPECT_EQ(make_observation(std::make_shared<PlanckSpectrum>(5000.0, 1.0), q, fx(true, true), true, range)
                ->method(),
            "planck table F(T/D)");
}

} // namespace
