// The spectral EXR through the real CLI (docs/outputs.md, "Spectral EXR"), read back with
// OpenImageIO and checked against independent numbers: the channel names parse by the
// naming rule of Fichet, Pacanowski and Wilkie (JCGT 10(3), 2021) to the requested
// wavelengths; the file's R, G, B are the CMF integral of its own spectrum (the CIE table
// read here from the CSV, the trapezoid rule over the stored wavelengths); a grey plane
// under a Planck light has the Planck shape at rest (Planck's law written here), and seen
// by an observer moving toward it the spectrum D^-5 L(lambda / D) of docs/physics.md
// section 3 with D = gamma (1 - beta).
#include "e2e_util.h"

#include "relray/spectral/colour.h"

#include <algorithm>
#include <glm/mat3x3.hpp>
#include <gtest/gtest.h>
#include <regex>

namespace relray::e2e {
namespace {

// Planck's law per metre of wavelength (CODATA constants), independent of relray.
double planck(double lambda_m, double T) {
  const double h = 6.62607015e-34, c = 299792458.0, k = 1.380649e-23;
  return 2.0 * h * c * c / std::pow(lambda_m, 5) / std::expm1(h * c / (lambda_m * k * T));
}

// The layout's naming rule for a spectral channel (its reference code's expression as it
// is now: Stokes S0-S3 emissive or T reflective; the Mueller-matrix M channels were dropped
// in 2020), returning the wavelength in nm, or -1 for a channel that is not spectral.
double layout_wavelength_nm(const std::string& name) {
  static const std::regex expr(
      R"(^((S([0-3]))|T)\.(\d*,?\d*([Ee][+-]?\d+)?)(Y|Z|E|P|T|G|M|k|h|da|d|c|m|u|n|p)?(m|Hz)$)");
  std::smatch m;
  if (!std::regex_search(name, m, expr)) return -1.0;
  EXPECT_EQ(m[1].str(), "S0") << name; // emissive, unpolarised
  std::string v = m[4].str();
  std::replace(v.begin(), v.end(), ',', '.');
  EXPECT_EQ(m[6].str(), "n") << name;
  EXPECT_EQ(m[7].str(), "m") << name;
  return std::stod(v);
}

struct Spectral {
  std::vector<double> nm;
  std::vector<std::string> channel; // per nm
};

Spectral spectral_channels(const Exr& e) {
  std::vector<std::pair<double, std::string>> found;
  for (const auto& [name, data] : e.channels) {
    const double l = layout_wavelength_nm(name);
    if (l > 0.0) found.push_back({l, name});
  }
  std::sort(found.begin(), found.end());
  Spectral s;
  for (const auto& [l, n] : found) {
    s.nm.push_back(l);
    s.channel.push_back(n);
  }
  return s;
}

std::string plane_scene(double beta, const std::string& output) {
  std::ostringstream s;
  s.precision(17);
  s << R"({ "format": "relray-scene/1",
  "camera": { "model": "pinhole", "position": [0, 2, 0], "forward": [0, -1, 0], "up": [0, 0, 1], "fov_deg": 0.01,
              "resolution": [3, 3], "velocity": { "beta": )"
    << beta << R"(, "direction": [0, -1, 0] } },
  "lights": [ { "type": "directional", "direction_to_light": [0, 1, 0],
                "spectrum": { "planck": { "temperature_K": 3000 } }, "illuminance_lux": 1000 } ],
  "materials": { "grey": { "type": "lambert", "reflectance": 0.5 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "grey" } ],
  "render": { "spp": 4 },
  "output": { "exr": "out.exr", "aovs": ["doppler"], )"
    << output << " } }";
  return s.str();
}

// Renders and reads back the spectral EXR, spectral.exr in the test's folder (named by the
// scene, or with `flag` by --spectral-exr).
Exr render(const std::string& name, const std::string& scene, bool flag = false) {
  const auto dir = test_dir(name);
  const RunResult r =
      run_relray("render " + write_text(dir / "s.json", scene).string() +
                 (flag ? " --spectral-exr " + (dir / "spectral.exr").string() : std::string()));
  if (r.exit_code != 0) throw std::runtime_error(r.output);
  if (r.output.find("spectral image:") == std::string::npos) throw std::runtime_error(r.output);
  return read_exr(dir / "spectral.exr");
}

TEST(SpectralExrCli, ChannelsFollowTheLayoutsNamingRule) {
  const Exr e = render("spectral_names", plane_scene(0.0, R"("spectral_exr": "spectral.exr")"));
  const Spectral s = spectral_channels(e);
  ASSERT_EQ(s.nm.size(), 48u); // the default: 360, 370, ..., 830 nm
  for (size_t i = 0; i < s.nm.size(); ++i)
    EXPECT_EQ(s.nm[i], 360.0 + 10.0 * double(i));
  EXPECT_EQ(s.channel[19], "S0.550,000000nm");
  EXPECT_EQ(e.spec.get_string_attribute("spectralLayoutVersion"), "1.0");
  EXPECT_EQ(e.spec.get_string_attribute("emissiveUnits"), "W.m^-2.sr^-1");
  for (const char* c : {"R", "G", "B", "A"})
    EXPECT_TRUE(e.has(c)) << c;
  // The two other forms of output.spectral_wavelengths, and the command-line path.
  const Exr l =
      render("spectral_list", plane_scene(0.0, R"("spectral_wavelengths": [450, 550.5, 1000])"), true);
  const Spectral sl = spectral_channels(l);
  EXPECT_EQ(sl.nm, (std::vector<double>{450.0, 550.5, 1000.0}));
  EXPECT_EQ(sl.channel[1], "S0.550,500000nm");
  const Exr r = render("spectral_range", plane_scene(0.0, R"("spectral_exr": "spectral.exr",
      "spectral_wavelengths": { "from": 400, "to": 700, "step": 2.5 })"));
  const Spectral sr = spectral_channels(r);
  ASSERT_EQ(sr.nm.size(), 121u);
  EXPECT_EQ(sr.nm.front(), 400.0);
  EXPECT_EQ(sr.nm.back(), 700.0);
}

// The CIE 1931 2-degree table, read from the data file here (wavelength -> xbar, ybar, zbar).
std::map<int, std::array<double, 3>> cie_table() {
  std::ifstream f(std::string(RELRAY_SOURCE_DIR) + "/data/cie1931_2deg_xyz_1nm.csv");
  std::string line;
  std::getline(f, line); // header
  std::map<int, std::array<double, 3>> t;
  while (std::getline(f, line)) {
    int nm;
    double x, y, z;
    if (std::sscanf(line.c_str(), "%d,%lf,%lf,%lf", &nm, &x, &y, &z) == 4) t[nm] = {x, y, z};
  }
  return t;
}

TEST(SpectralExrCli, RgbIsTheCmfIntegralOfTheStoredSpectrum) {
  // A moving fisheye over a checkered floor: a spread of colours, no-ray corners and sky.
  const std::string scene = R"({ "format": "relray-scene/1",
  "camera": { "model": "fisheye", "fov_deg": 200, "position": [0, 1, 0], "forward": [0, -0.3, 1], "up": [0, 1, 0],
              "resolution": [24, 16], "velocity": { "beta": 0.7, "direction": [1, 0, 1] } },
  "lights": [ { "type": "directional", "direction_to_light": [0.3, 1, 0],
                "spectrum": { "planck": { "temperature_K": 4000 } }, "illuminance_lux": 1000 } ],
  "materials": { "a": { "type": "lambert", "reflectance": 0.7 }, "b": { "type": "lambert", "reflectance": 0.1 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a",
                 "checker": { "size": 0.7, "material": "b" } } ],
  "render": { "spp": 4 },
  "output": { "exr": "out.exr", "spectral_exr": "spectral.exr" } })";
  const Exr e = render("spectral_rgb", scene);
  const Spectral s = spectral_channels(e);
  ASSERT_EQ(s.nm.size(), 48u);
  const auto cie = cie_table();
  // Trapezoid weights over the stored wavelengths, in nm.
  std::vector<double> w(s.nm.size(), 0.0);
  for (size_t i = 0; i + 1 < s.nm.size(); ++i) {
    w[i] += 0.5 * (s.nm[i + 1] - s.nm[i]);
    w[i + 1] += 0.5 * (s.nm[i + 1] - s.nm[i]);
  }
  const glm::dmat3 m = spectral::xyz_to_rec709_matrix();
  const Exr main = read_exr(std::filesystem::path(RELRAY_TEST_TMP) / "e2e" / "spectral_rgb" / "out.exr");
  double worst = 0.0;
  int lit = 0;
  for (int j = 0; j < e.height; ++j)
    for (int i = 0; i < e.width; ++i) {
      glm::dvec3 xyz(0.0);
      for (size_t k = 0; k < s.nm.size(); ++k) {
        const auto& c = cie.at(int(s.nm[k]));
        xyz += 683.0 * w[k] * double(e.at(s.channel[k], i, j)) * glm::dvec3(c[0], c[1], c[2]);
      }
      const glm::dvec3 rgb = m * xyz;
      const double scale = std::max({std::abs(rgb.r), std::abs(rgb.g), std::abs(rgb.b)});
      if (scale > 0.0) ++lit;
      for (int c = 0; c < 3; ++c) {
        const double got = e.at(std::string(1, "RGB"[c]), i, j);
        worst = std::max(worst, scale > 0.0 ? std::abs(got - rgb[c]) / scale : std::abs(got));
      }
      // The coverage is the main image's.
      EXPECT_EQ(e.at("A", i, j), main.at("A", i, j)) << i << "," << j;
    }
  EXPECT_GT(lit, 100);
  EXPECT_LT(worst, 1e-5);
}

// Spectrum of the centre pixel of the plane scene, and its D.
struct Centre {
  Spectral s;
  std::vector<double> value; // W m^-2 sr^-1 nm^-1
  double D;
};
Centre centre(const std::string& name, double beta) {
  const auto dir = test_dir(name);
  const RunResult r =
      run_relray("render " +
                 write_text(dir / "s.json", plane_scene(beta, R"("spectral_exr": "spectral.exr")")).string());
  if (r.exit_code != 0) throw std::runtime_error(r.output);
  const Exr e = read_exr(dir / "spectral.exr");
  Centre c{spectral_channels(e), {}, read_exr(dir / "out.exr").at("doppler.D", 1, 1)};
  for (const std::string& ch : c.s.channel)
    c.value.push_back(e.at(ch, 1, 1));
  return c;
}

TEST(SpectralExrCli, GreyPlaneUnderPlanckLightAtRestAndMoving) {
  const double T = 3000.0, rho = 0.5, lux = 1000.0;
  const Centre rest = centre("spectral_rest", 0.0);
  ASSERT_EQ(rest.s.nm.size(), 48u);
  EXPECT_EQ(rest.D, 1.0);
  // At rest: L(lambda) = rho / pi E(lambda), E = k B(lambda, T) with
  // 683 integral ybar E = lux (docs/physics.md section 3). Here the integral is a 0.1 nm
  // trapezoid over the linearly interpolated CIE table.
  const auto cie = cie_table();
  double integral = 0.0; // integral ybar B d lambda, B per m and d lambda in m
  for (int t = 3600; t <= 8300; ++t) {
    const double nm = 0.1 * t;
    const int lo = std::min(829, int(nm));
    const double f = nm - lo, y = (1.0 - f) * cie.at(lo)[1] + f * cie.at(lo + 1)[1];
    integral += (t == 3600 || t == 8300 ? 0.5 : 1.0) * 0.1e-9 * y * planck(nm * 1e-9, T);
  }
  const double k = lux / (683.0 * integral);
  double worst_shape = 0.0, worst_abs = 0.0;
  const size_t i550 = 19;
  ASSERT_EQ(rest.s.nm[i550], 550.0);
  for (size_t i = 0; i < rest.s.nm.size(); ++i) {
    const double l = rest.s.nm[i] * 1e-9;
    const double shape = rest.value[i] / rest.value[i550], want_shape = planck(l, T) / planck(550e-9, T);
    worst_shape = std::max(worst_shape, std::abs(shape - want_shape) / want_shape);
    const double want = rho / M_PI * k * planck(l, T) * 1e-9; // per nm
    worst_abs = std::max(worst_abs, std::abs(rest.value[i] - want) / want);
  }
  EXPECT_LT(worst_shape, 1e-6);
  // The light's normalisation uses the render's quadrature (docs/physics.md section 4).
  EXPECT_LT(worst_abs, 1e-3);

  // Moving toward the plane at beta = 0.5, looking along the motion: D = gamma (1 - beta)
  // (docs/physics.md section 2), and L'(lambda) = D^-5 L(lambda / D) of the same world
  // spectrum, whose scale the rest render gives at 550 nm.
  const double beta = 0.5, D = std::sqrt((1.0 - beta) / (1.0 + beta));
  const Centre moving = centre("spectral_moving", beta);
  EXPECT_NEAR(moving.D, D, 1e-6 * D);
  double worst = 0.0;
  for (size_t i = 0; i < moving.s.nm.size(); ++i) {
    const double l = moving.s.nm[i] * 1e-9;
    const double want = rest.value[i550] * std::pow(D, -5.0) * planck(l / D, T) / planck(550e-9, T);
    worst = std::max(worst, std::abs(moving.value[i] - want) / want);
  }
  // The pixel's footprint spans 1e-4 rad about the motion, where D varies by ~4e-9.
  EXPECT_LT(worst, 1e-5);
}

TEST(SpectralExrCli, TheRgbImageIsTheSameWithASpectralImageBeside) {
  const auto a = test_dir("spectral_same_a"), b = test_dir("spectral_same_b");
  const std::string scene = plane_scene(0.3, R"("spectral_wavelengths": [500, 600])");
  ASSERT_EQ(run_relray("render --reproducible " + write_text(a / "s.json", scene).string()).exit_code, 0);
  const RunResult r = run_relray("render --reproducible " + write_text(b / "s.json", scene).string() +
                                 " --spectral-exr " + (b / "spectral.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Exr ea = read_exr(a / "out.exr"), eb = read_exr(b / "out.exr");
  for (const char* c : {"R", "G", "B", "A", "doppler.D"})
    for (size_t p = 0; p < ea.channels.at(c).size(); ++p)
      EXPECT_NEAR(ea.channels.at(c)[p], eb.channels.at(c)[p], 1e-6 * std::abs(ea.channels.at(c)[p])) << c;
}

TEST(SpectralExrCli, BadWavelengthsAreOneLineErrors) {
  const auto dir = test_dir("spectral_bad");
  for (const auto& [bad, message] : std::vector<std::pair<std::string, std::string>>{
           {R"("spectral_wavelengths": [500, 400])",
            "output.spectral_wavelengths[1]: expected wavelengths in increasing order"},
           {R"("spectral_wavelengths": [])", "output.spectral_wavelengths: expected at least one wavelength"},
           {R"("spectral_wavelengths": { "from": 500, "to": 400, "step": 1 })",
            "output.spectral_wavelengths.to: expected"},
           {R"("spectral_wavelengths": [-1])", "output.spectral_wavelengths[0]"}}) {
    const RunResult r = run_relray(
        "render " +
        write_text(dir / "s.json", plane_scene(0.0, bad + R"(, "spectral_exr": "spectral.exr")")).string());
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "spectral.exr"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out.exr"));
  }
  // One image only: not with a frame sequence (checked before the worldline file is read).
  const RunResult r = run_relray(
      "render " + write_text(dir / "s.json", plane_scene(0.0, R"("spectral_exr": "y.exr")")).string() +
      " --worldline none.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output; // options that do not go together: a command-line error
  EXPECT_NE(r.output.find("make one image, not a --worldline sequence"), std::string::npos) << r.output;
}

} // namespace
} // namespace relray::e2e
