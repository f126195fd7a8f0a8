// Frame sequences along a worldline through the real CLI: frames split across runs equal
// the frames of one run byte for byte (render-farm sharding), every frame records its
// frame number and tau, --resume skips complete frames, and bad options are one-line
// errors that render nothing.
#include "e2e_util.h"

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
  const auto one = test_dir("seq_one"), two = test_dir("seq_two");
  const RunResult a = run_relray(seq(one, "--fps 0.25 --frames 0:3"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const RunResult b1 = run_relray(seq(two, "--fps 0.25 --frames 0:1 --threads 1"));
  const RunResult b2 = run_relray(seq(two, "--fps 0.25 --frames 2:3"));
  ASSERT_EQ(b1.exit_code, 0) << b1.output;
  ASSERT_EQ(b2.exit_code, 0) << b2.output;
  for (const char* f : {"f.000.exr", "f.001.exr", "f.002.exr", "f.003.exr"}) {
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

TEST(Sequence, ResumeSkipsCompleteFrames) {
  const auto dir = test_dir("seq_resume");
  ASSERT_EQ(run_relray(seq(dir, "--per-row --frames 0:1")).exit_code, 0);
  const RunResult r = run_relray(seq(dir, "--per-row --frames 0:2 --resume"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 0: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("skipped (--resume)"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "f.002.exr"));
}

TEST(Sequence, BadOptionsAreOneLineErrorsAndRenderNothing) {
  const auto dir = test_dir("seq_bad");
  const auto bad_wl =
      write_text(dir / "bad.csv", "# relray-worldline/1 units: c = 1, lengths in scene units, tau "
                                  "and t in scene units / c\ntau,t,x,y,z,ux,uy,uz\n0,0,0,1,0,0,0,0\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {seq(dir, "--frames 0:1"), "exactly one of --fps"},
      {seq(dir, "--fps 1 --per-row"), "exactly one of --fps"},
      {seq(dir, "--per-row --frames 0:99999"), "outside the worldline"},
      {seq(dir, "--per-row --frames 3:1"), "A:B"},
      {"render " + kScene + " --worldline " + kWorldline + " --per-row -o " + (dir / "f.exr").string() +
           kSmall,
       "frame number field"},
      {"render " + kScene + " --worldline " + bad_wl.string() + " --per-row -o " +
           (dir / "f.%d.exr").string() + kSmall,
       "bad.csv:"},
      {"render " + kScene + " --frames 0:1" + kSmall, "go with --worldline"},
  };
  for (const auto& [args, expect] : cases) {
    const RunResult r = run_relray(args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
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
