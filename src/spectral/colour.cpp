#include "relray/spectral/colour.h"

#include <glm/matrix.hpp>

namespace relray::spectral {

namespace {
// Standard derivation: columns of M (RGB -> XYZ) are the primaries' XYZ scaled so that
// RGB = (1, 1, 1) maps to the white point with Y = 1.
glm::dmat3 rec709_to_xyz_matrix() {
  const auto& c = kRec709Chromaticities;
  auto xyz_of = [](double x, double y) { return glm::dvec3(x / y, 1.0, (1.0 - x - y) / y); };
  const glm::dmat3 p(xyz_of(c[0], c[1]), xyz_of(c[2], c[3]), xyz_of(c[4], c[5])); // columns
  const glm::dvec3 w = xyz_of(c[6], c[7]);
  const glm::dvec3 s = glm::inverse(p) * w;
  return glm::dmat3(p[0] * s.x, p[1] * s.y, p[2] * s.z);
}
} // namespace

glm::dmat3 xyz_to_rec709_matrix() { return glm::inverse(rec709_to_xyz_matrix()); }

glm::dvec3 xyz_to_rec709(const glm::dvec3& xyz) { return xyz_to_rec709_matrix() * xyz; }

glm::dvec3 rec709_to_xyz(const glm::dvec3& rgb) { return rec709_to_xyz_matrix() * rgb; }

glm::dvec2 chromaticity(const glm::dvec3& xyz) {
  const double s = xyz.x + xyz.y + xyz.z;
  if (s == 0.0) return glm::dvec2(0.0);
  return glm::dvec2(xyz.x / s, xyz.y / s);
}

} // namespace relray::spectral
