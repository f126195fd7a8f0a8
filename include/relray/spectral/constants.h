// Physical constants (CODATA 2018 exact SI values) used by the spectral module.
#pragma once

namespace relray::spectral {

inline constexpr double kPlanck = 6.62607015e-34;  // h, J s
inline constexpr double kLightSpeed = 299792458.0; // c, m/s
inline constexpr double kBoltzmann = 1.380649e-23; // k, J/K
inline constexpr double kLuminousEfficacy = 683.0; // K_m, lm/W (docs/physics.md section 4)
inline constexpr double kNanometre = 1e-9;         // m

} // namespace relray::spectral
