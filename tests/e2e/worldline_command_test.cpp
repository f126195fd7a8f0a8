// `relray worldline` through the real CLI: a generated hyperbolic worldline against its
// closed form (read back with an independent CSV parse), the one-line summary, a render
// along the generated file, and bad profiles as one-line errors naming the file and the
// JSON path, exit 1, no output file.
#include "e2e_util.h"

#include <gtest/gtest.h>
#include <unistd.h>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";

// Rows of a relray-worldline/1 file as numbers, parsed here (not with relray's reader).
std::vector<std::vector<double>> read_rows(const std::filesystem::path& p, std::string& columns) {
  std::istringstream in(read_bytes(p));
  std::string line;
  std::vector<std::vector<double>> rows;
  std::getline(in, line); // header
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (columns.empty()) {
      columns = line;
      continue;
    }
    std::vector<double> v;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ','))
      v.push_back(std::stod(f));
    rows.push_back(v);
  }
  return rows;
}

TEST(WorldlineCommand, HyperbolicProfileGivesTheClosedFormAndRenders) {
  const auto dir = test_dir("wl_cmd");
  const auto profile = write_text(dir / "hyp.json", R"({
    "format": "relray-worldline-profile/1",
    "start": { "position": [0, 1, -4] },
    "segments": [ { "duration": 20, "acceleration": [0, 0, 0.05] },
                  { "duration": 5, "acceleration": [0, 0, 0] } ],
    "rows": { "per_tau": 0.5 }
  })");
  const RunResult r = run_relray("worldline " + profile.string() + " -o " + (dir / "w.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  // Rapidity 0.05 * 20 = 1: gamma cosh(1) = 1.54308063.
  EXPECT_NE(r.output.find("gamma 1.54308063"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rapidity 1,"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("estimated error"), std::string::npos) << r.output;
  std::string columns;
  const auto rows = read_rows(dir / "w.csv", columns);
  EXPECT_EQ(columns, "tau,t,x,y,z,ux,uy,uz,qw,qx,qy,qz");
  ASSERT_EQ(rows.size(), 14u); // tau 0, 2, ..., 24 and the end at 25
  for (const auto& v : rows) {
    const double tau = v[0], a = 0.05;
    const double e = a * std::min(tau, 20.0), sh = std::sinh(0.5 * e);
    const double coast = std::max(tau - 20.0, 0.0);
    const double t = std::sinh(e) / a + coast * std::cosh(1.0);
    const double z = -4.0 + 2.0 * sh * sh / a + coast * std::sinh(1.0);
    EXPECT_NEAR(v[1], t, 1e-12 * std::abs(t) + 1e-15) << "tau " << tau;
    EXPECT_NEAR(v[4], z, 1e-12 * std::abs(z) + 1e-15) << "tau " << tau;
    EXPECT_NEAR(v[7], std::sinh(e), 1e-13) << "tau " << tau;
    EXPECT_EQ(v[2], 0.0);
    EXPECT_EQ(v[3], 1.0);
    EXPECT_EQ(v[8], 1.0); // collinear: the body axes do not turn
  }
  const RunResult render =
      run_relray("render " + kScene + " --worldline " + (dir / "w.csv").string() +
                 " --per-row --frames 0:1 --spp 1 --set 'camera.resolution=[32,18]' -o " +
                 (dir / "f.%02d.exr").string());
  ASSERT_EQ(render.exit_code, 0) << render.output;
  EXPECT_EQ(read_exr(dir / "f.01.exr").width, 32);
}

TEST(WorldlineCommand, TheExampleProfileReproducesTheHandWrittenHyperbolicFile) {
  // scenes/worldline_hyperbolic.csv was written from the closed form (its comment says
  // how); the profile describes the same motion.
  const auto dir = test_dir("wl_cmd_example");
  const RunResult r = run_relray("worldline " + std::string(RELRAY_SOURCE_DIR) +
                                 "/scenes/worldline_hyperbolic_profile.json -o " + (dir / "w.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string c1, c2;
  const auto got = read_rows(dir / "w.csv", c1);
  const auto want = read_rows(std::string(RELRAY_SOURCE_DIR) + "/scenes/worldline_hyperbolic.csv", c2);
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i)
    for (size_t k = 0; k < 8; ++k)
      EXPECT_NEAR(got[i][k], want[i][k], 1e-13 * std::max(1.0, std::abs(want[i][k])))
          << "row " << i << " column " << k;
}

TEST(WorldlineCommand, BadProfilesAreOneLineErrorsAndWriteNothing) {
  const auto dir = test_dir("wl_cmd_bad");
  const std::string head = R"({ "format": "relray-worldline-profile/1", )";
  const std::string seg = R"("segments": [ { "duration": 1, "acceleration": [0, 0, 1] } ])";
  const struct {
    std::string name, body, expect;
  } cases[] = {
      {"unknown_key", head + seg + R"(, "speed": 2 })", "unknown_key.json: speed: unknown key"},
      {"no_duration", head + R"("segments": [ { "acceleration": [0, 0, 1] } ] })",
       "no_duration.json: segments[0].duration: missing required key"},
      {"negative", head + R"("segments": [ { "duration": -2, "acceleration": [0, 0, 1] } ] })",
       "negative.json: segments[0].duration: expected a number > 0, got -2"},
      {"huge", head + R"("segments": [ { "duration": 1e999, "acceleration": [0, 0, 1] } ] })", "huge.json:"},
      {"nan", head + R"("segments": [ { "duration": NaN, "acceleration": [0, 0, 1] } ] })", "nan.json:"},
      {"si", head + R"("units": "SI", )" + seg + "}", "si.json: length_m: missing required key"},
      {"frame", head + R"("segments": [ { "duration": 1, "acceleration": [0, 0, 1], "frame": "lab" } ] })",
       "frame.json: segments[0].frame:"},
      {"fast",
       head +
           R"("segments": [ { "duration": 1, "acceleration": [0, 0, 1] }, { "duration": 360, "acceleration": [0, 0, 1] }, { "duration": 360, "acceleration": [0, 0, 1] } ] })",
       "fast.json: segments[2]: the four-velocity exceeds relray's cap of rapidity 700"},
  };
  for (const auto& c : cases) {
    const auto p = write_text(dir / (c.name + ".json"), c.body);
    const RunResult r = run_relray("worldline " + p.string() + " -o " + (dir / "out.csv").string());
    EXPECT_EQ(r.exit_code, 1) << c.name << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.name << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << c.name << "\n" << r.output;
  }
  std::vector<std::string> unreadable = {(dir / "nope.json").string(), dir.string()};
  if (::geteuid() != 0) { // root reads a file of mode 000 anyway
    const auto locked = write_text(dir / "locked.json", head + seg + "}");
    std::filesystem::permissions(locked, std::filesystem::perms::none);
    unreadable.push_back(locked.string());
  }
  for (const std::string& missing : unreadable) {
    const RunResult r = run_relray("worldline " + missing + " -o " + (dir / "out.csv").string());
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(missing + ": cannot open the worldline profile"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  size_t csv = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    csv += e.path().extension() != ".json";
  EXPECT_EQ(csv, 0u) << "no output or temporary file";
}

TEST(WorldlineCommand, BeyondTheRendersRangeIsWrittenWithAWarningAndRefusedByRender) {
  // Coasting at rapidity 30 for tau 1e3 goes 5e15 scene units: a valid worldline file,
  // but no frame can be traced there.
  const auto dir = test_dir("wl_cmd_far");
  const auto p = write_text(dir / "far.json", R"({ "format": "relray-worldline-profile/1",
    "start": { "velocity": { "rapidity": 30, "direction": [1, 0, 0] } },
    "segments": [ { "duration": 1000, "acceleration": [0, 0, 0] } ] })");
  const RunResult r = run_relray("worldline " + p.string() + " -o " + (dir / "far.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: the worldline goes beyond 1e12 scene units"), std::string::npos)
      << r.output;
  const RunResult render = run_relray("render " + kScene + " --worldline " + (dir / "far.csv").string() +
                                      " --per-row --frames 1:1 --spp 1 --set 'camera.resolution=[8,8]' -o " +
                                      (dir / "f.%d.exr").string());
  EXPECT_EQ(render.exit_code, 1) << render.output;
  EXPECT_NE(render.output.find("frame 1: the observer is beyond 1e12 scene units"), std::string::npos)
      << render.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "f.1.exr"));
}

} // namespace
} // namespace relray::e2e
