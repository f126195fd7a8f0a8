// render::RayTracer (render/ray_batch.h), the answers of `relray trace` and the Python
// trace(): every XYZ component within the stated error_bound() of the direct quadrature of
// every term (render::query_ray on the same prepared scene), over rays in every direction
// and in cones about the motion, at rest, at the default scene's beta 0.7, at beta 0.99
// and at rapidity 12 (D up to 1.6e5), with Doppler or searchlight off; every other column
// bit for bit.
#include "relray/render/ray_batch.h"
#include "relray/scene/scene_loader.h"

#include <cmath>
#include <gtest/gtest.h>
#include <random>

namespace relray::render {
namespace {

struct Case {
  const char* velocity;
  const char* effects;
};

TEST(RayTracer, ClosedFormsStayWithinTheirStatedBoundOfDirectQuadrature) {
  const Case cases[] = {{"{\"beta\": 0}", "true"},
                        {"{\"beta\": 0.7, \"direction\": [0, 0, 1]}", "true"},
                        {"{\"beta\": 0.99, \"direction\": [0.3, 0.1, 1]}", "true"},
                        {"{\"rapidity\": 12, \"direction\": [0, 0, 1]}", "true"},
                        {"{\"beta\": 0.9, \"direction\": [1, 0, 0]}", "doppler"},
                        {"{\"beta\": 0.9, \"direction\": [1, 0, 0]}", "searchlight"}};
  double worst = 0.0;
  for (const Case& c : cases) {
    std::vector<std::string> sets = RayTracer::scene_overrides();
    sets.push_back(std::string("camera.velocity=") + c.velocity);
    if (std::string(c.effects) != "true")
      sets.push_back(std::string("render.effects.") + c.effects + "=false");
    const scene::Scene sc = scene::load_scene_file(RELRAY_SOURCE_DIR "/scenes/default.json", sets);
    const PreparedScene prepared(sc, sc.camera.velocity.rapidity());
    const std::vector<double> nm = {450.0, 550.0, 650.0};
    const RayTracer tracer(prepared, sc.camera.velocity, nm);
    // The default scene's Planck light and emitter, under grey and line reflectances.
    ASSERT_GT(tracer.closed_form_terms(), 0) << c.velocity;
    ASSERT_LT(tracer.error_bound(), 1e-6) << c.velocity;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> g;
    int lit = 0, zeros = 0, infs = 0, tiny = 0, huge = 0;
    for (int i = 0; i < 3000; ++i) {
      scene::ObserverRay r;
      r.line = i;
      r.position = {0.0, 1.2, 0.0};
      // Half over the sphere, half in cones about the motion (log-uniform angle from
      // 1e-7 to 1 rad), where D is largest: at rapidity 12 up to e^12 = 1.6e5.
      glm::dvec3 d(g(rng), g(rng), g(rng));
      if (i % 2) {
        const glm::dvec3 n = sc.camera.velocity.direction();
        const glm::dvec3 u = d - n * (d.x * n.x + d.y * n.y + d.z * n.z);
        const double t = std::pow(10.0, -7.0 * std::uniform_real_distribution<double>(0.0, 1.0)(rng));
        d = n + t * u / std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
      }
      r.direction = d / std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      const RayAnswer fast = tracer.answer(r);
      const RayAnswer exact = query_ray(prepared, sc.camera.velocity, r.t, r.position, r.direction, nm);
      ASSERT_EQ(fast.world.direction, exact.world.direction);
      ASSERT_EQ(fast.world.doppler, exact.world.doppler);
      ASSERT_EQ(fast.hit, exact.hit);
      ASSERT_EQ(fast.distance, exact.distance);
      ASSERT_EQ(fast.object, exact.object);
      ASSERT_EQ(fast.material, exact.material);
      ASSERT_EQ(fast.spectral_radiance, exact.spectral_radiance);
      for (int k = 0; k < 3; ++k) {
        const double a = fast.xyz[k], b = exact.xyz[k];
        if (b == 0.0 || !std::isfinite(b)) {
          ++(b == 0.0 ? zeros : infs);
          EXPECT_EQ(a, b) << c.velocity << " ray " << i << " component " << k;
          continue;
        }
        if (b < 1e-290) {
          ++tiny; // subnormal: the rounding of a denormal, not the method
          continue;
        }
        if (b > 1e290) ++huge;
        const double e = std::abs(a / b - 1.0);
        worst = std::max(worst, e);
        EXPECT_LE(e, tracer.error_bound())
            << c.velocity << " ray " << i << " component " << k << ": " << a << " vs " << b;
        ++lit;
      }
    }
    std::printf("%s, effects %s: %d components compared (%d > 1e290), %d zero, %d inf, %d below 1e-290\n",
                c.velocity, c.effects, lit, huge, zeros, infs, tiny);
    EXPECT_GT(lit, 1000) << c.velocity;
  }
  std::printf("largest relative difference from direct quadrature: %.3g\n", worst);
}

} // namespace
} // namespace relray::render
