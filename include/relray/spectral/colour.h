// Colour spaces: XYZ to scene-linear Rec.709 / sRGB primaries with D65 white
// (docs/physics.md section 4). Out-of-gamut values are kept (negative components allowed).
#pragma once

#include <array>
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace relray::spectral {

// Chromaticities of the output space, as OpenEXR's `chromaticities` attribute wants
// them: red, green, blue, white (x, y) pairs.
inline constexpr std::array<double, 8> kRec709Chromaticities = {0.64, 0.33, 0.30,   0.60,
                                                                0.15, 0.06, 0.3127, 0.3290};

// The XYZ -> linear Rec.709 matrix derived from those primaries and white.
glm::dmat3 xyz_to_rec709_matrix();
glm::dvec3 xyz_to_rec709(const glm::dvec3& xyz);
glm::dvec3 rec709_to_xyz(const glm::dvec3& rgb);

// (x, y) chromaticity; (0, 0) for black.
glm::dvec2 chromaticity(const glm::dvec3& xyz);

} // namespace relray::spectral
