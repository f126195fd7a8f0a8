// A frame of a worldline camera: an Observer built from a worldline sample and rendered
// with render_observer on one PreparedScene equals, byte for byte, the single-frame
// render of a scene whose camera has that sample's event, velocity and orientation,
// prepared again (with the same rapidity bound for the spectral error bound).
#include "relray/camera/observer.h"
#include "relray/render/renderer.h"
#include "relray/scene/formats/worldline_file.h"
#include "relray/scene/scene_loader.h"
#include "support/image_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <numbers>

namespace relray::render {
namespace {

const char* kScene = R"({ "format": "relray-scene/1",
  "camera": { "fov_deg": 80, "resolution": [40, 24], "position": [0, 1, -4], "forward": [0.2, -0.1, 1], "up": [0, 1, 0] },
  "lights": [ { "type": "directional", "direction_to_light": [0.3, 1, -0.5],
                "spectrum": { "planck": { "temperature_K": 5000 } }, "illuminance_lux": 1000 } ],
  "materials": { "a": { "type": "lambert", "reflectance": 0.6 },
                 "b": { "type": "lambert", "reflectance": { "lines_nm": [[470, 20], [620, 30]] } },
                 "e": { "type": "emitter", "spectrum": { "planck": { "temperature_K": 3000 } }, "scale": 1e-4 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a",
                 "checker": { "size": 1, "material": "b" } },
               { "type": "sphere", "center": [0, 1, 3], "radius": 1, "material": "b" },
               { "type": "sphere", "center": [2, 1, 6], "radius": 1, "material": "e" } ],
  "render": { "spp": 2, "seed": 5, "spectral": { "samples": 16 } },
  "output": { "aovs": ["doppler", "depth", "world_direction"] } })";

// A quarter of a circular orbit at beta = 0.6 around (0, 1, 0) in the xz plane, 64 rows,
// no orientation columns: the camera is Fermi-Walker transported (and so turns, Thomas).
std::string orbit_file() {
  const double beta = 0.6, gamma = 1.25, R = 4.0, omega = beta / R;
  std::string text = std::string(scene::kWorldlineHeader) + "\ntau,t,x,y,z,ux,uy,uz\n";
  char buf[512];
  for (int k = 0; k <= 64; ++k) {
    const double phi = 0.5 * std::numbers::pi * k / 64, t = phi / omega;
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,1,%.17g,%.17g,0,%.17g\n", t / gamma, t,
                  R * std::sin(phi), -R * std::cos(phi), gamma * beta * std::cos(phi),
                  gamma * beta * std::sin(phi));
    text += buf;
  }
  return text;
}

TEST(WorldlineFrame, ObserverFromASampleEqualsTheSingleFrameRenderOfThatCamera) {
  const scene::Scene base = scene::load_scene_string(kScene, "wl_frame.json", ".");
  const relativity::Worldline w = scene::load_worldline_string(orbit_file(), "orbit.csv");
  // The spectral error bound covers the worldline's fastest row, as `relray render
  // --worldline` prepares it (docs/physics.md section 4).
  double max_rapidity = 0.0;
  for (const relativity::WorldlineRow& row : w.rows())
    max_rapidity = std::max(max_rapidity, std::asinh(glm::length(row.u)));
  const PreparedScene prepared(base, max_rapidity);
  const auto projection = camera::make_projection(base.camera);
  const FrameOptions options{std::uint32_t(base.render.spp), base.render.seed, 2};
  bool turned = false;
  for (double f : {0.0, 0.37, 0.81, 1.0}) {
    const double tau = w.tau_begin() + f * (w.tau_end() - w.tau_begin());
    const relativity::WorldlineSample s = w.sample(tau);
    const glm::dvec3 forward = s.orientation * base.camera.forward, up = s.orientation * base.camera.up;
    turned = turned || std::abs(glm::dot(forward, base.camera.forward) - 1.0) > 1e-6;
    const camera::Observer observer(s.event.t, s.event.x, s.velocity, forward, up);
    const RenderResult frame =
        render_observer(prepared, observer, *projection, base.output.aovs, options, true);

    scene::Scene single = base;
    single.camera.time = s.event.t;
    single.camera.position = s.event.x;
    single.camera.velocity = s.velocity;
    single.camera.forward = forward;
    single.camera.up = up;
    const PreparedScene again(single, max_rapidity); // prepares everything again
    const RenderResult alone =
        render_observer(again, camera::Observer::from_camera(single.camera),
                        *camera::make_projection(single.camera), single.output.aovs, options, true);
    relray_test::expect_same_bytes(frame.image, alone.image, "tau " + std::to_string(tau));
    EXPECT_GT(frame.stats.primary_rays, 0u);
    EXPECT_NEAR(s.velocity.beta(), 0.6, 1e-3); // a geodesic step dips a little below the circle's speed
  }
  EXPECT_TRUE(turned); // the orientation is not the identity: the test sees it
}

} // namespace
} // namespace relray::render
