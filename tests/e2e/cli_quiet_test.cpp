// -q means the same for every command (docs/cli.md, "Output"): no progress bar and no
// per-frame or per-pass lines, the one summary line kept; and a summary names its output
// as the user gave it.
#include "e2e_util.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";
const std::string kWorldline = std::string(RELRAY_SOURCE_DIR) + "/scenes/worldline_hyperbolic.csv";
const std::string kSmall = " --spp 2 --reproducible --set 'camera.resolution=[24,16]'";

long lines(const std::string& s) { return long(std::count(s.begin(), s.end(), '\n')); }

TEST(CliQuiet, SingleRenderPrintsExactlyTheSummaryLine) {
  const auto dir = test_dir("quiet_single");
  const RunResult r = run_relray("render " + kScene + kSmall + " -q -o " + (dir / "a.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lines(r.output), 1) << r.output;
  EXPECT_EQ(r.output.rfind("rendered 24x16, 2 spp, ", 0), 0u) << r.output;
  // A noise target's per-pass lines are chatter too.
  const RunResult t =
      run_relray("render " + kScene + kSmall + " -q --target-noise 0.5 -o " + (dir / "b.exr").string());
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_EQ(lines(t.output), 1) << t.output;
  EXPECT_EQ(t.output.rfind("rendered 24x16, ", 0), 0u) << t.output;
  // Without -q the passes are listed before it.
  const RunResult v =
      run_relray("render " + kScene + kSmall + " --target-noise 0.5 -o " + (dir / "c.exr").string());
  ASSERT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("pass: 2 spp"), std::string::npos) << v.output;
}

TEST(CliQuiet, ThreeFrameSequencePrintsOneSummaryLine) {
  const auto dir = test_dir("quiet_sequence");
  const std::string pattern = (dir / "f.%03d.exr").string();
  const std::string cmd =
      "render " + kScene + kSmall + " --worldline " + kWorldline + " --fps 0.25 --frames 0:2 -o " + pattern;
  const RunResult r = run_relray(cmd + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lines(r.output), 1) << r.output;
  EXPECT_EQ(r.output.rfind("sequence: 3 frames, 3 rendered, 0 kept (--resume), ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find(" -> " + pattern + "\n"), std::string::npos) << r.output;
  for (const char* f : {"f.000.exr", "f.001.exr", "f.002.exr"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // --resume keeps them all: still one line, counting them as kept.
  const RunResult again = run_relray(cmd + " -q --resume");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(lines(again.output), 1) << again.output;
  EXPECT_EQ(again.output.rfind("sequence: 3 frames, 0 rendered, 3 kept (--resume), ", 0), 0u) << again.output;
  // Without -q: a line per frame, then the same summary.
  const RunResult loud = run_relray(cmd);
  ASSERT_EQ(loud.exit_code, 0) << loud.output;
  EXPECT_EQ(lines(loud.output), 4) << loud.output;
  EXPECT_NE(loud.output.find("frame 2 (3/3)"), std::string::npos) << loud.output;
  EXPECT_NE(loud.output.find("\nsequence: 3 frames, 3 rendered"), std::string::npos) << loud.output;
}

// The summary's path is the one given: relative stays relative, absolute stays absolute.
TEST(CliQuiet, OutputPathIsPrintedAsGiven) {
  const auto dir = test_dir("quiet_paths");
  std::filesystem::create_directories(dir / "sub");
  const RunResult rel = run_command("cd " + dir.string() + " && " + RELRAY_CLI + " render " + kScene +
                                    kSmall + " -q -o sub/r.exr");
  ASSERT_EQ(rel.exit_code, 0) << rel.output;
  EXPECT_TRUE(rel.output.ends_with(" -> sub/r.exr\n")) << rel.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "sub" / "r.exr"));
  const std::string abs = (std::filesystem::absolute(dir) / "sub" / "a.exr").string();
  const RunResult ab = run_relray("render " + kScene + kSmall + " -q -o " + abs);
  ASSERT_EQ(ab.exit_code, 0) << ab.output;
  EXPECT_TRUE(ab.output.ends_with(" -> " + abs + "\n")) << ab.output;
  // Without -o: output.exr relative to the scene file, as given relative to the current folder.
  std::filesystem::copy_file(kScene, dir / "s.json");
  const RunResult def = run_command("cd " + dir.string() + " && " + RELRAY_CLI + " render s.json" + kSmall +
                                    " -q --set output.exr=sub/d.exr");
  ASSERT_EQ(def.exit_code, 0) << def.output;
  EXPECT_TRUE(def.output.ends_with(" -> sub/d.exr\n")) << def.output;
}

// Times in a unit that fits, never "0.000 s" for a small render.
TEST(CliQuiet, TimesHaveAUnitThatFits) {
  const auto dir = test_dir("quiet_time");
  const RunResult r = run_relray("render " + kScene + kSmall + " -q -o " + (dir / "t.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("0.000 s"), std::string::npos) << r.output;
  EXPECT_TRUE(r.output.find(" ms, ") != std::string::npos || r.output.find(" s, ") != std::string::npos)
      << r.output;
}

} // namespace
} // namespace relray::e2e
