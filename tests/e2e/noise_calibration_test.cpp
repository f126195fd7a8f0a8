// Issue 23 items 4 and 5: relray's noise estimate is calibrated for its stratified
// sampling (the stderr AOV from render.replicas independent replica means), and `relray
// diff`'s tests hold their levels. The real CLI renders the README's default scene at
// 96x54 and 16 spp with 60 seed pairs; the EXRs are read with OpenImageIO, and the
// statistics below are computed here, independently of relray's own diff:
// - in each of 24 regions of every pair, z = sum(b - a) / sqrt(sum(sa^2 + sb^2)): under
//   "the same image, independent seeds" these ~1100 values (regions of sky alone have no
//   spread) are standard normal, so their spread must be within 10 % of 1 (a per-sample
//   stderr read 0.48 here: it overstated the error of stratified samples about 2x). The
//   spread is taken robustly (1.4826 x the median absolute deviation), because of a
//   known rare event: a pixel whose 4 replicas all drew the same strata of a small bright
//   feature shows almost no spread while its error is large (measured: 1 region of 1134,
//   z = -34, docs/outputs.md); at most 2 regions may have |z| > 6;
// - relray diff's image-mean z of G over the 60 pairs (spread within 0.3 of 1, over 3 of
//   its own standard errors), and its false alarms at level 0.01 (at most 3 of 60);
// - a 1 % brighter light is found in every one of 5 pairs.
#include "e2e_util.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <regex>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";

std::filesystem::path render_default(const std::filesystem::path& dir, int spp, int seed,
                                     const std::string& extra = "") {
  const auto out = dir / ("s" + std::to_string(seed) + (extra.empty() ? "" : "_light") + ".exr");
  const RunResult r =
      run_relray("render " + kScene + " -q --spp " + std::to_string(spp) + " --seed " + std::to_string(seed) +
                 " --set camera.resolution=[96,54] --set 'output.aovs=[\"stderr\",\"sample_stderr\"]' " +
                 extra + " -o " + out.string());
  if (r.exit_code != 0) throw std::runtime_error("render failed: " + r.output);
  return out;
}

double parse_z(const std::string& out, const std::string& channel) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(channel + " z = ([-0-9.e+]+)")))
    throw std::runtime_error("no z in: " + out);
  return std::stod(m[1]);
}

double robust_spread(std::vector<double> v) {
  const auto median = [](std::vector<double> x) {
    std::nth_element(x.begin(), x.begin() + long(x.size() / 2), x.end());
    return x[x.size() / 2];
  };
  const double m = median(v);
  for (double& x : v)
    x = std::abs(x - m);
  return 1.4826 * median(v);
}

double spread(const std::vector<double>& v) {
  double mean = 0.0, s2 = 0.0;
  for (double x : v)
    mean += x / double(v.size());
  for (double x : v)
    s2 += (x - mean) * (x - mean) / double(v.size() - 1);
  return std::sqrt(s2);
}

TEST(NoiseCalibration, StderrIsTheErrorOfStratifiedPixelsAndDiffHoldsItsLevel) {
  const auto dir = test_dir("noise_calibration");
  const int pairs = 60, spp = 16;
  std::vector<double> region_z, diff_z;
  int false_alarms = 0;
  for (int k = 0; k < pairs; ++k) {
    const auto a = render_default(dir, spp, 100 + 2 * k), b = render_default(dir, spp, 101 + 2 * k);
    const RunResult d = run_relray("diff " + a.string() + " " + b.string());
    ASSERT_TRUE(d.exit_code == 0 || d.exit_code == 1) << d.output;
    false_alarms += d.exit_code;
    diff_z.push_back(parse_z(d.output, "G"));
    const Exr A = read_exr(a), B = read_exr(b);
    for (int ry = 0; ry < 4; ++ry)
      for (int rx = 0; rx < 6; ++rx) {
        double sd = 0.0, sv = 0.0;
        for (int y = ry * 54 / 4; y < (ry + 1) * 54 / 4; ++y)
          for (int x = rx * 16; x < (rx + 1) * 16; ++x) {
            sd += double(B.at("G", x, y)) - double(A.at("G", x, y));
            sv += std::pow(double(A.at("stderr.G", x, y)), 2) + std::pow(double(B.at("stderr.G", x, y)), 2);
          }
        if (sv > 0.0) region_z.push_back(sd / std::sqrt(sv));
      }
  }
  const double rs = robust_spread(region_z), ds = spread(diff_z);
  const auto wild =
      std::count_if(region_z.begin(), region_z.end(), [](double z) { return std::abs(z) > 6.0; });
  std::printf(
      "%zu region z: robust spread %.3f, spread %.3f, %ld beyond 6; %d pairs: diff's G z spread %.3f; "
      "false alarms %d at level 0.01\n",
      region_z.size(), rs, spread(region_z), long(wild), pairs, ds, false_alarms);
  EXPECT_GT(region_z.size(), 1000u); // regions of sky alone have no spread
  EXPECT_NEAR(rs, 1.0, 0.1);
  EXPECT_LE(wild, 2);
  // 60 values: the spread's own standard error is ~9 %; over 3 of them either side.
  EXPECT_NEAR(ds, 1.0, 0.3);
  EXPECT_LE(false_alarms, 3); // 0.6 expected at level 0.01; P(>= 4) < 3e-3
}

TEST(NoiseCalibration, AOnePercentBrighterLightIsFoundAt16Spp) {
  const auto dir = test_dir("noise_calibration_light");
  for (int k = 0; k < 5; ++k) {
    const auto a = render_default(dir, 16, 500 + 2 * k);
    const auto b = render_default(dir, 16, 501 + 2 * k, "--set 'lights[0].illuminance_lux=10100'");
    const RunResult d = run_relray("diff " + a.string() + " " + b.string());
    EXPECT_EQ(d.exit_code, 1) << d.output;
    EXPECT_NE(d.output.find("signs lean one way"), std::string::npos) << d.output;
  }
}

TEST(NoiseCalibration, DiffRefusesNanOptionsAndFailsOnNan) {
  const auto dir = test_dir("noise_calibration_nan");
  const auto a = render_default(dir, 4, 1);
  for (const char* opt : {"--threshold nan", "--level nan", "--max-fraction nan"}) {
    const RunResult r = run_relray(std::string("diff ") + opt + " " + a.string() + " " + a.string());
    EXPECT_EQ(r.exit_code, 2) << opt << ": " << r.output;
    EXPECT_NE(r.output.find("relray: error: "), std::string::npos) << r.output;
  }
  // An EXR whose R is NaN everywhere, written by OpenImageIO's own tool.
  const auto nan = dir / "nan.exr";
  const RunResult w = run_command("oiiotool " + a.string() + " --ch R,G,B --mulc 0,1,1 --addc nan,0,0 -o " +
                                  nan.string() + " 2>&1");
  ASSERT_EQ(w.exit_code, 0) << w.output;
  const RunResult rgb =
      run_command("oiiotool " + a.string() + " --ch R,G,B -o " + (dir / "rgb.exr").string());
  ASSERT_EQ(rgb.exit_code, 0) << rgb.output;
  const RunResult d = run_relray("diff " + (dir / "rgb.exr").string() + " " + nan.string());
  EXPECT_EQ(d.exit_code, 1) << d.output;
  EXPECT_NE(d.output.find("NaN or infinite"), std::string::npos) << d.output;
  EXPECT_EQ(run_relray("diff " + nan.string() + " " + nan.string()).exit_code, 0);
  // Made NaN on purpose: not for the scan of the suite's images (output_scan_test.cpp).
  std::filesystem::remove(nan);
}

} // namespace
} // namespace relray::e2e
