// The batch Li's lean path (integrator_lean.cpp) restates the general path's shading rule
// (shade_hit in integrator.cpp) for scenes without glTF instances or per-hit colours. It
// must give the general batch path's bits: this test runs both on the same rays (the per-ray
// Li is not compared: Embree's single-ray traversal rounds a few hit distances differently
// from its packets, tests/e2e/fast_paths_test.cpp), over scenes that reach every branch of
// the rule (miss
// with and without a background, emitter, Lambert lit by one, two or three lights, lights
// behind the surface, blocked shadow rays, a checker, spheres, boxes and planes), at D
// from e^-12 to e^12 and, on the default scene at rapidity 700, at D = e^700, where the
// sums overflow and are computed again in logarithms.
#include "relray/render/integrator.h"
#include "relray/scene/scene_loader.h"

#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <random>
#include <string>
#include <vector>

namespace relray::render {
namespace {

bool same_bits(const glm::dvec3& a, const glm::dvec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Rays from the camera's position: random directions over the sphere, plus the axes and
// directions that graze the floor plane (y = 0 under the eye).
std::vector<glm::dvec3> directions(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<glm::dvec3> d = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},     {0, -1, 0},
                               {0, 0, 1}, {0, 0, -1}, {0, -1e-9, 1}, {1, -1e-12, 0}};
  while (d.size() < n) {
    glm::dvec3 v(g(rng), g(rng), g(rng));
    d.push_back(v / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z));
  }
  return d;
}

struct Counts {
  int lean_taken = 0, nonzero = 0, overflowed = 0;
};

// xyz of every ray two ways: the batch Li as the render loop calls it (keep_hits false: the
// lean path where it applies) and the batch Li keeping hits (the general path). All bits
// equal, and the counters.
void compare(const scene::Scene& sc, double rapidity, double log_d_max, std::size_t n, std::uint64_t seed,
             Counts& counts) {
  const PreparedScene prepared(sc, rapidity);
  const Integrator integrator(prepared);
  const glm::dvec3 origin = sc.camera.position;
  const std::vector<glm::dvec3> dirs = directions(n, seed);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> u(-log_d_max, log_d_max);
  std::vector<double> D(dirs.size());
  for (double& d : D)
    d = std::exp(u(rng));
  D[0] = std::exp(log_d_max); // the extremes themselves
  D[1] = std::exp(-log_d_max);
  // Batches of several sizes (a tile row, a packet and a half, one ray).
  for (std::size_t batch : {std::size_t(256), std::size_t(13), std::size_t(1)}) {
    BatchScratch lean, general;
    lean.keep_hits = false;
    general.keep_hits = true;
    for (std::size_t base = 0; base < dirs.size(); base += batch) {
      const std::size_t m = std::min(batch, dirs.size() - base);
      const std::span<const glm::dvec3> d(dirs.data() + base, m);
      const std::span<const double> dd(D.data() + base, m);
      std::vector<glm::dvec3> a(m), b(m);
      IntegratorCounters ca, cb;
      lean.hits.clear();
      integrator.Li(origin, d, dd, a, ca, lean);
      if (lean.hits.empty()) ++counts.lean_taken; // the general path fills `hits`; the lean one does not
      integrator.Li(origin, d, dd, b, cb, general);
      ASSERT_EQ(general.hits.size(), m);
      EXPECT_EQ(ca.primary, cb.primary);
      EXPECT_EQ(ca.shadow, cb.shadow);
      EXPECT_EQ(ca.spectral, cb.spectral);
      for (std::size_t i = 0; i < m; ++i) {
        ASSERT_TRUE(same_bits(a[i], b[i]))
            << sc.display_name() << " ray " << base + i << " batch " << batch << ": lean (" << a[i].x << ", "
            << a[i].y << ", " << a[i].z << ") general (" << b[i].x << ", " << b[i].y << ", " << b[i].z << ")";
        if (a[i].y != 0.0) ++counts.nonzero;
        if (!std::isfinite(a[i].y) || a[i].y > 1e300) ++counts.overflowed;
      }
    }
  }
}

const char* kLights[] = {
    R"({ "type": "directional", "direction_to_light": [0.4, 1.0, -0.6],
         "spectrum": { "planck": { "temperature_K": 5800 } }, "illuminance_lux": 10000 })",
    R"({ "type": "directional", "direction_to_light": [-0.7, 0.3, 0.2],
         "spectrum": { "rayleigh_jeans": { "temperature_K": 3000 } }, "illuminance_lux": 500 })",
    R"({ "type": "directional", "direction_to_light": [0.1, -1.0, 0.3],
         "spectrum": { "illuminant": { "name": "D65", "extrapolation": "zero" } }, "illuminance_lux": 2000 })"};

std::string scene_with(int lights, bool background) {
  std::string s = R"({ "format": "relray-scene/1",
    "camera": { "resolution": [64, 36], "position": [0.3, 1.2, -0.4], "velocity": { "beta": 0.5, "direction": [0, 0, 1] } },
    "lights": [)";
  for (int l = 0; l < lights; ++l)
    s += std::string(l ? ", " : "") + kLights[l];
  s += R"(],
    "materials": {
      "white": { "type": "lambert", "reflectance": 0.8 },
      "dark":  { "type": "lambert", "reflectance": 0.2 },
      "lines": { "type": "lambert", "reflectance": { "lines_nm": [[450, 40], [550, 60], [650, 50]] } },
      "hot":   { "type": "emitter", "spectrum": { "planck": { "temperature_K": 4000 } }, "scale": 2e-5 } },
    "objects": [
      { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white",
        "checker": { "size": 1, "material": "dark" } },
      { "type": "plane", "point": [0, 0, 30], "normal": [0, 0, -1], "material": "lines" },
      { "type": "sphere", "center": [0, 1, 4], "radius": 1, "material": "white" },
      { "type": "sphere", "center": [-2, 3, 1], "radius": 0.7, "material": "lines" },
      { "type": "sphere", "center": [2.5, 0.8, 0], "radius": 0.8, "material": "hot" },
      { "type": "box", "min": [1, 0, 2], "max": [2, 2.5, 3], "material": "white" },
      { "type": "box", "min": [-3, 0, -3], "max": [-1.5, 4, -1.5], "material": "dark" } ])";
  if (background) s += R"(, "background": { "spectrum": { "planck": { "temperature_K": 2000 } } })";
  return s + "}";
}

TEST(LeanPath, GivesTheGeneralPathsBitsOnEveryBranchOfTheShadingRule) {
  for (int lights = 1; lights <= 3; ++lights)
    for (bool background : {false, true}) {
      const scene::Scene sc = scene::load_scene_string(scene_with(lights, background), "lean.json", ".");
      Counts c;
      compare(sc, 12.0, 12.0, 2000, 17 + std::uint64_t(lights), c);
      // The comparison covered the lean path (every batch of every size), and lit pixels.
      EXPECT_EQ(c.lean_taken, 8 + 154 + 2000) << lights << " lights";
      EXPECT_GT(c.nonzero, 1500) << lights << " lights";
    }
}

TEST(LeanPath, GivesTheGeneralPathsBitsOnTheShippedScenes) {
  for (const char* f : {"/scenes/default.json", "/scenes/paper_fig7_lambert_2800K.json"}) {
    const scene::Scene sc = scene::load_scene_file(std::string(RELRAY_SOURCE_DIR) + f, {});
    Counts c;
    compare(sc, sc.camera.velocity.rapidity(), sc.camera.velocity.rapidity(), 1500, 5, c);
    EXPECT_EQ(c.lean_taken, 6 + 116 + 1500) << f;
  }
}

TEST(LeanPath, OverflowingSumsAreComputedAgainAsTheGeneralPathDoes) {
  // The default scene at rapidity 700: D up to e^700, where the observed XYZ of the lit and
  // emitting surfaces passes double's largest value, so the sums go through
  // overflowed_sample on both paths.
  const scene::Scene sc =
      scene::load_scene_file(std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json",
                             {"camera.velocity={\"rapidity\": 700, \"direction\": [0, 0, 1]}"});
  Counts c;
  compare(sc, 700.0, 700.0, 600, 9, c);
  EXPECT_EQ(c.lean_taken, 3 + 47 + 600);
  EXPECT_GT(c.overflowed, 0);
}

} // namespace
} // namespace relray::render
