// Frame sequences along a worldline through the real CLI: frames split across runs equal
// the frames of one run byte for byte (render-farm sharding), every frame records its
// frame number and tau, --resume skips complete frames, and bad options are one-line
// errors that render nothing.
#include "e2e_util.h"
#include "relray/relativity/worldline.h"
#include "relray/scene/formats/worldline_file.h"
#include "relray/scene/scene_loader.h"

#include <cstring>
#include <sstream>

#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";
const std::string kWorldline = std::string(RELRAY_SOURCE_DIR) + "/scenes/worldline_hyperbolic.csv";
const std::string kSmall =
    " --spp 2 --reproducible --set 'camera.resolution=[40,24]' --set 'output.aovs=[\"doppler\"]'";

std::string seq(const std::filesystem::path& dir, const std::string& extra) {
  return "render " + kScene + " --worldline " + kWorldline + " -o " + (dir / "f.%03d.exr").string() + kSmall +
         " " + extra;
}

TEST(Sequence, FramesSplitAcrossRunsEqualOneRun) {
  // Frames 0:9 in one run, and 0:4 and 5:9 in two runs with different thread counts (two
  // jobs of a render farm), give the same bytes.
  const auto one = test_dir("seq_one"), two = test_dir("seq_two");
  const RunResult a = run_relray(seq(one, "--fps 0.25 --frames 0:9"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const RunResult b1 = run_relray(seq(two, "--fps 0.25 --frames 0:4 --threads 1"));
  const RunResult b2 = run_relray(seq(two, "--fps 0.25 --frames 5:9 --threads 2"));
  ASSERT_EQ(b1.exit_code, 0) << b1.output;
  ASSERT_EQ(b2.exit_code, 0) << b2.output;
  for (int k = 0; k <= 9; ++k) {
    const std::string f = "f.00" + std::to_string(k) + ".exr";
    ASSERT_TRUE(std::filesystem::exists(one / f)) << f;
    EXPECT_EQ(read_bytes(one / f), read_bytes(two / f)) << f;
  }
  // Frame k is at tau_0 + k / fps, with its own velocity: the observer speeds up.
  const Exr f3 = read_exr(one / "f.003.exr");
  EXPECT_EQ(f3.spec.get_int_attribute("relray:frame"), 3);
  EXPECT_DOUBLE_EQ(f3.spec.get_float_attribute("relray:tau"), 12.0);
  // Hyperbolic motion at alpha = 0.05: rapidity alpha tau = 0.6 at tau = 12.
  EXPECT_NEAR(f3.spec.get_float_attribute("relray:rapidity"), 0.6, 1e-7); // read back as float
  EXPECT_NE(read_bytes(one / "f.000.exr"), read_bytes(one / "f.003.exr"));
}

// A frame of a sequence is the single-frame render of a scene whose camera has the
// worldline sample's event, velocity and orientation: the sequence adds no effect of its
// own (acceleration does not change a snapshot; the paper, section "Acceleration in Special
// Relativity"). The sample is taken from the library; the scene is written with 17 digits,
// so it carries the same doubles. The orbit worldline has no quaternions, so the camera is
// Fermi-Walker transported and turned by Thomas precession: the comparison includes the
// orientation. Pixels are compared bit for bit (the metadata differs: frame, tau, file).
TEST(Sequence, AFrameEqualsTheSingleRenderOfItsSample) {
  const auto dir = test_dir("seq_sample");
  const std::string orbit = std::string(RELRAY_SOURCE_DIR) + "/scenes/worldline_orbit.csv";
  const scene::Scene base = scene::load_scene_file(kScene);
  const relativity::Worldline w = scene::load_worldline_file(orbit);
  for (const size_t row : {size_t(0), size_t(131), w.rows().size() - 1}) {
    const std::string k = std::to_string(row);
    const RunResult a = run_relray("render " + kScene + " --worldline " + orbit + " --per-row --frames " + k +
                                   ":" + k + " -o " + (dir / "seq.%d.exr").string() + kSmall);
    ASSERT_EQ(a.exit_code, 0) << a.output;
    const relativity::WorldlineSample s = w.sample(w.rows()[row].tau);
    const glm::dvec3 u = w.rows()[row].u, f = s.orientation * base.camera.forward,
                     up = s.orientation * base.camera.up;
    std::ostringstream t;
    t.precision(17);
    t << "camera.time=" << s.event.t;
    const std::string cam = " --set 'camera.position=" + vec3(s.event.x.x, s.event.x.y, s.event.x.z) +
                            "' --set " + t.str() + " --set 'camera.forward=" + vec3(f.x, f.y, f.z) +
                            "' --set 'camera.up=" + vec3(up.x, up.y, up.z) +
                            "' --set 'camera.velocity={\"proper_velocity\": " + vec3(u.x, u.y, u.z) + "}'";
    const auto single = dir / ("single." + k + ".exr");
    const RunResult b = run_relray("render " + kScene + cam + " -o " + single.string() + kSmall);
    ASSERT_EQ(b.exit_code, 0) << b.output;
    const Exr e1 = read_exr(dir / ("seq." + k + ".exr")), e2 = read_exr(single);
    ASSERT_EQ(e1.channels.size(), e2.channels.size());
    for (const auto& [name, v] : e1.channels) {
      ASSERT_TRUE(e2.has(name)) << name;
      EXPECT_EQ(0, std::memcmp(v.data(), e2.channels.at(name).data(), v.size() * sizeof(float)))
          << "row " << row << ", channel " << name;
    }
  }
}

TEST(Sequence, ResumeSkipsCompleteFrames) {
  const auto dir = test_dir("seq_resume");
  ASSERT_EQ(run_relray(seq(dir, "--per-row --frames 0:1")).exit_code, 0);
  const RunResult r = run_relray(seq(dir, "--per-row --frames 0:2 --resume"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 0: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("skipped (--resume)"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "f.002.exr"));
}

// Without -o the frames are named after the scene's output.exr and the worldline, so a
// quick sequence does not overwrite frames rendered with -o out.%04d.exr (the README's).
TEST(Sequence, WithoutOutputTheFramesAreNamedAfterTheWorldline) {
  const auto dir = test_dir("seq_default_name");
  const auto scene = dir / "scene.json";
  std::filesystem::copy_file(kScene, scene);
  ASSERT_EQ(run_relray("render " + scene.string() + " --worldline " + kWorldline +
                       " --per-row --frames 0:0 -o " + (dir / "s.%04d.exr").string() + kSmall)
                .exit_code,
            0);
  const std::string readme_frame = read_bytes(dir / "s.0000.exr");
  const RunResult r = run_relray("render " + scene.string() + " --worldline " + kWorldline +
                                 " --fps 1 --frames 0:1 --set 'output.exr=\"s.exr\"'" + kSmall);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "s.worldline_hyperbolic.0000.exr")) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "s.worldline_hyperbolic.0001.exr")) << r.output;
  EXPECT_EQ(read_bytes(dir / "s.0000.exr"), readme_frame);
  EXPECT_FALSE(std::filesystem::exists(dir / "s.0001.exr"));
}

TEST(Sequence, BadOptionsAreOneLineErrorsAndRenderNothing) {
  const auto dir = test_dir("seq_bad");
  const auto bad_wl =
      write_text(dir / "bad.csv", "# relray-worldline/1 units: c = 1, lengths in scene units, tau "
                                  "and t in scene units / c\ntau,t,x,y,z,ux,uy,uz\n0,0,0,1,0,0,0,0\n");
  // Command-line mistakes exit 2 (README), a bad input file 1.
  struct Case {
    std::string args, expect;
    int code;
  };
  const std::vector<Case> cases = {
      {seq(dir, "--frames 0:1"), "exactly one of --fps", 2},
      {seq(dir, "--fps 1 --per-row"), "exactly one of --fps", 2},
      {seq(dir, "--per-row --frames 0:99999"), "outside the worldline", 2},
      {seq(dir, "--per-row --frames 3:1"), "A:B", 2},
      {"render " + kScene + " --worldline " + kWorldline + " --per-row -o " + (dir / "f.exr").string() +
           kSmall,
       "frame number field", 2},
      {"render " + kScene + " --worldline " + bad_wl.string() + " --per-row -o " +
           (dir / "f.%d.exr").string() + kSmall,
       "bad.csv:", 1},
      {"render " + kScene + " --frames 0:1" + kSmall, "go with --worldline", 2},
  };
  for (const auto& [args, expect, code] : cases) {
    const RunResult r = run_relray(args);
    EXPECT_EQ(r.exit_code, code) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  size_t exr = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    exr += e.path().extension() == ".exr";
  EXPECT_EQ(exr, 0u);
}

} // namespace
} // namespace relray::e2e
