// Issue 9 item 5 through the real CLI: the extreme cases give right pixels or a counted,
// documented clamp (docs/outputs.md). The expected values are computed here independently:
// D from the pinhole convention of docs/camera.md and the closed form
// D = exp(-eta) + sinh(eta) (1 - mu') (docs/physics.md section 2), colours from the shared
// trapezoid oracle over the CIE table (tests/support/spectral_oracle.h).
#include "e2e_util.h"
#include "support/rec709_reference.h"
#include "support/spectral_oracle.h"

#include <gtest/gtest.h>
#include <limits>

namespace relray::e2e {
namespace {

namespace oracle = relray_test::spectral;

// XYZ -> linear Rec.709 from data/reference_values.md (derived outside this project).
const double kM[3][3] = {{3.2409699, -1.5373832, -0.49861076},
                         {-0.96924364, 1.8759675, 0.041555057},
                         {0.05563008, -0.20397696, 1.0569715}};

std::array<double, 3> to_rgb(const std::array<long double, 3>& xyz, double scale) {
  std::array<double, 3> r{};
  for (int i = 0; i < 3; ++i)
    r[size_t(i)] = scale * double(kM[i][0] * xyz[0] + kM[i][1] * xyz[1] + kM[i][2] * xyz[2]);
  return r;
}

constexpr int kW = 9, kH = 33;
constexpr double kFov = 4.0;

// An infinite emitter floor (y = 0) seen from height 1, looking against the motion
// (camera forward -z, velocity +z): every observer direction below the horizon maps to a
// world direction below it (the perpendicular component is divided by D), so it must hit
// the floor however large eta is, even ~e^-eta below the horizon, ~e^eta units away.
std::string floor_scene(double eta, const std::string& spectrum, double scale) {
  std::ostringstream s;
  s.precision(17);
  s << R"({ "format": "relray-scene/1",
  "camera": { "fov_deg": )"
    << kFov << R"(, "resolution": [)" << kW << ", " << kH << R"(], "position": [0, 1, 0],
              "forward": [0, 0, -1], "up": [0, 1, 0],
              "velocity": { "rapidity": )"
    << eta << R"(, "direction": [0, 0, 1] } },
  "materials": { "floor": { "type": "emitter", "scale": )"
    << scale << R"(, "spectrum": )" << spectrum << R"( } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor" } ],
  "render": { "spp": 16 },
  "output": { "exr": "out.exr", "aovs": ["log_doppler", "object_id"] } })";
  return s.str();
}

// The analytic D at the centre of pixel (i, j).
double centre_doppler(double eta, int i, int j) {
  const PinholeConvention cam({0, 0, -1}, {0, 1, 0}, kFov, kW, kH);
  const std::array<double, 3> d = cam.dir(i + 0.5, j + 0.5);
  const double one_minus_mu = 1.0 - d[2]; // mu' = d'.n with n = +z; d[2] < 0: no cancellation
  return std::exp(-eta) + std::sinh(eta) * one_minus_mu;
}

struct FloorCase {
  double eta;
  bool planck; // Planck floor at T = 6000 K e^eta (T/D ~ 3000 K), else Rayleigh-Jeans
  double scale;
};

class AgainstTheMotion : public ::testing::TestWithParam<FloorCase> {};

TEST_P(AgainstTheMotion, EveryRowBelowTheHorizonHitsTheFloorWithItsTOverDColour) {
  const FloorCase fc = GetParam();
  const double T = fc.planck ? 6000.0 * std::exp(fc.eta) : 1e12;
  std::ostringstream spec;
  spec.precision(17);
  spec << (fc.planck ? R"({ "planck": { "temperature_K": )" : R"({ "rayleigh_jeans": { "temperature_K": )")
       << T << " } }";
  const auto dir = test_dir("floor_eta_" + std::to_string(int(fc.eta)));
  const auto s = write_text(dir / "s.json", floor_scene(fc.eta, spec.str(), fc.scale));
  const RunResult r = run_relray("render " + s.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Exr e = read_exr(dir / "out.exr");
  // Rows below the centre row (whose centre ray is parallel to the floor) lie below the
  // horizon; all of them, in every column, must hit the floor (object 0, written as id 1).
  int checked_colours = 0;
  for (int j = kH / 2 + 1; j < kH; ++j)
    for (int i = 0; i < kW; ++i) {
      ASSERT_EQ(e.at("object_id", i, j), 1.0f) << "eta " << fc.eta << " pixel " << i << "," << j;
      const double D = centre_doppler(fc.eta, i, j);
      // ln D is kept where D itself leaves float32 (eta = 300, 700).
      EXPECT_NEAR(e.at("doppler.lnD", i, j), std::log(D), 1e-6 * std::log(D)) << fc.eta;
      // The floor is a blackbody (or Rayleigh-Jeans source) of temperature T/D
      // (docs/physics.md section 3); beyond eta ~ 100 it is too dim for float32 (0).
      const long double Tp = (long double)T / D;
      const std::array<long double, 3> xyz =
          fc.planck ? oracle::blackbody_xyz(Tp) : oracle::CieTable::get().trapezoid_xyz([Tp](long double l) {
            return oracle::rayleigh_jeans(l, Tp);
          });
      const std::array<double, 3> want = to_rgb(xyz, 683.0 * fc.scale);
      const double wy = 0.2126 * want[0] + 0.7152 * want[1] + 0.0722 * want[2];
      const double gy = 0.2126 * e.at("R", i, j) + 0.7152 * e.at("G", i, j) + 0.0722 * e.at("B", i, j);
      if (wy < 1e-30) {
        EXPECT_EQ(gy, 0.0) << fc.eta;
        continue;
      }
      // D varies by < 1e-3 across a pixel here, so the box-filtered pixel is the
      // centre value within 3e-3 (Planck near 3000 K: d ln Y / d ln T ~ 5).
      EXPECT_NEAR(gy / wy, 1.0, 3e-3) << "eta " << fc.eta << " pixel " << i << "," << j;
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(e.at(std::string(1, "RGB"[k]), i, j) / wy, want[size_t(k)] / wy, 5e-3) << k;
      ++checked_colours;
    }
  if (fc.eta <= 100) {
    EXPECT_EQ(checked_colours, kW * (kH / 2)) << fc.eta;
  }
}

INSTANTIATE_TEST_SUITE_P(Rapidities, AgainstTheMotion,
                         ::testing::Values(FloorCase{8, true, 1}, FloorCase{10, true, 1},
                                           FloorCase{12, true, 1}, FloorCase{14, true, 1},
                                           FloorCase{30, false, 1}, FloorCase{100, false, 1e29},
                                           FloorCase{300, false, 1}, FloorCase{700, false, 1}));

// eta = 700 looking along the motion at a 2800 K background: T/D ~ 5e305 K, whose
// luminance (~1e310 cd/m^2) overflows double. The samples are clamped to the float
// maximum and counted, not dropped: the pixels are at the float maximum, not black, and
// keep their colour (docs/outputs.md, "Numerical trouble"): the Rayleigh-Jeans limit of a
// blackbody, lambda^-4, whose chromaticity the test computes from the CIE table. (A
// field of view of 1e-300 degrees keeps every sample inside the blueshifted cone, which
// at eta = 700 is ~1e-152 rad wide; that cone sees the whole world sphere, so the scene has
// no object that could hide the background.)
TEST(Overflow, SamplesBeyondDoubleAreClampedToTheFloatMaximumAndCounted) {
  const auto dir = test_dir("overflow_700");
  const auto s = write_text(dir / "s.json", R"({ "format": "relray-scene/1",
  "camera": { "fov_deg": 1e-300, "resolution": [3, 3], "position": [0, 0, 0], "forward": [0, 0, 1],
              "velocity": { "rapidity": 700, "direction": [0, 0, 1] } },
  "objects": [],
  "background": { "spectrum": { "planck": { "temperature_K": 2800 } } },
  "render": { "spp": 4 },
  "output": { "exr": "out.exr" } })");
  const RunResult r = run_relray("render " + s.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("clamped to the float maximum"), std::string::npos) << r.output;
  const Exr e = read_exr(dir / "out.exr");
  constexpr float fmax = std::numeric_limits<float>::max();
  // T/D ~ 5e305 K: x = hc / (lambda k T') ~ 1e-284, deep in the Rayleigh-Jeans limit.
  const std::array<long double, 3> rj =
      oracle::CieTable::get().trapezoid_xyz([](long double l) { return 1.0L / (l * l * l * l); });
  const long double rj_sum = rj[0] + rj[1] + rj[2];
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      // Blue is the largest component of that white-blue: exactly at the float maximum.
      EXPECT_EQ(e.at("B", i, j), fmax);
      EXPECT_GT(e.at("R", i, j), 0.0f);
      EXPECT_GT(e.at("G", i, j), 0.0f);
      // Its chromaticity, from the pixel's RGB by the inverse of the Rec.709 matrix
      // (data/reference_values.md), against the trapezoid integral of lambda^-4 (the
      // render's quadrature differs from it by its stated bound, 1e-3).
      const std::array<double, 2> xy =
          relray_test::rec709::chromaticity(e.at("R", i, j), e.at("G", i, j), e.at("B", i, j));
      EXPECT_NEAR(xy[0], double(rj[0] / rj_sum), 1e-3);
      EXPECT_NEAR(xy[1], double(rj[1] / rj_sum), 1e-3);
    }
  EXPECT_EQ(e.spec.get_float_attribute("relray:clamped_samples"), 36.0f);
  EXPECT_EQ(e.spec.get_float_attribute("relray:nonfinite_samples"), 0.0f);
}

// Issue 13: a 25 K Planck light at rest under the default `auto` method once overflowed
// its precomputed weights (s 2hc^2 lambda^-5 with s ~ e^690) and rendered black. `auto`
// must give what `exact` (direct quadrature) gives.
TEST(ColdLight, Planck25KAtRestRendersUnderAutoAsUnderExact) {
  const auto dir = test_dir("cold_25k");
  const auto s = write_text(dir / "s.json", R"({ "format": "relray-scene/1",
  "camera": { "fov_deg": 20, "resolution": [5, 5], "position": [0, 1, 0], "forward": [0, -1, 0], "up": [0, 0, 1] },
  "lights": [ { "type": "directional", "direction_to_light": [0, 1, 0],
                "spectrum": { "planck": { "temperature_K": 25 } }, "illuminance_lux": 1000 } ],
  "materials": { "g": { "type": "lambert", "reflectance": 0.8 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "g" } ],
  "render": { "spp": 2 },
  "output": { "exr": "out.exr" } })");
  Exr img[2];
  const char* methods[2] = {"auto", "exact"};
  for (int m = 0; m < 2; ++m) {
    const std::string out = (dir / (std::string(methods[m]) + ".exr")).string();
    const RunResult r =
        run_relray("render " + s.string() + " -o " + out + " --set render.spectral.method=" + methods[m]);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
    img[m] = read_exr(out);
  }
  for (const char* ch : {"R", "G", "B"})
    for (int p = 0; p < 25; ++p) {
      const float a = img[0].channels.at(ch)[size_t(p)], x = img[1].channels.at(ch)[size_t(p)];
      ASSERT_TRUE(std::isfinite(a)) << ch;
      EXPECT_NEAR(a, x, 1e-9 * std::abs(x) + 1e-30) << ch;
    }
  // Grey 0.8 facing a 1000 lux light: Y = 0.8 * 1000 / pi, the light being normalised with
  // the quadrature that renders it (docs/physics.md section 4). Y from linear Rec.709 with
  // the exact luminance row of the sRGB primaries (the colour is far out of gamut, so the
  // rounded 0.2126/0.7152/0.0722 row would be off by ~3e-4 here).
  const double y = 0.21263901 * img[0].at("R", 2, 2) + 0.71516868 * img[0].at("G", 2, 2) +
                   0.07219232 * img[0].at("B", 2, 2);
  EXPECT_NEAR(y / (800.0 / M_PI), 1.0, 1e-3);
}

} // namespace
} // namespace relray::e2e
