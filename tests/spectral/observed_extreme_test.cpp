// Oracles 5 and 6 at extreme Doppler factors. docs/physics.md section 2 promises finite,
// accurate aberration up to eta ~ 700, and a ray along the motion has D = e^-eta, so the
// renderer hands observed_xyz factors from ~1e-304 to ~1e304. Where the exact observed
// value is a normal double the result must be finite and correct, not inf or NaN:
//  - Planck (oracle 5): XYZ(T/D); for T/D >> 1e10 K the visible band is deep in the
//    Rayleigh-Jeans regime (x = hc/(lambda k T/D) < 1e-15), so the oracle is
//    2 c k (T/D) * integral cmf lambda^-4, times K_m: ~4e14 / D cd/m^2 for T = 6500 K,
//    finite for D >~ 1e-294.
//  - Rayleigh-Jeans (oracle 6): D^-1 * rest XYZ for every D.
// Tolerance 3e-4: the 128-node quadrature error of a lambda^-4 spectrum (measured 1.2e-4).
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

// Rayleigh-Jeans XYZ (no 683) of temperature T: 2ckT * integral cmf lambda^-4.
std::array<long double, 3> rj_xyz(long double T) {
  return o::CieTable::get().trapezoid_xyz([T](long double l) { return o::rayleigh_jeans(l, T); });
}

void expect_close(const glm::dvec3& code, const std::array<long double, 3>& oracle, double tol, double D) {
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(std::isfinite(code[k])) << "D = " << D << ": component " << k << " is " << code[k]
                                        << ", expected " << double(683.0L * oracle[size_t(k)]);
    EXPECT_NEAR(code[k] / double(683.0L * oracle[size_t(k)]), 1.0, tol) << "D = " << D << " component " << k;
  }
}

// Oracle 5, strong blueshift. D = 1e-20 .. 1e-60 work. At D = 1e-62 (eta ~ 143) the
// factor D^-5 computed in smooth_transform overflows to inf (result inf, expected X ~
// 4.3e72), and from D ~ 3e-68 (eta ~ 155) planck_radiance(lambda'/D) also returns 0
// because lambda^5 overflows, so the product is inf * 0 = NaN (expected X ~ 4.3e80 at
// D = 1e-70 ... 4.3e260 at D = 1e-250, eta ~ 576).
TEST(ObservedExtremeDoppler, PlanckBlueshiftIsTemperatureOverD) {
  for (double D : {1e-20, 1e-40, 1e-60, 1e-62, 1e-70, 1e-100, 1e-200, 1e-250}) {
    const long double Tp = 6500.0L / D;
    ASSERT_LT(o::kH * o::kC / (360e-9L * o::kK * Tp), 1e-15L); // Rayleigh-Jeans regime
    expect_close(observed_xyz(PlanckSpectrum(6500.0, 1.0), D, relray::relativity::Effects{}, q128()),
                 rj_xyz(Tp), 3e-4, D);
  }
}

// Oracle 5, strong redshift: T/D -> 0, the exact value underflows to 0; it must be 0, not
// NaN.
TEST(ObservedExtremeDoppler, PlanckRedshiftGoesToZero) {
  for (double D : {1e3, 1e20, 1e80, 1e200, 1e304}) {
    const glm::dvec3 xyz =
        observed_xyz(PlanckSpectrum(6500.0, 1.0), D, relray::relativity::Effects{}, q128());
    EXPECT_EQ(xyz, glm::dvec3(0.0)) << D;
  }
}

// Oracle 6 at extreme D in both directions: D^-1 * rest XYZ, an exact identity. Fails
// today for D = 1e-70, 1e-80 (D^-5 overflows: inf), 1e-250 (inf * 0 = NaN), for
// D = 1e70 (D^-5 underflows to 0 although D^-1 * rest ~ 4e-60 is normal: result 0) and
// for D = 1e80, 1e250 ((lambda'/D)^-4 overflows to inf too: 0 * inf = NaN). D = 1e+-60 pass.
TEST(ObservedExtremeDoppler, RayleighJeansIsInverseDEverywhere) {
  const auto rest = rj_xyz(6500.0L);
  for (double D : {1e-60, 1e-70, 1e-80, 1e-250, 1e60, 1e70, 1e80, 1e250}) {
    std::array<long double, 3> expected = rest;
    for (long double& c : expected)
      c /= D;
    expect_close(observed_xyz(RayleighJeansSpectrum(6500.0, 1.0), D, relray::relativity::Effects{}, q128()),
                 expected, 3e-4, D);
  }
}

} // namespace
