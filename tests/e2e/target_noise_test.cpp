// Issue 9 item 3 through the real CLI: `--target-noise P` renders passes of doubling spp
// until the estimated relative noise is at most P (docs/outputs.md, "Rendering to a
// target"). The actual error of the image it stops at, measured against a 2048-spp render
// of the same scene with another seed, is at most P within the estimate's stated margin
// (reported / actual in [0.8, 1.25], tests/render/noise_estimate_test.cpp), and more than
// half of P: the calibrated estimate (render.replicas) does not over-render, where the
// per-sample one read 1.4-3.2x the actual error. The passes are deterministic.
#include "e2e_util.h"

#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

std::vector<double> luminance(const Exr& e) {
  const auto& r = e.channels.at("R");
  const auto& g = e.channels.at("G");
  const auto& b = e.channels.at("B");
  std::vector<double> y(r.size());
  for (size_t i = 0; i < y.size(); ++i)
    y[i] = 0.2126 * r[i] + 0.7152 * g[i] + 0.0722 * b[i];
  return y;
}

TEST(TargetNoise, DefaultSceneStopsWhereTheActualErrorIsWithinTheTarget) {
  const auto dir = test_dir("target_noise");
  const std::string scene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";
  // The default scene at 48x27 pixels keeps the 2048-spp reference affordable.
  const std::string small = scene + " --set camera.resolution=[48,27] --reproducible";
  const double target = 0.05;
  const RunResult r =
      run_relray("render " + small + " --target-noise 0.05 --threads 2 -o " + (dir / "t.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("target: target reached"), std::string::npos) << r.output;
  const Exr t = read_exr(dir / "t.exr");
  const int spp = t.spec.get_int_attribute("relray:spp");
  const double reported = t.spec.get_float_attribute("relray:relative_noise");
  EXPECT_LE(reported, target);
  EXPECT_GT(spp, 4); // the scene's own 4 spp are not enough
  EXPECT_NE(t.spec.get_string_attribute("relray:target").find("target reached"), std::string::npos);

  // The same passes give the same bytes, on one thread as on two.
  const RunResult r1 =
      run_relray("render " + small + " --target-noise 0.05 --threads 1 -o " + (dir / "t1.exr").string());
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  EXPECT_EQ(read_bytes(dir / "t.exr"), read_bytes(dir / "t1.exr"));

  const RunResult rr =
      run_relray("render " + small + " --spp 2048 --seed 77 -o " + (dir / "ref.exr").string());
  ASSERT_EQ(rr.exit_code, 0) << rr.output;
  const std::vector<double> y = luminance(t), ref = luminance(read_exr(dir / "ref.exr"));
  double mean = 0.0, e2 = 0.0;
  for (size_t i = 0; i < y.size(); ++i) {
    mean += ref[i] / double(y.size());
    e2 += (y[i] - ref[i]) * (y[i] - ref[i]) / double(y.size());
  }
  const double actual = std::sqrt(e2) / mean;
  std::printf("stopped at %d spp: reported %.4g, actual %.4g (target %.3g)\n", spp, reported, actual, target);
  EXPECT_LE(actual, target / 0.8);
  // One pass fewer (half the spp) would have missed: noise falls at most ~1/spp^0.75 with
  // stratification, so the pass that stops is within 2^0.75 of the target, less margin.
  EXPECT_GT(actual, 0.5 * target);
}

TEST(TargetNoise, TimeLimitAndWorldlineAreChecked) {
  const auto dir = test_dir("target_limits");
  const std::string scene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";
  // A time limit far below one pass still renders the first pass, then stops.
  const RunResult r = run_relray("render " + scene + " --set camera.resolution=[16,9] --time-limit 1e-6 -o " +
                                 (dir / "t.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("time limit"), std::string::npos) << r.output;
  EXPECT_EQ(read_exr(dir / "t.exr").spec.get_int_attribute("relray:spp"), 4);
  const RunResult bad = run_relray("render " + scene + " --target-noise -1");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

} // namespace
} // namespace relray::e2e
