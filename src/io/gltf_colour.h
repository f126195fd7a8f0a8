// Internal to src/io (gltf_export.cpp): the glTF colours of relray spectra (docs/export.md):
// linear Rec.709 of a reflectance under D65, of an emitter's radiance, of a light's
// chromaticity, observed by the CIE 1931 observer.
#pragma once

#include "relray/scene/scene.h"

#include <glm/vec3.hpp>

namespace relray::io::detail {

// The reflectance's colour under CIE D65, linear Rec.709, clamped to [0, 1]: a grey value
// g gives (g, g, g) exactly, an rgb reflectance its fitted colour.
glm::dvec3 reflectance_rgb(const scene::SpectrumDesc& s);

// The radiance's colour, linear Rec.709 with Y = 0.2126 R + 0.7152 G + 0.0722 B its
// luminance in cd/m^2 (at unit scale), negative components clamped to 0.
glm::dvec3 radiance_rgb(const scene::SpectrumDesc& s);

// Its chromaticity: the colour divided by its largest component (white when black).
glm::dvec3 chromaticity_rgb(const glm::dvec3& rgb);

double luminance(const glm::dvec3& rgb);

} // namespace relray::io::detail
