// The ln D table (spectral/log_doppler_table.h) through the real CLI: a moving camera
// sees coloured (RGB-upsampled and tabulated) reflectances under a Planck light; with
// render.spectral.method auto those terms go through the table, with exact through
// direct quadrature. `relray info` names the table for them, and the images agree
// within the stated bounds: every term of a pixel is positive, so the pixel's XYZ is
// within the largest term bound B relative per component, and RGB = M XYZ gives
// |dRGB|_inf <= |M|_inf |M^-1|_inf B |RGB|_inf ~ 5.8 B |RGB|_inf (as in
// fast_paths_test.cpp), plus float32 rounding of both images. B is the larger of the
// Planck table's bound and the ln D table's, which is at most 2 kTarget + kRounding by
// construction (and each term's bound is printed in the plan).
#include "e2e_util.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/log_doppler_table.h"
#include "relray/spectral/planck_table.h"
#include "relray/spectral/quadrature.h"

#include <cmath>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

const char* kScene = R"({
  "format": "relray-scene/1",
  "camera": {
    "model": "pinhole", "fov_deg": 100, "resolution": [96, 54],
    "position": [0, 1.2, 0], "forward": [0, -0.1, 1], "up": [0, 1, 0],
    "velocity": { "beta": 0.7, "direction": [0, 0, 1] }
  },
  "lights": [
    { "type": "directional", "direction_to_light": [0.4, 1.0, -0.6],
      "spectrum": { "planck": { "temperature_K": 5800 } }, "illuminance_lux": 10000 }
  ],
  "materials": {
    "orange": { "type": "lambert", "reflectance": { "rgb": [0.8, 0.3, 0.1] } },
    "teal": { "type": "lambert", "reflectance": { "table": { "values":
      [[380, 0.1], [420, 0.3], [460, 0.55], [500, 0.6], [540, 0.45], [580, 0.25], [620, 0.15], [700, 0.1], [780, 0.1]],
      "extrapolation": "clamp" } } }
  },
  "objects": [
    { "type": "plane", "name": "floor", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "orange",
      "checker": { "size": 1, "material": "teal" } },
    { "type": "sphere", "name": "ball", "center": [0, 1, 7], "radius": 1, "material": "teal" }
  ],
  "render": { "spp": 2, "seed": 1, "spectral": { "method": "auto", "samples": 96 } },
  "output": { "exr": "out.exr" }
})";

TEST(LogDopplerTableCli, InfoNamesTheTableAndAutoAgreesWithExact) {
  const auto dir = test_dir("log_doppler_table");
  const auto scene = write_text(dir / "coloured.json", kScene);

  const RunResult info = run_relray("info " + scene.string());
  ASSERT_EQ(info.exit_code, 0) << info.output;
  // The smooth coloured term (rgb reflectance x light 0) is tabulated over ln D. The table
  // reflectance's kinks (rows 40 nm apart) raise its nodes (their h^2/8 bound,
  // docs/physics.md section 4) to where the ln D table no longer pays: it says which.
  for (const char* m : {"material 'orange' x light 0", "material 'teal' x light 0"}) {
    const size_t at = info.output.find(m);
    ASSERT_NE(at, std::string::npos) << info.output;
    const std::string line = info.output.substr(at, info.output.find('\n', at) - at);
    if (std::string(m).find("orange") != std::string::npos) {
      EXPECT_NE(line.find("ln D table ("), std::string::npos) << line;
    } else {
      EXPECT_TRUE(line.find("ln D table (") != std::string::npos ||
                  line.find("direct quadrature") != std::string::npos)
          << line;
    }
  }
  const RunResult exact_info = run_relray("info " + scene.string() + " --set render.spectral.method=exact");
  ASSERT_EQ(exact_info.exit_code, 0) << exact_info.output;
  EXPECT_EQ(exact_info.output.find("ln D table"), std::string::npos) << exact_info.output;

  const RunResult a =
      run_relray("render " + scene.string() + " --threads 2 -o " + (dir / "auto.exr").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const RunResult e =
      run_relray("render " + scene.string() + " --threads 2 --set render.spectral.method=exact -o " +
                 (dir / "exact.exr").string());
  ASSERT_EQ(e.exit_code, 0) << e.output;
  const Exr fast = read_exr(dir / "auto.exr"), exact = read_exr(dir / "exact.exr");

  const auto cmf = spectral::ColorMatchingFunctions::load(RELRAY_SOURCE_DIR "/data/cie1931_2deg_xyz_1nm.csv");
  double bound = 2.0 * spectral::LogDopplerTable::kTarget + spectral::LogDopplerTable::kRounding;
  for (int n : {96, 191, 381})
    bound = std::max(bound, spectral::SpectralQuadrature(cmf, n).planck_table().relative_error_bound());
  ASSERT_LE(bound, 1e-5);
  const double tol = 5.8 * bound + 4.0 * 0x1.0p-24;
  const size_t n = fast.channels.at("R").size();
  double worst = 0.0;
  size_t lit = 0, differ = 0;
  for (size_t i = 0; i < n; ++i) {
    double peak = 0.0;
    for (const char* ch : {"R", "G", "B"})
      peak = std::max(peak, double(std::abs(exact.channels.at(ch)[i])));
    lit += peak > 0.0;
    for (const char* ch : {"R", "G", "B"}) {
      const double d = std::abs(double(fast.channels.at(ch)[i]) - double(exact.channels.at(ch)[i]));
      differ += d > 0.0;
      ASSERT_LE(d, tol * peak + 1e-38) << "channel " << ch << " pixel " << i;
      if (peak > 0.0) worst = std::max(worst, d / peak);
    }
  }
  EXPECT_GT(lit, n / 2) << "a black image would prove nothing";
  // The table is really used: the images are not bitwise the same everywhere.
  EXPECT_GT(differ, 0u);
  std::printf("coloured scene: auto (ln D table) vs exact, worst |dRGB| / |RGB|_inf %.3g (allowed %.3g)\n",
              worst, tol);
}

} // namespace
} // namespace relray::e2e
