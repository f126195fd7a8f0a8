// Stiff and extreme cases (beta -> 1, huge Doppler factors): whatever the velocity, no
// NaN or inf reaches a pixel, and what could not be represented is counted, not hidden.
#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"

#include <cmath>
#include <gtest/gtest.h>

namespace relray::render {
namespace {

RenderResult render_at(double eta) {
  std::ostringstream s;
  s.precision(17);
  s << R"({ "format": "relray-scene/1",
    "camera": { "fov_deg": 60, "resolution": [31, 31], "position": [0, 1, 0],
                "velocity": { "rapidity": )"
    << eta << R"(, "direction": [0, 0, 1] } },
    "lights": [ { "type": "directional", "direction_to_light": [0.2, 1, -0.3],
                  "spectrum": { "rayleigh_jeans": { "temperature_K": 5000 } }, "illuminance_lux": 1000 } ],
    "materials": { "g": { "type": "lambert", "reflectance": 0.5 },
                   "l": { "type": "lambert", "reflectance": { "lines_nm": [[500, 0.5]] } },
                   "e": { "type": "emitter", "spectrum": { "planck": { "temperature_K": 3000 } } } },
    "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "g",
                   "checker": { "size": 1, "material": "l" } },
                 { "type": "sphere", "center": [0, 1, 10], "radius": 1, "material": "e" },
                 { "type": "sphere", "center": [0, 1, -10], "radius": 3, "material": "g" } ],
    "background": { "spectrum": { "rayleigh_jeans": { "temperature_K": 3 } } },
    "render": { "spp": 2, "spectral": { "samples": 32 } },
    "output": { "aovs": ["doppler", "depth", "world_direction", "normal", "stderr"] } })";
  return render(scene::load_scene_string(s.str(), "extreme.json", "."), RenderSettings{});
}

class Extreme : public ::testing::TestWithParam<double> {};

TEST_P(Extreme, NoNonFiniteValueReachesAPixel) {
  const double eta = GetParam();
  const RenderResult r = render_at(eta);
  for (const Channel& c : r.image.channels)
    for (float v : c.data)
      ASSERT_TRUE(std::isfinite(v) || (c.name == "Z" && v == INFINITY))
          << c.name << " at eta " << eta; // Z: +inf on misses
  // The centre ray looks along the motion: D = exp(-eta), where float32 can hold it.
  const float d = r.image.find("doppler.D")->data[15 * 31 + 15];
  if (eta < 85) {
    EXPECT_NEAR(d / std::exp(-eta), 1.0, 1e-6) << eta;
  }
  // World directions stay unit vectors.
  for (size_t p = 0; p < 31 * 31; ++p) {
    const double x = r.image.find("world_dir.X")->data[p], y = r.image.find("world_dir.Y")->data[p],
                 z = r.image.find("world_dir.Z")->data[p];
    ASSERT_NEAR(x * x + y * y + z * z, 1.0, 1e-6);
  }
}

// Up to eta ~ 19 beta is distinguishable from 1 in double; beyond, only rapidity works.
// 38..94 is where world rays graze the lit floor and meet it ~1e18 units away (shadow
// rays must still be traceable there).
INSTANTIATE_TEST_SUITE_P(Rapidities, Extreme,
                         ::testing::Values(1e-9, 3.0, 19.0, 38.0, 40.0, 60.0, 90.0, 150.0, 400.0, 700.0));

TEST(Extreme, UnrepresentableValuesAreCounted) {
  // At eta = 700 the forward emitter would have luminance ~exp(700) cd/m^2: beyond double.
  // Such samples are dropped and counted; the D AOV far off-axis overflows float32 and is
  // clamped and counted.
  const RenderResult r = render_at(700.0);
  EXPECT_GT(r.stats.nonfinite_samples + r.stats.clamped_values, 0u);
  const RenderResult calm = render_at(3.0);
  EXPECT_EQ(calm.stats.nonfinite_samples, 0u);
  EXPECT_EQ(calm.stats.clamped_values, 0u);
}

} // namespace
} // namespace relray::render
