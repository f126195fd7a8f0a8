// Acceptance point (a): an observer at rest renders exactly the non-relativistic image,
// and a moving observer with every effect switched off does too (docs/physics.md section 3:
// with aberration off the world ray is the observer ray; without Doppler and
// searchlight the spectrum is unchanged).
#include "e2e_util.h"

#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

std::string scene(const std::string& velocity, bool effects) {
  const std::string fx = effects ? "true" : "false";
  return R"({
  "format": "relray-scene/1",
  "camera": { "fov_deg": 80, "resolution": [80, 60], "position": [0, 1.5, -4],
              "forward": [0.1, -0.1, 1], "velocity": )" +
         velocity + R"( },
  "lights": [ { "type": "directional", "direction_to_light": [0.5, 1, -0.2],
                "spectrum": { "planck": { "temperature_K": 2800 } }, "illuminance_lux": 500 },
              { "type": "directional", "direction_to_light": [-0.7, 0.4, 0.1],
                "spectrum": { "rayleigh_jeans": { "temperature_K": 9000 } }, "illuminance_lux": 200 } ],
  "materials": { "g": { "type": "lambert", "reflectance": 0.6 },
                 "l": { "type": "lambert", "reflectance": { "lines_nm": [[480, 0.9], [590, 0.4]] } },
                 "e": { "type": "emitter", "spectrum": { "planck": { "temperature_K": 6000 } }, "scale": 1e-7 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "g",
                 "checker": { "size": 0.7, "material": "l" } },
               { "type": "sphere", "center": [0.5, 1, 3], "radius": 1, "material": "l" },
               { "type": "sphere", "center": [-2, 0.8, 4], "radius": 0.8, "material": "e" },
               { "type": "mesh", "vertices": [[1.5, 0, 5], [3, 0, 5], [2, 2.5, 6]], "triangles": [[0, 1, 2]], "material": "g" } ],
  "background": { "spectrum": { "planck": { "temperature_K": 12000 } }, "scale": 1e-9 },
  "render": { "spp": 3, "seed": 3, "spectral": { "samples": 32 },
              "effects": { "aberration": )" +
         fx + R"(, "doppler": )" + fx + R"(, "searchlight": )" + fx + R"( } },
  "output": { "exr": "out.exr", "aovs": ["depth", "normal", "object_id"] }
})";
}

Exr render(const std::string& name, const std::string& velocity, bool effects) {
  const auto dir = test_dir(name);
  const auto s = write_text(dir / "s.json", scene(velocity, effects));
  const RunResult r = run_relray("render " + s.string() + " --threads 2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_exr(dir / "out.exr");
}

void expect_identical(const Exr& a, const Exr& b) {
  ASSERT_EQ(a.channels.size(), b.channels.size());
  for (const auto& [name, data] : a.channels) {
    const auto& other = b.channels.at(name);
    ASSERT_EQ(data.size(), other.size());
    size_t diff = 0;
    for (size_t i = 0; i < data.size(); ++i)
      diff += data[i] != other[i];
    EXPECT_EQ(diff, 0u) << "channel " << name << " differs in " << diff << " pixels";
  }
}

TEST(Effects, RestEqualsEffectsOffBitForBit) {
  const Exr on = render("rest_on", R"({ "beta": 0, "direction": [0, 0, 1] })", true);
  const Exr off = render("rest_off", R"({ "beta": 0, "direction": [0, 0, 1] })", false);
  expect_identical(on, off);
  // The image is not trivially black.
  double sum = 0.0;
  for (float v : on.channels.at("G"))
    sum += v;
  EXPECT_GT(sum, 0.0);
}

TEST(Effects, MovingWithAllEffectsOffEqualsRest) {
  const Exr rest = render("rest_ref", R"({ "beta": 0, "direction": [0, 0, 1] })", true);
  const Exr moving = render("moving_off", R"({ "beta": 0.95, "direction": [0.2, 0.3, 1] })", false);
  expect_identical(rest, moving);
}

TEST(Effects, SpectralMethodAutoEqualsExact) {
  // "auto" evaluates Planck, Rayleigh-Jeans and grey terms by exact rearrangements of the
  // same quadrature that "exact" sums directly; the images agree to float32 rounding.
  const auto dir = test_dir("methods");
  const auto s = write_text(dir / "s.json", scene(R"({ "beta": 0.8, "direction": [0.2, 0.1, 1] })", true));
  const RunResult a = run_relray("render " + s.string() + " -o " + (dir / "auto.exr").string());
  const RunResult b = run_relray("render " + s.string() + " --set render.spectral.method=exact -o " +
                                 (dir / "exact.exr").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const Exr ea = read_exr(dir / "auto.exr"), eb = read_exr(dir / "exact.exr");
  EXPECT_EQ(ea.spec.get_string_attribute("relray:spectral_method"), "auto");
  EXPECT_EQ(eb.spec.get_string_attribute("relray:spectral_method"), "exact");
  double worst = 0.0, peak = 0.0;
  for (const char* ch : {"R", "G", "B"})
    for (float v : ea.channels.at(ch))
      peak = std::max(peak, double(std::abs(v)));
  for (const char* ch : {"R", "G", "B"}) {
    const auto& x = ea.channels.at(ch);
    const auto& y = eb.channels.at(ch);
    for (size_t i = 0; i < x.size(); ++i)
      worst = std::max(worst, std::abs(double(x[i]) - double(y[i])) / (std::abs(double(y[i])) + 1e-6 * peak));
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(Effects, MovingWithEffectsOnDiffers) {
  // Guards the two tests above against a renderer that ignores velocity altogether.
  const Exr rest = render("rest_ref2", R"({ "beta": 0, "direction": [0, 0, 1] })", true);
  const Exr moving = render("moving_on", R"({ "beta": 0.5, "direction": [0, 0, 1] })", true);
  size_t diff = 0;
  const auto& a = rest.channels.at("G");
  const auto& b = moving.channels.at("G");
  for (size_t i = 0; i < a.size(); ++i)
    diff += a[i] != b[i];
  EXPECT_GT(diff, a.size() / 2);
}

} // namespace
} // namespace relray::e2e
