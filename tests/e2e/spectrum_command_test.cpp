// `relray spectrum` through the real CLI, against independent numbers: Planck and CIE
// integrals written out in tests/support/spectral_oracle.h, and the CIE table itself.
#include "e2e_util.h"
#include "support/spectral_oracle.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <regex>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace {

using relray::e2e::run_relray;
using relray::e2e::test_dir;
using relray::e2e::write_text;
namespace oracle = relray_test::spectral;

struct Obs {
  double X = 0, Y = 0, Z = 0, x = 0, y = 0;
  double r = 0, g = 0, b = 0;
  int R = -1, G = -1, B = -1;
};

// Reads the block that starts with `label` ("rest" or "observed").
Obs parse_block(const std::string& out, const std::string& label) {
  const std::size_t at = out.find(label + " (D = ");
  if (at == std::string::npos) throw std::runtime_error("no " + label + " block in:\n" + out);
  Obs o;
  const std::size_t xyz = out.find("XYZ ", at);
  std::istringstream(out.substr(xyz + 4)) >> o.X >> o.Y >> o.Z;
  const std::size_t ch = out.find("chromaticity x ", at);
  if (ch == std::string::npos) throw std::runtime_error("no chromaticity in:\n" + out);
  std::string ylabel;
  std::istringstream(out.substr(ch + 15)) >> o.x >> ylabel >> o.y;
  const std::size_t lin = out.find("linear Rec.709 ", at);
  std::istringstream(out.substr(lin + 15)) >> o.r >> o.g >> o.b;
  const std::size_t s8 = out.find("sRGB 8-bit ", at);
  std::istringstream(out.substr(s8 + 11)) >> o.R >> o.G >> o.B;
  return o;
}

std::array<long double, 2> xy(const std::array<long double, 3>& v) {
  const long double s = v[0] + v[1] + v[2];
  return {v[0] / s, v[1] / s};
}

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s)
    n += c == '\n';
  return n;
}

TEST(SpectrumCommand, PlanckAtDopplerIsPlanckAtTOverD) {
  // docs/physics.md section 3: L'(lambda') = D^-5 B(lambda'/D, T) = B(lambda', T/D), so the
  // observed chromaticity is Planck's at T/D and Y(D)/Y(1) = Y_B(T/D) / Y_B(T).
  const double T = 5000.0;
  for (double D : {0.7, 1.3, 2.0}) {
    std::ostringstream arg;
    arg << "--doppler " << D;
    const auto r = run_relray("spectrum '{\"planck\": {\"temperature_K\": 5000}}' " + arg.str());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Obs rest = parse_block(r.output, "rest"), seen = parse_block(r.output, "observed");
    const auto rest_ref = oracle::blackbody_xyz(T), seen_ref = oracle::blackbody_xyz(T / D);
    const auto c_rest = xy(rest_ref), c_seen = xy(seen_ref);
    EXPECT_NEAR(rest.x, double(c_rest[0]), 1e-4) << D;
    EXPECT_NEAR(rest.y, double(c_rest[1]), 1e-4) << D;
    EXPECT_NEAR(seen.x, double(c_seen[0]), 1e-4) << D;
    EXPECT_NEAR(seen.y, double(c_seen[1]), 1e-4) << D;
    // Y in the spectrum's units times 683 lm/W.
    EXPECT_LT(oracle::rel_err(rest.Y, double(oracle::kKm * rest_ref[1])), 1e-3) << D;
    EXPECT_LT(oracle::rel_err(seen.Y / rest.Y, double(seen_ref[1] / rest_ref[1])), 1e-3) << D;
  }
}

TEST(SpectrumCommand, LineChromaticityIsTheCieTablesAtTheShiftedWavelength) {
  const oracle::CieTable& cie = oracle::CieTable::get();
  const auto r = run_relray("spectrum '{\"lines_nm\": [[545, 2]]}' --doppler 1.1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Obs rest = parse_block(r.output, "rest"), seen = parse_block(r.output, "observed");
  const auto a = xy(cie.at_nm(545.0L)), b = xy(cie.at_nm(599.5L));
  EXPECT_NEAR(rest.x, double(a[0]), 2e-6);
  EXPECT_NEAR(rest.y, double(a[1]), 2e-6);
  EXPECT_NEAR(seen.x, double(b[0]), 2e-6);
  EXPECT_NEAR(seen.y, double(b[1]), 2e-6);
  // A spectral colour is outside the Rec.709 gamut: its linear display colour has a
  // negative component, and the output says that it was clipped.
  EXPECT_LT(std::min({rest.r, rest.g, rest.b}), 0.0);
  EXPECT_NE(r.output.find("clipped to [0, 1]"), std::string::npos) << r.output;
  // A line of weight w (W sr^-1 m^-2) gives Y = 683 w ybar(lambda); observed, the weight
  // carries D^-4 (observed.h, eq. 11-13).
  EXPECT_LT(oracle::rel_err(rest.Y, double(683.0L * 2.0L * cie.at_nm(545.0L)[1])), 1e-9);
  EXPECT_LT(oracle::rel_err(seen.Y, double(683.0L * 2.0L * std::pow(1.1L, -4.0L) * cie.at_nm(599.5L)[1])),
            1e-9);
}

TEST(SpectrumCommand, GreyRadianceYAndD65DisplayWhite) {
  const oracle::CieTable& cie = oracle::CieTable::get();
  const auto r = run_relray("spectrum 1 --doppler 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double y1 = double(oracle::kKm * cie.trapezoid_xyz([](long double) { return 1.0L; })[1]);
  const Obs rest = parse_block(r.output, "rest"), seen = parse_block(r.output, "observed");
  EXPECT_LT(oracle::rel_err(rest.Y, y1), 1e-3);
  EXPECT_LT(oracle::rel_err(seen.Y / rest.Y, std::pow(2.0, -5.0)), 1e-6); // D^-5 of a constant

  // D65's chromaticity is Rec.709's white: linear (1, 1, 1) at Y = 1, sRGB 255 255 255.
  const auto d = run_relray("spectrum '{\"illuminant\": {\"name\": \"D65\", \"extrapolation\": \"zero\"}}'");
  ASSERT_EQ(d.exit_code, 0) << d.output;
  const Obs w = parse_block(d.output, "rest");
  EXPECT_NEAR(w.r, 1.0, 2e-3);
  EXPECT_NEAR(w.g, 1.0, 2e-3);
  EXPECT_NEAR(w.b, 1.0, 2e-3);
  EXPECT_GE(w.R, 254);
  EXPECT_GE(w.G, 254);
  EXPECT_GE(w.B, 254);
  EXPECT_EQ(d.output.find("clipped"), std::string::npos) << d.output;
  EXPECT_EQ(d.output.find("observed (D ="), std::string::npos); // rest only without --doppler
}

TEST(SpectrumCommand, SpecFromFileAndPlot) {
  const auto dir = test_dir("spectrum_plot");
  const auto spec = write_text(dir / "s.json", R"({"planck": {"temperature_K": 3000}})");
  const auto png = dir / "plot.png";
  const auto r = run_relray("spectrum " + spec.string() + " --doppler 0.8 -o " + png.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto in = OIIO::ImageInput::open(png.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_EQ(in->spec().width, 640);
  EXPECT_EQ(in->spec().height, 360);
  EXPECT_EQ(in->spec().nchannels, 3);
  std::vector<unsigned char> px(640 * 360 * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
  // White background, and both documented curve colours drawn.
  int white = 0, blue = 0, red = 0;
  for (std::size_t i = 0; i < px.size(); i += 3) {
    white += px[i] == 255 && px[i + 1] == 255 && px[i + 2] == 255;
    blue += px[i] == 0 && px[i + 1] == 90 && px[i + 2] == 200;
    red += px[i] == 220 && px[i + 1] == 40 && px[i + 2] == 30;
  }
  EXPECT_GT(white, 640 * 360 / 2);
  EXPECT_GT(blue, 400);
  EXPECT_GT(red, 400);
}

TEST(SpectrumCommand, BadInputsGiveOneLineAndNoFile) {
  const auto dir = test_dir("spectrum_bad");
  const auto png = dir / "plot.png";
  struct Case {
    std::string args, expect;
    int code = 1; // 2: a command-line error (a --doppler that is no D relray observes at)
  };
  const Case cases[] = {
      {"'{\"fluorescent\": {}}'", "spec argument: fluorescent: unknown spectrum type"},
      {"'{\"planck\": {\"temperature_K\": -1}}'", "spec argument: planck.temperature_K"},
      {"1 --doppler 0", "--doppler: expected a Doppler factor D from e^-700 (9.86e-305) to e^700 (1.01e304)",
       2},
      {"1 --doppler inf", "got 'inf'", 2},
      {"1 --doppler nan", "got 'nan'", 2},
      {"1 --doppler 1e-308", "got '1e-308'", 2},
      {"1 --doppler 2e304", "got '2e304'", 2},
      {"1 --doppler ''", "--doppler: expected a Doppler factor D, got an empty string", 2},
      {(dir / "missing.json").string(), "missing.json: cannot open the spectrum file"},
      {"'{\"table\": {\"values\": [[400, 1], [700, 1]], \"extrapolation\": \"error\"}}'",
       "spec argument: table: the table covers 400-700 nm with extrapolation \"error\""},
      {"'{\"table\": {\"values\": [[300, 1], [900, 1]], \"extrapolation\": \"error\"}}' --doppler 0.5",
       "needs world wavelengths 360-1660 nm"},
  };
  for (const Case& c : cases) {
    const auto r = run_relray("spectrum " + c.args + " -o " + png.string());
    EXPECT_EQ(r.exit_code, c.code) << c.args << "\n" << r.output;
    EXPECT_EQ(count_lines(r.output), 1) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(png)) << c.args;
  }
}

// Within the range, a grey emitter's D^-5 at D = 1e-64 leaves double: it is printed from
// its logarithms, which are exact: ln Y = ln Y(rest) + 5 ln(1e64) (docs/physics.md section 3).
TEST(SpectrumCommand, AnObservationBeyondDoublesRangeIsPrintedFromItsLogarithms) {
  const auto r = run_relray("spectrum 1 --doppler 1e-64");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch rest, seen;
  ASSERT_TRUE(std::regex_search(r.output, rest, std::regex("rest \\(D = 1\\): XYZ (\\S+) (\\S+) (\\S+)")))
      << r.output;
  ASSERT_TRUE(std::regex_search(r.output, seen, std::regex("ln X, ln Y, ln Z = (\\S+) (\\S+) (\\S+)")))
      << r.output;
  for (int c = 1; c <= 3; ++c)
    EXPECT_NEAR(std::stod(seen[c]), std::log(std::stod(rest[c])) + 5.0 * 64.0 * std::log(10.0), 1e-5) << c;
}

} // namespace
