// Effects::radiance_exponent against what the switches mean (docs/physics.md section 3).
// Observed per unit wavelength, L'(lambda') = D^p L(lambda' / D) with Doppler (the
// argument unshifted without it). The searchlight is the D^-4 of the radiance integrated
// over wavelength, whose integral over lambda' picks up the Jacobian D of
// lambda' = D lambda when Doppler shifts it; without the searchlight the values per unit
// wavelength are left as they are (Doppler alone only moves the spectrum).
#include "relray/relativity/effects.h"

#include <gtest/gtest.h>

namespace relray::relativity {
namespace {

TEST(EffectSwitches, RadianceExponentGivesTheIntegratedRadianceItsSearchlightFactor) {
  for (bool aberration : {false, true})
    for (bool doppler : {false, true})
      for (bool searchlight : {false, true}) {
        const Effects fx{aberration, doppler, searchlight};
        if (searchlight)
          EXPECT_EQ(fx.radiance_exponent() + (doppler ? 1 : 0), -4) << fx.to_string();
        else
          EXPECT_EQ(fx.radiance_exponent(), 0) << fx.to_string();
      }
}

} // namespace
} // namespace relray::relativity
