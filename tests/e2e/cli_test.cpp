// The CLI as a user meets it: help, one-line errors, exit codes, determinism across
// thread counts (acceptance point (e)) and no partial output on failure.
#include "e2e_util.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

std::string small_scene(const std::string& exr) {
  return R"({
  "format": "relray-scene/1",
  "camera": { "fov_deg": 70, "resolution": [67, 41], "position": [0, 1, -5],
              "velocity": { "beta": 0.8, "direction": [0.3, 0.1, 1] } },
  "lights": [ { "type": "directional", "direction_to_light": [0.3, 1, -0.4],
                "spectrum": { "planck": { "temperature_K": 3500 } }, "illuminance_lux": 2000 } ],
  "materials": { "a": { "type": "lambert", "reflectance": 0.7 },
                 "b": { "type": "lambert", "reflectance": { "lines_nm": [[460, 0.5], [610, 0.8]] } },
                 "e": { "type": "emitter", "spectrum": { "rayleigh_jeans": { "temperature_K": 5000 } }, "scale": 1e-9 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a",
                 "checker": { "size": 1, "material": "b" } },
               { "type": "sphere", "center": [0, 1, 3], "radius": 1, "material": "b" },
               { "type": "sphere", "center": [2, 1, 5], "radius": 1, "material": "e" },
               { "type": "box", "min": [-3, 0, 4], "max": [-2, 2, 5], "material": "a" } ],
  "render": { "spp": 5, "seed": 7, "spectral": { "samples": 40 } },
  "output": { "exr": ")" +
         exr + R"(", "aovs": ["doppler", "depth", "normal", "object_id", "stderr", "world_direction"] }
})";
}

TEST(Cli, HelpListsSubcommands) {
  const RunResult r = run_relray("--help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("render"), std::string::npos);
  EXPECT_NE(r.output.find("info"), std::string::npos);
  const RunResult rr = run_relray("render --help");
  EXPECT_EQ(rr.exit_code, 0);
  EXPECT_NE(rr.output.find("--threads"), std::string::npos);
  EXPECT_NE(rr.output.find("--set"), std::string::npos);
}

// -o names the scene-linear EXR (display images go to --display): a non-EXR name must not
// receive EXR bytes: one line, exit 1, and no file of any kind left behind.
TEST(Cli, NonExrOutputNameIsAnErrorAndWritesNothing) {
  const auto dir = test_dir("non_exr");
  const auto scene = write_text(dir / "s.json", small_scene("out.exr"));
  for (const char* name : {"x.png", "x.jpg", "x.EXR.tif", "x"}) {
    const RunResult r = run_relray("render " + scene.string() + " -o " + (dir / name).string());
    EXPECT_EQ(r.exit_code, 1) << name << ": " << r.output;
    EXPECT_NE(r.output.find("relray: error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("expected an .exr file name"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  // The scene's own output.exr is held to the same rule.
  const auto scene_png = write_text(dir / "p.json", small_scene("out.png"));
  const RunResult r = run_relray("render " + scene_png.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    files += e.path().extension() != ".json";
  EXPECT_EQ(files, 0u) << "a failed render left files in " << dir;
  // Upper-case .EXR is an EXR name.
  const RunResult ok = run_relray("render " + scene.string() + " -o " + (dir / "y.EXR").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

TEST(Cli, RenderPrintsOneLineSummaryAndWritesExr) {
  const auto dir = test_dir("summary");
  const auto scene = write_text(dir / "s.json", small_scene("out.exr"));
  const RunResult r = run_relray("render " + scene.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rendered 67x41, 5 spp"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Mrays/s"), std::string::npos) << r.output;
  ASSERT_TRUE(std::filesystem::exists(dir / "out.exr")); // relative to the scene's folder
  const Exr e = read_exr(dir / "out.exr");
  EXPECT_EQ(e.width, 67);
  for (const char* ch : {"R", "G", "B", "A", "doppler.D", "Z", "N.X", "object_id", "stderr.R", "world_dir.X"})
    EXPECT_TRUE(e.has(ch)) << ch;
  // Metadata a reference image must carry.
  EXPECT_EQ(e.spec.get_string_attribute("relray:effects"), "aberration,doppler,searchlight");
  EXPECT_EQ(e.spec.get_int_attribute("relray:spp"), 5);
  EXPECT_EQ(e.spec.get_string_attribute("relray:seed"), "7");
  EXPECT_NEAR(e.spec.get_float_attribute("relray:beta_magnitude"), 0.8, 1e-7);
  EXPECT_EQ(e.spec.get_string_attribute("relray:scene_sha256").size(), 64u);
  EXPECT_NE(e.spec.find_attribute("chromaticities"), nullptr);
  EXPECT_NE(e.spec.find_attribute("relray:render_time_s"), nullptr);
  // No pixel may hold NaN or inf, but Z, which is +inf where nothing is hit (docs/outputs.md).
  for (const auto& [name, data] : e.channels)
    for (float v : data)
      ASSERT_TRUE(std::isfinite(v) || (name == "Z" && v == INFINITY)) << name;
}

TEST(Cli, SameBytesOnOneAndTwoThreads) {
  const auto dir = test_dir("threads");
  const auto scene = write_text(dir / "s.json", small_scene("unused.exr"));
  const RunResult a =
      run_relray("render " + scene.string() + " --reproducible --threads 1 -o " + (dir / "t1.exr").string());
  const RunResult b =
      run_relray("render " + scene.string() + " --reproducible --threads 2 -o " + (dir / "t2.exr").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const std::string fa = read_bytes(dir / "t1.exr"), fb = read_bytes(dir / "t2.exr");
  ASSERT_GT(fa.size(), 1000u);
  EXPECT_TRUE(fa == fb) << "EXR files differ between --threads 1 and --threads 2";
  // Without --reproducible the metadata holds the wall time, but the pixels still match.
  const RunResult c = run_relray("render " + scene.string() + " --threads 2 -o " + (dir / "t3.exr").string());
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const Exr e1 = read_exr(dir / "t1.exr"), e3 = read_exr(dir / "t3.exr");
  for (const auto& [name, data] : e1.channels)
    EXPECT_TRUE(data == e3.channels.at(name)) << name;
}

TEST(Cli, BadSceneGivesOneLineErrorWithFileAndPathAndNoOutput) {
  const auto dir = test_dir("bad");
  std::string text = small_scene("never.exr");
  text.replace(text.find("\"radius\": 1,"), 12, "\"radius\": -1,");
  const auto scene = write_text(dir / "bad.json", text);
  const RunResult r = run_relray("render " + scene.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("objects[1].radius"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "never.exr"));
}

TEST(Cli, BetaOneIsRejectedAndSetOverrides) {
  const auto dir = test_dir("set");
  const auto scene = write_text(dir / "s.json", small_scene("o.exr"));
  const RunResult r = run_relray("render " + scene.string() + " --set camera.velocity.beta=1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("camera.velocity"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.exr"));
  const RunResult ok = run_relray("render " + scene.string() + " --set camera.velocity.beta=0.25 --spp 2");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const Exr e = read_exr(dir / "o.exr");
  EXPECT_NEAR(e.spec.get_float_attribute("relray:beta_magnitude"), 0.25, 1e-7);
  EXPECT_EQ(e.spec.get_int_attribute("relray:spp"), 2);
}

TEST(Cli, MissingSceneAndUnwritableOutput) {
  const RunResult r = run_relray("render /nonexistent/scene.json");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("/nonexistent/scene.json"), std::string::npos) << r.output;
  const auto dir = test_dir("unwritable");
  const auto scene = write_text(dir / "s.json", small_scene("o.exr"));
  write_text(dir / "blocker", "a file where a folder should be");
  const RunResult w =
      run_relray("render " + scene.string() + " --spp 2 -o " + (dir / "blocker" / "x.exr").string());
  EXPECT_NE(w.exit_code, 0);
  EXPECT_NE(w.output.find("x.exr"), std::string::npos) << w.output;
}

TEST(Cli, CommandLineErrorsAreOneLine) {
  for (const char* args : {"", "render", "render s.json --spp -1", "render s.json --bogus", "frobnicate"}) {
    const RunResult r = run_relray(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_EQ(r.output.rfind("relray: error: ", 0), 0u) << args << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << ": " << r.output;
  }
  EXPECT_EQ(run_relray("--version").exit_code, 0);
}

TEST(Cli, InfoPrintsSceneAndPlan) {
  const auto dir = test_dir("info");
  const auto scene = write_text(dir / "s.json", small_scene("o.exr"));
  const RunResult r = run_relray("info " + scene.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("render plan"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("shadow rays: on"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.exr")); // info renders nothing
}

} // namespace
} // namespace relray::e2e
