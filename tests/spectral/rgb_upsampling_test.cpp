// RGB reflectance upsampling (spectral/rgb_upsampling.h; docs/physics.md section 3). The
// round trip is checked by an independent computation: the test reads the CIE 1931 table
// (support/spectral_oracle.h) and D65 (its own reader of data/cie_d65_5nm.csv), integrates
// rho D65 xbar... by the trapezoid rule, and maps XYZ to linear Rec.709 with the
// data/reference_values.md matrix, none of it relray's code.
#include "relray/spectral/observed.h"
#include "relray/spectral/rgb_upsampling.h"
#include "support/spectral_fixtures.h"
#include "support/spectral_oracle.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

namespace {

namespace o = relray_test::spectral;
using namespace relray::spectral;

// data/reference_values.md, rows of M with RGB = M XYZ.
const double kM[3][3] = {{3.2409699, -1.5373832, -0.49861076},
                         {-0.96924364, 1.8759675, 0.041555057},
                         {0.05563008, -0.20397696, 1.0569715}};

struct D65 {
  std::vector<long double> nm, v;
  static const D65& get() {
    static const D65 d = [] {
      D65 t;
      std::ifstream in(RELRAY_SOURCE_DIR "/data/cie_d65_5nm.csv");
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) {
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream s(line);
        long double a, b;
        if (s >> a >> b) {
          t.nm.push_back(a);
          t.v.push_back(b);
        }
      }
      return t;
    }();
    return d;
  }
  // Linear between rows, the end values beyond them (as the fit states).
  long double at(long double l) const {
    if (l <= nm.front()) return v.front();
    if (l >= nm.back()) return v.back();
    const size_t i = size_t((l - nm.front()) / 5.0L);
    const long double f = (l - nm[i]) / (nm[i + 1] - nm[i]);
    return v[i] + f * (v[i + 1] - v[i]);
  }
};

// Linear Rec.709 of reflectance rho under D65, white (rho = 1) normalised to Y = 1.
glm::dvec3 rgb_under_d65(const std::function<double(double nm)>& rho) {
  const D65& d = D65::get();
  const auto& t = o::CieTable::get();
  const auto xyz = t.trapezoid_xyz([&](long double l) { return rho(double(l * 1e9L)) * d.at(l * 1e9L); });
  const auto white = t.trapezoid_xyz([&](long double l) { return d.at(l * 1e9L); });
  glm::dvec3 rgb;
  for (int r = 0; r < 3; ++r)
    rgb[r] = double((kM[r][0] * xyz[0] + kM[r][1] * xyz[1] + kM[r][2] * xyz[2]) / white[1]);
  return rgb;
}

double max_abs(const glm::dvec3& a, const glm::dvec3& b) {
  return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
}

std::vector<glm::dvec3> grid11() {
  std::vector<glm::dvec3> g;
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j)
      for (int k = 0; k <= 10; ++k)
        g.emplace_back(i / 10.0, j / 10.0, k / 10.0);
  return g;
}

TEST(RgbUpsampling, SigmoidIsBoundedAndStable) {
  for (double x : {-1e300, -1e200, -1e20, -3.0, -1e-9, 0.0, 1e-9, 2.0, 1e20, 1e300}) {
    const double s = sigmoid(x);
    EXPECT_GE(s, 0.0) << x;
    EXPECT_LE(s, 1.0) << x;
    EXPECT_NEAR(sigmoid(x) + sigmoid(-x), 1.0, 1e-15) << x; // S(-x) = 1 - S(x)
  }
  EXPECT_EQ(sigmoid(0.0), 0.5);
  // No cancellation in the tail: S(-a) = (h - a) / (2 h) ~ 1 / (4 a^2) for large a.
  EXPECT_NEAR(sigmoid(-1e4) / (1.0 / (4e8)), 1.0, 1e-7);
  for (double y : {0.01, 0.3, 0.5, 0.77, 0.999})
    EXPECT_NEAR(sigmoid(inverse_sigmoid(y)), y, 1e-15) << y;
  EXPECT_EQ(sigmoid(inverse_sigmoid(0.0)), 0.0);
  EXPECT_EQ(sigmoid(inverse_sigmoid(1.0)), 1.0);
}

TEST(RgbUpsampling, FitRoundTripsTheGrid) {
  double worst = 0.0;
  glm::dvec3 worst_rgb(0.0);
  for (const glm::dvec3& rgb : grid11()) {
    const SigmoidPolynomial p = fit_rgb_reflectance(rgb);
    const double e = max_abs(rgb_under_d65([&](double nm) { return p(nm); }), rgb);
    if (e > worst) worst = e, worst_rgb = rgb;
    // Bounded at every wavelength, far outside the visible too.
    for (double nm : {1e-3, 100.0, 360.0, 555.0, 830.0, 5000.0, 1e6, 1e300}) {
      EXPECT_GE(p(nm), 0.0) << nm;
      EXPECT_LE(p(nm), 1.0) << nm;
    }
  }
  std::printf("fit round trip: max |rgb error| %.3g over the 11^3 grid (at %g %g %g)\n", worst, worst_rgb.x,
              worst_rgb.y, worst_rgb.z);
  EXPECT_LT(worst, 1e-3);
}

TEST(RgbUpsampling, GreyIsFlatAndWhiteIsOne) {
  for (double v : {0.0, 0.18, 0.5, 0.9, 1.0}) {
    const SigmoidPolynomial p = fit_rgb_reflectance(glm::dvec3(v));
    EXPECT_TRUE(p.is_flat()) << v;
    for (double nm : {100.0, 400.0, 550.0, 700.0, 5000.0})
      EXPECT_NEAR(p(nm), v, 1e-15) << v << " at " << nm;
    RgbReflectanceSpectrum s(p, glm::dvec3(v));
    ASSERT_TRUE(s.constant_value().has_value());
    EXPECT_NEAR(*s.constant_value(), v, 1e-15);
  }
  EXPECT_EQ(fit_rgb_reflectance(glm::dvec3(1.0))(550.0), 1.0);
  // White renders as white: rho = 1 under D65 is (1, 1, 1) up to D65's own chromaticity
  // (0.31271, 0.32901 against the Rec.709 white 0.3127, 0.3290).
  EXPECT_LT(max_abs(rgb_under_d65([](double) { return 1.0; }), glm::dvec3(1.0)), 1e-3);
}

TEST(RgbUpsampling, SpectrumWrapperIsTheModelInMetres) {
  const glm::dvec3 rgb(0.8, 0.3, 0.1);
  const SigmoidPolynomial p = fit_rgb_reflectance(rgb);
  RgbReflectanceSpectrum s(p, rgb);
  EXPECT_FALSE(s.constant_value().has_value());
  for (double nm : {380.0, 500.0, 650.0})
    EXPECT_NEAR(s.value(nm * 1e-9), p(nm), 1e-14);
  EXPECT_NEAR(s.scaled(0.5)->value(600e-9), 0.5 * p(600.0), 1e-16);
  // log_value stays finite where the value underflows (lambda'/D far from the visible).
  for (double l : {1e-12, 1e-3, 1e3})
    EXPECT_TRUE(std::isfinite(s.log_value(l)) || s.value(l) > 0.0) << l;
  EXPECT_NEAR(s.log_value(600e-9), std::log(s.value(600e-9)), 1e-13);
  EXPECT_NE(s.describe().find("rgb reflectance"), std::string::npos);
}

TEST(RgbUpsampling, OutOfRangeIsRefused) {
  EXPECT_THROW(fit_rgb_reflectance(glm::dvec3(1.1, 0.5, 0.5)), std::invalid_argument);
  EXPECT_THROW(fit_rgb_reflectance(glm::dvec3(-0.1, 0.5, 0.5)), std::invalid_argument);
  EXPECT_THROW(fit_rgb_reflectance(glm::dvec3(NAN, 0.5, 0.5)), std::invalid_argument);
}

TEST(RgbUpsampling, TableRoundTrip) {
  const RgbToSpectrumTable& table = RgbToSpectrumTable::shared();
  double worst_grid = 0.0, worst_random = 0.0;
  for (const glm::dvec3& rgb : grid11()) {
    const SigmoidPolynomial p = table.lookup(rgb);
    worst_grid = std::max(worst_grid, max_abs(rgb_under_d65([&](double nm) { return p(nm); }), rgb));
    for (double nm : {100.0, 5000.0}) {
      EXPECT_GE(p(nm), 0.0);
      EXPECT_LE(p(nm), 1.0);
    }
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 rgb(u(rng), u(rng), u(rng));
    const SigmoidPolynomial p = table.lookup(rgb);
    worst_random = std::max(worst_random, max_abs(rgb_under_d65([&](double nm) { return p(nm); }), rgb));
  }
  std::printf("table round trip: max |rgb error| %.3g over the 11^3 grid, %.3g over 2000 random colours\n",
              worst_grid, worst_random);
  // The bounds docs/physics.md section 3 states (measured: 2.3e-3 and 3.8e-3).
  EXPECT_LT(worst_grid, 1e-2);
  EXPECT_LT(worst_random, 1e-2);
}

// ---- The RGB white: Planck 6504 K with a visible-only correction (issue 25, item 1) ----

// xy of an XYZ.
std::array<double, 2> xy(double X, double Y, double Z) { return {X / (X + Y + Z), Y / (X + Y + Z)}; }

// At rest (the fit's 1 nm trapezoid, our own reader of the tables) the white has D65's XYZ,
// and its luminance is D65's.
TEST(RgbWhite, AtRestItHasD65sXyz) {
  const D65& d = D65::get();
  const auto& t = o::CieTable::get();
  const SpectrumPtr w = rgb_white_spectrum();
  const auto white = t.trapezoid_xyz([&](long double l) { return (long double)w->value(double(l)); });
  const auto d65 = t.trapezoid_xyz([&](long double l) { return d.at(l * 1e9L); });
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(double(white[size_t(k)] / d65[size_t(k)]), 1.0, 1e-5) << k;
}

// Outside 300-850 nm it is Planck 6504 K itself (to 1e-9): its tails are physical.
TEST(RgbWhite, ItsTailsArePlancksShape) {
  const SpectrumPtr w = rgb_white_spectrum();
  const double at = 560e-9;
  const double k = w->value(at) / double(o::planck(at, 6504.0L)); // the scale, with g(560 nm)
  const auto& a = static_cast<const RgbWhiteSpectrum&>(*w).coefficients();
  const double scale = k / std::exp(RgbWhiteSpectrum::correction(at, a));
  for (double nm : {100.0, 200.0, 300.0, 850.0, 1200.0, 3000.0, 1e5}) {
    const double l = nm * 1e-9;
    EXPECT_NEAR(w->value(l) / (scale * double(o::planck(l, 6504.0L))), 1.0, 1e-9) << nm;
    EXPECT_NEAR(w->log_value(l), std::log(w->value(l)), 1e-9) << nm;
  }
  // Inside the visible it corrects Planck by 5 % at most.
  for (double nm = 380; nm <= 780; nm += 10)
    EXPECT_LT(std::abs(RgbWhiteSpectrum::correction(nm * 1e-9, a)), 0.05) << nm;
}

// A white RGB emitter seen at D behaves like a 6504 K body seen at D, whose colour is that
// of Planck(6504 K / D) (oracle 5): at D = 0.7 within 0.01 in xy, brighter than at rest, and
// visible over D in [1e-6, 20] (redshifts beyond ~50 take the 6504 K Wien tail below
// double's range, as they do Planck's). Observed by relray's quadrature; the oracle is our
// own Planck integral.
TEST(RgbWhite, AWhiteEmitterSeenAtDIsA6504KBodySeenAtD) {
  const SpectrumPtr e = rgb_radiance_spectrum(glm::dvec3(1.0));
  const relray::relativity::Effects full = o::fx(true, true);
  const glm::dvec3 rest = observed_xyz(*e, 1.0, full, o::q128());
  EXPECT_NEAR(rest.y, 1.0, 1e-4); // 1 cd/m^2
  const auto r = xy(rest.x, rest.y, rest.z);
  EXPECT_NEAR(r[0], 0.31272, 2e-4);
  EXPECT_NEAR(r[1], 0.32903, 2e-4);
  for (double D : {0.7, 0.45, 0.3, 1.5, 2.0}) {
    const glm::dvec3 got = observed_xyz(*e, D, full, o::q128());
    const auto bb = o::blackbody_xyz(6504.0L / D);
    const auto want = xy(double(bb[0]), double(bb[1]), double(bb[2]));
    const auto g = xy(got.x, got.y, got.z);
    EXPECT_LT(std::hypot(g[0] - want[0], g[1] - want[1]), 0.01) << "D = " << D;
    if (D < 1) {
      EXPECT_GT(got.y, rest.y) << "D = " << D;
    }
  }
  for (double D : {1e-6, 1e-3, 0.1, 0.45, 5.0, 20.0}) {
    const glm::dvec3 got = observed_xyz(*e, D, full, o::q128());
    EXPECT_GT(got.y, 0.0) << "D = " << D;
    EXPECT_TRUE(std::isfinite(got.x) && std::isfinite(got.y) && std::isfinite(got.z)) << "D = " << D;
  }
}

// Coloured emitters: the luminance at rest is Y(rgb) exactly by the fit's sum (our own
// trapezoid), and the chromaticity within the residual docs/physics.md states (0.005 in
// xy; it was 0 with D65, which had no tails).
TEST(RgbWhite, ColouredEmittersKeepTheirLuminanceAndNearlyTheirChromaticity) {
  const auto& t = o::CieTable::get();
  for (const glm::dvec3 rgb :
       {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1), glm::dvec3(1, 1, 0),
        glm::dvec3(0, 1, 1), glm::dvec3(1, 0, 1), glm::dvec3(0.8, 0.3, 0.1), glm::dvec3(0.2, 0.5, 0.9),
        glm::dvec3(2.5, 2.5, 2.5)}) {
    const SpectrumPtr e = rgb_radiance_spectrum(rgb);
    const auto xyz = t.trapezoid_xyz([&](long double l) { return (long double)e->value(double(l)); });
    const double X = double(xyz[0]) * 683, Y = double(xyz[1]) * 683, Z = double(xyz[2]) * 683;
    // The colour's own XYZ (by the inverse of the reference matrix kM): its Y is the
    // luminance (0.2126 r + 0.7152 g + 0.0722 b to the matrix's digits).
    const glm::dmat3 m(kM[0][0], kM[1][0], kM[2][0], kM[0][1], kM[1][1], kM[2][1], kM[0][2], kM[1][2],
                       kM[2][2]);
    const glm::dvec3 want = glm::inverse(m) * rgb;
    EXPECT_NEAR(Y / want.y, 1.0, 1e-6) << rgb.x << " " << rgb.y << " " << rgb.z << ": Y " << Y;
    const auto a = xy(X, Y, Z), b = xy(want.x, want.y, want.z);
    EXPECT_LT(std::hypot(a[0] - b[0], a[1] - b[1]), 0.005) << rgb.x << " " << rgb.y << " " << rgb.z;
  }
}

} // namespace
