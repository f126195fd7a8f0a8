// The engine's seams, used as an animation and new projections will use them: one
// PreparedScene rendering many observers, a projection defined in test code only, and the
// render plan's skipped stages doing no work (counted through RenderStats).
#include "relray/camera/observer.h"
#include "relray/camera/pinhole.h"
#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"
#include "support/image_compare.h"

#include <cmath>
#include <cstring>
#include <gtest/gtest.h>

namespace relray::render {
namespace {

const char* kScene = R"({ "format": "relray-scene/1",
  "camera": { "fov_deg": 80, "resolution": [48, 32], "position": [0, 1, -4],
              "velocity": { "beta": 0.6, "direction": [0, 0, 1] } },
  "lights": [ { "type": "directional", "direction_to_light": [0.3, 1, -0.5],
                "spectrum": { "planck": { "temperature_K": 5000 } }, "illuminance_lux": 1000 } ],
  "materials": { "a": { "type": "lambert", "reflectance": 0.6 },
                 "b": { "type": "lambert", "reflectance": { "lines_nm": [[470, 20], [620, 30]] } },
                 "e": { "type": "emitter", "spectrum": { "planck": { "temperature_K": 3000 } }, "scale": 1e-4 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a",
                 "checker": { "size": 1, "material": "b" } },
               { "type": "sphere", "center": [0, 1, 3], "radius": 1, "material": "b" },
               { "type": "sphere", "center": [2, 1, 6], "radius": 1, "material": "e" },
               { "type": "box", "min": [-3, 0, 4], "max": [-2, 2, 5], "material": "a" } ],
  "render": { "spp": 3, "seed": 11, "spectral": { "samples": 24 } },
  "output": { "aovs": ["doppler", "depth", "normal", "object_id", "stderr", "world_direction"] } })";

scene::Scene load() { return scene::load_scene_string(kScene, "frames.json", "."); }

// The i-th of ten observers: moving along a line, speeding up and turning.
void set_observer(scene::CameraDesc& c, int i) {
  c.time = 0.5 * i;
  c.position = {0.2 * i, 1.0 + 0.05 * i, -4.0 + 0.4 * i};
  c.velocity = relativity::Velocity::from_rapidity(0.3 * i, {0.1 * i, 0.0, 1.0});
  c.forward = {0.05 * i, -0.02 * i, 1.0};
}

TEST(Frames, TenObserversOfOnePreparedSceneEqualSingleFrameRenders) {
  const scene::Scene base = load();
  // Built once for all ten frames; the spectral error bound covers the fastest observer
  // (rapidity 0.3 * 9), as a sequence's does (docs/physics.md section 4).
  const double max_rapidity = 2.7;
  const PreparedScene prepared(base, max_rapidity);
  const auto projection = camera::make_projection(base.camera);
  const FrameOptions options{3, 11, 2};
  for (int i = 0; i < 10; ++i) {
    scene::Scene single = base;
    set_observer(single.camera, i);
    const camera::Observer observer = camera::Observer::from_camera(single.camera);
    const RenderResult frame =
        render_observer(prepared, observer, *projection, base.output.aovs, options, true);
    const PreparedScene again(single, max_rapidity); // prepares everything again
    const RenderResult alone = render_observer(again, observer, *camera::make_projection(single.camera),
                                               single.output.aovs, options, true);
    relray_test::expect_same_bytes(frame.image, alone.image, "frame " + std::to_string(i));
    EXPECT_GT(frame.stats.primary_rays, 0u);
  }
}

// A projection that exists only here: the pinhole's right half, and no ray on the left.
class RightHalfPinhole final : public camera::Projection {
public:
  explicit RightHalfPinhole(const scene::CameraDesc& d) : Projection(d.width, d.height), pinhole_(d) {}
  std::optional<glm::dvec3> direction(double x, double y) const override {
    if (x < 0.5 * width()) return std::nullopt;
    return pinhole_.direction(x, y);
  }
  std::string describe() const override { return "right-half pinhole (test)"; }
  std::string model() const override { return "right_half"; }
  std::vector<camera::ProjectionParameter> parameters() const override {
    return {{"half", std::string("right")}};
  }
  std::string pixel_convention() const override { return "as pinhole, left half empty"; }

private:
  camera::PinholeProjection pinhole_;
};

TEST(Frames, AProjectionDefinedInTestCodeRendersAndCanSayNoRay) {
  const scene::Scene sc = load();
  const PreparedScene prepared(sc);
  const camera::Observer observer = camera::Observer::from_camera(sc.camera);
  const FrameOptions options{3, 11, 0};
  const RenderResult toy =
      render_observer(prepared, observer, RightHalfPinhole(sc.camera), {scene::Aov::Stderr}, options, true);
  const RenderResult pin = render_observer(prepared, observer, camera::PinholeProjection(sc.camera),
                                           {scene::Aov::Stderr}, options, true);
  const int W = sc.camera.width, H = sc.camera.height;
  // Pixels wholly right of the middle see exactly the pinhole; wholly left, nothing at all.
  int lit_right = 0;
  for (const char* ch : {"R", "G", "B", "stderr.G"})
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const size_t p = size_t(y * W + x);
        const float t = toy.image.find(ch)->data[p], q = pin.image.find(ch)->data[p];
        if (x >= W / 2) {
          EXPECT_EQ(t, q) << ch << " at " << x << "," << y;
          lit_right += t != 0.0f;
        } else if (x < W / 2 - 1) {
          EXPECT_EQ(t, 0.0f) << ch << " at " << x << "," << y;
        }
      }
  EXPECT_GT(lit_right, W * H / 4);
  // Rays only where the projection has them: half the samples of the pinhole (the middle
  // column's samples fall either side of x = W/2).
  EXPECT_LT(toy.stats.primary_rays, pin.stats.primary_rays * 6 / 10);
  EXPECT_GT(toy.stats.primary_rays, pin.stats.primary_rays * 4 / 10);
  // The projection's own metadata reaches the image.
  bool found = false;
  for (const Attribute& a : toy.image.attributes)
    found = found || (a.name == "relray:camera_model" && a.s == "right_half");
  EXPECT_TRUE(found);
}

// Each stage the plan turns off does no work, counted by the frame's statistics.
TEST(Frames, SkippedStagesDoNoWork) {
  const FrameOptions options{2, 1, 0};
  auto frame = [&](scene::Scene sc, const std::vector<scene::Aov>& aovs) {
    const PreparedScene prepared(sc);
    return render_observer(prepared, camera::Observer::from_camera(sc.camera),
                           *camera::make_projection(sc.camera), aovs, options, true);
  };
  const scene::Scene moving = load();
  const RenderResult all = frame(moving, {scene::Aov::Doppler, scene::Aov::Depth});
  EXPECT_TRUE(all.plan.aberrate);
  EXPECT_EQ(all.stats.aberrations,
            all.stats.primary_rays + all.stats.aov_rays); // every sample and centre ray
  EXPECT_EQ(all.stats.doppler_evaluations, 0u);
  EXPECT_GT(all.stats.shadow_rays, 0u);
  EXPECT_GT(all.stats.spectral_evaluations, 0u);
  EXPECT_EQ(all.stats.aov_rays, 48u * 32u);

  scene::Scene rest = moving;
  rest.camera.velocity = relativity::Velocity();
  const RenderResult r = frame(rest, {});
  EXPECT_TRUE(r.plan.at_rest);
  EXPECT_FALSE(r.plan.aberrate);
  EXPECT_FALSE(r.plan.doppler_factor);
  EXPECT_EQ(r.stats.aberrations, 0u);
  EXPECT_EQ(r.stats.doppler_evaluations, 0u);
  EXPECT_EQ(r.stats.aov_rays, 0u); // no AOVs asked for: no centre rays

  scene::Scene doppler_only = moving;
  doppler_only.render.effects.aberration = false;
  const RenderResult d = frame(doppler_only, {});
  EXPECT_FALSE(d.plan.aberrate);
  EXPECT_TRUE(d.plan.doppler_factor);
  EXPECT_EQ(d.stats.aberrations, 0u);
  EXPECT_EQ(d.stats.doppler_evaluations, d.stats.primary_rays);

  scene::Scene no_effects = doppler_only;
  no_effects.render.effects.doppler = no_effects.render.effects.searchlight = false;
  const RenderResult n = frame(no_effects, {});
  EXPECT_FALSE(n.plan.doppler_factor);
  EXPECT_EQ(n.stats.aberrations + n.stats.doppler_evaluations, 0u);

  scene::Scene unlit = moving;
  unlit.lights.clear();
  const RenderResult u = frame(unlit, {});
  EXPECT_FALSE(u.plan.shadow_rays);
  EXPECT_EQ(u.stats.shadow_rays, 0u);
  // Only the emitter's hits are observed, one spectral evaluation each.
  EXPECT_GT(u.stats.spectral_evaluations, 0u);
  EXPECT_LT(u.stats.spectral_evaluations, u.stats.primary_rays / 4);
}

} // namespace
} // namespace relray::render
