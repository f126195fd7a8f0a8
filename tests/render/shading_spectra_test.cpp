// prepare_shading with spectrum kinds that exist only in this test (render/shading.h): a
// scene built in C++ whose SpectrumDesc holds the spectrum object itself. A smooth
// non-grey reflectance becomes rho E / pi observed by direct quadrature, a grey one is
// folded into the light's closed form, an emitter of a toy kind is scaled generically;
// each observed XYZ is checked against the independent integral
// K_m * integral cmf(l') D^-5 L(l' / D) dl' (docs/physics.md section 3) of spectral_oracle.h.
#include "relray/render/shading.h"
#include "support/spectral_fixtures.h"
#include "support/spectral_oracle.h"

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

namespace relray::render {
namespace {

namespace o = relray_test::spectral;

// 0.5 + 0.4 tanh((lambda - 550 nm) / 60 nm): a reddish reflectance, in [0.1, 0.9] everywhere.
long double ramp(long double l) { return 0.5L + 0.4L * std::tanh((l - 550e-9L) / 60e-9L); }
class RampReflectance final : public spectral::SmoothSpectrum {
public:
  double value(double l) const override { return double(ramp(l)); }
  std::string describe() const override { return "ramp reflectance (test)"; }
};

// peak * exp(-(lambda - 550 nm)^2 / (2 (40 nm)^2)), W sr^-1 m^-3.
long double bump(long double l) {
  const long double u = (l - 550e-9L) / 40e-9L;
  return 1e-3L * std::exp(-0.5L * u * u);
}
class BumpEmission final : public spectral::SmoothSpectrum {
public:
  double value(double l) const override { return double(bump(l)); }
  std::string describe() const override { return "bump emission (test)"; }
};

constexpr double kT = 4000.0, kLux = 1000.0, kEmitterScale = 2.0;

scene::Scene toy_scene() {
  scene::Scene sc;
  scene::LightDesc light;
  light.spectrum.smooth = std::make_shared<spectral::PlanckSpectrum>(kT, 1.0);
  light.illuminance_lux = kLux;
  sc.lights.push_back(light);
  scene::MaterialDesc ramp_m, grey_m, emit_m;
  ramp_m.name = "ramp";
  ramp_m.spectrum.smooth = std::make_shared<RampReflectance>();
  grey_m.name = "grey";
  grey_m.spectrum.smooth = std::make_shared<spectral::ConstantSpectrum>(0.5);
  emit_m.name = "emit";
  emit_m.type = scene::MaterialDesc::Type::Emitter;
  emit_m.spectrum.smooth = std::make_shared<BumpEmission>();
  emit_m.scale = kEmitterScale;
  sc.materials = {ramp_m, grey_m, emit_m};
  return sc;
}

// The light's irradiance scale, independently: lux / (K_m * integral of ybar B), the integral
// the sensor's node quadrature (which normalises the light) converges to.
long double light_scale() {
  const auto xyz = o::CieTable::get().fine_xyz([](long double l) { return o::planck(l, kT); }, 8);
  return kLux / (o::kKm * xyz[1]);
}

// K_m * integral cmf(l) D^-5 L(l / D) dl (Simpson inside each 1 nm of the table).
glm::dvec3 oracle(double D, const std::function<long double(long double)>& L) {
  const long double Dl = D;
  const auto xyz =
      o::CieTable::get().fine_xyz([&](long double l) { return std::pow(Dl, -5.0L) * L(l / Dl); }, 8);
  return glm::dvec3(double(xyz[0]), double(xyz[1]), double(xyz[2])) * double(o::kKm);
}

void expect_rel(const glm::dvec3& got, const glm::dvec3& want, double rel, const std::string& what) {
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(got[k], want[k], rel * std::abs(want[k])) << what << " channel " << k;
}

TEST(ShadingSpectra, ToyKindsAreObservedAsTheIndependentIntegrals) {
  const relativity::Effects fx = o::fx(true, true);
  const SpectralSensor sensor(o::cmf(), 1024, fx, true);
  ShadingModel m = prepare_shading(toy_scene(), sensor);
  sensor.bind(m);
  ASSERT_EQ(m.materials.size(), 3u);
  const RadianceTerm& ramp_t = m.materials[0].per_light.at(0);
  const RadianceTerm& grey_t = m.materials[1].per_light.at(0);
  const RadianceTerm& emit_t = m.materials[2].emission;
  // Only the grey reflectance folds into the light's closed form; a toy kind has none.
  EXPECT_EQ(ramp_t.observation->method(), "direct quadrature");
  EXPECT_EQ(grey_t.observation->method().rfind("planck", 0), 0u) << grey_t.observation->method();
  EXPECT_EQ(emit_t.observation->method(), "direct quadrature");

  const long double s = light_scale();
  const long double inv_pi = 1.0L / std::numbers::pi_v<long double>;
  for (double D : {0.8, 1.0, 1.25}) {
    const std::string at = "D " + std::to_string(D);
    // 1024 nodes (0.46 nm apart): the interpolant's error O(h^2 L'') measured <= 6.2e-5 (in Z
    // of the red-shifted bump, a far tail; <= 2.7e-5 elsewhere), falling 4x per doubling
    // of the nodes; the light is normalised with the same 1024-node quadrature.
    expect_rel(sensor.observe(ramp_t, D),
               oracle(D, [&](long double l) { return ramp(l) * s * o::planck(l, kT) * inv_pi; }), 2e-4,
               "ramp x planck, " + at);
    expect_rel(sensor.observe(grey_t, D),
               oracle(D, [&](long double l) { return 0.5L * s * o::planck(l, kT) * inv_pi; }), 2e-4,
               "grey x planck, " + at);
    expect_rel(sensor.observe(emit_t, D), oracle(D, [&](long double l) { return kEmitterScale * bump(l); }),
               2e-4, "bump emitter, " + at);
  }
}

TEST(ShadingSpectra, LightsNeedASmoothSpectrum) {
  scene::Scene sc = toy_scene();
  sc.lights[0].spectrum.smooth = nullptr;
  sc.lights[0].spectrum.lines.lines = {{550e-9, 1.0}};
  try {
    const SpectralSensor sensor(o::cmf(), 128, o::fx(true, true), true);
    prepare_shading(sc, sensor);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "lights[0]: a light needs a smooth spectrum");
  }
}

} // namespace
} // namespace relray::render
