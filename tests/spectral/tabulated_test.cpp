// Spectrum tables and the CIE illuminants (spectral/tabulated.h): linear interpolation,
// the three extrapolations, and illuminant A's formula against the CIE's published 5 nm
// table (data/cie_a_5nm.csv, read here with our own parser).
#include "relray/spectral/tabulated.h"

#include <cmath>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>

namespace relray::spectral {
namespace {

TEST(Tabulated, InterpolatesLinearlyAndExtrapolatesAsAsked) {
  const std::vector<double> l{400e-9, 500e-9, 700e-9}, v{1.0, 3.0, 2.0};
  const TabulatedSpectrum zero(l, v, Extrapolation::Zero, "t"), clamp(l, v, Extrapolation::Clamp, "t"),
      error(l, v, Extrapolation::Error, "t");
  for (const TabulatedSpectrum* s : {&zero, &clamp, &error}) {
    EXPECT_DOUBLE_EQ(s->value(400e-9), 1.0);
    EXPECT_DOUBLE_EQ(s->value(450e-9), 2.0);
    EXPECT_DOUBLE_EQ(s->value(500e-9), 3.0);
    EXPECT_DOUBLE_EQ(s->value(650e-9), 2.25);
    EXPECT_DOUBLE_EQ(s->value(700e-9), 2.0);
  }
  EXPECT_EQ(zero.value(399e-9), 0.0);
  EXPECT_EQ(zero.value(1e-3), 0.0);
  EXPECT_EQ(clamp.value(1e-12), 1.0);
  EXPECT_EQ(clamp.value(701e-9), 2.0);
  EXPECT_TRUE(std::isnan(error.value(701e-9)));
  EXPECT_DOUBLE_EQ(zero.scaled(4.0)->value(450e-9), 8.0);
  EXPECT_EQ(clamp.describe(), "t (3 rows, 400-700 nm, extrapolation clamp)");
  EXPECT_THROW(TabulatedSpectrum({400e-9, 400e-9}, {1, 1}, Extrapolation::Zero, "t"), std::invalid_argument);
  EXPECT_THROW(TabulatedSpectrum({400e-9, 500e-9}, {1, -1}, Extrapolation::Zero, "t"), std::invalid_argument);
  EXPECT_THROW(TabulatedSpectrum({400e-9}, {1}, Extrapolation::Zero, "t"), std::invalid_argument);
}

TEST(CieIlluminant, AMatchesThePublishedTable) {
  std::ifstream in(std::string(RELRAY_SOURCE_DIR) + "/data/cie_a_5nm.csv");
  ASSERT_TRUE(in);
  std::string line;
  std::getline(in, line);
  const CieIlluminantA a;
  int rows = 0;
  double worst = 0.0;
  while (std::getline(in, line)) {
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream s(line);
    double nm = 0, v = 0;
    if (!(s >> nm >> v)) continue;
    worst = std::max(worst, std::abs(a.value(nm * 1e-9) - v) / v);
    ++rows;
  }
  EXPECT_EQ(rows, 97);
  // The table is the formula printed to 6 significant digits: up to 5e-6 of rounding.
  EXPECT_LT(worst, 6e-6);
  EXPECT_DOUBLE_EQ(a.value(560e-9), 100.0);
  // Far beyond the table: finite, falling as lambda^-5 in the Wien tail towards 0, and
  // log_value agrees with value where both are representable.
  for (const double l : {1e-9, 1e-7, 1e-5, 1e-2})
    EXPECT_NEAR(a.log_value(l), std::log(a.value(l)), 1e-9 * std::abs(std::log(a.value(l))) + 1e-12) << l;
  EXPECT_EQ(a.value(1e-300), 0.0);
  EXPECT_TRUE(std::isfinite(a.log_value(1e-300)));
}

} // namespace
} // namespace relray::spectral
