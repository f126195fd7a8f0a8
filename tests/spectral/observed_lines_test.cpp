// Line spectra (docs/physics.md section 3, the paper's eq. 9-13; oracle 7): the observed
// tristimulus values are exact sums, X = D^-4 sum_i a_i xbar(D lambda_i) with full
// effects, no quadrature. Expected values use our own CSV reader with linear
// interpolation (spectral_oracle.h) and the data/reference_values.md line-spectrum numbers.
#include "relray/spectral/observed.h"
#include "support/spectral_fixtures.h"
#include "support/spectral_oracle.h"

#include <cmath>

#include <gtest/gtest.h>

namespace {

namespace o = relray_test::spectral;
using o::cmf;
using o::q128;
using namespace relray::spectral;
using relray::relativity::Effects;

using o::fx;

LineSpectrum three_lines() { return LineSpectrum{{{435e-9, 1.0}, {545e-9, 1.0}, {700e-9, 1.0}}}; }

// Oracle sum: weight_factor * sum_i a_i cmf(shift * lambda_i) (no 683).
std::array<long double, 3> line_sum(const LineSpectrum& s, long double shift, long double weight_factor) {
  std::array<long double, 3> r{0, 0, 0};
  for (const SpectralLine& l : s.lines) {
    const auto c = o::CieTable::get().at_nm(shift * (long double)l.lambda_m * 1e9L);
    for (int k = 0; k < 3; ++k)
      r[size_t(k)] += weight_factor * l.weight * c[size_t(k)];
  }
  return r;
}

void expect_xyz(const glm::dvec3& code, const std::array<long double, 3>& oracle, double tol,
                const char* what) {
  for (int k = 0; k < 3; ++k) {
    const double e = double(oracle[size_t(k)]);
    if (e == 0.0) {
      EXPECT_EQ(code[k], 0.0) << what << " component " << k;
    } else {
      EXPECT_NEAR(code[k] / 683.0 / e, 1.0, tol) << what << " component " << k;
    }
  }
}

// data/reference_values.md: unit peaks at 435, 545, 700 nm at rest,
// XYZ = (0.69955916, 1.001242, 1.63636) (the Z is given to 6 digits).
TEST(ObservedLines, RestFrameMatchesReferenceValues) {
  const glm::dvec3 xyz = observed_xyz(three_lines(), nullptr, 1.0, fx(true, true), cmf()) / 683.0;
  EXPECT_NEAR(xyz.x / 0.69955916, 1.0, 1e-7);
  EXPECT_NEAR(xyz.y / 1.001242, 1.0, 1e-6);
  EXPECT_NEAR(xyz.z / 1.63636, 1.0, 5e-6);
  const double s = xyz.x + xyz.y + xyz.z;
  EXPECT_NEAR(xyz.x / s, 0.20962702, 1e-7);
  EXPECT_NEAR(xyz.y / s, 0.30002806, 1e-7);
  // Our own reader agrees with the table too (sanity of the oracle used below).
  const auto mine = line_sum(three_lines(), 1.0L, 1.0L);
  EXPECT_NEAR(double(mine[0]) / 0.69955916, 1.0, 1e-7);
}

// Oracle 7 with full effects: peaks move to D lambda_i, weights D^-4. D values move lines
// between table samples (fractional nm), to the table ends, and out of it (-> 0).
TEST(ObservedLines, FullEffectsMovePeaksAndWeightDToMinusFour) {
  const LineSpectrum s = three_lines();
  for (double D : {0.3, 0.6, 0.8283, 0.9, 0.99, 1.01, 1.1, 1.2, 1.5223, 2.5}) {
    const long double Dl = D;
    const glm::dvec3 got = observed_xyz(s, nullptr, D, fx(true, true), cmf());
    expect_xyz(got, line_sum(s, Dl, std::pow(Dl, -4.0L)), 1e-12, "full");
  }
  // Far outside the CMF support every line vanishes: exactly zero.
  EXPECT_EQ(observed_xyz(s, nullptr, 1e-3, fx(true, true), cmf()), glm::dvec3(0.0));
  EXPECT_EQ(observed_xyz(s, nullptr, 10.0, fx(true, true), cmf()), glm::dvec3(0.0));
}

// A single line placed to land exactly on a table sample: X = D^-4 xbar(sample).
TEST(ObservedLines, LineLandsOnTableSample) {
  const double D = 0.8;
  const LineSpectrum s{{{693.75e-9, 2.0}}}; // 0.8 * 693.75 nm = 555 nm, ybar(555) = 1
  const glm::dvec3 got = observed_xyz(s, nullptr, D, fx(true, true), cmf()) / 683.0;
  EXPECT_NEAR(got.y / (2.0 * std::pow(D, -4.0)), 1.0, 1e-12);
}

// Effect-switch table for lines (observed.h / docs/physics.md section 3 applied to deltas):
// Doppler only: lines at D lambda_i with weight D (the Jacobian of delta(lambda'/D));
// searchlight only: at lambda_i with weight D^-4; neither: at lambda_i, weight 1.
// Aberration does not enter.
TEST(ObservedLines, EffectSwitchTable) {
  const LineSpectrum s{{{450e-9, 0.5}, {532.25e-9, 1.5}, {610e-9, 1.0}, {680.5e-9, 0.25}}};
  for (double D : {0.7, 0.95, 1.0, 1.05, 1.3}) {
    const long double Dl = D;
    for (bool aberr : {true, false}) {
      expect_xyz(observed_xyz(s, nullptr, D, fx(true, true, aberr), cmf()),
                 line_sum(s, Dl, std::pow(Dl, -4.0L)), 1e-12, "full");
      expect_xyz(observed_xyz(s, nullptr, D, fx(true, false, aberr), cmf()), line_sum(s, Dl, Dl), 1e-12,
                 "doppler only");
      expect_xyz(observed_xyz(s, nullptr, D, fx(false, true, aberr), cmf()),
                 line_sum(s, 1.0L, std::pow(Dl, -4.0L)), 1e-12, "searchlight only");
      expect_xyz(observed_xyz(s, nullptr, D, fx(false, false, aberr), cmf()), line_sum(s, 1.0L, 1.0L), 1e-12,
                 "none");
    }
  }
}

// A line reflectance lit by a smooth light: each weight is multiplied by the modulation at
// the world wavelength lambda_i (both at rest in S), before the shift.
TEST(ObservedLines, ModulationIsEvaluatedAtWorldWavelength) {
  const LineSpectrum s = three_lines();
  const PlanckSpectrum light(2800.0, 1e-13);
  for (double D : {0.75, 1.0, 1.2}) {
    const long double Dl = D;
    std::array<long double, 3> expected{0, 0, 0};
    for (const SpectralLine& l : s.lines) {
      const auto c = o::CieTable::get().at_nm(Dl * (long double)l.lambda_m * 1e9L);
      const long double a = l.weight * 1e-13L * o::planck(l.lambda_m, 2800.0L);
      for (int k = 0; k < 3; ++k)
        expected[size_t(k)] += std::pow(Dl, -4.0L) * a * c[size_t(k)];
    }
    expect_xyz(observed_xyz(s, &light, D, fx(true, true), cmf()), expected, 1e-12, "modulated");
  }
}

// luminous_integral of lines: K_m sum_i a_i ybar(lambda_i).
TEST(ObservedLines, LuminousIntegral) {
  const LineSpectrum s{{{435e-9, 1.0}, {545e-9, 3.0}, {555e-9, 0.5}}};
  const auto y = line_sum(s, 1.0L, 1.0L)[1];
  EXPECT_NEAR(luminous_integral(s, cmf()) / double(683.0L * y), 1.0, 1e-14);
  EXPECT_EQ(luminous_integral(LineSpectrum{}, cmf()), 0.0);
}

} // namespace
