// glTF's material model rendered through the real CLI and read back with OpenImageIO:
// emission on top of reflection (additive, in colour with a texture), COLOR_0,
// KHR_texture_transform and TEXCOORD_1, EXT_mesh_gpu_instancing against plain nodes, the
// file's own light and camera against the same ones written in the scene, and no shadow-
// terminator facets on a coarse smooth-normal sphere.
#include "e2e_util.h"
#include "support/gltf_writer.h"

#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <functional>
#include <gtest/gtest.h>
#include <sstream>

namespace relray::e2e {
namespace {

using nlohmann::json;
using relray::test::GltfWriter;
using relray::test::quad_primitive;

// A 90-degree camera at the origin looking along +z at a quad at z = 1 that fills it
// (tests/support/gltf_writer.h), lit head-on by D65 (rgb white) of 1000 lux: a white
// Lambert surface there has R = G = B = 1000 / pi.
std::string scene(const std::string& object_extra = "", const std::string& lights = "", int res = 40,
                  const std::string& camera = "") {
  return R"({ "format": "relray-scene/1",
    "camera": { )" +
         (camera.empty()
              ? std::string(R"("model": "pinhole", "fov_deg": 90, "forward": [0, 0, 1], "up": [0, 1, 0], )")
              : camera) +
         R"("resolution": [)" + std::to_string(res) + ", " + std::to_string(res) + R"(] },
    "lights": [ )" +
         (lights.empty() ? std::string(R"({ "type": "directional", "direction_to_light": [0, 0, -1],
                  "spectrum": { "rgb": [1, 1, 1] }, "illuminance_lux": 1000 })")
                         : lights) +
         R"( ],
    "objects": [ { "type": "gltf", "file": "model.gltf", "emissive_luminance": 100 )" +
         object_extra + R"( } ],
    "render": { "spp": 1, "spectral": { "samples": 64 } }, "output": { "exr": "out.exr", "aovs": ["object_id"] } })";
}

Exr render(const std::filesystem::path& dir, const std::string& gltf, const std::string& scene_json) {
  write_text(dir / "model.gltf", gltf);
  write_text(dir / "scene.json", scene_json);
  const RunResult r = run_relray("render " + (dir / "scene.json").string() + " -q");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_exr(dir / "out.exr");
}

std::string quad_file(const json& material, const std::function<void(GltfWriter&, json&)>& more = {}) {
  GltfWriter w;
  json p = quad_primitive(w, 1, 1);
  if (!material.is_null()) {
    w.j["materials"] = json::array({material});
    p["material"] = 0;
  }
  if (more) more(w, p);
  w.mesh_node(json::array({p}));
  return w.text();
}

double luminance(const Exr& e, int x, int y) {
  return 0.2126 * e.at("R", x, y) + 0.7152 * e.at("G", x, y) + 0.0722 * e.at("B", x, y);
}

TEST(GltfShading, EmissionAddsToTheReflectedBaseColour) {
  const json base = {
      {"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.3, 0.1, 1}}, {"metallicFactor", 0}}}};
  json emit = {{"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 0, 1}}, {"metallicFactor", 0}}},
               {"emissiveFactor", {0.1, 0.6, 0.3}}};
  json both = base;
  both["emissiveFactor"] = emit["emissiveFactor"];
  const Exr a = render(test_dir("gltf_emit_base"), quad_file(base), scene());
  const Exr b = render(test_dir("gltf_emit_only"), quad_file(emit), scene());
  const Exr c = render(test_dir("gltf_emit_both"), quad_file(both), scene());
  // The emission alone has the emitter's luminance: 100 cd/m^2 x Y(0.1, 0.6, 0.3).
  const double y_emit = 100.0 * (0.2126 * 0.1 + 0.7152 * 0.6 + 0.0722 * 0.3);
  EXPECT_NEAR(luminance(b, 20, 20), y_emit, 2e-3 * y_emit);
  // Reflected and emitted light add, pixel by pixel, and each keeps its colour: the sum is
  // neither the base colour alone (the old loader) nor the emission alone.
  for (int y = 2; y < 40; y += 9)
    for (int x = 2; x < 40; x += 9)
      for (const char* ch : {"R", "G", "B"}) {
        const double sum = double(a.at(ch, x, y)) + double(b.at(ch, x, y));
        EXPECT_NEAR(c.at(ch, x, y), sum, 1e-5 * std::abs(sum) + 1e-4) << ch << " " << x << "," << y;
      }
  EXPECT_GT(a.at("R", 20, 20), 5.0 * b.at("R", 20, 20)); // red comes from the reflection
  EXPECT_GT(b.at("G", 20, 20), 0.2 * a.at("G", 20, 20)); // and a good part of the green from the emission
}

TEST(GltfShading, EmissiveTexturesEmitInColour) {
  // A 2x2 emissive texture (red, green / blue, white) on a black quad, no light: each
  // quadrant emits its texel's linear colour times 100 cd/m^2 (the texture's sRGB decoded),
  // to the RGB upsampling's round trip (3.8e-3) and the residual of a per-hit colour, fitted
  // under D65, times the RGB white (measured 8.6e-3 here; docs/physics.md section 3).
  const std::vector<std::uint8_t> texels = {230, 20, 20, 20, 200, 40, 30, 40, 220, 240, 240, 240};
  const std::string gltf =
      quad_file({{"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 0, 1}}}},
                 {"emissiveFactor", {1, 1, 1}},
                 {"emissiveTexture", {{"index", 0}}}},
                [&](GltfWriter& w, json&) {
                  w.j["images"] = json::array(
                      {{{"uri", "data:image/png;base64," +
                                    relray::test::base64(relray::test::png_rgb8(2, 2, texels))}}});
                  w.j["samplers"] = json::array({{{"wrapS", 33071}, {"wrapT", 33071}}});
                  w.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
                });
  const Exr e = render(test_dir("gltf_emissive_texture"), gltf,
                       scene("", R"({ "type": "directional", "direction_to_light": [0, 0, 1],
                  "spectrum": { "rgb": [1, 1, 1] }, "illuminance_lux": 1000 })"));
  auto decode = [](int c) {
    const double v = c / 255.0;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  for (int q = 0; q < 4; ++q) {
    const int px = q % 2 ? 35 : 4, py = q / 2 ? 35 : 4;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(e.at(std::string(1, "RGB"[c]), px, py) / 100.0, decode(texels[std::size_t(3 * q + c)]),
                  1.2e-2)
          << "quadrant " << q << " "
          << "RGB"[c];
  }
}

TEST(GltfShading, VertexColoursMultiplyTheBaseColourAsAFactorWould) {
  // COLOR_0 (0.8, 0.5, 0.25) on every vertex x base colour (1, 0.6, 1) renders as a base
  // colour of (0.8, 0.3, 0.25), to the per-hit upsampling's round trip.
  const std::vector<float> colour = {0.8f, 0.5f, 0.25f, 0.8f, 0.5f, 0.25f,
                                     0.8f, 0.5f, 0.25f, 0.8f, 0.5f, 0.25f};
  const Exr vc = render(test_dir("gltf_vertex_colours"),
                        quad_file({{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0.6, 1, 1}}}}},
                                  [&](GltfWriter& w, json& p) {
                                    p["attributes"]["COLOR_0"] = w.accessor(colour, "VEC3", 5126);
                                  }),
                        scene());
  const Exr f =
      render(test_dir("gltf_vertex_colours_factor"),
             quad_file({{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.3, 0.25, 1}}}}}), scene());
  const double white = 1000.0 / M_PI;
  for (int c = 0; c < 3; ++c) {
    const std::string ch(1, "RGB"[c]);
    EXPECT_NEAR(vc.at(ch, 20, 20) / white, f.at(ch, 20, 20) / white, 6e-3) << ch;
    EXPECT_NEAR(vc.at(ch, 20, 20) / white, (std::array<double, 3>{0.8, 0.3, 0.25})[std::size_t(c)], 6e-3)
        << ch;
  }
}

// A 2x2 base colour texture (red, green / blue, white) with repeat wrapping, mapped by
// `texture_info` (a glTF textureInfo), and the quad's UV 1 set to `uv1`.
std::string textured_quad(const json& texture_info, const std::vector<float>& uv1 = {}) {
  const std::vector<std::uint8_t> texels = {230, 20, 20, 20, 200, 40, 30, 40, 220, 240, 240, 240};
  return quad_file({{"pbrMetallicRoughness", {{"baseColorTexture", texture_info}, {"metallicFactor", 0}}}},
                   [&](GltfWriter& w, json& p) {
                     w.j["images"] = json::array(
                         {{{"uri", "data:image/png;base64," +
                                       relray::test::base64(relray::test::png_rgb8(2, 2, texels))}}});
                     w.j["textures"] = json::array({{{"source", 0}}});
                     if (!uv1.empty()) p["attributes"]["TEXCOORD_1"] = w.accessor(uv1, "VEC2", 5126);
                   });
}

// The colour of the quadrant centred on pixel (px, py), as the index of its dominant
// channel, or 3 for white.
int quadrant_colour(const Exr& e, int px, int py) {
  const double r = e.at("R", px, py), g = e.at("G", px, py), b = e.at("B", px, py);
  if (std::min({r, g, b}) > 0.6 * std::max({r, g, b})) return 3;
  return r > g && r > b ? 0 : g > b ? 1 : 2;
}

TEST(GltfShading, TextureTransformAndUvSetMoveTheTexture) {
  // Quadrant centres (10, 10), (30, 10), (10, 30), (30, 30) see UV (0.25, 0.25), (0.75, 0.25),
  // (0.25, 0.75), (0.75, 0.75): texels red, green, blue, white as they are.
  const Exr plain = render(test_dir("gltf_tt_plain"), textured_quad({{"index", 0}}), scene());
  EXPECT_EQ(quadrant_colour(plain, 10, 10), 0);
  EXPECT_EQ(quadrant_colour(plain, 30, 10), 1);
  EXPECT_EQ(quadrant_colour(plain, 10, 30), 2);
  EXPECT_EQ(quadrant_colour(plain, 30, 30), 3);
  // offset (0.5, 0): u' = u + 0.5 swaps left and right (repeat wrapping).
  const Exr shifted = render(
      test_dir("gltf_tt_offset"),
      textured_quad({{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0}}}}}}}),
      scene());
  EXPECT_EQ(quadrant_colour(shifted, 10, 10), 1);
  EXPECT_EQ(quadrant_colour(shifted, 30, 10), 0);
  EXPECT_EQ(quadrant_colour(shifted, 10, 30), 3);
  // rotation pi/2: u' = v, v' = -u (KHR_texture_transform), so UV (0.25, 0.75) -> (0.75, -0.25)
  // = texel (1, 1) wrapped: white; (0.75, 0.25) -> (0.25, -0.75): texel (0, 0): red.
  const Exr rotated = render(
      test_dir("gltf_tt_rotation"),
      textured_quad({{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"rotation", M_PI / 2}}}}}}),
      scene());
  EXPECT_EQ(quadrant_colour(rotated, 10, 30), 3);
  EXPECT_EQ(quadrant_colour(rotated, 30, 10), 0);
  // TEXCOORD_1, mirrored left to right, chosen by the textureInfo and by the transform's
  // texCoord override.
  const std::vector<float> mirrored = {1, 0, 0, 0, 0, 1, 1, 1};
  for (const json& info :
       {json{{"index", 0}, {"texCoord", 1}},
        json{{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"texCoord", 1}}}}}}}) {
    const Exr m = render(test_dir("gltf_uv1"), textured_quad(info, mirrored), scene());
    EXPECT_EQ(quadrant_colour(m, 10, 10), 1) << info.dump();
    EXPECT_EQ(quadrant_colour(m, 30, 10), 0) << info.dump();
  }
}

TEST(GltfShading, GpuInstancesRenderAsTheSameNodesWould) {
  // Three quads side by side: as three rows of EXT_mesh_gpu_instancing, and as three nodes.
  // Same transforms, same Embree instances: the same pixels.
  const std::vector<float> t = {-1.2f, 0, 0, 0, 0, 0.5f, 1.2f, 0, 1};
  GltfWriter a;
  const int ta = a.accessor(t, "VEC3", 5126);
  a.mesh_node(json::array({quad_primitive(a, 0.5f, 3)}),
              {{"extensions", {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", ta}}}}}}}});
  GltfWriter b;
  b.j["meshes"] = json::array({{{"primitives", json::array({quad_primitive(b, 0.5f, 3)})}}});
  for (int i = 0; i < 3; ++i)
    b.add_node({{"mesh", 0}, {"translation", {t[3 * i], t[3 * i + 1], t[3 * i + 2]}}});
  const Exr ea = render(test_dir("gltf_instancing_ext"), a.text(), scene());
  const Exr eb = render(test_dir("gltf_instancing_nodes"), b.text(), scene());
  int hit = 0;
  for (std::size_t i = 0; i < ea.channels.at("R").size(); ++i) {
    EXPECT_EQ(ea.channels.at("R")[i], eb.channels.at("R")[i]) << i;
    hit += ea.channels.at("object_id")[i] > 0;
  }
  EXPECT_GT(hit, 100);
  // All three are seen, not just one: image x = -world x / z (docs/camera.md), so the quad
  // at x = -1.2, z = 3 covers pixels 24.7-31.3 of row 20, the one at x = 0, z = 3.5 pixels
  // 17.1-22.9, and the one at x = 1.2, z = 4 pixels 11.5-16.5; pixels 5 and 35 see none.
  for (int x : {14, 20, 28})
    EXPECT_GT(ea.at("object_id", x, 20), 0.0f) << x;
  for (int x : {5, 35})
    EXPECT_EQ(ea.at("object_id", x, 20), 0.0f) << x;
}

TEST(GltfShading, TheFilesLightAndCameraRenderAsTheSameOnesWrittenInTheScene) {
  GltfWriter w;
  w.mesh_node(json::array({quad_primitive(w, 1, 1)}));
  w.j["cameras"] =
      json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 1.2}, {"znear", 0.01}}}}});
  // The camera at (0.3, -0.2, -2) turned 10 degrees about +y (its -Z toward +z, tilted);
  // the sun shining along its node's -Z, turned to come from (0.5, 0.5, -1) normalised.
  const glm::dquat qc = glm::angleAxis(glm::radians(190.0), glm::dvec3(0, 1, 0));
  w.add_node({{"camera", 0},
              {"name", "view"},
              {"translation", {0.3, -0.2, -2}},
              {"rotation", {qc.x, qc.y, qc.z, qc.w}}});
  const glm::dvec3 to_light = glm::normalize(glm::dvec3(0.5, 0.5, -1));
  // The rotation taking the node's +Z to the light: about z x L by the angle between them.
  const glm::dquat ql =
      glm::angleAxis(std::acos(to_light.z), glm::normalize(glm::cross(glm::dvec3(0, 0, 1), to_light)));
  w.add_node(
      {{"rotation", {ql.x, ql.y, ql.z, ql.w}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  w.j["extensions"] = {
      {"KHR_lights_punctual",
       {{"lights",
         json::array({{{"type", "directional"}, {"color", {1, 0.9, 0.7}}, {"intensity", 3000}}})}}}};
  const Exr from_file = render(test_dir("gltf_file_camera"), w.text(),
                               scene(R"(, "lights": true, "camera": "view")", " ", 40, " "));
  const glm::dvec3 fwd = glm::dmat3(glm::mat3_cast(qc)) * glm::dvec3(0, 0, -1);
  std::ostringstream fov;
  fov.precision(17);
  fov << 1.2 * 180 / M_PI;
  const std::string camera = R"("model": "pinhole", "fov_deg": )" + fov.str() +
                             R"(, "fov_axis": "y", "position": [0.3, -0.2, -2], "forward": )" +
                             vec3(fwd.x, fwd.y, fwd.z) + R"(, "up": [0, 1, 0], )";
  const std::string light = R"({ "type": "directional", "direction_to_light": )" +
                            vec3(to_light.x, to_light.y, to_light.z) +
                            R"(, "spectrum": { "rgb": [1, 0.9, 0.7] }, "illuminance_lux": 3000 })";
  const Exr written = render(test_dir("gltf_written_camera"), w.text(), scene("", light, 40, camera));
  double peak = 0.0;
  for (std::size_t i = 0; i < written.channels.at("G").size(); ++i) {
    peak = std::max(peak, double(written.channels.at("G")[i]));
    EXPECT_NEAR(from_file.channels.at("G")[i], written.channels.at("G")[i],
                1e-4 * (1 + written.channels.at("G")[i]))
        << i;
  }
  EXPECT_GT(peak, 100.0); // lit: 3000 lux on a white quad at an angle
}

TEST(GltfShading, NoShadowTerminatorFacetsOnACoarseSmoothSphere) {
  // A 10 x 16 UV sphere with exact sphere normals at its vertices, lit from 80 degrees off
  // the view axis. Every pixel whose interpolated shading normal faces the light by more
  // than cos = 0.15 is lit by Lambert's law in the smooth shading; from the flat facets, the
  // shadow rays of the facets near the terminator that face away from the light entered the
  // mesh and left them black (jagged blocks). Independently of relray: the pixel's ray hits
  // the mesh at depth t (AOV), where the shading normal is close to the sphere's p / |p|.
  GltfWriter w;
  std::vector<float> pos, nrm;
  std::vector<std::uint16_t> idx;
  const int stacks = 10, slices = 16;
  for (int i = 0; i <= stacks; ++i)
    for (int j = 0; j <= slices; ++j) {
      const double th = M_PI * i / stacks, ph = 2 * M_PI * j / slices;
      const double n[3] = {std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)};
      for (int k = 0; k < 3; ++k) {
        pos.push_back(float(n[k]));
        nrm.push_back(float(n[k]));
      }
    }
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const std::uint16_t a = std::uint16_t(i * (slices + 1) + j), b = std::uint16_t(a + slices + 1);
      // Counter-clockwise seen from outside: the fronts face out (the mesh is single-sided).
      idx.insert(idx.end(), {a, std::uint16_t(a + 1), b, std::uint16_t(a + 1), std::uint16_t(b + 1), b});
    }
  json p;
  p["attributes"] = {{"POSITION", w.accessor(pos, "VEC3", 5126)}, {"NORMAL", w.accessor(nrm, "VEC3", 5126)}};
  p["indices"] = w.accessor(idx, "SCALAR", 5123);
  w.mesh_node(json::array({p}), {{"translation", {0, 0, 3}}});
  const double a = 80.0 * M_PI / 180.0;
  const glm::dvec3 L(std::sin(a), 0.0, -std::cos(a));
  std::string s = scene("",
                        R"({ "type": "directional", "direction_to_light": )" + vec3(L.x, L.y, L.z) +
                            R"(, "spectrum": { "rgb": [1, 1, 1] }, "illuminance_lux": 1000 })",
                        120, R"("model": "pinhole", "fov_deg": 45, "forward": [0, 0, 1], "up": [0, 1, 0], )");
  const std::string aovs = R"("aovs": ["object_id"])";
  s.replace(s.find(aovs), aovs.size(), R"("aovs": ["object_id", "depth"])");
  const Exr e = render(test_dir("gltf_terminator"), w.text(), s);
  const PinholeConvention cam({0, 0, 1}, {0, 1, 0}, 45, 120, 120);
  int lit = 0, black = 0;
  double worst = 0.0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 120; ++x) {
      // Only pixels inside the silhouette: the colour's sample lies anywhere in the pixel,
      // the AOVs' at its centre, so an edge pixel's sample may miss the sphere.
      bool inside = x > 0 && y > 0 && x < 119 && y < 119;
      for (int dy = -1; inside && dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          inside = inside && e.at("object_id", x + dx, y + dy) != 0.0f;
      if (!inside) continue;
      const auto d = cam.dir(x + 0.5, y + 0.5);
      const double t = e.at("Z", x, y);
      const glm::dvec3 hit(t * d[0], t * d[1], t * d[2] - 3.0);
      const double cs = glm::dot(glm::normalize(hit), L);
      if (cs < 0.15) continue;
      ++lit;
      const double y_px = luminance(e, x, y), expect = 1000.0 / M_PI * cs;
      if (y_px < 0.05 * expect) ++black;
      worst = std::max(worst, std::abs(y_px - expect) / expect);
    }
  EXPECT_GT(lit, 500);
  EXPECT_EQ(black, 0) << "of " << lit << " lit pixels";
  // The interpolated normal of a 10 x 16 sphere is within a few degrees of p / |p|.
  EXPECT_LT(worst, 0.35);
}

} // namespace
} // namespace relray::e2e
