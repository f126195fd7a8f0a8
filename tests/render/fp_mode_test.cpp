// Issue 9 item 5: flush-to-zero / denormals-are-zero is set only around Embree's own
// queries (include/relray/geometry/fp_mode.h), so that shading, the spectral sums in
// particular, computes with IEEE subnormals and gives the library's values. A spectrum kind
// that exists only in this test reads the MXCSR register and computes through the subnormal
// range each time the renderer evaluates it.
#include "relray/render/renderer.h"
#include "relray/spectral/colour.h"
#include "support/spectral_oracle.h"

#include <atomic>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <xmmintrin.h>

namespace relray::render {
namespace {

std::atomic<int> calls{0}, calls_with_ftz{0};

// A constant `level`, computed as level * (DBL_MIN / 2^20) * 2^20 / DBL_MIN: exact with
// IEEE subnormals, 0 with FTZ/DAZ (DBL_MIN / 2^20 is subnormal).
class SubnormalProbe final : public spectral::SmoothSpectrum {
public:
  explicit SubnormalProbe(double level) : level_(level) {}
  double value(double) const override {
    ++calls;
    if ((_mm_getcsr() & 0x8040u) != 0) ++calls_with_ftz;
    volatile double tiny = std::numeric_limits<double>::min() / 1048576.0;
    return level_ * (tiny * 1048576.0) / std::numeric_limits<double>::min();
  }
  std::string describe() const override { return "subnormal probe (test)"; }

private:
  double level_;
};

TEST(FpMode, ShadingRunsWithIeeeSubnormals) {
  scene::Scene sc;
  sc.camera.fov_deg = 10;
  sc.camera.width = sc.camera.height = 4;
  scene::MaterialDesc m;
  m.name = "probe";
  m.type = scene::MaterialDesc::Type::Emitter;
  m.spectrum.smooth = std::make_shared<SubnormalProbe>(1e-3);
  m.scale = 1.0;
  sc.materials.push_back(m);
  scene::ObjectDesc o;
  o.type = scene::ObjectDesc::Type::Sphere;
  o.center = {0, 0, 10};
  o.radius = 5;
  o.material = 0;
  sc.objects.push_back(o);
  sc.render.spp = 2;
  sc.render.spectral.samples = 16;
  calls = 0;
  calls_with_ftz = 0;
  const RenderResult r = render(sc, RenderSettings{});
  EXPECT_GT(calls.load(), 0);
  EXPECT_EQ(calls_with_ftz.load(), 0);
  // The value is the constant 1e-3 W sr^-1 m^-3, seen at rest: 683 * 1e-3 * integral cmf.
  const auto xyz = relray_test::spectral::CieTable::get().trapezoid_xyz([](long double) { return 1e-3L; });
  const glm::dvec3 want =
      spectral::xyz_to_rec709(glm::dvec3(double(xyz[0]), double(xyz[1]), double(xyz[2])) * 683.0);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(r.image.channels[size_t(k)].data[5], want[k], 1e-3 * std::abs(want.y)) << k;
  // The caller's floating-point mode is left as it was.
  EXPECT_EQ(_mm_getcsr() & 0x8040u, 0u);
}

} // namespace
} // namespace relray::render
