// Issue 25, item 4: the Doppler range a single frame's spectral bound is checked over must
// bracket every D its pixels see, at rapidity 700 too, with and without the searchlight.
// The stated range (relray:spectral_error, "D in [lo, hi]") is compared with the log_doppler
// AOV (ln D of each pixel's centre ray, exact where D leaves float32) over a sweep of
// rapidities, fields of view and directions of motion.
#include "e2e_util.h"

#include <cmath>
#include <gtest/gtest.h>
#include <regex>

namespace relray::e2e {
namespace {

struct Range {
  double lo = 0, hi = 0;
};

Range stated(const Exr& e) {
  const std::string s = e.spec.get_string_attribute("relray:spectral_error");
  std::smatch m;
  const std::regex re("D in \\[([-+0-9.eE]+), ([-+0-9.eE]+)\\]");
  EXPECT_TRUE(std::regex_search(s, m, re)) << s;
  return {std::stod(m[1]), std::stod(m[2])};
}

TEST(DopplerRange, TheStatedRangeBracketsEveryPixelsDAtAnyRapidity) {
  const auto dir = test_dir("doppler_range");
  int cases = 0;
  for (const double eta : {0.3, 3.0, 30.0, 300.0, 700.0})
    for (const double fov : {1.0, 10.0, 90.0})
      for (const char* motion : {"[0, 0, 1]", "[1, 0, 0.2]", "[0, 0, -1]"})
        for (const bool searchlight : {true, false}) {
          if (!searchlight && eta < 700.0) continue; // with and without it at the extreme
          const auto scene = write_text(dir / "s.json", std::string(R"({ "format": "relray-scene/1",
  "camera": { "resolution": [24, 24], "fov_deg": )") + std::to_string(fov) +
                                                            R"(, "forward": [0, 0, 1], "up": [0, 1, 0],
              "velocity": { "rapidity": )" + std::to_string(eta) +
                                                            R"(, "direction": )" + motion + R"( } },
  "background": { "spectrum": { "planck": { "temperature_K": 2800 } } },
  "objects": [],
  "render": { "spp": 1, "effects": { "searchlight": )" + (searchlight ? "true" : "false") +
                                                            R"( } },
  "output": { "aovs": ["log_doppler"] } })");
          const auto exr = dir / "o.exr";
          const RunResult r = run_relray("render " + scene.string() + " -q -o " + exr.string());
          ASSERT_EQ(r.exit_code, 0) << r.output;
          const Exr e = read_exr(exr);
          const Range s = stated(e);
          ASSERT_GT(s.lo, 0.0);
          ASSERT_GE(s.hi, s.lo);
          const double llo = std::log(s.lo), lhi = std::log(s.hi);
          const auto& ln = e.channels.at("doppler.lnD");
          double mn = INFINITY, mx = -INFINITY;
          for (float v : ln) {
            mn = std::min(mn, double(v));
            mx = std::max(mx, double(v));
          }
          const std::string what = "eta " + std::to_string(eta) + " fov " + std::to_string(fov) + " motion " +
                                   motion + (searchlight ? " searchlight" : "");
          // float32 ln D: 1e-6 relative slack for its rounding.
          EXPECT_LE(llo, mn + 1e-6 * std::abs(mn) + 1e-9)
              << what << ": stated [" << llo << ", " << lhi << "], pixels [" << mn << ", " << mx << "]";
          EXPECT_GE(lhi, mx - 1e-6 * std::abs(mx) - 1e-9)
              << what << ": stated [" << llo << ", " << lhi << "], pixels [" << mn << ", " << mx << "]";
          // The view's range, not the whole sphere's [e^-eta, e^eta] (D = 1 is always in it:
          // the lights' normalisation): a 1-degree view along n at eta >= 30 sees at most
          // D = 2 sinh(eta) sin^2(0.5 deg / 2 x sqrt 2) ~ e^(eta - 10).
          if (fov == 1.0 && std::string(motion) == "[0, 0, 1]" && eta >= 30.0) {
            EXPECT_LT(lhi, eta - 5.0) << what;
          }
          ++cases;
        }
  EXPECT_EQ(cases, 54);
}

} // namespace
} // namespace relray::e2e
