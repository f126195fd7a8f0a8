// Linear Rec.709 <-> XYZ for tests, from data/reference_values.md (derived outside this
// project from the sRGB primaries and the D65 white): the XYZ -> RGB matrix as written
// there, and its inverse by Cramer's rule in double, so that a test can take a pixel back
// to XYZ and its chromaticity without relray's own colour code.
#pragma once

#include <array>

namespace relray_test::rec709 {

inline constexpr double kXyzToRgb[3][3] = {{3.2409699, -1.5373832, -0.49861076},
                                           {-0.96924364, 1.8759675, 0.041555057},
                                           {0.05563008, -0.20397696, 1.0569715}};

inline double det3(const double (&a)[3][3]) {
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
         a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

// XYZ of a linear Rec.709 colour: kXyzToRgb^-1 rgb (each column of the matrix replaced by
// rgb in turn). Only one column holds rgb, so values up to the float maximum do not overflow.
inline std::array<double, 3> to_xyz(double r, double g, double b) {
  const double v[3] = {r, g, b};
  std::array<double, 3> out{};
  for (int c = 0; c < 3; ++c) {
    double a[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        a[i][j] = j == c ? v[i] : kXyzToRgb[i][j];
    out[size_t(c)] = det3(a) / det3(kXyzToRgb);
  }
  return out;
}

// The chromaticity (x, y) of a linear Rec.709 colour.
inline std::array<double, 2> chromaticity(double r, double g, double b) {
  const std::array<double, 3> xyz = to_xyz(r, g, b);
  const double s = xyz[0] + xyz[1] + xyz[2];
  return {xyz[0] / s, xyz[1] / s};
}

} // namespace relray_test::rec709
