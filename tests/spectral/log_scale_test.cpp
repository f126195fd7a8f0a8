// Spectra scaled by factors beyond double's range, and observations in logarithms (issue 25
// item 5; docs/physics.md sections 3-4): a Planck light of a few kelvin normalised to its
// illuminance has a scale of e^1700 (10 K) to e^17000 (1 K), which only its logarithm
// holds, while each value it contributes is an ordinary number. The oracles are long double
// (exponents to 1e4932: e^1700 is a number there) and plain sums of the same nodes.
#include "relray/spectral/observation.h"
#include "relray/spectral/observed.h"
#include "support/spectral_fixtures.h"
#include "support/spectral_oracle.h"

#include <bit>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>

namespace {

namespace o = relray_test::spectral;
using namespace relray::spectral;

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(LogSum, SumsTermsGivenByTheirLogarithms) {
  LogSum s;
  EXPECT_EQ(s.value(), -kInf); // no terms
  for (double t : {1.0, -3.0, 800.0, 799.0, -kInf})
    s.add(t);
  // ln(e^800 + e^799 + ...) = 800 + ln(1 + e^-1 + e^-799 + e^-803).
  EXPECT_NEAR(s.value(), 800.0 + std::log1p(std::exp(-1.0)), 1e-13);
  LogSum n;
  n.add(1.0);
  n.add(std::nan(""));
  EXPECT_TRUE(std::isnan(n.value()));
  LogSum i;
  i.add(kInf);
  i.add(kInf);
  i.add(3.0);
  EXPECT_EQ(i.value(), kInf);
}

// B(lambda, T) s in long double, the textbook form (spectral_oracle.h) times e^log_s.
long double planck_scaled(long double lambda_m, long double T, long double log_s) {
  return o::planck(lambda_m, T) * std::exp(log_s);
}

TEST(PlanckLogScale, ValuesAreTheProductWhereItIsADouble) {
  // 10 K at 700-830 nm: B ~ e^-1733..-2055, times e^1740: e^-315..+7, ordinary doubles.
  const double T = 10.0, log_s = 1740.0;
  const PlanckSpectrum p(T, PlanckSpectrum::LogScale{log_s});
  EXPECT_EQ(p.scale(), kInf); // no number...
  EXPECT_EQ(p.log_scale(), log_s);
  for (double nm : {700.0, 760.0, 800.0, 830.0}) {
    const double l = nm * 1e-9;
    const long double want = planck_scaled(l, T, log_s);
    ASSERT_GT(want, 1e-300L);
    // ln s and ln B each ~1.7e3, rounded to ~1 ulp: ~1e-12 relative.
    EXPECT_NEAR(p.value(l) / double(want), 1.0, 1e-12) << nm;
    EXPECT_NEAR(p.log_value(l), double(std::log(want)), 1e-12 * 1740.0) << nm;
  }
  // Scaling adds logarithms; a factor that brings the scale back into range makes it plain.
  EXPECT_NEAR(p.scaled(0.5)->log_value(8e-7), p.log_value(8e-7) - std::log(2.0), 1e-9);
  const SpectrumPtr back = p.scaled_log(-log_s);
  EXPECT_NEAR(back->value(5e-4) / double(o::planck(5e-4L, T)), 1.0, 1e-12);
}

TEST(PlanckLogScale, PlainScalesKeepTheirBits) {
  // An ordinary light's scale stays the product it always was (the same image bits).
  const PlanckSpectrum a(5800.0, 2.0);
  const SpectrumPtr b = a.scaled(3.0);
  const PlanckSpectrum c(5800.0, 6.0);
  for (double nm : {380.0, 555.0, 800.0})
    EXPECT_EQ(std::bit_cast<std::uint64_t>(b->value(nm * 1e-9)),
              std::bit_cast<std::uint64_t>(c.value(nm * 1e-9)));
  // A product that would overflow is kept in logarithms instead of becoming inf.
  const SpectrumPtr big = PlanckSpectrum(5800.0, 1e300).scaled(1e300);
  EXPECT_NEAR(big->log_value(555e-9), std::log(1e300) * 2.0 + double(std::log(o::planck(555e-9L, 5800.0L))),
              1e-10);
  EXPECT_EQ(big->value(555e-9), kInf); // (the value itself is beyond double)
}

// The default scaled_log wraps any spectrum in exp(log_k + log_value).
TEST(PlanckLogScale, OtherSpectraWrapTheLogarithm) {
  const SpectrumPtr rj = std::make_shared<RayleighJeansSpectrum>(1e-3, 1.0);
  // e^-720 is subnormal, no scale to hold as a number; the products are ordinary (~6e-306).
  const SpectrumPtr s = rj->scaled_log(-720.0);
  const double l = 600e-9;
  EXPECT_NEAR(s->value(l) / double(std::exp(-720.0L) * o::rayleigh_jeans(l, 1e-3L)), 1.0, 1e-12);
  EXPECT_NEAR(s->log_value(l), double(std::log(o::rayleigh_jeans(l, 1e-3L))) - 720.0, 1e-12 * 720.0);
  // In range: the plain scaled(exp(log_k)).
  EXPECT_EQ(rj->scaled_log(std::log(3.0))->value(l), rj->scaled(std::exp(std::log(3.0)))->value(l));
}

// observed_log_xyz is ln of observed_xyz where that is a double; the Planck closed forms'
// log_xyz likewise; and observed_xyz of a spectrum scaled beyond double, seen where the
// result is ordinary (D^-5 B(lambda'/D, T) s, a value per node beyond double at long
// world wavelengths), is the exact node sum, not inf: checked against the same nodes
// summed in long double.
TEST(ObservedLog, AgreesWithThePlainSumWhereBothExist) {
  const auto fx = o::fx(true, true);
  const PlanckSpectrum p(2800.0, 0.3);
  const SpectrumPtr sp = std::make_shared<PlanckSpectrum>(p);
  const auto table = make_observation(sp, o::q128(), fx, true);
  for (double D : {1.0, 0.3, 2.0, 1e-10, 1e10}) {
    const glm::dvec3 a = observed_xyz(p, D, fx, o::q128()), la = observed_log_xyz(p, D, fx, o::q128());
    const glm::dvec3 lt = table->log_xyz(D), t = table->xyz(D);
    for (int c = 0; c < 3; ++c) {
      if (!(a[c] > 1e-300)) continue;
      EXPECT_NEAR(la[c], std::log(a[c]), 1e-12 * std::max(1.0, std::abs(la[c]))) << D;
      EXPECT_NEAR(lt[c], std::log(t[c]), 1e-12 * std::max(1.0, std::abs(lt[c]))) << D;
    }
  }
}

TEST(ObservedLog, ALightScaledBeyondDoubleIsSummedExactly) {
  const auto fx = o::fx(true, true);
  // 10 K at e^1740 seen at D = 0.9 (T/D = 11.1 K): node values at lambda'/D reach e^+180
  // before D^-5, but the sum is ~e^170: finite.
  const double T = 10.0, log_s = 1740.0, D = 0.9;
  const PlanckSpectrum p(T, PlanckSpectrum::LogScale{log_s});
  const glm::dvec3 got = observed_xyz(p, D, fx, o::q128());
  long double want[3] = {0, 0, 0};
  const auto& l = o::q128().wavelengths_m();
  for (size_t j = 0; j < l.size(); ++j) {
    const long double v = std::pow((long double)D, -5.0L) * planck_scaled(l[j] / D, T, log_s);
    for (int c = 0; c < 3; ++c)
      want[c] += (long double)o::q128().weights()[j][c] * v;
  }
  for (int c = 0; c < 3; ++c) {
    ASSERT_TRUE(std::isfinite(got[c])) << c;
    if (want[c] > 1e-300L) {
      EXPECT_NEAR(got[c] / double(want[c]), 1.0, 1e-11) << c;
    }
  }
  // The closed form (the Planck table) agrees within its bound, which includes the
  // rounding of ln s (~eps |ln s|).
  const auto table = make_observation(std::make_shared<PlanckSpectrum>(p), o::q128(), fx, true);
  EXPECT_GT(table->error_bound(), 1740.0 * 2.2e-16);
  for (int c = 0; c < 3; ++c)
    if (want[c] > 1e-300L) {
      EXPECT_NEAR(table->xyz(D)[c] / double(want[c]), 1.0, table->error_bound()) << c;
    }
}

} // namespace
