// CIE 1931 colour-matching table, the wavelength quadrature built on it, and the
// luminous integral (docs/physics.md section 4). Oracles: our own CSV reader, the column sums
// and luminance in data/reference_values.md, and exact properties of the quadrature weights.
#include "relray/spectral/cmf.h"
#include "relray/spectral/observed.h"
#include "relray/spectral/quadrature.h"
#include "support/spectral_oracle.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

namespace {

namespace o = relray_test::spectral;
using namespace relray::spectral;

const std::string kCsv = RELRAY_SOURCE_DIR "/data/cie1931_2deg_xyz_1nm.csv";

const ColorMatchingFunctions& cmf() {
  static const ColorMatchingFunctions c = ColorMatchingFunctions::load(kCsv);
  return c;
}

TEST(CieTable, LoadsTheWholeTable) {
  const auto& rows = o::CieTable::get().rows();
  ASSERT_EQ(rows.size(), 471u); // 360..830 nm at 1 nm
  EXPECT_EQ(cmf().first_nm(), 360.0);
  EXPECT_EQ(cmf().last_nm(), 830.0);
  EXPECT_EQ(cmf().step_nm(), 1.0);
  ASSERT_EQ(cmf().samples().size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    // Our reader parses into long double; rounding that to double may differ by an ulp
    // from a direct decimal -> double conversion (double rounding), hence DOUBLE_EQ.
    EXPECT_DOUBLE_EQ(cmf().samples()[i].x, double(rows[i].x)) << rows[i].nm;
    EXPECT_DOUBLE_EQ(cmf().samples()[i].y, double(rows[i].y)) << rows[i].nm;
    EXPECT_DOUBLE_EQ(cmf().samples()[i].z, double(rows[i].z)) << rows[i].nm;
  }
  // The runtime lookup finds the same table.
  const ColorMatchingFunctions rt = ColorMatchingFunctions::load_cie1931();
  EXPECT_EQ(rt.samples().size(), rows.size());
  EXPECT_EQ(rt.samples()[195].y, 1.0);
}

// data/reference_values.md: plain 1 nm sums of the columns, and ybar(555) = 1 by definition.
TEST(CieTable, ColumnSumsAndPhotopicPeak) {
  long double sx = 0, sy = 0, sz = 0;
  for (const glm::dvec3& c : cmf().samples()) {
    sx += c.x;
    sy += c.y;
    sz += c.z;
  }
  EXPECT_NEAR(double(sx) / 106.86547, 1.0, 1e-7);
  EXPECT_NEAR(double(sy) / 106.85692, 1.0, 1e-7);
  EXPECT_NEAR(double(sz) / 106.89225, 1.0, 1e-7);
  EXPECT_EQ(cmf().at_nm(555.0).y, 1.0);
  for (double l = 360.0; l <= 830.0; l += 0.5)
    EXPECT_LE(cmf().at_nm(l).y, 1.0) << l;
}

// Linear interpolation between samples, zero outside [360, 830] (also for NaN).
TEST(CieTable, InterpolationAndSupport) {
  for (double l : {360.0, 360.25, 447.5, 554.9, 600.123, 829.5, 830.0}) {
    const auto e = o::CieTable::get().at_nm(l);
    const glm::dvec3 g = cmf().at_nm(l);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(g[k], double(e[size_t(k)]), 1e-15) << l;
  }
  for (double l : {359.999, 0.0, -5.0, 830.001, 1e6, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()})
    EXPECT_EQ(cmf().at_nm(l), glm::dvec3(0.0)) << l;
}

TEST(CieTable, MalformedFilesThrowWithFileName) {
  const std::filesystem::path dir = std::filesystem::path(RELRAY_TEST_TMP) / "spectral";
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    const std::filesystem::path p = dir / name;
    std::ofstream(p) << text;
    return p;
  };
  const std::filesystem::path bad[] = {
      write("no_header.csv", "360,1,2,3\n361,1,2,3\n"),
      write("bad_number.csv", "wavelength_nm,xbar,ybar,zbar\n360,1,2,3\n361,1,x,3\n"),
      write("uneven.csv", "wavelength_nm,xbar,ybar,zbar\n360,1,2,3\n361,1,2,3\n363,1,2,3\n"),
      write("one_row.csv", "wavelength_nm,xbar,ybar,zbar\n360,1,2,3\n"), dir / "does_not_exist.csv"};
  for (const auto& p : bad) {
    try {
      (void)ColorMatchingFunctions::load(p);
      ADD_FAILURE() << "no exception for " << p;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(p.filename().string()), std::string::npos) << e.what();
    }
  }
}

// Quadrature structure: N nodes from 360 to 830 nm; the weights of a constant spectrum
// sum to K_m * the exact integral of the piecewise-linear CMF (= 1 nm trapezoid of the
// table, exact for piecewise-linear functions), in metres.
TEST(SpectralQuadratureWeights, NodesAndExactForConstants) {
  const auto exact = o::CieTable::get().trapezoid_xyz([](long double) { return 1.0L; });
  for (int N : {2, 3, 16, 128, 471, 1000}) {
    const SpectralQuadrature q(cmf(), N);
    ASSERT_EQ(q.size(), N);
    EXPECT_NEAR(q.wavelengths_m().front(), 360e-9, 1e-20);
    EXPECT_NEAR(q.wavelengths_m().back(), 830e-9, 1e-20);
    EXPECT_NEAR(q.spacing_nm(), 470.0 / (N - 1), 1e-12);
    glm::dvec3 sum(0.0);
    for (const glm::dvec3& w : q.weights()) {
      sum += w;
      EXPECT_GE(w.x, 0.0);
      EXPECT_GE(w.y, 0.0);
      EXPECT_GE(w.z, 0.0);
    }
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(sum[k] / double(683.0L * exact[size_t(k)]), 1.0, 1e-12) << N;
  }
  EXPECT_THROW(SpectralQuadrature(cmf(), 1), std::invalid_argument);
  EXPECT_THROW(SpectralQuadrature(cmf(), 0), std::invalid_argument);
}

// Linear spectra are integrated exactly: first moment sum_j W_j lambda_j equals the exact
// integral of lambda * cmf(lambda) (Simpson per 1 nm piece, exact for quadratics).
TEST(SpectralQuadratureWeights, ExactForLinearSpectra) {
  const auto exact = o::CieTable::get().fine_xyz([](long double l) { return l; }, 2);
  for (int N : {2, 7, 128}) {
    const SpectralQuadrature q(cmf(), N);
    glm::dvec3 m(0.0);
    for (int j = 0; j < N; ++j)
      m += q.weights()[size_t(j)] * q.wavelengths_m()[size_t(j)];
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(m[k] / double(683.0L * exact[size_t(k)]), 1.0, 1e-12) << N;
  }
}

// data/reference_values.md: 2800 K luminance L_v = 683 * 24227.197 cd/m^2 (1 nm trapezoid,
// the same rule luminous_integral documents), and our own oracle at other T.
TEST(LuminousIntegral, PlanckMatchesReference) {
  EXPECT_NEAR(luminous_integral(PlanckSpectrum(2800.0, 1.0), cmf()) / (683.0 * 24227.197), 1.0, 1e-6);
  EXPECT_NEAR(luminous_integral(PlanckSpectrum(2800.0, 1.0), cmf()) / 1.6547176e7, 1.0, 1e-6);
  EXPECT_NEAR(luminous_integral(PlanckSpectrum(6500.0, 1.0), cmf()) / (683.0 * 4498563.7), 1.0, 1e-6);
  for (double T : {1000.0, 4000.0, 25000.0}) {
    const double expected = double(683.0L * o::blackbody_xyz(T)[1]);
    EXPECT_NEAR(luminous_integral(PlanckSpectrum(T, 3.0), cmf()) / (3.0 * expected), 1.0, 1e-12) << T;
  }
  EXPECT_NEAR(
      luminous_integral(ConstantSpectrum(2.0), cmf()) /
          double(2.0L * 683.0L * o::CieTable::get().trapezoid_xyz([](long double) { return 1.0L; })[1]),
      1.0, 1e-13);
}

} // namespace
