// The integrator on scenes built in C++ (no JSON text), with a spectrum kind that exists
// only in this test: a Gaussian emission line of finite width. Its observed XYZ must be
// the independent integral of D^-5 L(lambda'/D) against the CIE table (docs/physics.md
// section 3, the paper's eq. 7), through Integrator::Li and through a whole render.
#include "relray/camera/observer.h"
#include "relray/camera/pinhole.h"
#include "relray/render/integrator.h"
#include "relray/render/renderer.h"
#include "relray/spectral/colour.h"
#include "support/spectral_oracle.h"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>

namespace relray::render {
namespace {

// peak * exp(-(lambda - mu)^2 / (2 sigma^2)), W sr^-1 m^-3: defined for every lambda > 0.
class GaussianSpectrum final : public spectral::SmoothSpectrum {
public:
  GaussianSpectrum(double mu_m, double sigma_m, double peak) : mu_(mu_m), sigma_(sigma_m), peak_(peak) {}
  double value(double l) const override {
    const double u = (l - mu_) / sigma_;
    return peak_ * std::exp(-0.5 * u * u);
  }
  std::string describe() const override { return "gaussian (test)"; }

private:
  double mu_, sigma_, peak_;
};

// One emitter sphere straight ahead of an observer moving toward it at beta.
scene::Scene toy_scene(double beta, const spectral::SpectrumPtr& s) {
  scene::Scene sc;
  sc.camera.fov_deg = 0.5;
  sc.camera.width = sc.camera.height = 3;
  sc.camera.velocity = relativity::Velocity::from_beta(beta, {0, 0, 1});
  scene::MaterialDesc m;
  m.name = "toy";
  m.type = scene::MaterialDesc::Type::Emitter;
  m.spectrum.smooth = s;
  m.scale = 2.0;
  sc.materials.push_back(m);
  scene::ObjectDesc o;
  o.type = scene::ObjectDesc::Type::Sphere;
  o.center = {0, 0, 10};
  o.radius = 3;
  o.material = 0;
  sc.objects.push_back(o);
  sc.render.spp = 4;
  sc.render.spectral.samples = 400;
  return sc;
}

// Independent: 683 * integral cmf(l') D^-5 scale L(l'/D) dl' (Simpson inside each 1 nm).
glm::dvec3 oracle_xyz(double D, double scale, const GaussianSpectrum& g) {
  const auto xyz = relray_test::spectral::CieTable::get().fine_xyz(
      [&](long double l) { return scale * std::pow(D, -5.0) * g.value(double(l) / D); }, 8);
  return glm::dvec3(double(xyz[0]), double(xyz[1]), double(xyz[2])) * 683.0;
}

TEST(ToySpectrum, IntegratorObservesAToyKindAsTheIndependentIntegral) {
  const auto g = std::make_shared<GaussianSpectrum>(520e-9, 25e-9, 1e-3);
  for (double beta : {0.0, 0.3, -0.4}) {
    const scene::Scene sc = toy_scene(std::abs(beta), g);
    const PreparedScene prepared(sc);
    const Integrator li(prepared);
    IntegratorCounters c;
    // Head-on along +z: D = sqrt((1 - beta) / (1 + beta)) for motion toward the sphere;
    // a negative beta stands for motion away (D > 1), given to Li directly.
    const double D = std::sqrt((1.0 - beta) / (1.0 + beta));
    const geometry::Ray ray{{0, 0, 0}, {0, 0, 1}, 0.0, std::numeric_limits<double>::infinity()};
    const glm::dvec3 got = li.Li(ray, D, c);
    const glm::dvec3 want = oracle_xyz(D, 2.0, *g);
    for (int k = 0; k < 3; ++k)
      // The quadrature error at 400 nodes (h = 1.18 nm) is O(h^2 L''): measured 9e-4 for the
      // blue-shifted cases, falling 16x for 4x the nodes.
      EXPECT_NEAR(got[k], want[k], 2e-3 * std::abs(want[k])) << "beta " << beta << " channel " << k;
    EXPECT_EQ(c.primary, 1u);
    EXPECT_EQ(c.spectral, 1u);
  }
}

TEST(ToySpectrum, WholeRenderOfAToyKindHasTheColourOfTheShiftedSpectrum) {
  const auto g = std::make_shared<GaussianSpectrum>(600e-9, 30e-9, 1e-3);
  const double beta = 0.2;
  const RenderResult r = render(toy_scene(beta, g), RenderSettings{});
  // The centre pixel looks (within 0.1 degree) straight along the motion: D = sqrt(2/3).
  const double D = std::sqrt((1.0 - beta) / (1.0 + beta));
  const glm::dvec3 want = spectral::xyz_to_rec709(oracle_xyz(D, 2.0, *g));
  const size_t centre = 4; // pixel (1, 1) of 3x3
  const float got[3] = {r.image.find("R")->data[centre], r.image.find("G")->data[centre],
                        r.image.find("B")->data[centre]};
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(got[k], want[k], 2e-3 * std::abs(want.y)) << "channel " << k;
  // Blue-shifted from 600 nm to 490 nm: blue dominates red.
  EXPECT_GT(got[2], got[0]);
}

} // namespace
} // namespace relray::render
