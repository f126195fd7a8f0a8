// Spectrum tables and CIE illuminants through the real CLI: D65 seen at rest is the
// white of linear Rec.709 (R = G = B within 1e-3, the D65 white point of the Rec.709
// primaries); a reflectance table behaves as the constant it holds; bad tables are one-line
// errors naming the file and line, exit 1, no output; extrapolation "error" is checked
// against the camera's rapidity and a worldline's before anything renders.
#include "e2e_util.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

std::string emitter_scene(const std::string& spectrum, double beta = 0.0) {
  std::ostringstream s;
  s << R"({ "format": "relray-scene/1",
    "camera": { "resolution": [8, 8], "fov_deg": 10, "velocity": { "beta": )"
    << beta << R"(, "direction": [0, 0, 1] } },
    "materials": { "e": { "type": "emitter", "spectrum": )"
    << spectrum << R"( } },
    "objects": [ { "type": "sphere", "center": [0, 0, 10], "radius": 3, "material": "e" } ],
    "render": { "spp": 1, "spectral": { "samples": 256 } },
    "output": { "exr": "out.exr", "aovs": [] } })";
  return s.str();
}

TEST(SpectrumTableCli, D65IsTheWhiteOfRec709) {
  const auto dir = test_dir("table_d65");
  write_text(dir / "s.json", emitter_scene(R"({ "illuminant": { "name": "D65", "extrapolation": "zero" } })"));
  const RunResult r = run_relray("render " + (dir / "s.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Exr e = read_exr(dir / "out.exr");
  const double R = e.at("R", 4, 4), G = e.at("G", 4, 4), B = e.at("B", 4, 4);
  EXPECT_NEAR(R / G, 1.0, 1e-3);
  EXPECT_NEAR(B / G, 1.0, 1e-3);
}

TEST(SpectrumTableCli, AFlatTableEqualsTheGreyItHolds) {
  const auto dir = test_dir("table_flat");
  write_text(dir / "flat.csv", "wavelength_nm,value\n# a flat table\n100,0.25\n\n2000,0.25\n");
  write_text(dir / "t.json", emitter_scene(R"({ "table": { "file": "flat.csv", "extrapolation": "clamp" } })", 0.6));
  write_text(dir / "g.json", emitter_scene("0.25", 0.6));
  for (const char* s : {"t.json", "g.json"}) {
    const RunResult r = run_relray("render " + (dir / s).string() + " -o " + (dir / (std::string(s) + ".exr")).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const Exr t = read_exr(dir / "t.json.exr"), g = read_exr(dir / "g.json.exr");
  for (const char* c : {"R", "G", "B"})
    EXPECT_NEAR(t.at(c, 4, 4), g.at(c, 4, 4), 1e-6 * g.at(c, 4, 4)) << c;
}

TEST(SpectrumTableCli, BadTablesAreOneLineErrors) {
  const auto dir = test_dir("table_bad");
  write_text(dir / "dec.csv", "nm,v\n400,1\n500,2\n450,3\n");
  write_text(dir / "neg.csv", "400,1\n500,-2\n");
  write_text(dir / "one.csv", "nm,v\n400,1\n");
  write_text(dir / "three.csv", "400,1,2\n500,2\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({ "table": { "file": "dec.csv", "extrapolation": "zero" } })",
       "materials.e.spectrum.table.file: " + (dir / "dec.csv").string() + ":4: expected wavelengths strictly increasing, got '450' after '500'"},
      {R"({ "table": { "file": "neg.csv", "extrapolation": "zero" } })", "neg.csv:2: expected a finite value >= 0, got '-2'"},
      {R"({ "table": { "file": "one.csv", "extrapolation": "zero" } })", "expected at least two rows"},
      {R"({ "table": { "file": "three.csv", "extrapolation": "zero" } })", "three.csv:1: expected two values"},
      {R"({ "table": { "file": "missing.csv", "extrapolation": "zero" } })", "missing.csv: cannot read the spectrum table"},
      {R"({ "table": { "values": [[400, 1], [500, 2]] } })", "materials.e.spectrum.table.extrapolation"},
      {R"({ "table": { "values": [[400, 1], [400, 2]], "extrapolation": "zero" } })",
       "materials.e.spectrum.table.values[1][0]: expected wavelengths strictly increasing"},
      {R"({ "illuminant": { "name": "D50", "extrapolation": "zero" } })", "expected one of \"D65\", \"A\""},
      {R"({ "illuminant": { "name": "A", "extrapolation": "zero" } })", "defined by its formula"},
  };
  for (const auto& [spectrum, want] : cases) {
    write_text(dir / "s.json", emitter_scene(spectrum));
    const RunResult r = run_relray("render " + (dir / "s.json").string());
    EXPECT_EQ(r.exit_code, 1) << spectrum << ": " << r.output;
    EXPECT_NE(r.output.find(want), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.exr"));
  }
  // A reflectance table above 1.
  write_text(dir / "r.json", R"({ "format": "relray-scene/1", "camera": { "resolution": [4, 4] },
    "materials": { "m": { "type": "lambert", "reflectance": { "table": { "values": [[400, 0.5], [500, 1.5]], "extrapolation": "zero" } } } } })");
  const RunResult r = run_relray("info " + (dir / "r.json").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("materials.m.reflectance.table.values[1][1]: expected a number in [0, 1]"),
            std::string::npos)
      << r.output;
}

TEST(SpectrumTableCli, ExtrapolationErrorIsCheckedAgainstTheObserversRapidity) {
  const auto dir = test_dir("table_coverage");
  const std::string table = R"({ "table": { "values": [[100, 1], [2000, 1]], "extrapolation": "error" } })";
  // 100-2000 nm covers 360 e^-eta .. 830 e^eta up to eta = ln(2000/830) = 0.879 (beta 0.706).
  write_text(dir / "ok.json", emitter_scene(table, 0.7));
  EXPECT_EQ(run_relray("render " + (dir / "ok.json").string()).exit_code, 0);
  write_text(dir / "fast.json", emitter_scene(table, 0.72));
  const RunResult r = run_relray("render " + (dir / "fast.json").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("materials.e.spectrum.table: the table covers 100-2000 nm with extrapolation \"error\", "
                          "but the camera's velocity (rapidity 0.9076) needs world wavelengths"),
            std::string::npos)
      << r.output;
  // A worldline reaching rapidity 2 (scenes/worldline_hyperbolic.csv) is refused before
  // any frame renders, though the scene's own camera is at rest.
  write_text(dir / "rest.json", emitter_scene(table, 0.0));
  const RunResult w = run_relray("render " + (dir / "rest.json").string() + " --worldline " +
                                 std::string(RELRAY_SOURCE_DIR) + "/scenes/worldline_hyperbolic.csv --per-row -o " +
                                 (dir / "f.%02d.exr").string());
  EXPECT_EQ(w.exit_code, 1) << w.output;
  EXPECT_NE(w.output.find("but the worldline"), std::string::npos) << w.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "f.00.exr"));
}

} // namespace
} // namespace relray::e2e
