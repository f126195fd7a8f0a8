// Issue 9 item 2 through the real CLI: lights are normalised with the same wavelength
// quadrature that renders them, at the node count their computed error bound asks for
// (docs/physics.md section 4). A grey 0.8 facing a 1000 lux Planck light gives
// Y = 0.8 * 1000 / pi within 1e-3 at the default settings, and the colour is that of the
// independent fine integral (tests/support/spectral_oracle.h) within the printed bounds,
// also for a steep spectrum (2800 K seen redshifted to 200 K).
#include "e2e_util.h"
#include "support/spectral_oracle.h"

#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

namespace oracle = relray_test::spectral;

// Linear Rec.709 -> XYZ (the sRGB primaries and D65 white, IEC 61966-2-1).
const double kToXyz[3][3] = {{0.41239080, 0.35758434, 0.18048079},
                             {0.21263901, 0.71516868, 0.07219232},
                             {0.01933082, 0.11919478, 0.95053215}};

std::array<double, 3> xyz_of(const Exr& e, int x, int y) {
  const double rgb[3] = {e.at("R", x, y), e.at("G", x, y), e.at("B", x, y)};
  std::array<double, 3> out{};
  for (int i = 0; i < 3; ++i)
    out[size_t(i)] = kToXyz[i][0] * rgb[0] + kToXyz[i][1] * rgb[1] + kToXyz[i][2] * rgb[2];
  return out;
}

// Within the light's bound plus the term's (each <= 1e-3 of the largest component) and
// float rounding.
void expect_xyz_near(const std::array<double, 3>& got, const std::array<double, 3>& want,
                     const std::string& what) {
  const double scale = std::max({std::abs(want[0]), std::abs(want[1]), std::abs(want[2])});
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(got[size_t(k)], want[size_t(k)], 2e-3 * scale) << what << " component " << k;
}

std::string scene(double T, double eta) {
  std::ostringstream s;
  s.precision(17);
  // Looking straight down at the floor (normal +y), moving away from it (+y): the centre
  // ray looks against the motion, D = exp(eta) (docs/physics.md section 2).
  s << R"({ "format": "relray-scene/1",
  "camera": { "fov_deg": 1, "resolution": [3, 3], "position": [0, 1, 0], "forward": [0, -1, 0], "up": [0, 0, 1],
              "velocity": { "rapidity": )"
    << eta << R"(, "direction": [0, 1, 0] } },
  "lights": [ { "type": "directional", "direction_to_light": [0, 1, 0],
                "spectrum": { "planck": { "temperature_K": )"
    << T << R"( } }, "illuminance_lux": 1000 } ],
  "materials": { "g": { "type": "lambert", "reflectance": 0.8 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "g" } ],
  "render": { "spp": 4 },
  "output": { "exr": "out.exr" } })";
  return s.str();
}

// The expected XYZ: 0.8 / pi * E(lambda) seen at D, with E normalised to 1000 lux by the
// fine integral, XYZ = 0.8 / pi * 1000 * xyz(B(., T/D)) / Y(B(., T)) (all effects on:
// D^-5 B(lambda'/D, T) = B(lambda', T/D)).
std::array<double, 3> expected_xyz(double T, double D) {
  const auto& cie = oracle::CieTable::get();
  const auto rest = cie.fine_xyz([T](long double l) { return oracle::planck(l, T); }, 16);
  const long double Tp = T / D;
  const auto seen = cie.fine_xyz([Tp](long double l) { return oracle::planck(l, Tp); }, 16);
  const long double k = 0.8L / M_PI * 1000.0L / rest[1];
  return {double(k * seen[0]), double(k * seen[1]), double(k * seen[2])};
}

TEST(LightNormalisation, GreyFacingA1000LuxPlanckLightHasLuminance800OverPi) {
  for (double T : {30.0, 100.0, 300.0, 2800.0, 1e6}) {
    const auto dir = test_dir("norm_" + std::to_string(int(T)));
    const auto s = write_text(dir / "s.json", scene(T, 0.0));
    const RunResult r = run_relray("render " + s.string() + " -v");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("light 0 normalisation (D = 1): "), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("ABOVE TOLERANCE"), std::string::npos) << r.output;
    const Exr e = read_exr(dir / "out.exr");
    const std::array<double, 3> got = xyz_of(e, 1, 1);
    EXPECT_NEAR(got[1] / (800.0 / M_PI), 1.0, 1e-3) << T;
    std::printf("%g K: Y / (800/pi) - 1 = %.3g\n", T, got[1] / (800.0 / M_PI) - 1.0);
    // The colour, not only Y.
    expect_xyz_near(got, expected_xyz(T, 1.0), std::to_string(T) + " K");
  }
}

TEST(LightNormalisation, RedshiftedTo200KTheColourIsWithinTheBound) {
  const double D = 14.0; // 2800 K -> 200 K
  const auto dir = test_dir("norm_redshift");
  const auto s = write_text(dir / "s.json", scene(2800.0, std::log(D)));
  const RunResult r = run_relray("render " + s.string() + " -v");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(raised)"), std::string::npos) << r.output; // 128 nodes are not enough at 200 K
  EXPECT_EQ(r.output.find("ABOVE TOLERANCE"), std::string::npos) << r.output;
  const Exr e = read_exr(dir / "out.exr");
  expect_xyz_near(xyz_of(e, 1, 1), expected_xyz(2800.0, D), "200 K");
}

} // namespace
} // namespace relray::e2e
