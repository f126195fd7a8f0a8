// Effects::radiance_exponent against what the switches mean for the radiance integrated
// over wavelength (docs/physics.md section 3): the searchlight scales it by D^-4, nothing
// else changes it. Observed per unit wavelength, L'(lambda') = D^p L(lambda' / D), whose
// integral over lambda' is D^(p + 1) times the rest one when Doppler shifts the argument
// (lambda' = D lambda) and D^p times it when not.
#include "relray/relativity/effects.h"

#include <gtest/gtest.h>

namespace relray::relativity {
namespace {

TEST(EffectSwitches, RadianceExponentGivesTheIntegratedRadianceItsSearchlightFactor) {
  for (bool aberration : {false, true})
    for (bool doppler : {false, true})
      for (bool searchlight : {false, true}) {
        const Effects fx{aberration, doppler, searchlight};
        const int integrated = fx.radiance_exponent() + (doppler ? 1 : 0);
        EXPECT_EQ(integrated, searchlight ? -4 : 0) << fx.to_string();
      }
}

} // namespace
} // namespace relray::relativity
