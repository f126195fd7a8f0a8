// Unit conventions at the edges (docs/physics.md section 1): c = 1, lengths in scene units,
// proper acceleration in 1/length.
#pragma once

namespace relray::relativity {

inline constexpr double kSpeedOfLight = 299792458.0; // m/s, exact (SI)
inline constexpr double kStandardGravity = 9.80665;  // m/s^2, exact (CGPM 1901)

// Proper acceleration a (m/s^2) as a / c^2 in 1/m.
constexpr double acceleration_per_metre(double a_si) { return a_si / (kSpeedOfLight * kSpeedOfLight); }

} // namespace relray::relativity
