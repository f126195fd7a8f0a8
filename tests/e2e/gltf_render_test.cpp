// glTF objects through the real CLI: a known triangle's depth at rest and at beta = 0.9
// (the hit direction is the inverse-aberrated pixel direction of docs/physics.md section 2,
// computed here), a 2x2 texture's four texels in the four quadrants of a quad, the Duck
// scene, and malformed files as one-line errors with exit code 1.
#include "e2e_util.h"
#include "support/gltf_builder.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

std::string scene_with_gltf(const std::string& camera_extra, const std::string& aovs) {
  return R"({ "format": "relray-scene/1",
    "camera": { "model": "pinhole", "fov_deg": 60, "resolution": [33, 33], "position": [0, 0, 0],
                "forward": [0, 0, 1], "up": [0, 1, 0])" +
         camera_extra + R"( },
    "lights": [ { "type": "directional", "direction_to_light": [0, 0, -1],
                  "spectrum": { "planck": { "temperature_K": 6500 } }, "illuminance_lux": 1000 } ],
    "objects": [ { "type": "gltf", "file": "model.gltf" } ],
    "render": { "spp": 1, "spectral": { "samples": 64 } },
    "output": { "exr": "out.exr", "aovs": )" +
         aovs + R"( } })";
}

TEST(GltfRender, CentrePixelDepthOfAKnownTriangleAtRestAndAtBeta09) {
  // One large triangle in the plane z = 5 (node translation), seen at rest along +z; moving
  // at beta = 0.9 along +x, the centre pixel's world direction is d = (d' - gamma beta n) / D
  // with d'.n = 0, D = gamma: d = (-beta, 0, 1 / gamma), and the depth 5 / d.z.
  relray::test::GltfBuilder g;
  g.positions = {-100, -100, 0, 100, -100, 0, 0, 100, 0};
  g.indices = {0, 2, 1}; // counter-clockwise from -z: the camera sees the single-sided front
  g.nodes = {{{"mesh", 0}, {"translation", {0, 0, 5}}}};
  for (double beta : {0.0, 0.9}) {
    SCOPED_TRACE(beta);
    const auto dir = test_dir(beta == 0 ? "gltf_depth_rest" : "gltf_depth_moving");
    relray::test::write_bytes(dir / "model.gltf", g.json().dump());
    const std::string vel = beta == 0 ? "" : R"(, "velocity": { "beta": 0.9, "direction": [1, 0, 0] })";
    write_text(dir / "scene.json", scene_with_gltf(vel, R"(["depth", "world_direction"])"));
    const RunResult r = run_relray("render " + (dir / "scene.json").string() + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Exr e = read_exr(dir / "out.exr");
    const double gamma = 1.0 / std::sqrt(1.0 - beta * beta);
    const double dx = -beta, dz = 1.0 / gamma;
    EXPECT_NEAR(e.at("world_dir.X", 16, 16), dx, 1e-6);
    EXPECT_NEAR(e.at("world_dir.Y", 16, 16), 0.0, 1e-6);
    EXPECT_NEAR(e.at("world_dir.Z", 16, 16), dz, 1e-6);
    const double depth = 5.0 / dz;
    EXPECT_NEAR(e.at("Z", 16, 16), depth, 1e-5 * depth);
  }
}

double srgb_decode(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

TEST(GltfRender, TwoByTwoTextureGivesItsFourTexelsInTheFourQuadrants) {
  const auto dir = test_dir("gltf_texture");
  // The texture, written by OpenImageIO (not relray): texel (i, j), row 0 at the top.
  const unsigned char texels[2][2][3] = {{{200, 30, 30}, {40, 180, 60}}, {{20, 40, 220}, {230, 230, 230}}};
  {
    auto out = OIIO::ImageOutput::create((dir / "tex.png").string());
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open((dir / "tex.png").string(), OIIO::ImageSpec(2, 2, 3, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, texels));
    out->close();
  }
  // A quad at z = 1 filling a 90-degree view; image +x is world -x (docs/camera.md), so
  // the texture's top-left texel, UV (0, 0), sits at world (+1, +1).
  relray::test::GltfBuilder g;
  g.positions = {1, 1, 1, -1, 1, 1, -1, -1, 1, 1, -1, 1};
  g.uvs = {0, 0, 1, 0, 1, 1, 0, 1};
  g.indices = {0, 1, 2, 0, 2, 3};
  g.material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0}}},
                {"doubleSided", true}}; // the quad is wound to face +z, away from the camera
  nlohmann::json j = g.json();
  j["images"] = nlohmann::json::array({{{"uri", "tex.png"}}});
  j["samplers"] = nlohmann::json::array({{{"wrapS", 33071}, {"wrapT", 33071}}});
  j["textures"] = nlohmann::json::array({{{"source", 0}, {"sampler", 0}}});
  write_text(dir / "model.gltf", j.dump());
  write_text(dir / "scene.json", R"({ "format": "relray-scene/1",
    "camera": { "model": "pinhole", "fov_deg": 90, "resolution": [40, 40], "forward": [0, 0, 1], "up": [0, 1, 0] },
    "lights": [ { "type": "directional", "direction_to_light": [0, 0, -1],
                  "spectrum": { "illuminant": { "name": "D65", "extrapolation": "zero" } }, "illuminance_lux": 1000 } ],
    "objects": [ { "type": "gltf", "file": "model.gltf" } ],
    "render": { "spp": 4, "spectral": { "samples": 64 } }, "output": { "exr": "out.exr" } })");
  const RunResult r = run_relray("render " + (dir / "scene.json").string() + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Exr e = read_exr(dir / "out.exr");
  // With CLAMP_TO_EDGE, UV within a quarter of an edge is exactly the corner texel (bilinear
  // between a texel and its clamped copy). Pixel (4, 4) spans image x in [-0.8, -0.75] of the
  // half-width: world x = 0.8 .. 0.75, u = (1 - x) / 2 <= 0.125. Likewise for the others.
  const PinholeConvention cam({0, 0, 1}, {0, 1, 0}, 90, 40, 40);
  for (int qy = 0; qy < 2; ++qy)
    for (int qx = 0; qx < 2; ++qx) {
      const int px = qx ? 35 : 4, py = qy ? 35 : 4;
      for (double cx : {0.0, 1.0})
        for (double cy : {0.0, 1.0}) {
          const auto d = cam.dir(px + cx, py + cy);
          const double u = (1.0 - d[0] / d[2]) / 2.0, v = (1.0 - d[1] / d[2]) / 2.0;
          ASSERT_TRUE(qx ? u >= 0.75 : u <= 0.25) << u;
          ASSERT_TRUE(qy ? v >= 0.75 : v <= 0.25) << v;
        }
      // The decoded texel, upsampled per hit to a reflectance fitted under D65, lit by D65
      // (the CIE table: the illuminant of the fit; an rgb white light, Planck-tailed, shifts
      // saturated texels by up to 1.5 %, docs/physics.md section 3) of E lux (white at rest: a white Lambert
      // surface gives R = G = B = E / pi): the pixel is the texel's linear colour times E / pi, to the
      // upsampling's round trip (3.8e-3, docs/physics.md section 3) and the 64-node quadrature.
      const unsigned char* t = texels[qy][qx];
      const double white = 1000.0 / M_PI;
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(e.at(std::string(1, "RGB"[c]), px, py) / white, srgb_decode(t[c] / 255.0), 6e-3)
            << qx << qy << " "
            << "RGB"[c];
    }
}

TEST(GltfRender, DuckSceneRendersTheTexturedDuckInTheCentre) {
  // scenes/duck.json at low resolution: the duck (object 1, 53 degrees left of the view
  // axis, outside the 70-degree view at rest) is brought to the centre by aberration at
  // beta = 0.8, seen at D = gamma = 5/3 (d'.n = 0: docs/physics.md section 2).
  const auto dir = test_dir("gltf_duck");
  const RunResult r = run_relray("render " + std::string(RELRAY_SOURCE_DIR) +
                                 "/scenes/duck.json -q --spp 1 --set camera.resolution=[48,36] "
                                 "--set 'output.aovs=[\"doppler\",\"object_id\"]' -o " +
                                 (dir / "duck.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Exr e = read_exr(dir / "duck.exr");
  ASSERT_TRUE(e.has("doppler.D")) << r.output;
  // D = gamma (1 - beta d'.n) for the centre ray of pixel (24, 18), n = +x.
  const PinholeConvention cam({0, -0.12, 1}, {0, 1, 0}, 70, 48, 36);
  const double D = 5.0 / 3.0 * (1.0 - 0.8 * cam.dir(24.5, 18.5)[0]);
  EXPECT_NEAR(e.at("doppler.D", 24, 18), D, 1e-5 * D);
  // object_id is 1 + the object's index (0 = no hit): the duck, object 1, is id 2.
  EXPECT_EQ(e.at("object_id", 24, 18), 2.0f) << "the centre pixel should see the duck (object 1)";
  for (float v : e.channels.at("R"))
    EXPECT_TRUE(std::isfinite(v));
}

TEST(GltfRender, MalformedGltfIsOneLineErrorExitOne) {
  const auto dir = test_dir("gltf_malformed");
  relray::test::GltfBuilder g;
  g.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  g.indices = {0, 1, 9};
  relray::test::write_bytes(dir / "model.gltf", g.json().dump());
  write_text(dir / "scene.json", scene_with_gltf("", "[]"));
  const RunResult r = run_relray("render " + (dir / "scene.json").string() + " -q");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_NE(r.output.find("model.gltf"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("index 9"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.exr"));
}

} // namespace
} // namespace relray::e2e
