// XYZ <-> linear Rec.709 / sRGB primaries, D65 white (docs/physics.md section 4). Oracles: the
// data/reference_values.md matrix and 2800 K colour, and the defining chromaticities of
// ITU-R BT.709 (primaries map to themselves, the white point to equal RGB).
#include "relray/spectral/colour.h"
#include "relray/spectral/observed.h"
#include "support/spectral_oracle.h"

#include <cmath>

#include <glm/matrix.hpp>
#include <gtest/gtest.h>

namespace {

namespace o = relray_test::spectral;
using namespace relray::spectral;

glm::dvec3 xyz_from_xy(double x, double y, double Y = 1.0) { return {x / y * Y, Y, (1.0 - x - y) / y * Y}; }

// data/reference_values.md, rows of M with RGB = M XYZ.
const double kM[3][3] = {{3.2409699, -1.5373832, -0.49861076},
                         {-0.96924364, 1.8759675, 0.041555057},
                         {0.05563008, -0.20397696, 1.0569715}};

TEST(Rec709Colour, MatrixMatchesReference) {
  const glm::dmat3 m = xyz_to_rec709_matrix(); // glm: m[column][row]
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(m[c][r], kM[r][c], 1e-6) << r << "," << c;
  // And xyz_to_rec709 applies it as RGB = M XYZ (not the transpose).
  const glm::dvec3 rgb = xyz_to_rec709(glm::dvec3(0.2, 0.5, 0.9));
  for (int r = 0; r < 3; ++r)
    EXPECT_NEAR(rgb[r], kM[r][0] * 0.2 + kM[r][1] * 0.5 + kM[r][2] * 0.9, 2e-6);
}

TEST(Rec709Colour, InverseAndDefiningChromaticities) {
  for (const glm::dvec3& v : {glm::dvec3(1, 0, 0), glm::dvec3(0.3, -0.2, 2.0), glm::dvec3(5, 6, 7)}) {
    const glm::dvec3 r = xyz_to_rec709(rec709_to_xyz(v));
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(r[k], v[k], 1e-14);
  }
  // BT.709 primaries R (0.64, 0.33), G (0.30, 0.60), B (0.15, 0.06), white D65 (0.3127, 0.3290).
  const double prim[3][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}};
  for (int i = 0; i < 3; ++i) {
    glm::dvec3 e(0.0);
    e[i] = 1.0;
    const glm::dvec2 xy = chromaticity(rec709_to_xyz(e));
    EXPECT_NEAR(xy.x, prim[i][0], 1e-14) << i;
    EXPECT_NEAR(xy.y, prim[i][1], 1e-14) << i;
  }
  const glm::dvec3 w = rec709_to_xyz(glm::dvec3(1.0));
  EXPECT_NEAR(w.y, 1.0, 1e-14); // white normalised to Y = 1
  EXPECT_NEAR(chromaticity(w).x, 0.3127, 1e-14);
  EXPECT_NEAR(chromaticity(w).y, 0.3290, 1e-14);
  // The Y row of RGB -> XYZ is the BT.709 luma weights 0.2126, 0.7152, 0.0722 (4 digits).
  EXPECT_NEAR(rec709_to_xyz(glm::dvec3(1, 0, 0)).y, 0.2126, 1e-4);
  EXPECT_NEAR(rec709_to_xyz(glm::dvec3(0, 1, 0)).y, 0.7152, 1e-4);
  EXPECT_NEAR(rec709_to_xyz(glm::dvec3(0, 0, 1)).y, 0.0722, 1e-4);
}

// D65 white (0.3127, 0.3290) with Y = 1 maps to RGB = (1, 1, 1); the data/reference_values.md
// 5 nm-SPD D65 chromaticity (0.31271107, 0.32900848) to equal RGB within 1e-4.
TEST(Rec709Colour, D65IsEqualRgb) {
  const glm::dvec3 rgb = xyz_to_rec709(xyz_from_xy(0.3127, 0.3290));
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(rgb[k], 1.0, 1e-12);
  const glm::dvec3 rgb2 = xyz_to_rec709(xyz_from_xy(0.31271107, 0.32900848));
  EXPECT_NEAR(rgb2.r / rgb2.g, 1.0, 1e-4);
  EXPECT_NEAR(rgb2.b / rgb2.g, 1.0, 1e-4);
  // Illuminant A is warm: R > G > B.
  const glm::dvec3 a = xyz_to_rec709(xyz_from_xy(0.44757143, 0.40744043));
  EXPECT_GT(a.r, a.g);
  EXPECT_GT(a.g, a.b);
}

// data/reference_values.md: 2800 K with Y = 1 is (1.876198, 0.81838023, 0.21840557) in linear
// Rec.709. Once from the reference XYZ (tests the matrix, 1e-4 relative per the brief;
// measured agreement is ~1e-7), once from the code's own 128-node XYZ (quadrature error
// 1.25e-4 in Z, see observed_test.cpp; tolerance 5e-4).
TEST(Rec709Colour, Blackbody2800K) {
  const glm::dvec3 expected(1.876198, 0.81838023, 0.21840557);
  const glm::dvec3 ref_xyz = glm::dvec3(26790.066, 24227.197, 8271.5678) / 24227.197;
  const glm::dvec3 rgb = xyz_to_rec709(ref_xyz);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(rgb[k] / expected[k], 1.0, 1e-4) << k;

  const ColorMatchingFunctions cmf =
      ColorMatchingFunctions::load(RELRAY_SOURCE_DIR "/data/cie1931_2deg_xyz_1nm.csv");
  const SpectralQuadrature q(cmf, 128);
  const glm::dvec3 xyz = observed_xyz(PlanckSpectrum(2800.0, 1.0), 1.0, relray::relativity::Effects{}, q);
  const glm::dvec3 rgb2 = xyz_to_rec709(xyz / xyz.y);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(rgb2[k] / expected[k], 1.0, 5e-4) << k;
  // And from our own trapezoid oracle.
  const auto m = o::blackbody_xyz(2800.0L);
  const glm::dvec3 rgb3 = xyz_to_rec709(glm::dvec3(double(m[0]), double(m[1]), double(m[2])) / double(m[1]));
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(rgb3[k] / expected[k], 1.0, 1e-6) << k;
}

TEST(Rec709Colour, Chromaticity) {
  EXPECT_EQ(chromaticity(glm::dvec3(0.0)), glm::dvec2(0.0));
  const glm::dvec2 c = chromaticity(glm::dvec3(1, 2, 3));
  EXPECT_NEAR(c.x, 1.0 / 6.0, 1e-16);
  EXPECT_NEAR(c.y, 2.0 / 6.0, 1e-16);
  // Out-of-gamut values are kept (negative components allowed): a spectral green.
  const glm::dvec3 g = xyz_to_rec709(xyz_from_xy(0.1, 0.8));
  EXPECT_LT(g.r, 0.0);
}

} // namespace
