// `relray trace` through the real CLI: rays along, against and across the motion give the
// closed forms of docs/physics.md section 2 to 1e-12 (world direction, D); the hit
// distance to a sphere; the observed spectral radiance of a Planck emitter head-on is
// D^-5 B(lambda'/D, T) (Planck's law written here, CODATA constants); a grey Lambert floor
// at rest has Y = rho E cos(theta) / pi. Bad ray lists are one-line errors naming the line.
#include "e2e_util.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

const std::string kHeader = "# relray-rays/1 units: c = 1, lengths in scene units, t in scene units / c\n"
                            "t,x,y,z,dx,dy,dz\n";

std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_bytes(p));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');)
      cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

double planck(double lambda_m, double T) {
  const double h = 6.62607015e-34, c = 299792458.0, k = 1.380649e-23;
  return 2.0 * h * c * c / std::pow(lambda_m, 5) / std::expm1(h * c / (lambda_m * k * T));
}

TEST(TraceCli, DirectionsAndDopplerFactorsMatchTheClosedForms) {
  const auto dir = test_dir("trace_closed");
  const double beta = 0.9, gamma = 1.0 / std::sqrt((1.0 - beta) * (1.0 + beta));
  // An oblique velocity direction n and a direction d' across it.
  const double n[3] = {2.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0}, p[3] = {1.0 / 3.0, 2.0 / 3.0, -2.0 / 3.0};
  const auto scene = write_text(dir / "s.json", R"({ "format": "relray-scene/1",
    "camera": { "resolution": [4, 4], "velocity": { "beta": 0.9, "direction": [2, 1, 2] } },
    "objects": [ { "type": "sphere", "center": [0, 0, 50], "radius": 1, "material": "m" } ],
    "materials": { "m": { "type": "emitter", "spectrum": { "planck": { "temperature_K": 5000 } } } } })");
  std::ostringstream rays;
  rays.precision(17);
  rays << kHeader << "0,0,0,0," << n[0] << "," << n[1] << "," << n[2] << "\n"
       << "0,0,0,0," << -n[0] << "," << -n[1] << "," << -n[2] << "\n"
       << "0,0,0,0," << p[0] << "," << p[1] << "," << p[2] << "\n";
  write_text(dir / "rays.csv", rays.str());
  const RunResult r = run_relray("trace " + scene.string() + " --rays " + (dir / "rays.csv").string() +
                                 " -o " + (dir / "out.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = read_csv(dir / "out.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0][11], "D");
  auto num = [&](int row, int col) { return std::stod(rows[size_t(row)][size_t(col)]); };
  // Along: d = n, D = gamma (1 - beta) = 1 / (gamma (1 + beta)). Against: d = -n, D = gamma (1 + beta).
  const double along = 1.0 / (gamma * (1.0 + beta)), against = gamma * (1.0 + beta);
  EXPECT_NEAR(num(1, 11), along, 1e-12 * along);
  EXPECT_NEAR(num(2, 11), against, 1e-12 * against);
  // Across (mu' = 0): D = gamma, d = d' / gamma - beta n.
  EXPECT_NEAR(num(3, 11), gamma, 1e-12 * gamma);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(num(1, 8 + i), n[i], 1e-12);
    EXPECT_NEAR(num(2, 8 + i), -n[i], 1e-12);
    EXPECT_NEAR(num(3, 8 + i), p[i] / gamma - beta * n[i], 1e-12);
  }
}

TEST(TraceCli, HitsAndObservedRadianceMatchIndependentValues) {
  const auto dir = test_dir("trace_radiance");
  // A 5000 K emitter sphere straight ahead along the motion (beta 0.6: D = 0.5), and a grey
  // 0.8 floor under a 1000 lux, 5800 K light from straight above, seen at rest by a second
  // scene file.
  const std::string objects = R"("objects": [
      { "type": "sphere", "name": "hot", "center": [0, 0, 10], "radius": 2, "material": "hot" },
      { "type": "plane", "name": "floor", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "grey" } ],
    "materials": { "hot": { "type": "emitter", "spectrum": { "planck": { "temperature_K": 5000 } } },
                   "grey": { "type": "lambert", "reflectance": 0.8 } },
    "lights": [ { "type": "directional", "direction_to_light": [0, 1, 0],
                  "spectrum": { "planck": { "temperature_K": 5800 } }, "illuminance_lux": 1000 } ] })";
  const auto moving = write_text(dir / "moving.json", R"({ "format": "relray-scene/1",
    "camera": { "resolution": [4, 4], "velocity": { "beta": 0.6, "direction": [0, 0, 1] } }, )" +
                                                          objects);
  const auto rest = write_text(dir / "rest.json", R"({ "format": "relray-scene/1",
    "camera": { "resolution": [4, 4] }, )" + objects);
  write_text(dir / "rays.csv", kHeader + "0,0,0,0,0,0,1\n5,3,0,-4,0,-1,0\n");
  for (const auto& [scene, name] : {std::pair{moving, "m.csv"}, std::pair{rest, "r.csv"}}) {
    const RunResult r = run_relray("trace " + scene.string() + " --rays " + (dir / "rays.csv").string() +
                                   " --wavelengths 450,550.5,700 -o " + (dir / name).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const auto m = read_csv(dir / "m.csv"), rs = read_csv(dir / "r.csv");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0][21], "L_450nm");
  EXPECT_EQ(m[0][22], "L_550.5nm");
  // Head-on: hit at distance 8 (Embree's single-precision sphere), the emitter, D = 0.5.
  EXPECT_EQ(m[1][12], "1");
  EXPECT_NEAR(std::stod(m[1][13]), 8.0, 8.0 * 1e-6);
  EXPECT_EQ(m[1][15], "\"hot\"");
  EXPECT_EQ(m[1][17], "\"hot\"");
  const double D = std::stod(m[1][11]);
  EXPECT_NEAR(D, 0.5, 1e-15);
  const double lambdas[3] = {450e-9, 550.5e-9, 700e-9};
  for (int i = 0; i < 3; ++i) {
    const double want = std::pow(D, -5.0) * planck(lambdas[i] / D, 5000.0);
    EXPECT_NEAR(std::stod(m[1][size_t(21 + i)]), want, 1e-12 * want) << lambdas[i];
  }
  // The floor straight below at rest: Y = 0.8 * 1000 / pi cd/m^2 (cos theta = 1), within
  // the exact quadrature's error; the spectrum is 0.8 / pi times the light's irradiance,
  // so its ratio between wavelengths is Planck's at 5800 K.
  EXPECT_EQ(rs[2][15], "\"floor\"");
  EXPECT_NEAR(std::stod(rs[2][13]), 1.0, 1e-12); // the plane is intersected in double
  EXPECT_NEAR(std::stod(rs[2][19]), 0.8 * 1000.0 / M_PI, 1e-4 * 0.8 * 1000.0 / M_PI);
  EXPECT_NEAR(std::stod(rs[2][21]) / std::stod(rs[2][23]), planck(450e-9, 5800) / planck(700e-9, 5800),
              1e-12);
}

TEST(TraceCli, BadRayListsAreOneLineErrorsNamingTheLine) {
  const auto dir = test_dir("trace_bad");
  const auto scene =
      write_text(dir / "s.json", R"({ "format": "relray-scene/1", "camera": { "resolution": [4, 4] } })");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"t,x,y,z,dx,dy,dz\n0,0,0,0,0,0,1\n", "rays.csv:1: expected the header line"},
      {kHeader + "0,0,0,0,0,0\n", "rays.csv:3: expected 7 values (t,x,y,z,dx,dy,dz), got 6"},
      {kHeader + "0,0,0,0,0,nan,1\n", "rays.csv:3: expected a finite number in column 6 (dy), got 'nan'"},
      {kHeader + "0,0,0,0,0,0,1\n0,0,0,0,0,0,0\n", "rays.csv:4: expected a non-zero direction"},
      {kHeader, "expected at least one ray"},
  };
  for (const auto& [text, want] : cases) {
    write_text(dir / "rays.csv", text);
    const RunResult r = run_relray("trace " + scene.string() + " --rays " + (dir / "rays.csv").string() +
                                   " -o " + (dir / "out.csv").string());
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(want), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
  }
  const RunResult w = run_relray("trace " + scene.string() + " --rays x.csv -o o.csv --wavelengths 500,-3");
  EXPECT_EQ(w.exit_code, 1);
  EXPECT_NE(w.output.find("--wavelengths: expected"), std::string::npos) << w.output;
}

} // namespace
} // namespace relray::e2e
