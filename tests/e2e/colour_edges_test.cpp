// Issue 25 ("Colour physics at the edges"), items 2 and 5, through the real CLI.
//
// Item 2: a pixel beyond float32 is scaled as a whole, so that its largest component is the
// float maximum and its chromaticity and the sign of its luminance are kept
// (docs/outputs.md, "Numerical trouble"). Item 5: Planck lights of any temperature are
// normalised to their illuminance in logarithms (docs/physics.md sections 3-4), so a 1 K
// light lights a grey wall at rest to rho E / pi and its Doppler-shifted image is that of a
// blackbody at T/D.
//
// The expected values are independent of relray: Planck's law integrated against the CIE
// table in mpmath (tests/support/planck_reference.py, with the observed radiance
// D^-5 L(lambda'/D) written out), and the pixels taken back to XYZ by the inverse of the
// reference Rec.709 matrix (tests/support/rec709_reference.h).
#include "e2e_util.h"
#include "support/rec709_reference.h"

#include <gtest/gtest.h>
#include <iostream>
#include <limits>

namespace relray::e2e {
namespace {

namespace rec709 = relray_test::rec709;

constexpr float kFmax = std::numeric_limits<float>::max();
constexpr double kRho = 0.8, kLux = 1000.0;

// What planck_reference.py prints: X Y Z (possibly beyond double: inf or 0 then), x y, ln Y.
struct Reference {
  double X = 0, Y = 0, Z = 0, x = 0, y = 0, lnY = 0;
};

Reference reference(double T, double D) {
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << "/usr/bin/python3 " << RELRAY_SOURCE_DIR << "/tests/support/planck_reference.py "
      << RELRAY_SOURCE_DIR << "/data/cie1931_2deg_xyz_1nm.csv " << T << " " << D << " " << kRho << " "
      << kLux;
  const RunResult r = run_command(cmd.str());
  if (r.exit_code != 0) throw std::runtime_error("planck_reference.py failed: " + r.output);
  std::istringstream in(r.output);
  std::string f[6];
  for (std::string& s : f)
    in >> s;
  Reference ref;
  double* v[6] = {&ref.X, &ref.Y, &ref.Z, &ref.x, &ref.y, &ref.lnY};
  for (int i = 0; i < 6; ++i)
    *v[i] = std::strtod(f[i].c_str(), nullptr); // beyond double: +-HUGE_VAL or 0, never used then
  return ref;
}

// A grey 0.8 Lambert floor (y = 0) under a directional Planck light of T kelvin, 1000 lux,
// from straight above; the camera at height 1 looks straight down and moves down at
// `rapidity` (toward the floor), so the centre ray's Doppler factor is D = e^-rapidity
// (docs/physics.md section 2, mu' = 1) and it sees the floor head-on (cos theta = 1).
std::string wall_scene(double T, double rapidity, double fov_deg, int res, int spp, const std::string& aovs) {
  std::ostringstream s;
  s.precision(17);
  s << R"({ "format": "relray-scene/1",
  "camera": { "fov_deg": )"
    << fov_deg << R"(, "resolution": [)" << res << ", " << res
    << R"(], "position": [0, 1, 0], "forward": [0, -1, 0], "up": [0, 0, 1])";
  if (rapidity > 0.0) s << R"(, "velocity": { "rapidity": )" << rapidity << R"(, "direction": [0, -1, 0] })";
  s << R"( },
  "lights": [ { "type": "directional", "direction_to_light": [0, 1, 0],
                "spectrum": { "planck": { "temperature_K": )"
    << T << R"( } }, "illuminance_lux": )" << kLux << R"( } ],
  "materials": { "g": { "type": "lambert", "reflectance": )"
    << kRho << R"( } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "g" } ],
  "render": { "spp": )"
    << spp << R"( },
  "output": { "exr": "out.exr", "aovs": [)"
    << aovs << "] } }";
  return s.str();
}

std::array<double, 3> pixel_xyz(const Exr& e, int i, int j) {
  return rec709::to_xyz(e.at("R", i, j), e.at("G", i, j), e.at("B", i, j));
}

// ---- Item 5: cold lights -------------------------------------------------------------

class ColdLightAtRest : public ::testing::TestWithParam<double> {};

// At rest the light is normalised with the quadrature that renders it (docs/physics.md
// section 4), so a grey rho facing E lux has Y = rho E / pi to rounding at any T > 0; before,
// lights at 23 K and below were refused ("emits no visible light").
TEST_P(ColdLightAtRest, GreyWallHasRhoEOverPi) {
  const double T = GetParam();
  const auto dir = test_dir("cold_rest_" + std::to_string(int(T)));
  const auto s = write_text(dir / "s.json", wall_scene(T, 0.0, 20.0, 3, 2, ""));
  const RunResult r = run_relray("render " + s.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  const Exr e = read_exr(dir / "out.exr");
  const double want = kRho * kLux / M_PI;
  double worst = 0.0;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      worst = std::max(worst, std::abs(pixel_xyz(e, i, j)[1] / want - 1.0));
  // float32 pixels of a colour far out of gamut (R ~ 7 Y): ~1e-7.
  EXPECT_LT(worst, 1e-6) << T << " K";
  // relray trace, in double (4096 nodes, direct quadrature): to rounding.
  const auto rays = write_text(dir / "rays.csv", "# relray-rays/1 units: c = 1, lengths in scene units, t in "
                                                 "scene units / c\nt,x,y,z,dx,dy,dz\n0,0,1,0,0,-1,0\n");
  const RunResult t =
      run_relray("trace " + s.string() + " --rays " + rays.string() + " -o " + (dir / "t.csv").string());
  ASSERT_EQ(t.exit_code, 0) << t.output;
  std::istringstream csv(read_bytes(dir / "t.csv"));
  std::string line, last;
  while (std::getline(csv, line))
    if (!line.empty()) last = line;
  std::vector<std::string> col;
  std::istringstream row(last);
  for (std::string c; std::getline(row, c, ',');)
    col.push_back(c);
  ASSERT_EQ(col.size(), 21u) << last;
  const double trace_y = std::stod(col[19]);
  EXPECT_NEAR(trace_y / want, 1.0, 1e-11) << T << " K";
  std::cout << "[measured] " << T << " K at rest: pixel |Y / (rho E / pi) - 1| <= " << worst << ", trace "
            << trace_y / want - 1.0 << "\n";
}

INSTANTIATE_TEST_SUITE_P(Temperatures, ColdLightAtRest,
                         ::testing::Values(1.0, 10.0, 23.0, 30.0, 100.0, 6500.0));

struct Shift {
  double T, D;
};

class ColdLightDoppler : public ::testing::TestWithParam<Shift> {};

// Seen with Doppler factor D the wall is a blackbody at T/D times the light's scale
// (docs/physics.md oracle 5); D is chosen so that the wall is ~1e25 cd/m^2 brighter than at
// rest and still within float32 (ln Y(T/D)/Y(T) ~ (hc / (830 nm k T)) (1 - D) ~ 52). The
// render must match the mpmath integral within its stated spectral bound: its error is
// that of the light's normalisation at T (at rest it cancels, here not) plus that of the
// term at T/D, each bounded by relray:spectral_error_max, so within twice it (plus float32
// rounding). At 1 K the bound is above the tolerance (the node cap, 16257, is reached:
// `relray info` says so), at 10 K and above within it.
TEST_P(ColdLightDoppler, WallIsABlackbodyAtTOverDWithinTheStatedBound) {
  const Shift sh = GetParam();
  const auto dir = test_dir("cold_doppler_" + std::to_string(int(sh.T)));
  // A field of view of 1e-4 degrees: D is the centre's to 1e-12 in every pixel.
  const auto s = write_text(dir / "s.json", wall_scene(sh.T, -std::log(sh.D), 1e-4, 3, 2, ""));
  const RunResult r = run_relray("render " + s.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Exr e = read_exr(dir / "out.exr");
  const Reference ref = reference(sh.T, sh.D);
  ASSERT_TRUE(std::isfinite(ref.Y) && ref.Y < 1e38) << ref.Y;
  const double bound = e.spec.get_float_attribute("relray:spectral_error_max");
  const double top = std::max({ref.X, ref.Y, ref.Z});
  double worst = 0.0;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const std::array<double, 3> xyz = pixel_xyz(e, i, j);
      const double want[3] = {ref.X, ref.Y, ref.Z};
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(xyz[size_t(c)] - want[c]) / top);
    }
  EXPECT_LE(worst, 2.0 * bound + 2e-6) << sh.T << " K at D = " << sh.D;
  if (sh.T >= 10.0) {
    EXPECT_LE(bound, 1e-3) << sh.T;
  }
  std::cout << "[measured] " << sh.T << " K at D = " << sh.D << " (T/D = " << sh.T / sh.D
            << " K, Y = " << ref.Y << " cd/m^2): error " << worst << ", stated bound " << bound << "\n";
}

INSTANTIATE_TEST_SUITE_P(Temperatures, ColdLightDoppler,
                         ::testing::Values(Shift{1.0, 0.997}, Shift{10.0, 0.97}, Shift{23.0, 0.93},
                                           Shift{30.0, 0.9}, Shift{100.0, 0.75}, Shift{6500.0, 0.5}));

// A 1 K light seen at D = 1/3000 is a 3000 K blackbody of 1e7537 cd/m^2: far beyond double,
// so every sample is recomputed in logarithms and clamped to the float maximum keeping its
// colour (docs/outputs.md, "Numerical trouble"), and counted: the pixels are at the float
// maximum, in the colour of 3000 K.
TEST(ColdLightDoppler, OneKelvinSeenAt3000KIsClampedInTheColourOf3000K) {
  const double D = 1.0 / 3000.0;
  const auto dir = test_dir("cold_1k_3000k");
  const auto s = write_text(dir / "s.json", wall_scene(1.0, -std::log(D), 1e-4, 3, 2, ""));
  const RunResult r = run_relray("render " + s.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("18 samples overflowed double"), std::string::npos) << r.output;
  const Exr e = read_exr(dir / "out.exr");
  const Reference ref = reference(1.0, D);
  EXPECT_GT(ref.lnY, 17000.0); // e^17355: beyond double
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const float rgb[3] = {e.at("R", i, j), e.at("G", i, j), e.at("B", i, j)};
      EXPECT_EQ(std::max({rgb[0], rgb[1], rgb[2]}), kFmax);
      const std::array<double, 2> xy = rec709::chromaticity(rgb[0], rgb[1], rgb[2]);
      // The chromaticity depends on the term at T/D alone (the light's normalisation scales
      // all three): its node sum at 16257 nodes is within ~1e-8 at 3000 K and the Planck
      // table within its 8.3e-7; float32 adds ~1e-7.
      EXPECT_NEAR(xy[0], ref.x, 1e-5);
      EXPECT_NEAR(xy[1], ref.y, 1e-5);
    }
  // The 2 samples of each of the 9 pixels; the pixels, at the float maximum, then fit.
  EXPECT_EQ(e.spec.get_float_attribute("relray:clamped_samples"), 18.0f);
  EXPECT_EQ(e.spec.get_float_attribute("relray:clamped_values"), 0.0f);
}

// `relray info` describes a 1 K light's normalisation truthfully: above the tolerance at the
// node cap (the Wien tail changes by e^21 per nm at 830 nm), where 10 K is within it. And
// the bound it states holds: the luminance that normalisation divides by, which `relray
// spectrum` prints for the unit-scale blackbody from the same sum (16257 nodes) in
// logarithms, against mpmath's integral.
TEST(ColdLightInfo, InfoStatesTheNormalisationBoundAndItHolds) {
  const auto dir = test_dir("cold_info");
  for (double T : {1.0, 3.0, 10.0}) {
    const auto s =
        write_text(dir / ("s" + std::to_string(int(T)) + ".json"), wall_scene(T, 0.0, 20.0, 3, 2, ""));
    const RunResult r = run_relray("info " + s.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string head = "light 0 normalisation (D = 1): 16257 nodes (raised), error <= ";
    const size_t at = r.output.find(head);
    ASSERT_NE(at, std::string::npos) << r.output;
    const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
    EXPECT_EQ(line.find("ABOVE TOLERANCE") != std::string::npos, T < 10.0) << line;
    const double bound = std::strtod(line.c_str() + head.size(), nullptr);
    const RunResult sp =
        run_relray("spectrum '{\"planck\": {\"temperature_K\": " + std::to_string(int(T)) + "}}'");
    ASSERT_EQ(sp.exit_code, 0) << sp.output;
    EXPECT_NE(sp.output.find("16257 wavelength nodes"), std::string::npos) << sp.output;
    const size_t l = sp.output.find("from ln X, ln Y, ln Z = ");
    ASSERT_NE(l, std::string::npos) << sp.output;
    double lx = 0, ly = 0, lz = 0;
    ASSERT_EQ(std::sscanf(sp.output.c_str() + l, "from ln X, ln Y, ln Z = %lf %lf %lf", &lx, &ly, &lz), 3);
    const RunResult ref = run_command("/usr/bin/python3 " + std::string(RELRAY_SOURCE_DIR) +
                                      "/tests/support/planck_reference.py " + RELRAY_SOURCE_DIR +
                                      "/data/cie1931_2deg_xyz_1nm.csv " + std::to_string(int(T)));
    ASSERT_EQ(ref.exit_code, 0) << ref.output;
    const double want = std::strtod(ref.output.c_str() + ref.output.find(' '), nullptr);
    const double err = std::abs(std::expm1(ly - want));
    EXPECT_LE(err, bound) << T << " K";
    std::cout << "[measured] " << T << " K light: luminance per unit scale e^" << ly << " (mpmath e^" << want
              << "), error " << err << ", stated bound " << bound << "\n";
  }
}

// `relray spectrum` of a 1 K blackbody: its XYZ at rest (~1e-7528) is printed from its
// logarithms, with its chromaticity, rather than as 0 "no luminance".
TEST(ColdLightSpectrum, OneKelvinIsPrintedFromItsLogarithms) {
  const RunResult r = run_relray("spectrum '{\"planck\": {\"temperature_K\": 1}}'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("beyond double's range"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("no luminance"), std::string::npos) << r.output;
  const size_t at = r.output.find("chromaticity x ");
  ASSERT_NE(at, std::string::npos) << r.output;
  double x = 0, y = 0;
  ASSERT_EQ(std::sscanf(r.output.c_str() + at, "chromaticity x %lf y %lf", &x, &y), 2) << r.output;
  const Reference ref = reference(1.0, 1.0); // (only x, y matter: rho E / pi scales all three)
  // The deep red end of the CIE table (the Wien tail is ~0.05 nm wide at 830 nm).
  EXPECT_NEAR(x, ref.x, 1e-4);
  EXPECT_NEAR(y, ref.y, 1e-4);
}

// ---- Item 2: the hue-keeping clamp ---------------------------------------------------

// The issue's scene: a 30 K light on grey at beta 0.6 (D = 0.5 straight ahead: the wall is a
// 60 K blackbody of ~1e128 cd/m^2). Before, each channel was clamped alone: R = +3.4e38,
// G = B = -3.4e38, Y = -1.96e38. Now the colour is scaled as a whole: the largest component
// is the float maximum, the luminance positive and the chromaticity the unclamped one.
TEST(HueKeepingClamp, IssueSceneKeepsItsChromaticityAndAPositiveLuminance) {
  const auto dir = test_dir("hue_clamp_issue");
  const double eta = std::atanh(0.6);
  const auto s = write_text(dir / "s.json", wall_scene(30.0, eta, 20.0, 4, 4, R"("stderr")"));
  const RunResult r = run_relray("render " + s.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("112 pixel values"), std::string::npos) << r.output;
  const Exr e = read_exr(dir / "out.exr");
  for (const auto& [name, v] : e.channels)
    for (float f : v)
      ASSERT_TRUE(std::isfinite(f)) << name;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const float R = e.at("R", i, j), G = e.at("G", i, j), B = e.at("B", i, j);
      // Deep red, out of gamut: R at the float maximum, G and B negative and smaller.
      EXPECT_EQ(R, kFmax) << i << "," << j;
      EXPECT_LT(G, 0.0f);
      EXPECT_LT(B, 0.0f);
      EXPECT_GT(pixel_xyz(e, i, j)[1], 1e37) << i << "," << j;
      EXPECT_GT(0.2126 * R + 0.7152 * G + 0.0722 * B, 0.0); // the issue's luminance row
      // The error AOVs are scaled with the colour (their ratio to it kept), finite.
      for (const char* c : {"stderr.R", "stderr.G", "stderr.B", "stderr.Y"}) {
        EXPECT_GE(e.at(c, i, j), 0.0f) << c;
        EXPECT_LE(e.at(c, i, j), kFmax) << c;
      }
    }
  // Every value written scaled is counted: R, G, B and the 4 stderr values of 16 pixels.
  EXPECT_EQ(e.spec.get_float_attribute("relray:clamped_values"), 112.0f);
  EXPECT_EQ(e.spec.get_float_attribute("relray:clamped_samples"), 0.0f);

  // The chromaticity, on a view narrow enough (1e-4 degrees) that every sample has the
  // centre's D = 0.5: against the mpmath integral at T = 30 K, D = 0.5 and against relray
  // trace's unclamped XYZ of the centre ray (double, 4096 nodes).
  const auto narrow = write_text(dir / "n.json", wall_scene(30.0, eta, 1e-4, 3, 2, ""));
  const RunResult rn = run_relray("render " + narrow.string() + " -o " + (dir / "n.exr").string());
  ASSERT_EQ(rn.exit_code, 0) << rn.output;
  const Exr n = read_exr(dir / "n.exr");
  const Reference ref = reference(30.0, 0.5);
  EXPECT_GT(ref.lnY, std::log(double(kFmax))); // the unclamped value is beyond float32
  const auto rays = write_text(dir / "rays.csv", "# relray-rays/1 units: c = 1, lengths in scene units, t in "
                                                 "scene units / c\nt,x,y,z,dx,dy,dz\n0,0,1,0,0,-1,0\n");
  const RunResult t =
      run_relray("trace " + narrow.string() + " --rays " + rays.string() + " -o " + (dir / "t.csv").string());
  ASSERT_EQ(t.exit_code, 0) << t.output;
  std::istringstream csv(read_bytes(dir / "t.csv"));
  std::string line, last;
  while (std::getline(csv, line))
    if (!line.empty()) last = line;
  std::vector<double> col;
  std::istringstream row(last);
  for (std::string c; std::getline(row, c, ',');)
    col.push_back(std::strtod(c.c_str(), nullptr));
  ASSERT_EQ(col.size(), 21u) << last;
  const double tsum = col[18] + col[19] + col[20];
  // Components within the render's stated bound (relative to the largest, i.e. X) give the
  // chromaticity within about twice it.
  const double tol = 2.0 * n.spec.get_float_attribute("relray:spectral_error_max") + 1e-6;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(std::max({n.at("R", i, j), n.at("G", i, j), n.at("B", i, j)}), kFmax);
      const std::array<double, 2> xy =
          rec709::chromaticity(n.at("R", i, j), n.at("G", i, j), n.at("B", i, j));
      EXPECT_NEAR(xy[0], ref.x, tol);
      EXPECT_NEAR(xy[1], ref.y, tol);
      EXPECT_NEAR(xy[0], col[18] / tsum, tol);
      EXPECT_NEAR(xy[1], col[19] / tsum, tol);
      if (i == 1 && j == 1)
        std::cout << "[measured] 30 K at D = 0.5, clamped pixel xy (" << xy[0] << ", " << xy[1]
                  << "), mpmath unclamped (" << ref.x << ", " << ref.y << "), trace unclamped ("
                  << col[18] / tsum << ", " << col[19] / tsum << "), Y unclamped e^" << ref.lnY << "\n";
    }
  EXPECT_EQ(n.spec.get_float_attribute("relray:clamped_values"), 27.0f);
}

} // namespace
} // namespace relray::e2e
