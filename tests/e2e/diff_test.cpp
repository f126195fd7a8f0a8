// `relray diff` through the real CLI on real renders: two seeds of the same scene are
// consistent with noise; the searchlight effect switched off, and a 1 % brighter light at
// 64 spp, are different; exit status 0 / 1 / 2 like diff(1), errors in one line.
#include "e2e_util.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";

std::filesystem::path render(const std::filesystem::path& dir, const std::string& name, const std::string& extra) {
  const auto out = dir / (name + ".exr");
  const RunResult r = run_relray("render " + kScene +
                                 " --set 'camera.resolution=[96,54]' --set 'output.aovs=[\"stderr\"]' --spp 64 "
                                 "--reproducible -o " +
                                 out.string() + " " + extra);
  if (r.exit_code != 0) throw std::runtime_error(r.output);
  return out;
}

TEST(DiffCli, SeedsAgreeAndRealChangesDiffer) {
  const auto dir = test_dir("diff");
  const auto a = render(dir, "a", "--seed 1"), b = render(dir, "b", "--seed 2");
  const RunResult same = run_relray("diff " + a.string() + " " + b.string() + " --diff-image " +
                                    (dir / "d.png").string());
  EXPECT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find("consistent with noise"), std::string::npos) << same.output;
  auto in = OIIO::ImageInput::open((dir / "d.png").string());
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().width, 96);
  EXPECT_EQ(in->spec().nchannels, 3);

  const auto no_searchlight = render(dir, "c", "--seed 2 --set render.effects.searchlight=false");
  const RunResult off = run_relray("diff " + a.string() + " " + no_searchlight.string());
  EXPECT_EQ(off.exit_code, 1) << off.output;
  EXPECT_NE(off.output.find("DIFFERENT"), std::string::npos) << off.output;

  // The default light is 10000 lux: 1 % more.
  const auto brighter = render(dir, "d", "--seed 2 --set lights[0].illuminance_lux=10100");
  const RunResult one = run_relray("diff " + a.string() + " " + brighter.string());
  EXPECT_EQ(one.exit_code, 1) << one.output;
  EXPECT_NE(one.output.find("image means differ"), std::string::npos) << one.output;
}

TEST(DiffCli, TroubleIsExitTwoInOneLine) {
  const auto dir = test_dir("diff_bad");
  const auto a = render(dir, "a", "--seed 1");
  for (const std::string& args : {a.string() + " " + (dir / "missing.exr").string(),
                                  a.string() + " " + a.string() + " --diff-image " + (dir / "x.jpg").string(),
                                  a.string() + " " + a.string() + " --channels Q"}) {
    const RunResult r = run_relray("diff " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_EQ(r.output.rfind("relray: error: ", 0), 0u) << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.jpg"));
  // A file equals itself exactly.
  EXPECT_EQ(run_relray("diff " + a.string() + " " + a.string()).exit_code, 0);
}

} // namespace
} // namespace relray::e2e
