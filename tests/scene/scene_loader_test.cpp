// Loading valid scenes: every section and feature, defaults, velocity forms, files.
#include "scene_test_util.h"

#include "relray/util/sha256.h"

#include <cmath>
#include <glm/geometric.hpp>

namespace relray::scene {
namespace {

using test::Json;

// A scene that uses every key of the format.
const char* kFullScene = R"({
  "format": "relray-scene/1",
  "units": { "length_m": 0.5 },
  "camera": {
    "model": "pinhole", "fov_deg": 75, "fov_axis": "y", "resolution": [320, 200],
    "position": [1, 2, -6], "time": 3.5,
    "forward": [0, 0, 2], "up": [0, 1, 1],
    "velocity": { "beta": 0.9, "direction": [0, 0, 3] }
  },
  "lights": [
    { "type": "directional", "direction_to_light": [0, 3, 4],
      "spectrum": { "planck": { "temperature_K": 2800 } }, "illuminance_lux": 500 },
    { "type": "directional", "direction_to_light": [1, 0, 0],
      "spectrum": { "rayleigh_jeans": { "temperature_K": 6500 } } }
  ],
  "materials": {
    "white": { "type": "lambert", "reflectance": 0.8 },
    "lines": { "type": "lambert", "reflectance": { "lines_nm": [[435, 0.2], [545, 0.5], [700, 0.9]] } },
    "hot":   { "type": "emitter", "spectrum": { "planck": { "temperature_K": 10000 } }, "scale": 2.5 },
    "rj":    { "type": "emitter", "spectrum": { "rayleigh_jeans": { "temperature_K": 300 } } },
    "grey":  { "type": "emitter", "spectrum": 0.25 },
    "neon":  { "type": "emitter", "spectrum": { "lines_nm": [[640.2, 3], [585.2, 1.5]] } }
  },
  "objects": [
    { "type": "sphere", "name": "ball", "center": [0, 1, 4], "radius": 1, "material": "white" },
    { "type": "plane", "point": [0, 0, 0], "normal": [0, 2, 0], "material": "white",
      "checker": { "size": 0.5, "material": "lines" } },
    { "type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "grey" },
    { "type": "box", "min": [-3, 0, 6], "max": [-2, 2, 7], "material": "hot" },
    { "type": "mesh", "name": "tri", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
      "triangles": [[0, 1, 2], [0, 2, 3]], "material": "neon" }
  ],
  "background": { "spectrum": { "planck": { "temperature_K": 2.725 } }, "scale": 3 },
  "render": {
    "spp": 64, "seed": 12345678901234,
    "effects": { "aberration": true, "doppler": false, "searchlight": true },
    "spectral": { "method": "auto", "samples": 64 }
  },
  "output": { "exr": "renders/full.exr", "aovs": ["doppler", "depth", "world_direction", "normal", "object_id", "stderr"] }
})";

int material(const Scene& s, const std::string& name) {
  for (std::size_t i = 0; i < s.materials.size(); ++i)
    if (s.materials[i].name == name) return int(i);
  return -1;
}

TEST(SceneLoader, FullSceneFromFile) {
  const auto path = test::write_file("full.json", kFullScene);
  const Scene s = load_scene_file(path);

  EXPECT_EQ(s.file, path);
  EXPECT_EQ(s.file_sha256, util::sha256_hex(kFullScene));
  EXPECT_TRUE(s.overrides.empty());
  EXPECT_DOUBLE_EQ(s.length_m, 0.5);

  const CameraDesc& c = s.camera;
  EXPECT_EQ(c.model, "pinhole");
  EXPECT_DOUBLE_EQ(c.fov_deg, 75);
  EXPECT_EQ(c.fov_axis, 'y');
  EXPECT_EQ(c.width, 320);
  EXPECT_EQ(c.height, 200);
  EXPECT_EQ(c.position, glm::dvec3(1, 2, -6));
  EXPECT_DOUBLE_EQ(c.time, 3.5);
  EXPECT_EQ(c.forward, glm::dvec3(0, 0, 1));
  // up is orthogonalised against forward and normalised.
  EXPECT_NEAR(c.up.x, 0, 1e-15);
  EXPECT_NEAR(c.up.y, 1, 1e-15);
  EXPECT_NEAR(c.up.z, 0, 1e-15);
  EXPECT_NEAR(c.velocity.beta(), 0.9, 1e-15);
  EXPECT_NEAR(c.velocity.rapidity(), std::atanh(0.9), 1e-15);
  EXPECT_EQ(c.velocity.direction(), glm::dvec3(0, 0, 1));

  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_NEAR(s.lights[0].direction_to_light.y, 0.6, 1e-15);
  EXPECT_NEAR(s.lights[0].direction_to_light.z, 0.8, 1e-15);
  EXPECT_EQ(test::kind_of(s.lights[0].spectrum), "planck");
  EXPECT_DOUBLE_EQ(test::temperature_of(s.lights[0].spectrum), 2800);
  EXPECT_DOUBLE_EQ(s.lights[0].illuminance_lux, 500);
  EXPECT_EQ(test::kind_of(s.lights[1].spectrum), "rayleigh_jeans");
  EXPECT_DOUBLE_EQ(s.lights[1].illuminance_lux, 1000); // default

  ASSERT_EQ(s.materials.size(), 6u);
  const MaterialDesc& white = s.materials[std::size_t(material(s, "white"))];
  EXPECT_EQ(white.type, MaterialDesc::Type::Lambert);
  EXPECT_EQ(test::kind_of(white.spectrum), "constant");
  EXPECT_DOUBLE_EQ(test::value_of(white.spectrum), 0.8);
  const MaterialDesc& lines = s.materials[std::size_t(material(s, "lines"))];
  ASSERT_EQ(test::kind_of(lines.spectrum), "lines");
  ASSERT_EQ(lines.spectrum.lines.lines.size(), 3u);
  EXPECT_DOUBLE_EQ(lines.spectrum.lines.lines[1].lambda_m, 545e-9); // nm in the file, metres in code
  EXPECT_DOUBLE_EQ(lines.spectrum.lines.lines[1].weight, 0.5);
  const MaterialDesc& hot = s.materials[std::size_t(material(s, "hot"))];
  EXPECT_EQ(hot.type, MaterialDesc::Type::Emitter);
  EXPECT_EQ(test::kind_of(hot.spectrum), "planck");
  EXPECT_DOUBLE_EQ(test::temperature_of(hot.spectrum), 10000);
  EXPECT_DOUBLE_EQ(hot.scale, 2.5);
  const MaterialDesc& rj = s.materials[std::size_t(material(s, "rj"))];
  EXPECT_EQ(test::kind_of(rj.spectrum), "rayleigh_jeans");
  EXPECT_DOUBLE_EQ(rj.scale, 1.0);
  EXPECT_DOUBLE_EQ(test::value_of(s.materials[std::size_t(material(s, "grey"))].spectrum), 0.25);
  const MaterialDesc& neon = s.materials[std::size_t(material(s, "neon"))];
  ASSERT_EQ(neon.spectrum.lines.lines.size(), 2u);
  EXPECT_DOUBLE_EQ(neon.spectrum.lines.lines[0].lambda_m, 640.2e-9);
  EXPECT_DOUBLE_EQ(neon.spectrum.lines.lines[0].weight, 3);

  ASSERT_EQ(s.objects.size(), 5u);
  const ObjectDesc& ball = s.objects[0];
  EXPECT_EQ(ball.type, ObjectDesc::Type::Sphere);
  EXPECT_EQ(ball.name, "ball");
  EXPECT_EQ(ball.material, material(s, "white"));
  EXPECT_EQ(ball.center, glm::dvec3(0, 1, 4));
  EXPECT_DOUBLE_EQ(ball.radius, 1);
  const ObjectDesc& floor = s.objects[1];
  EXPECT_EQ(floor.type, ObjectDesc::Type::Plane);
  EXPECT_EQ(floor.name, "objects[1]"); // default name
  EXPECT_EQ(floor.normal, glm::dvec3(0, 1, 0));
  ASSERT_TRUE(floor.checker.has_value());
  EXPECT_DOUBLE_EQ(floor.checker->size, 0.5);
  EXPECT_EQ(floor.checker->material, material(s, "lines"));
  EXPECT_FALSE(s.objects[2].checker.has_value());
  const ObjectDesc& box = s.objects[3];
  EXPECT_EQ(box.type, ObjectDesc::Type::Box);
  EXPECT_EQ(box.box_min, glm::dvec3(-3, 0, 6));
  EXPECT_EQ(box.box_max, glm::dvec3(-2, 2, 7));
  const ObjectDesc& mesh = s.objects[4];
  EXPECT_EQ(mesh.type, ObjectDesc::Type::Mesh);
  EXPECT_EQ(mesh.name, "tri");
  ASSERT_EQ(mesh.vertices.size(), 4u);
  EXPECT_EQ(mesh.vertices[3], glm::dvec3(0, 0, 1));
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.triangles[1], glm::ivec3(0, 2, 3));
  EXPECT_EQ(mesh.material, material(s, "neon"));

  ASSERT_TRUE(s.background.spectrum.has_value());
  EXPECT_EQ(test::kind_of(*s.background.spectrum), "planck");
  EXPECT_DOUBLE_EQ(test::temperature_of(*s.background.spectrum), 2.725);
  EXPECT_DOUBLE_EQ(s.background.scale, 3);

  EXPECT_EQ(s.render.spp, 64);
  EXPECT_EQ(s.render.seed, 12345678901234u);
  EXPECT_TRUE(s.render.effects.aberration);
  EXPECT_FALSE(s.render.effects.doppler);
  EXPECT_TRUE(s.render.effects.searchlight);
  EXPECT_EQ(s.render.spectral.method, SpectralMethod::Auto);
  EXPECT_EQ(s.render.spectral.samples, 64);

  EXPECT_EQ(s.output.exr, path.parent_path() / "renders" / "full.exr");
  EXPECT_EQ(s.output.aovs, (std::vector<Aov>{Aov::Doppler, Aov::Depth, Aov::WorldDirection, Aov::Normal,
                                             Aov::ObjectId, Aov::Stderr}));

  // The effective JSON is kept for the output metadata and parses back to the input.
  EXPECT_EQ(Json::parse(s.source_json), Json::parse(kFullScene));
}

TEST(SceneLoader, Defaults) {
  const Scene s = test::load(test::minimal_scene());
  EXPECT_TRUE(s.file.empty());
  EXPECT_TRUE(s.file_sha256.empty());
  EXPECT_DOUBLE_EQ(s.length_m, 1.0);
  EXPECT_EQ(s.camera.model, "pinhole");
  EXPECT_DOUBLE_EQ(s.camera.fov_deg, 60);
  EXPECT_EQ(s.camera.fov_axis, 'x');
  EXPECT_EQ(s.camera.position, glm::dvec3(0));
  EXPECT_DOUBLE_EQ(s.camera.time, 0);
  EXPECT_EQ(s.camera.forward, glm::dvec3(0, 0, 1));
  EXPECT_EQ(s.camera.up, glm::dvec3(0, 1, 0));
  EXPECT_TRUE(s.camera.velocity.at_rest());
  EXPECT_TRUE(s.lights.empty());
  EXPECT_FALSE(s.background.spectrum.has_value());
  EXPECT_DOUBLE_EQ(s.background.scale, 1);
  EXPECT_EQ(s.render.spp, 16);
  EXPECT_EQ(s.render.seed, 1u);
  EXPECT_TRUE(s.render.effects.aberration && s.render.effects.doppler && s.render.effects.searchlight);
  EXPECT_EQ(s.render.spectral.method, SpectralMethod::Auto);
  EXPECT_EQ(s.render.spectral.samples, 128);
  EXPECT_EQ(s.output.exr, std::filesystem::path("/scenes/out.exr")); // against base_dir
  EXPECT_TRUE(s.output.aovs.empty());
}

TEST(SceneLoader, AbsoluteOutputPathIsKept) {
  Json j = test::minimal_scene();
  j["output"] = {{"exr", "/tmp/elsewhere/x.exr"}};
  EXPECT_EQ(test::load(j).output.exr, std::filesystem::path("/tmp/elsewhere/x.exr"));
}

TEST(SceneLoader, IntegralFloatsCountAsIntegers) {
  Json j = test::minimal_scene();
  j["camera"]["resolution"] = Json::parse("[64.0, 48]");
  j["render"] = {{"spp", 1e3}};
  const Scene s = test::load(j);
  EXPECT_EQ(s.camera.width, 64);
  EXPECT_EQ(s.render.spp, 1000);
}

TEST(SceneLoader, MethodQuadratureIsAnAliasOfExact) {
  Json j = test::minimal_scene();
  j["render"] = Json::parse(R"({"spectral": {"method": "quadrature", "samples": 2}})");
  const Scene s = test::load(j);
  EXPECT_EQ(s.render.spectral.method, SpectralMethod::Exact);
  EXPECT_EQ(s.render.spectral.samples, 2);
}

// beta 0.6 <=> gamma 1.25 <=> gamma*beta 0.75 <=> rapidity atanh(0.6) = ln 2.
TEST(SceneLoader, VelocityFormsAgree) {
  const double eta = std::atanh(0.6);
  const char* forms[] = {
      R"({"beta": 0.6, "direction": [1, 0, 0]})", R"({"gamma": 1.25, "direction": [1, 0, 0]})",
      R"({"proper_velocity": 0.75, "direction": [2, 0, 0]})",
      R"({"rapidity": 0.6931471805599453, "direction": [1, 0, 0]})", R"({"proper_velocity": [0.75, 0, 0]})"};
  for (const char* f : forms) {
    Json j = test::minimal_scene();
    j["camera"]["velocity"] = Json::parse(f);
    const Scene s = test::load(j);
    EXPECT_NEAR(s.camera.velocity.rapidity(), eta, 4e-16) << f;
    EXPECT_NEAR(s.camera.velocity.beta(), 0.6, 4e-16) << f;
    EXPECT_EQ(s.camera.velocity.direction(), glm::dvec3(1, 0, 0)) << f;
  }
}

TEST(SceneLoader, BetaVeryCloseToOne) {
  Json j = test::minimal_scene();
  j["camera"]["velocity"] = Json::parse(R"({"beta": 0.9999999985, "direction": [0, 0, 1]})");
  const Scene s = test::load(j);
  EXPECT_NEAR(s.camera.velocity.one_minus_beta(), 1.5e-9, 1e-15);
  EXPECT_GT(s.camera.velocity.gamma(), 18000);
}

TEST(SceneLoader, AtRestNeedsNoDirection) {
  for (const char* f : {R"({"beta": 0})", R"({"gamma": 1})", R"({"rapidity": 0})",
                        R"({"proper_velocity": 0})", R"({"proper_velocity": [0, 0, 0]})"}) {
    Json j = test::minimal_scene();
    j["camera"]["velocity"] = Json::parse(f);
    EXPECT_TRUE(test::load(j).camera.velocity.at_rest()) << f;
  }
}

TEST(SceneLoader, BackgroundOnlyScene) {
  const Scene s = test::load(Json::parse(R"({"format": "relray-scene/1", "camera": {"resolution": [8, 8]},
      "background": {"spectrum": 0.5}})"));
  EXPECT_TRUE(s.objects.empty());
  ASSERT_TRUE(s.background.spectrum.has_value());
  EXPECT_EQ(test::kind_of(*s.background.spectrum), "constant");
  EXPECT_DOUBLE_EQ(test::value_of(*s.background.spectrum), 0.5);
}

TEST(SceneLoader, UpIsOrthogonalisedAgainstForward) {
  Json j = test::minimal_scene();
  j["camera"]["forward"] = {1, 0, 1};
  j["camera"]["up"] = {0, 1, 0.5};
  const Scene s = test::load(j);
  EXPECT_NEAR(glm::dot(s.camera.up, s.camera.forward), 0, 1e-15);
  EXPECT_NEAR(glm::length(s.camera.up), 1, 1e-15);
  EXPECT_NEAR(glm::length(s.camera.forward), 1, 1e-15);
  EXPECT_GT(s.camera.up.y, 0.9);
}

TEST(SceneLoader, MissingFileNamesTheFile) {
  const auto path = test::temp_dir() / "does-not-exist.json";
  try {
    load_scene_file(path);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path.string() + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
  }
}

TEST(SceneLoader, DirectoryIsNotAScene) {
  try {
    load_scene_file(test::temp_dir());
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
}

TEST(SceneLoader, FileErrorsNameTheFileAndPath) {
  Json j = test::minimal_scene();
  j["objects"][0]["radius"] = -1;
  const auto path = test::write_file("bad-radius.json", j.dump(2));
  try {
    load_scene_file(path);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": objects[0].radius: expected a number > 0, got -1");
  }
}

TEST(SceneLoader, SyntaxErrorInFileGivesLineAndColumn) {
  const auto path =
      test::write_file("syntax.json", "{\n  \"format\": \"relray-scene/1\",\n  \"camera\": {,\n}\n");
  try {
    load_scene_file(path);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path.string() + ": line 3, column 14: JSON syntax error", 0), 0u) << msg;
  }
}

TEST(SceneLoader, DescribeScene) {
  const Scene s = load_scene_string(kFullScene, "full.json", "/scenes");
  const std::string d = describe_scene(s);
  for (const char* part :
       {"pinhole", "320 x 200", "fov 75 deg (vertical)", "beta = 0.9", "gamma = 2.2941573387",
        "rapidity = 1.4722194895", "2800 K", "500 lux", "lambert", "emitter", "ball: sphere",
        "checker 0.5 with lines", "4 vertices, 2 triangles", "64 spp", "seed 12345678901234",
        "aberration,searchlight", "auto with 64 samples", "/scenes/renders/full.exr", "object_id"})
    EXPECT_NE(d.find(part), std::string::npos) << "missing \"" << part << "\" in:\n" << d;
}

TEST(SceneLoader, DescribeSceneAtRest) {
  const std::string d = describe_scene(test::load(test::minimal_scene()));
  EXPECT_NE(d.find("velocity: at rest"), std::string::npos) << d;
  EXPECT_NE(d.find("background: black"), std::string::npos) << d;
}

} // namespace
} // namespace relray::scene
