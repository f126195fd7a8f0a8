// Observed tristimulus values of smooth spectra (docs/physics.md sections 3-4): oracle 5
// (Planck: T -> T/D), oracle 6 (Rayleigh-Jeans: D^-1), oracle 11 (paper figure 7), the
// rest-frame data/reference_values.md numbers, and the effect-switch table of section 3.
//
// Expected values come from spectral_oracle.h (own CSV reader, long double Planck,
// trapezoid or fine Simpson sums) or from exact identities; the code's XYZ carry
// K_m = 683 lm/W, the oracles do not, so code results are divided by 683.
//
// Measured relative errors of the default 128-node quadrature (a piecewise-linear
// interpolant of L' through nodes 3.7 nm apart, integrated exactly against the CMFs),
// against the 1 nm trapezoid of the reference recipe:
//   rest frame 2800 / 6500 / 10000 K: <= 1.6e-5 in X, Y and 1.25e-4 in Z (2800 K);
//   T/D for D in [0.05, 1]: <= 1.2e-4;  D = 2: <= 1.3e-3;  D = 3: <= 3.0e-3;
//   D = 5, 10, 20 (T/D down to 140 K, deep Wien tail): 0.3 % to 7 % (Z at 2800 K, D = 20).
// The error falls as h^2 (x16 per 4x nodes) toward the fine Simpson oracle.
#include "relray/spectral/observed.h"
#include "support/spectral_fixtures.h"
#include "support/spectral_oracle.h"

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

namespace {

namespace o = relray_test::spectral;
using o::cmf;
using o::q128;
using namespace relray::spectral;
using relray::relativity::Effects;

using o::fx;
const Effects kFull = fx(true, true);

// Largest relative component error of code XYZ (with 683) against an oracle (without).
double worst_rel(const glm::dvec3& code, const std::array<long double, 3>& oracle, long double scale = 1.0L) {
  double w = 0.0;
  for (int k = 0; k < 3; ++k)
    w = std::max(w, o::rel_err(code[k] / 683.0, double(oracle[size_t(k)] * scale)));
  return w;
}

// data/reference_values.md: blackbody XYZ at rest (no 683 factor).
struct RefRow {
  double T, X, Y, Z;
};
const RefRow kRef[] = {{2800, 26790.066, 24227.197, 8271.5678},
                       {6500, 4358133.2, 4498563.7, 5043690.1},
                       {10000, 18899498, 19415005, 29031266}};

// Sanity of the oracle itself: our trapezoid reproduces the independent table to 1e-7.
TEST(ObservedPlanck, OwnTrapezoidOracleMatchesReferenceTable) {
  for (const RefRow& r : kRef) {
    const auto m = o::blackbody_xyz(r.T);
    EXPECT_NEAR(double(m[0]) / r.X, 1.0, 1e-7) << r.T;
    EXPECT_NEAR(double(m[1]) / r.Y, 1.0, 1e-7) << r.T;
    EXPECT_NEAR(double(m[2]) / r.Z, 1.0, 1e-7) << r.T;
  }
}

// Rest-frame XYZ against data/reference_values.md. 128 nodes: measured <= 1.25e-4 (Z, 2800 K),
// tolerance 3e-4. 4096 nodes: the remaining ~1e-5 is the difference between the exact
// piecewise-linear product (code) and the 1 nm trapezoid (reference): tolerance 2e-5.
TEST(ObservedPlanck, RestFrameMatchesReferenceValues) {
  const SpectralQuadrature q4096(cmf(), 4096);
  for (const RefRow& r : kRef) {
    const std::array<long double, 3> ref = {r.X, r.Y, r.Z};
    for (const Effects& e : {kFull, fx(false, false), fx(true, false), fx(false, true)}) {
      EXPECT_LE(worst_rel(observed_xyz(PlanckSpectrum(r.T, 1.0), 1.0, e, q128()), ref), 3e-4) << r.T;
    }
    EXPECT_LE(worst_rel(observed_xyz(PlanckSpectrum(r.T, 1.0), 1.0, kFull, q4096), ref), 2e-5) << r.T;
    // More samples move toward the reference (measured at 2800 K, Z: 1.2e-4, 1.6e-5, 8.9e-6).
    double prev = 1.0;
    for (int N : {32, 128, 512, 2048}) {
      const double e =
          worst_rel(observed_xyz(PlanckSpectrum(r.T, 1.0), 1.0, kFull, SpectralQuadrature(cmf(), N)), ref);
      EXPECT_LT(e, prev) << "T " << r.T << " N " << N;
      prev = e;
    }
    // Chromaticity to the table's 8 digits, loosely (1e-5 absolute).
    const glm::dvec3 xyz = observed_xyz(PlanckSpectrum(r.T, 1.0), 1.0, kFull, q4096);
    const double s = xyz.x + xyz.y + xyz.z;
    const double sr = r.X + r.Y + r.Z;
    EXPECT_NEAR(xyz.x / s, r.X / sr, 1e-5);
    EXPECT_NEAR(xyz.y / s, r.Y / sr, 1e-5);
  }
}

// Oracle 5: full effects, observed XYZ of Planck(T) at D = XYZ of Planck(T/D) at rest.
// Honest tolerances from the measurements in the header comment: 5e-4 for D <= 1,
// 0.5 % for D = 2, 3 (T/D >= 933 K).
TEST(ObservedPlanck, TemperatureOverDopplerAt128Samples) {
  for (double T : {2800.0, 6500.0}) {
    for (double D : {0.05, 0.1, 0.3, 0.5, 0.9, 1.0, 1.1, 2.0, 3.0}) {
      const auto expected = o::blackbody_xyz((long double)T / D);
      const double tol = D <= 1.0 ? 5e-4 : 5e-3;
      EXPECT_LE(worst_rel(observed_xyz(PlanckSpectrum(T, 1.0), D, kFull, q128()), expected), tol)
          << "T " << T << " D " << D;
      // The scale factor is linear.
      EXPECT_LE(worst_rel(observed_xyz(PlanckSpectrum(T, 2.5), D, kFull, q128()), expected, 2.5L), tol);
    }
  }
}

// Oracle 5 convergence: with more nodes the quadrature converges (as h^2) to the exact
// integral against the linearly interpolated CMFs (fine Simpson oracle), including the
// strongly redshifted cases where 128 nodes are off by up to 7 %.
TEST(ObservedPlanck, TemperatureOverDopplerConvergesWithSamples) {
  const SpectralQuadrature q512(cmf(), 512), q4096(cmf(), 4096);
  for (double T : {2800.0, 6500.0}) {
    for (double D : {0.05, 1.0, 3.0, 5.0, 10.0, 20.0}) {
      const long double Tp = (long double)T / D;
      const auto fine = o::CieTable::get().fine_xyz([Tp](long double l) { return o::planck(l, Tp); });
      const double e128 = worst_rel(observed_xyz(PlanckSpectrum(T, 1.0), D, kFull, q128()), fine);
      const double e512 = worst_rel(observed_xyz(PlanckSpectrum(T, 1.0), D, kFull, q512), fine);
      const double e4096 = worst_rel(observed_xyz(PlanckSpectrum(T, 1.0), D, kFull, q4096), fine);
      EXPECT_LT(e128, 0.1) << "T " << T << " D " << D;
      EXPECT_LT(e512, e128 / 10) << "T " << T << " D " << D;  // h^2 predicts / 16
      EXPECT_LT(e4096, e512 / 20) << "T " << T << " D " << D; // h^2 predicts / 64
      EXPECT_LT(e4096, 1e-4) << "T " << T << " D " << D;
    }
  }
}

// Oracle 5 for a grey Lambertian surface lit by a Planck source: rho * XYZ(T/D) (times
// the constant geometric factor, here `scale`).
TEST(ObservedPlanck, GreyLambertianTimesPlanck) {
  for (double rho : {0.18, 0.8}) {
    const ProductSpectrum s(std::make_shared<ConstantSpectrum>(rho),
                            std::make_shared<PlanckSpectrum>(2800.0, 1.0), 0.25);
    for (double D : {0.2294, 0.5, 1.0, 2.0}) {
      const auto expected = o::blackbody_xyz(2800.0L / D);
      const double tol = D <= 1.0 ? 5e-4 : 5e-3;
      EXPECT_LE(worst_rel(observed_xyz(s, D, kFull, q128()), expected, 0.25L * rho), tol) << D;
    }
  }
}

// Oracle 11 (paper figure 7): grey Lambertian scene lit by 2800 K, head-on at beta = 0.9:
// D = sqrt(0.1/1.9), looks like T/D = 12205 K, about three orders of magnitude brighter.
TEST(ObservedPlanck, PaperFigureSevenHeadOn) {
  const double D = std::sqrt(0.1 / 1.9);
  EXPECT_NEAR(2800.0 / D, 12205.0, 1.0);
  const ProductSpectrum s(std::make_shared<ConstantSpectrum>(0.5),
                          std::make_shared<PlanckSpectrum>(2800.0, 1.0), 1.0);
  const double ratio = observed_xyz(s, D, kFull, q128()).y / observed_xyz(s, 1.0, kFull, q128()).y;
  const long double expected = o::blackbody_xyz(2800.0L / D)[1] / o::blackbody_xyz(2800.0L)[1];
  EXPECT_NEAR(ratio / double(expected), 1.0, 5e-4);
  EXPECT_GT(ratio, 300.0);
  EXPECT_LT(ratio, 3000.0);
}

// Oracle 6: Rayleigh-Jeans, observed XYZ = D^-1 * rest XYZ with full effects (an exact
// pointwise identity, D^-5 * 2ckT (lambda'/D)^-4 = D^-1 L(lambda'), so the same quadrature
// nodes give it to rounding). Same colour. The rest XYZ itself against our trapezoid of
// 2ckT lambda^-4 (measured 1.2e-4 at 128 nodes).
TEST(ObservedRayleighJeans, FullEffectsScaleByInverseD) {
  const RayleighJeansSpectrum rj(6500.0, 1.0);
  const glm::dvec3 rest = observed_xyz(rj, 1.0, kFull, q128());
  const auto oracle =
      o::CieTable::get().trapezoid_xyz([](long double l) { return o::rayleigh_jeans(l, 6500.0L); });
  EXPECT_LE(worst_rel(rest, oracle), 3e-4);
  for (double D : {0.05, 0.3, 1.0, 3.0, 20.0}) {
    const glm::dvec3 got = observed_xyz(rj, D, kFull, q128());
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(got[k] / (rest[k] / D), 1.0, 1e-13) << "D " << D << " c " << k;
    EXPECT_LE(worst_rel(got, oracle, 1.0L / D), 3e-4) << D;
    // Other switch settings, also exact: Doppler only L(l'/D) = D^4 L(l'); searchlight
    // only D^-4 L(l'); neither L(l').
    const glm::dvec3 dop = observed_xyz(rj, D, fx(true, false), q128());
    const glm::dvec3 sea = observed_xyz(rj, D, fx(false, true), q128());
    const glm::dvec3 none = observed_xyz(rj, D, fx(false, false), q128());
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(dop[k] / (rest[k] * std::pow(D, 4)), 1.0, 1e-13) << D;
      EXPECT_NEAR(sea[k] / (rest[k] * std::pow(D, -4)), 1.0, 1e-13) << D;
      EXPECT_NEAR(none[k] / rest[k], 1.0, 1e-15) << D;
    }
  }
}

// A spectrum linear in wavelength, L = p + q lambda (positive on every range used). Its
// Doppler-shifted form L(lambda'/D) is linear in lambda' too, so the quadrature is exact
// and the fine oracle with 2 Simpson pieces per nm (exact for linear x linear) must agree
// to rounding: this pins the effect-switch table of docs/physics.md section 3 exactly.
class LinearSpectrum final : public SmoothSpectrum {
public:
  double value(double l) const override { return 3.0e9 + 2.0e15 * l; }
  std::string describe() const override { return "linear test spectrum"; }
};

TEST(ObservedSmooth, EffectSwitchTableIsExactForLinearSpectra) {
  const LinearSpectrum s;
  auto L = [](long double l) { return 3.0e9L + 2.0e15L * l; };
  for (double D : {0.37, 1.0, 1.9}) {
    const long double Dl = D;
    const auto plain = o::CieTable::get().fine_xyz(L, 2);
    const auto shifted = o::CieTable::get().fine_xyz([&](long double l) { return L(l / Dl); }, 2);
    struct Row {
      bool dop, sea;
      const std::array<long double, 3>* base;
      long double factor;
    };
    const Row rows[] = {{false, false, &plain, 1.0L},
                        {true, false, &shifted, 1.0L},
                        {false, true, &plain, std::pow(Dl, -4.0L)},
                        {true, true, &shifted, std::pow(Dl, -5.0L)}};
    for (const Row& r : rows) {
      for (bool aberr : {true, false}) { // aberration does not enter the spectrum
        const glm::dvec3 got = observed_xyz(s, D, fx(r.dop, r.sea, aberr), q128());
        EXPECT_LE(worst_rel(got, *r.base, r.factor), 1e-12)
            << "D " << D << " dop " << r.dop << " sea " << r.sea;
      }
      const SmoothTransform t = smooth_transform(D, fx(r.dop, r.sea));
      EXPECT_NEAR(t.arg_scale, r.dop ? 1.0 / D : 1.0, 1e-15);
      EXPECT_NEAR(t.factor / double(r.factor), 1.0, 1e-15);
    }
  }
}

// The same table for Planck, via B(l'/D, T) = D^5 B(l', T/D): Doppler only gives
// D^5 XYZ(T/D), searchlight only D^-4 XYZ(T), neither XYZ(T) (128-node tolerances).
TEST(ObservedSmooth, EffectSwitchTableForPlanck) {
  const PlanckSpectrum p(6500.0, 1.0);
  const auto rest = o::blackbody_xyz(6500.0L);
  for (double D : {0.5, 0.8, 1.25}) {
    const long double Dl = D;
    const auto shifted = o::blackbody_xyz(6500.0L / Dl);
    EXPECT_LE(worst_rel(observed_xyz(p, D, fx(true, false), q128()), shifted, std::pow(Dl, 5.0L)), 5e-4) << D;
    EXPECT_LE(worst_rel(observed_xyz(p, D, fx(false, true), q128()), rest, std::pow(Dl, -4.0L)), 5e-4) << D;
    EXPECT_LE(worst_rel(observed_xyz(p, D, fx(false, false), q128()), rest), 5e-4) << D;
  }
}

// Equal-energy white (a constant spectrum) is x = y = 1/3 up to the CMF table's own
// imbalance (its column sums differ in the 4th digit). A constant stays constant under
// the Doppler shift, so Doppler-only changes nothing.
TEST(ObservedSmooth, EqualEnergyWhite) {
  const ConstantSpectrum c(1.0);
  for (double D : {0.3, 1.0, 4.0}) {
    const glm::dvec3 xyz = observed_xyz(c, D, fx(true, false), q128());
    const double s = xyz.x + xyz.y + xyz.z;
    EXPECT_NEAR(xyz.x / s, 1.0 / 3.0, 1e-3);
    EXPECT_NEAR(xyz.y / s, 1.0 / 3.0, 1e-3);
    // Exact: the interpolant of a constant is the constant; the trapezoid oracle is not
    // exact for the CMF alone, so compare with the exact piecewise-linear integral.
    const auto exact = o::CieTable::get().fine_xyz([](long double) { return 1.0L; }, 2);
    EXPECT_LE(worst_rel(xyz, exact), 1e-12);
  }
}

} // namespace
