// Analytic-scene tests of the integrator (pbrt-v4 style): real Embree scenes rendered
// through render::render, compared with closed forms and with data/reference_values.md
// numbers computed outside the project.
#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"
#include "support/spectral_oracle.h"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace relray::render {
namespace {

// XYZ -> linear Rec.709 (data/reference_values.md) and the Rec.709 luminance row.
const double kM[3][3] = {{3.2409699, -1.5373832, -0.49861076},
                         {-0.96924364, 1.8759675, 0.041555057},
                         {0.05563008, -0.20397696, 1.0569715}};
glm::dvec3 rgb_of(double X, double Y, double Z) {
  return {kM[0][0] * X + kM[0][1] * Y + kM[0][2] * Z, kM[1][0] * X + kM[1][1] * Y + kM[1][2] * Z,
          kM[2][0] * X + kM[2][1] * Y + kM[2][2] * Z};
}
double luminance(const glm::dvec3& rgb) { return 0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z; }

// Reference blackbody XYZ (no 683 factor), data/reference_values.md.
struct Ref {
  double T, X, Y, Z;
};
constexpr Ref k2800{2800, 26790.066, 24227.197, 8271.5678};
constexpr Ref k6500{6500, 4358133.2, 4498563.7, 5043690.1};
constexpr Ref k10000{10000, 18899498, 19415005, 29031266};

// A grey wall facing the camera, lit head-on by a directional Planck light, seen by an
// observer moving toward it with the given rapidity. Returns the centre pixel.
glm::dvec3 wall_pixel(double temperature, double rapidity, const std::string& reflectance, double lux,
                      double light_angle_deg, const std::string& effects = "") {
  const double a = light_angle_deg * std::numbers::pi / 180;
  std::ostringstream s;
  s.precision(17);
  s << R"({ "format": "relray-scene/1",
    "camera": { "fov_deg": 0.5, "resolution": [9, 9], "position": [0, 0, 0],
                "velocity": { "rapidity": )"
    << rapidity << R"(, "direction": [0, 0, 1] } },
    "lights": [ { "type": "directional", "direction_to_light": [)"
    << std::sin(a) << ", 0, " << -std::cos(a) << R"(],
                  "spectrum": { "planck": { "temperature_K": )"
    << temperature << R"( } }, "illuminance_lux": )" << lux << R"( } ],
    "materials": { "grey": { "type": "lambert", "reflectance": )"
    << reflectance << R"( } },
    "objects": [ { "type": "plane", "point": [0, 0, 10], "normal": [0, 0, -1], "material": "grey" } ],
    "render": { "spp": 4 )"
    << effects << R"( } })";
  const scene::Scene sc = scene::load_scene_string(s.str(), "wall.json", ".");
  const RenderResult r = render(sc, RenderSettings{});
  const Image& img = r.image;
  const size_t p = 4 * 9 + 4;
  return {img.find("R")->data[p], img.find("G")->data[p], img.find("B")->data[p]};
}

glm::dvec3 wall_pixel(double temperature, double rapidity, double reflectance, double lux,
                      double light_angle_deg, const std::string& effects = "") {
  std::ostringstream r;
  r.precision(17);
  r << reflectance;
  return wall_pixel(temperature, rapidity, r.str(), lux, light_angle_deg, effects);
}

void expect_rel(const glm::dvec3& got, const glm::dvec3& want, double rel) {
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(got[i], want[i], rel * std::abs(want[i])) << "channel " << i;
}

TEST(Integrator, LambertAtRestHasLuminanceRhoEOverPi) {
  // L_v = rho E cos(theta) / pi for a Lambert surface (docs/physics.md section 3).
  const glm::dvec3 px = wall_pixel(2800, 0.0, 0.8, 1000, 0);
  EXPECT_NEAR(luminance(px), 0.8 * 1000 / std::numbers::pi, 1e-3 * 254.65);
  // Its colour is that of the 2800 K light (data/reference_values.md: linear Rec.709 for Y = 1).
  expect_rel(px / luminance(px), {1.876198, 0.81838023, 0.21840557}, 5e-3);
  const glm::dvec3 tilted = wall_pixel(2800, 0.0, 0.8, 1000, 60);
  EXPECT_NEAR(luminance(tilted), 0.5 * luminance(px), 1e-3 * luminance(px));
}

TEST(Integrator, LambertLitByPlanckLooksLikeBlackbodyAtTOverD) {
  // Oracle 5: the reflected spectrum is k B(lambda, T) with k = rho E / (pi K_m Y_T); seen
  // with Doppler factor D = exp(-eta) it is k D^-5 B(lambda'/D, T) = k B(lambda', T/D).
  // Choosing eta = ln(T'/T) makes T/D one of the tabulated reference temperatures.
  for (const Ref& target : {k6500, k10000}) {
    const double eta = std::log(target.T / k2800.T);
    const double rho = 0.5, lux = 100;
    const glm::dvec3 px = wall_pixel(2800, eta, rho, lux, 0);
    const double k = rho * lux / (std::numbers::pi * k2800.Y); // per unit of reference XYZ
    expect_rel(px, k * rgb_of(target.X, target.Y, target.Z), 5e-3);
  }
}

TEST(Integrator, LineReflectanceIsExactSum) {
  // A line reflectance of equivalent width w nm at lambda_0 lit by E(lambda): the surface
  // radiates the line w * 1e-9 m * E(lambda_0) / pi (docs/scene-format.md); seen with
  // Doppler factor D = exp(-eta) the line sits at D lambda_0 with weight D^-4 (docs/physics.md
  // oracle 7). No quadrature is involved, so the agreement is to float32 rounding.
  namespace o = relray_test::spectral;
  const double w = 2.0, lux = 300;
  // E(lambda) = lux * B(lambda, 2800) / (K_m * Y_2800), with data/reference_values.md Y for 2800 K.
  const long double E = lux * o::planck(550e-9L, 2800.0L) / (683.0L * k2800.Y);
  for (double D : {1.0, 500.0 / 550.0, 420.0 / 550.0}) {
    const glm::dvec3 px = wall_pixel(2800, -std::log(D), R"({"lines_nm": [[550, 2]]})", lux, 0);
    const auto c = o::CieTable::get().at_nm(D * 550.0L);
    const long double scale = 683.0L * w * 1e-9L * E / std::numbers::pi_v<long double> / powl(D, 4);
    expect_rel(px, rgb_of(double(scale * c[0]), double(scale * c[1]), double(scale * c[2])), 2e-5);
  }
}

TEST(Integrator, PaperFigure7BrightnessGain) {
  // Oracle 11: at beta = 0.9 head-on, D = sqrt(0.1/1.9) and the luminance is about three
  // orders of magnitude above the rest value.
  const double eta = std::atanh(0.9);
  const double gain =
      luminance(wall_pixel(2800, eta, 0.7, 1000, 0)) / luminance(wall_pixel(2800, 0, 0.7, 1000, 0));
  EXPECT_GT(gain, 300);
  EXPECT_LT(gain, 3000);
}

TEST(Integrator, EffectSwitchesBrightnessOnly) {
  // Searchlight only: D^-4 L(lambda'): the colour of rest, the luminance times D^-4.
  const double eta = 0.7, D = std::exp(-eta);
  const glm::dvec3 rest = wall_pixel(2800, 0, 0.6, 500, 0);
  const glm::dvec3 bright =
      wall_pixel(2800, eta, 0.6, 500, 0,
                 R"(, "effects": { "aberration": true, "doppler": false, "searchlight": true })");
  expect_rel(bright, rest / std::pow(D, 4), 1e-6); // float32 output
  // Doppler only: L(lambda'/D) = D^5 B(lambda', T/D): the T/D blackbody colour, dimmer by D^5.
  const double eta10 = std::log(k10000.T / k2800.T), D10 = std::exp(-eta10);
  const glm::dvec3 shifted =
      wall_pixel(2800, eta10, 0.6, 500, 0,
                 R"(, "effects": { "aberration": true, "doppler": true, "searchlight": false })");
  const double k = 0.6 * 500 / (std::numbers::pi * k2800.Y);
  expect_rel(shifted, std::pow(D10, 5) * k * rgb_of(k10000.X, k10000.Y, k10000.Z), 5e-3);
}

// The wall point on the centre ray is shadowed by a sphere off to the side, toward the
// light; without the sphere the same pixel is lit.
glm::dvec3 shadow_pixel(bool with_sphere) {
  const std::string sphere =
      with_sphere ? R"(, { "type": "sphere", "center": [2, 0, 8], "radius": 0.5, "material": "g" })" : "";
  const scene::Scene sc = scene::load_scene_string(R"({ "format": "relray-scene/1",
    "camera": { "fov_deg": 1, "resolution": [3, 3], "position": [0, 0, 0] },
    "lights": [ { "type": "directional", "direction_to_light": [1, 0, -1],
                  "spectrum": { "planck": { "temperature_K": 4000 } }, "illuminance_lux": 1000 } ],
    "materials": { "g": { "type": "lambert", "reflectance": 0.5 } },
    "objects": [ { "type": "plane", "point": [0, 0, 10], "normal": [0, 0, -1], "material": "g" })" +
                                                       sphere + "] }",
                                                   "shadow.json", ".");
  const RenderResult r = render(sc, RenderSettings{});
  EXPECT_EQ(r.stats.shadow_rays, r.stats.primary_rays);
  const size_t p = 4;
  return {r.image.find("R")->data[p], r.image.find("G")->data[p], r.image.find("B")->data[p]};
}

TEST(Integrator, ShadowedPointReceivesNothing) {
  const glm::dvec3 lit = shadow_pixel(false), dark = shadow_pixel(true);
  // rho E cos(45 deg) / pi.
  EXPECT_NEAR(luminance(lit), 0.5 * 1000 * std::sqrt(0.5) / std::numbers::pi, 0.2);
  EXPECT_EQ(dark, glm::dvec3(0.0));
}

TEST(Integrator, EmitterOnlySceneTracesNoShadowRays) {
  const scene::Scene sc = scene::load_scene_string(R"({ "format": "relray-scene/1",
    "camera": { "resolution": [8, 8], "velocity": { "beta": 0.5, "direction": [0, 0, 1] } },
    "lights": [ { "type": "directional", "direction_to_light": [0, 1, 0],
                  "spectrum": { "planck": { "temperature_K": 4000 } } } ],
    "materials": { "e": { "type": "emitter", "spectrum": { "rayleigh_jeans": { "temperature_K": 6000 } } } },
    "objects": [ { "type": "sphere", "center": [0, 0, 5], "radius": 1, "material": "e" } ],
    "render": { "spp": 2 } })",
                                                   "emit.json", ".");
  const RenderResult r = render(sc, RenderSettings{});
  EXPECT_FALSE(r.plan.shadow_rays);
  EXPECT_EQ(r.stats.shadow_rays, 0u);
  EXPECT_EQ(r.stats.primary_rays, 8u * 8u * 2u);
}

} // namespace
} // namespace relray::render

namespace relray::render {
namespace {

RenderResult sphere_edges(int spp) {
  std::ostringstream s;
  s << R"({ "format": "relray-scene/1",
    "camera": { "fov_deg": 40, "resolution": [32, 32], "velocity": { "beta": 0.6, "direction": [0.3, 0, 1] } },
    "materials": { "e": { "type": "emitter", "spectrum": { "planck": { "temperature_K": 4000 } } } },
    "objects": [ { "type": "sphere", "center": [0, 0, 5], "radius": 1, "material": "e" },
                 { "type": "sphere", "center": [1.2, 0.8, 6], "radius": 0.7, "material": "e" } ],
    "render": { "spp": )"
    << spp << R"(, "spectral": { "samples": 16 } } })";
  return render(scene::load_scene_string(s.str(), "noise.json", "."), RenderSettings{});
}

TEST(NoiseEstimate, UndefinedForOneSampleAndZeroForFlatImages) {
  EXPECT_LT(sphere_edges(1).stats.relative_noise, 0.0);
  // A wall filling the view has the same radiance everywhere in a pixel: no variance.
  const scene::Scene wall = scene::load_scene_string(R"({ "format": "relray-scene/1",
    "camera": { "fov_deg": 1, "resolution": [8, 8] },
    "materials": { "e": { "type": "emitter", "spectrum": 1 } },
    "objects": [ { "type": "plane", "point": [0, 0, 10], "normal": [0, 0, -1], "material": "e" } ],
    "render": { "spp": 4 } })",
                                                     "flat.json", ".");
  EXPECT_EQ(render(wall, RenderSettings{}).stats.relative_noise, 0.0);
}

TEST(NoiseEstimate, BoundsTheActualError) {
  // The estimate treats samples as independent; stratified (CMJ) samples do better, so
  // the actual rms error against a converged reference must not exceed it, and a sane
  // estimate is not wildly pessimistic either.
  const RenderResult ref = sphere_edges(1024), r = sphere_edges(16);
  auto lum = [](const Image& img, size_t p) {
    return 0.2126 * img.find("R")->data[p] + 0.7152 * img.find("G")->data[p] +
           0.0722 * img.find("B")->data[p];
  };
  double se = 0.0, sum = 0.0;
  for (size_t p = 0; p < 32 * 32; ++p) {
    const double d = lum(r.image, p) - lum(ref.image, p);
    se += d * d;
    sum += lum(ref.image, p);
  }
  const double actual = std::sqrt(se / (32 * 32)) / (sum / (32 * 32));
  EXPECT_GT(r.stats.relative_noise, 0.0);
  EXPECT_LE(actual, 1.1 * r.stats.relative_noise) << actual << " vs " << r.stats.relative_noise;
  EXPECT_GE(actual, 0.05 * r.stats.relative_noise) << actual << " vs " << r.stats.relative_noise;
}

} // namespace
} // namespace relray::render

namespace relray::render {
namespace {

TEST(Integrator, CheckerFollowsTheDocumentedGrid) {
  // Floor y = 0 seen from straight above; material "a" is bright, "b" dark. With cells
  // floor(x) + floor(z) from the origin, x in [0.25, 0.75] is even for z in [0, 1)
  // (bright) and odd for z in [1, 2) (dark), whatever the frame's handedness.
  const scene::Scene sc = scene::load_scene_string(R"({ "format": "relray-scene/1",
    "camera": { "fov_deg": 1, "resolution": [1, 1], "position": [0.5, 10, 0.5], "forward": [0, -1, 0], "up": [0, 0, 1] },
    "materials": { "a": { "type": "emitter", "spectrum": 1 }, "b": { "type": "emitter", "spectrum": 0 } },
    "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a",
                   "checker": { "size": 1, "material": "b" } } ],
    "render": { "spp": 1 } })",
                                                   "checker.json", ".");
  EXPECT_GT(render(sc, RenderSettings{}).image.find("G")->data[0], 0.0f);
  scene::Scene moved = sc;
  moved.camera.position = {0.5, 10, 1.5};
  EXPECT_EQ(render(moved, RenderSettings{}).image.find("G")->data[0], 0.0f);
  moved.camera.position = {-0.5, 10, 1.5}; // cell (-1, 1): even again
  EXPECT_GT(render(moved, RenderSettings{}).image.find("G")->data[0], 0.0f);
}

} // namespace
} // namespace relray::render
