// What the gltf object reads of glTF's material model, instancing, lights and cameras, on
// files written here byte by byte (tests/support/gltf_writer.h): the values the loader
// gives are checked against the file's own numbers and the specs' formulas, computed here.
#include "scene_test_util.h"
#include "support/gltf_writer.h"

#include "relray/scene/scene_error.h"

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace relray::scene::test {
namespace {

using relray::test::GltfWriter;
using relray::test::quad_primitive;

Scene load_file(const std::string& name, const std::string& gltf_text, const Json& extra = Json::object(),
                const Json& camera = Json::object()) {
  const std::filesystem::path f = write_file(name, gltf_text);
  Json s = minimal_scene();
  if (!camera.empty()) s["camera"] = camera;
  Json o = {{"type", "gltf"}, {"file", f.string()}, {"name", "m"}};
  o.update(extra);
  s["objects"] = Json::array({o});
  return load_scene_string(s.dump(), "features.json", "/");
}

std::string load_error(const std::string& name, const std::string& gltf_text,
                       const Json& extra = Json::object(), const Json& camera = Json::object()) {
  try {
    load_file(name, gltf_text, extra, camera);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

const MaterialDesc& material_of(const Scene& sc, int prim = 0) {
  return sc.materials[std::size_t(sc.meshes.at(0)->primitives.at(std::size_t(prim)).material)];
}

TEST(GltfFeatures, EmissionIsAddedToTheReflectedBaseColour) {
  GltfWriter w;
  Json p = quad_primitive(w, 1, 2);
  p["material"] = 0;
  w.j["materials"] = Json::array(
      {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.2, 0.1, 1}}, {"metallicFactor", 0}}},
        {"emissiveFactor", {0.0, 0.5, 0.25}},
        {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}}}});
  w.mesh_node(Json::array({p}));
  const Scene sc = load_file("emit_base.gltf", w.text(), {{"emissive_luminance", 100}});
  const MaterialDesc& m = material_of(sc);
  EXPECT_EQ(m.type, MaterialDesc::Type::Lambert); // it still reflects
  EXPECT_EQ(m.factor, glm::dvec3(0.8, 0.2, 0.1));
  EXPECT_NE(kind_of(m.spectrum), "constant"); // the base colour's fitted reflectance
  ASSERT_TRUE(m.emission.has_value());
  EXPECT_EQ(m.emission->factor, glm::dvec3(0.0, 0.5, 0.25));
  EXPECT_DOUBLE_EQ(m.emission->luminance, 400.0); // emissive_luminance x strength
  EXPECT_FALSE(m.emission->texture.used());
  // The upsampled colour's luminance: 400 cd/m^2 x Y(factor), Y = 0.2126 r + 0.7152 g + 0.0722 b;
  // the spectrum itself is checked against that in the render tests.
  ASSERT_TRUE(m.emission->spectrum.smooth);
}

TEST(GltfFeatures, ZeroEmissiveFactorOrStrengthEmitsNothing) {
  for (const Json& mat :
       {Json{{"emissiveFactor", {0, 0, 0}}},
        Json{{"emissiveFactor", {1, 1, 1}},
             {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 0}}}}}}}) {
    GltfWriter w;
    Json p = quad_primitive(w, 1, 2);
    p["material"] = 0;
    w.j["materials"] = Json::array({mat});
    w.mesh_node(Json::array({p}));
    EXPECT_FALSE(material_of(load_file("emit_zero.gltf", w.text())).emission.has_value()) << mat.dump();
  }
}

TEST(GltfFeatures, VertexColoursInEveryComponentTypeAreReadAsLinearRgb) {
  // COLOR_0 as float VEC3, normalised unsigned byte VEC4 and normalised unsigned short VEC4
  // (glTF 2.0 section 3.7.2.1); the alpha is dropped.
  GltfWriter w;
  Json prims = Json::array();
  const std::vector<float> f = {0.25f, 0.5f, 1.0f, 0, 0, 0, 1, 1, 1, 0.5f, 0.5f, 0.5f};
  const std::vector<std::uint8_t> b = {51, 102, 255, 200, 7, 0, 0, 0, 0, 0, 255, 255, 1, 2, 3, 4};
  const std::vector<std::uint16_t> s = {65535, 0, 32768, 9, 1, 0, 0, 0, 0, 0, 65535, 65535, 1, 2, 3, 4};
  Json p0 = quad_primitive(w, 1, 2);
  p0["attributes"]["COLOR_0"] = w.accessor(f, "VEC3", 5126);
  Json p1 = quad_primitive(w, 1, 3);
  p1["attributes"]["COLOR_0"] = w.accessor(b, "VEC4", 5121, true);
  Json p2 = quad_primitive(w, 1, 4);
  p2["attributes"]["COLOR_0"] = w.accessor(s, "VEC4", 5123, true);
  p2["material"] = 0;
  w.j["materials"] = Json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 1, 1, 1}}}}}});
  w.mesh_node(Json::array({p0, p1, p2}));
  const Scene sc = load_file("colours.gltf", w.text());
  const auto& prims_out = sc.meshes.at(0)->primitives;
  ASSERT_EQ(prims_out.size(), 3u);
  EXPECT_EQ(prims_out[0].colours, std::vector<float>(f.begin(), f.end()));
  EXPECT_FLOAT_EQ(prims_out[1].colours[0], float(51 / 255.0));
  EXPECT_FLOAT_EQ(prims_out[1].colours[1], float(102 / 255.0));
  EXPECT_FLOAT_EQ(prims_out[1].colours[3], float(7 / 255.0)); // vertex 1; vertex 0's alpha 200 dropped
  EXPECT_FLOAT_EQ(prims_out[1].colours[9], float(1 / 255.0)); // vertex 3: (1, 2, 3), alpha 4 dropped
  EXPECT_FLOAT_EQ(prims_out[2].colours[2], float(32768 / 65535.0));
  EXPECT_FLOAT_EQ(prims_out[2].colours[3], float(1 / 65535.0));
  // A primitive with colours gets a material that multiplies them in: the default material
  // (base colour 1) and the file's material, each as a vertex-colour variant.
  for (int k = 0; k < 3; ++k)
    EXPECT_TRUE(material_of(sc, k).vertex_colours) << k;
  EXPECT_EQ(material_of(sc, 2).factor, glm::dvec3(0.5, 1, 1));
  EXPECT_EQ(material_of(sc, 0).name, "m/default (vertex colours)");
  EXPECT_EQ(kind_of(material_of(sc, 2).spectrum), "constant"); // grey 1: the colour is per hit
}

TEST(GltfFeatures, TextureTransformAndTexCoordOverridePerTexture) {
  GltfWriter w;
  Json p = quad_primitive(w, 1, 2);
  const std::vector<float> uv1 = {0, 0, 2, 0, 2, 2, 0, 2};
  p["attributes"]["TEXCOORD_1"] = w.accessor(uv1, "VEC2", 5126);
  p["material"] = 0;
  // A 1x1 PNG (any image does: only the mapping is checked here).
  const std::string png = relray::test::tiny_png();
  w.j["images"] = Json::array({{{"uri", "data:image/png;base64," + relray::test::base64(png)}}});
  w.j["textures"] = Json::array({{{"source", 0}}});
  const double r = 0.3;
  w.j["materials"] = Json::array(
      {{{"pbrMetallicRoughness",
         {{"baseColorTexture",
           {{"index", 0},
            {"texCoord", 0},
            {"extensions",
             {{"KHR_texture_transform",
               {{"offset", {0.25, -0.5}}, {"rotation", r}, {"scale", {2, 3}}, {"texCoord", 1}}}}}}}}},
        {"emissiveFactor", {1, 1, 1}},
        {"emissiveTexture", {{"index", 0}, {"texCoord", 1}}}}});
  w.mesh_node(Json::array({p}));
  const Scene sc = load_file("transform.gltf", w.text());
  const auto& prim = sc.meshes.at(0)->primitives.at(0);
  EXPECT_EQ(prim.uv1, uv1);
  const MaterialDesc& m = material_of(sc);
  ASSERT_TRUE(m.texture.used());
  EXPECT_EQ(m.texture.texcoord, 1); // the extension's texCoord overrides the textureInfo's
  ASSERT_TRUE(m.texture.transformed);
  // KHR_texture_transform: u' = u sx cos r + v sy sin r + ox, v' = -u sx sin r + v sy cos r + oy.
  const double u = 0.4, v = 0.7;
  const double* M = m.texture.m;
  EXPECT_NEAR(M[0] * u + M[2] * v + M[4], u * 2 * std::cos(r) + v * 3 * std::sin(r) + 0.25, 1e-15);
  EXPECT_NEAR(M[1] * u + M[3] * v + M[5], -u * 2 * std::sin(r) + v * 3 * std::cos(r) - 0.5, 1e-15);
  ASSERT_TRUE(m.emission.has_value());
  EXPECT_TRUE(m.emission->texture.used());
  EXPECT_EQ(m.emission->texture.texcoord, 1);
  EXPECT_FALSE(m.emission->texture.transformed);
  EXPECT_EQ(m.emission->texture.texture, m.texture.texture); // one texture, decoded once
  EXPECT_EQ(sc.textures.size(), 1u);
}

TEST(GltfFeatures, GpuInstancingPlacesOneInstancePerRow) {
  // EXT_mesh_gpu_instancing: 5 x 5 x 5 rows (as Khronos' SimpleInstancing), each row's
  // T R S applied before the node's own matrix.
  GltfWriter w;
  std::vector<float> t, r, s;
  for (int i = 0; i < 125; ++i) {
    t.insert(t.end(), {float(i % 5) * 3, float(i / 5 % 5) * 3, float(i / 25) * 3});
    const glm::quat q = glm::angleAxis(float(i) * 0.1f, glm::normalize(glm::vec3(1, 2, 3)));
    r.insert(r.end(), {q.x, q.y, q.z, q.w});
    s.insert(s.end(), {1.0f + float(i) * 0.01f, 1, 0.5f});
  }
  const int ta = w.accessor(t, "VEC3", 5126), ra = w.accessor(r, "VEC4", 5126),
            sa = w.accessor(s, "VEC3", 5126);
  w.mesh_node(Json::array({quad_primitive(w, 1, 0)}),
              {{"translation", {10, 0, 0}},
               {"extensions",
                {{"EXT_mesh_gpu_instancing",
                  {{"attributes", {{"TRANSLATION", ta}, {"ROTATION", ra}, {"SCALE", sa}}}}}}}});
  w.j["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
  const Scene sc = load_file("instancing.gltf", w.text());
  const ObjectDesc& o = sc.objects.at(0);
  ASSERT_EQ(o.instances.size(), 125u);
  EXPECT_EQ(sc.meshes.size(), 1u); // one mesh, 125 instances of it
  for (int i : {0, 7, 124}) {
    const glm::quat q = glm::angleAxis(float(i) * 0.1f, glm::normalize(glm::vec3(1, 2, 3)));
    const glm::dmat4 expect =
        glm::translate(glm::dmat4(1.0), glm::dvec3(10, 0, 0)) *
        glm::translate(glm::dmat4(1.0), glm::dvec3(t[3 * i], t[3 * i + 1], t[3 * i + 2])) *
        glm::mat4_cast(glm::dquat(q.w, q.x, q.y, q.z)) *
        glm::scale(glm::dmat4(1.0), glm::dvec3(s[3 * i], s[3 * i + 1], s[3 * i + 2]));
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(o.instances[std::size_t(i)].transform[c][k], expect[c][k], 1e-6) << i;
  }
  // Bounds of the 125 placed quads: x from 10 + 0 - ~1.6 to 10 + 12 + ~2.3.
  EXPECT_LT(o.bounds_min.x, 10.0);
  EXPECT_GT(o.bounds_max.x, 22.0);
}

TEST(GltfFeatures, GpuInstancingErrorsNameTheAttribute) {
  GltfWriter w;
  const std::vector<float> t = {0, 0, 0, 1, 1, 1}, sc = {1, 1, 1};
  const int ta = w.accessor(t, "VEC3", 5126), sa = w.accessor(sc, "VEC3", 5126);
  w.mesh_node(Json::array({quad_primitive(w, 1, 0)}),
              {{"extensions",
                {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", ta}, {"SCALE", sa}}}}}}}});
  const std::string e = load_error("instancing_bad.gltf", w.text());
  EXPECT_NE(e.find("nodes[0].extensions.EXT_mesh_gpu_instancing.attributes.SCALE"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 2 elements"), std::string::npos) << e;
}

Json light_file(GltfWriter& w, const Json& lights) {
  w.j["extensions"] = {{"KHR_lights_punctual", {{"lights", lights}}}};
  w.j["extensionsUsed"] = {"KHR_lights_punctual"};
  return w.j;
}

TEST(GltfFeatures, DirectionalLightsComeFromTheFileWhenAsked) {
  GltfWriter w;
  w.mesh_node(Json::array({quad_primitive(w, 1, 2)}));
  light_file(
      w,
      Json::array({{{"type", "directional"}, {"name", "sun"}, {"color", {1, 0.5, 0.25}}, {"intensity", 2500}},
                   {{"type", "point"}, {"name", "bulb"}, {"intensity", 10}}}));
  // The sun node turned 90 degrees about +x: its -Z (the light's direction of travel) points
  // along +y, so the direction to the light is -y.
  const glm::dquat q = glm::angleAxis(glm::radians(90.0), glm::dvec3(1, 0, 0));
  w.add_node({{"rotation", {q.x, q.y, q.z, q.w}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  w.add_node({{"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  const Scene without = load_file("lights.gltf", w.text());
  EXPECT_TRUE(without.lights.empty());
  bool said = false;
  for (const std::string& s : without.warnings)
    said = said || s.find("\"lights\": true") != std::string::npos;
  EXPECT_TRUE(said);
  const Scene with = load_file("lights.gltf", w.text(), {{"lights", true}});
  ASSERT_EQ(with.lights.size(), 1u);
  const LightDesc& l = with.lights[0];
  EXPECT_EQ(l.name, "m/sun");
  EXPECT_NEAR(l.direction_to_light.x, 0.0, 1e-12);
  EXPECT_NEAR(l.direction_to_light.y, -1.0, 1e-12);
  EXPECT_NEAR(l.direction_to_light.z, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(l.illuminance_lux, 2500.0);
  ASSERT_TRUE(l.spectrum.smooth);
  bool point = false;
  for (const std::string& s : with.warnings)
    point = point ||
            (s.find("point and spot lights") != std::string::npos && s.find("bulb") != std::string::npos);
  EXPECT_TRUE(point);
}

TEST(GltfFeatures, AGltfCameraPlacesTheSceneCamera) {
  GltfWriter w;
  w.mesh_node(Json::array({quad_primitive(w, 1, 2)}));
  w.j["cameras"] = Json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}}}}});
  // Rotated 180 degrees about +y and placed at (1, 2, 8): looks along +z... turned, so -Z
  // of the node is world +z.
  const glm::dquat q = glm::angleAxis(glm::radians(180.0), glm::dvec3(0, 1, 0));
  w.add_node(
      {{"name", "cam"}, {"camera", 0}, {"translation", {1, 2, -8}}, {"rotation", {q.x, q.y, q.z, q.w}}});
  const Json cam = {{"resolution", {64, 48}}};
  for (const Json& key : {Json("cam"), Json(1)}) {
    const Scene sc = load_file("camera.gltf", w.text(), {{"camera", key}}, cam);
    EXPECT_NEAR(sc.camera.position.x, 1.0, 1e-12);
    EXPECT_NEAR(sc.camera.position.y, 2.0, 1e-12);
    EXPECT_NEAR(sc.camera.position.z, -8.0, 1e-12);
    EXPECT_NEAR(sc.camera.forward.z, 1.0, 1e-12);
    EXPECT_NEAR(sc.camera.up.y, 1.0, 1e-12);
    EXPECT_NEAR(sc.camera.fov_deg, 0.5 * 180.0 / M_PI, 1e-12);
    EXPECT_EQ(sc.camera.fov_axis, 'y');
    EXPECT_EQ(sc.camera.width, 64);
    EXPECT_NE(sc.camera_source.find("nodes[1] \"cam\""), std::string::npos) << sc.camera_source;
  }
  std::string e = load_error("camera.gltf", w.text(), {{"camera", "nope"}}, cam);
  EXPECT_NE(e.find("objects[0].camera"), std::string::npos) << e;
  EXPECT_NE(e.find("1 \"cam\""), std::string::npos) << e; // lists the camera nodes there are
  e = load_error("camera.gltf", w.text(), {{"camera", "cam"}}, {{"resolution", {64, 48}}, {"fov_deg", 30}});
  EXPECT_NE(e.find("camera.fov_deg: not allowed with a glTF camera"), std::string::npos) << e;
}

TEST(GltfFeatures, WarningsAreOneLinePerKindWithACount) {
  GltfWriter w;
  Json prims = Json::array();
  w.j["materials"] = Json::array();
  for (int i = 0; i < 5; ++i) {
    Json p = quad_primitive(w, 1, 2 + float(i));
    p["material"] = i;
    prims.push_back(p);
    w.j["materials"].push_back(
        {{"name", "mat" + std::to_string(i)}, {"pbrMetallicRoughness", {{"roughnessFactor", 0.5}}}});
  }
  w.mesh_node(prims);
  const Scene sc = load_file("warnings.gltf", w.text());
  int lines = 0;
  for (const std::string& s : sc.warnings)
    if (s.find("roughness is ignored") != std::string::npos) {
      ++lines;
      EXPECT_NE(s.find("(5: mat0, mat1, mat2, ...)"), std::string::npos) << s;
    }
  EXPECT_EQ(lines, 1);
}

} // namespace
} // namespace relray::scene::test
