// Invalid scenes: each message names the file, the exact JSON path and what was wrong.
#include "scene_test_util.h"

namespace relray::scene {
namespace {

using test::error_of;
using test::error_of_text;
using test::Json;
using test::minimal_scene;

// minimal_scene() with the JSON at `pointer` (RFC 6901) replaced by `value`.
std::string error_with(const std::string& pointer, const Json& value) {
  Json j = minimal_scene();
  j[Json::json_pointer(pointer)] = value;
  return error_of(j);
}

std::string error_without(const std::string& pointer) {
  Json j = minimal_scene();
  const Json::json_pointer p(pointer);
  j[p.parent_pointer()].erase(p.back());
  return error_of(j);
}

TEST(SceneErrors, ExactMessageFormat) {
  EXPECT_EQ(error_with("/objects/0/radius", -1),
            "test.json: objects[0].radius: expected a number > 0, got -1");
}

TEST(SceneErrors, UnknownKeys) {
  EXPECT_SCENE_ERROR(error_with("/camera/fov", 60), "camera.fov", "unknown key");
  EXPECT_SCENE_ERROR(error_with("/camera/fov", 60), "camera.fov", "did you mean \"fov_deg\"?");
  EXPECT_SCENE_ERROR(error_with("/camera/fov", 60), "camera.fov", "allowed keys: model, fov_deg, fov_axis");
  EXPECT_SCENE_ERROR(error_with("/cameras", Json::object()), "cameras", "unknown key");
  EXPECT_SCENE_ERROR(error_with("/objects/0/colour", 1), "objects[0].colour",
                     "allowed keys: type, name, material, center, radius");
  EXPECT_SCENE_ERROR(error_with("/render/effects/dopler", false), "render.effects.dopler",
                     "did you mean \"doppler\"?");
  EXPECT_SCENE_ERROR(error_with("/materials/white/scale", 1), "materials.white.scale",
                     "unknown key; allowed keys: type, reflectance");
  EXPECT_SCENE_ERROR(
      error_with("/camera/velocity", Json::parse(R"({"beta": 0.5, "direction": [0,0,1], "v": 1})")),
      "camera.velocity.v", "unknown key");
  EXPECT_SCENE_ERROR(error_with("/output/display", Json::object()), "output.display", "not supported yet");
}

TEST(SceneErrors, WrongTypes) {
  EXPECT_SCENE_ERROR(
      error_with("/camera/fov_deg", "60"), "camera.fov_deg",
      "expected a number in (0, 180), got the string \"60\" (write the number without quotes)");
  EXPECT_SCENE_ERROR(error_with("/camera/resolution", 640), "camera.resolution", "expected [width, height]");
  EXPECT_SCENE_ERROR(error_with("/camera/resolution/0", 2.5), "camera.resolution[0]",
                     "expected an integer in [1, 65536], got 2.5");
  EXPECT_SCENE_ERROR(error_with("/camera/position", Json::array({1, 2})), "camera.position",
                     "expected an array of 3 numbers [x, y, z], got an array of 2 elements");
  EXPECT_SCENE_ERROR(error_with("/camera/position", Json::parse("[0, true, 0]")), "camera.position[1]",
                     "expected a number, got true");
  EXPECT_SCENE_ERROR(error_with("/render", Json::parse(R"({"spp": 2.5})")), "render.spp",
                     "expected an integer in [1, 16777216], got 2.5");
  EXPECT_SCENE_ERROR(error_with("/render", Json::parse(R"({"effects": {"doppler": 0}})")),
                     "render.effects.doppler", "expected true or false, got 0");
  EXPECT_SCENE_ERROR(error_with("/render", Json::parse(R"({"seed": -1})")), "render.seed",
                     "expected a non-negative integer");
  EXPECT_SCENE_ERROR(error_with("/render", Json::parse(R"({"seed": 1.5})")), "render.seed",
                     "expected a non-negative integer");
  EXPECT_SCENE_ERROR(error_with("/objects", Json::object()), "objects", "expected an array of objects");
  EXPECT_SCENE_ERROR(error_with("/objects/0", 3), "objects[0]", "expected an object, got 3");
  EXPECT_SCENE_ERROR(error_with("/materials", Json::array()), "materials", "expected an object mapping");
  EXPECT_SCENE_ERROR(error_with("/camera", nullptr), "camera", "expected an object, got null");
  EXPECT_SCENE_ERROR(error_of_text("[1, 2]"), "(top level)", "expected a JSON object");
}

TEST(SceneErrors, MissingFields) {
  EXPECT_SCENE_ERROR(error_without("/camera"), "camera", "missing required key");
  EXPECT_SCENE_ERROR(error_without("/camera/resolution"), "camera.resolution", "missing required key");
  EXPECT_SCENE_ERROR(error_without("/objects/0/radius"), "objects[0].radius",
                     "missing required key (expected a number > 0)");
  EXPECT_SCENE_ERROR(error_without("/objects/0/material"), "objects[0].material", "missing required key");
  EXPECT_SCENE_ERROR(error_without("/objects/0/type"), "objects[0].type", "missing required key");
  EXPECT_SCENE_ERROR(error_without("/materials/white/reflectance"), "materials.white.reflectance",
                     "missing required key");
  EXPECT_SCENE_ERROR(error_without("/format"), "format", "missing required key (expected \"relray-scene/1\"");
  EXPECT_SCENE_ERROR(error_with("/lights", Json::parse(R"([{"type": "directional", "spectrum": {"planck":
                                                           {"temperature_K": 3000}}}])")),
                     "lights[0].direction_to_light", "missing required key");
  EXPECT_SCENE_ERROR(error_with("/lights", Json::parse(R"([{"direction_to_light": [0, 1, 0]}])")),
                     "lights[0].type", "missing required key");
}

TEST(SceneErrors, Format) {
  EXPECT_SCENE_ERROR(error_with("/format", "relray-scene/2"), "format", "unsupported format version");
  EXPECT_SCENE_ERROR(error_with("/format", "mitsuba"), "format",
                     "expected \"relray-scene/1\", got \"mitsuba\"");
  EXPECT_SCENE_ERROR(error_with("/format", 1), "format", "expected a string, got 1");
}

TEST(SceneErrors, Velocity) {
  auto vel = [](const char* text) { return error_with("/camera/velocity", Json::parse(text)); };
  EXPECT_SCENE_ERROR(vel(R"({"beta": 1, "direction": [0, 0, 1]})"), "camera.velocity.beta",
                     "beta must be < 1");
  EXPECT_SCENE_ERROR(vel(R"({"beta": 1.5, "direction": [0, 0, 1]})"), "camera.velocity.beta",
                     "beta must be < 1");
  EXPECT_SCENE_ERROR(vel(R"({"beta": 1})"), "camera.velocity.beta",
                     "beta must be < 1"); // before the direction
  EXPECT_SCENE_ERROR(vel(R"({"beta": -0.5, "direction": [0, 0, 1]})"), "camera.velocity.beta",
                     "reverse the direction");
  EXPECT_SCENE_ERROR(vel(R"({"gamma": 0.5, "direction": [0, 0, 1]})"), "camera.velocity.gamma",
                     "gamma must be >= 1");
  EXPECT_SCENE_ERROR(vel(R"({"rapidity": 800, "direction": [0, 0, 1]})"), "camera.velocity.rapidity",
                     "rapidity must be <= 700");
  EXPECT_SCENE_ERROR(vel(R"({"beta": 0.5, "direction": [0, 0, 0]})"), "camera.velocity.direction",
                     "expected a non-zero direction");
  EXPECT_SCENE_ERROR(vel(R"({"beta": 0.5})"), "camera.velocity.direction", "missing required key");
  EXPECT_SCENE_ERROR(vel(R"({"beta": 0.5, "gamma": 2, "direction": [0, 0, 1]})"), "camera.velocity",
                     "expected exactly one of beta, gamma, rapidity, proper_velocity, got beta, gamma");
  EXPECT_SCENE_ERROR(vel(R"({"direction": [0, 0, 1]})"), "camera.velocity", "got none");
  EXPECT_SCENE_ERROR(vel(R"({"proper_velocity": [1, 0, 0], "direction": [1, 0, 0]})"),
                     "camera.velocity.direction", "must not be given when proper_velocity is a vector");
  EXPECT_SCENE_ERROR(vel(R"({"beta": "fast", "direction": [0, 0, 1]})"), "camera.velocity.beta",
                     "expected a number, got the string \"fast\"");
}

TEST(SceneErrors, CameraValues) {
  EXPECT_SCENE_ERROR(error_with("/camera/fov_deg", 180), "camera.fov_deg",
                     "expected a number in (0, 180), got 180");
  EXPECT_SCENE_ERROR(error_with("/camera/fov_deg", 0), "camera.fov_deg", "in (0, 180)");
  EXPECT_SCENE_ERROR(error_with("/camera/fov_axis", "z"), "camera.fov_axis", "expected one of \"x\", \"y\"");
  // A field of view means nothing to the full-sky equirect, and a fov_axis nothing to the
  // fisheye, whose field of view spans its circle (up to 360 degrees, not beyond).
  Json equirect = minimal_scene();
  equirect["camera"]["model"] = "equirect";
  EXPECT_EQ(error_of(equirect), "");
  equirect["camera"]["fov_deg"] = 90;
  EXPECT_SCENE_ERROR(error_of(equirect), "camera.fov_deg",
                     "the equirect camera always covers the full sky (360 x 180 deg); remove fov_deg");
  Json fisheye = minimal_scene();
  fisheye["camera"]["model"] = "fisheye";
  fisheye["camera"]["fov_deg"] = 360;
  EXPECT_EQ(error_of(fisheye), "");
  fisheye["camera"]["fov_deg"] = 361;
  EXPECT_SCENE_ERROR(error_of(fisheye), "camera.fov_deg", "expected a number in (0, 360], got 361");
  fisheye["camera"]["fov_deg"] = 200;
  fisheye["camera"]["fov_axis"] = "y";
  EXPECT_SCENE_ERROR(error_of(fisheye), "camera.fov_axis", "remove fov_axis");
  EXPECT_SCENE_ERROR(error_with("/camera/model", "orthographic"), "camera.model",
                     "expected one of \"pinhole\", \"equirect\", \"fisheye\", got the string \"orthographic\"");
  EXPECT_SCENE_ERROR(error_with("/camera/resolution", Json::array({0, 10})), "camera.resolution[0]",
                     "expected an integer in [1, 65536], got 0");
  EXPECT_SCENE_ERROR(error_with("/camera/resolution", Json::array({10, -3})), "camera.resolution[1]",
                     "got -3");
  EXPECT_SCENE_ERROR(error_with("/camera/forward", Json::array({0, 0, 0})), "camera.forward",
                     "expected a non-zero direction");
  EXPECT_SCENE_ERROR(error_with("/camera/up", Json::array({0, 0, 5})), "camera.up",
                     "expected up not parallel to forward");
}

TEST(SceneErrors, ObjectValues) {
  EXPECT_SCENE_ERROR(error_with("/objects/0/material", "gold"), "objects[0].material",
                     "unknown material \"gold\"; defined materials: \"white\"");
  EXPECT_SCENE_ERROR(error_with("/objects/0/type", "cone"), "objects[0].type",
                     "expected one of \"sphere\", \"plane\", \"box\", \"mesh\", \"gltf\", got the string \"cone\"");
  EXPECT_SCENE_ERROR(error_with("/objects/0", Json::parse(R"({"type": "gltf", "file": "duck.gltf"})")),
                     "objects[0].file", "duck.gltf: cannot open the glTF file");
  EXPECT_SCENE_ERROR(
      error_with("/objects/0",
                 Json::parse(R"({"type": "box", "min": [0, 0, 0], "max": [1, 0, 1], "material": "white"})")),
      "objects[0].max[1]", "expected max > min on every axis");
  EXPECT_SCENE_ERROR(
      error_with("/objects/0", Json::parse(R"({"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 0],
                                                "material": "white"})")),
      "objects[0].normal", "non-zero direction");
  EXPECT_SCENE_ERROR(
      error_with("/objects/0", Json::parse(R"({"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0],
                                                "material": "white", "checker": {"size": 0, "material": "white"}})")),
      "objects[0].checker.size", "expected a number > 0, got 0");
  EXPECT_SCENE_ERROR(
      error_with("/objects/0", Json::parse(R"({"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0],
                                                "material": "white", "checker": {"material": "black"}})")),
      "objects[0].checker.material", "unknown material \"black\"");
  EXPECT_SCENE_ERROR(error_with("/objects/0/name", ""), "objects[0].name", "non-empty");
}

TEST(SceneErrors, Mesh) {
  auto mesh = [](const char* tris) {
    Json m = Json::parse(R"({"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]],
                             "material": "white"})");
    m["triangles"] = Json::parse(tris);
    return error_with("/objects/0", m);
  };
  EXPECT_SCENE_ERROR(mesh("[[0, 1, 2], [0, 1, 4]]"), "objects[0].triangles[1][2]",
                     "expected an integer in [0, 3], got 4");
  EXPECT_SCENE_ERROR(mesh("[[0, -1, 2]]"), "objects[0].triangles[0][1]", "got -1");
  EXPECT_SCENE_ERROR(mesh("[[0, 1.5, 2]]"), "objects[0].triangles[0][1]", "got 1.5");
  EXPECT_SCENE_ERROR(mesh("[[0, 1, 1]]"), "objects[0].triangles[0]", "degenerate triangle [0, 1, 1]");
  EXPECT_SCENE_ERROR(mesh("[[0, 1, 3]]"), "objects[0].triangles[0]", "collinear");
  EXPECT_SCENE_ERROR(mesh("[[0, 1]]"), "objects[0].triangles[0]", "expected a triangle [i, j, k]");
  EXPECT_SCENE_ERROR(mesh("[]"), "objects[0].triangles", "non-empty");
}

TEST(SceneErrors, Spectra) {
  EXPECT_SCENE_ERROR(error_with("/materials/white/reflectance", 1.2), "materials.white.reflectance",
                     "expected a number in [0, 1], got 1.2");
  // An rgb reflectance outside [0, 1] names the component.
  EXPECT_SCENE_ERROR(error_with("/materials/white/reflectance", Json::parse(R"({"rgb": [1, 1.5, 0]})")),
                     "materials.white.reflectance.rgb[1]", "expected a number in [0, 1], got 1.5");
  EXPECT_SCENE_ERROR(error_with("/materials/white/reflectance", Json::parse(R"({"rgb": [1, 0]})")),
                     "materials.white.reflectance.rgb", "expected an array [r, g, b]");
  EXPECT_SCENE_ERROR(error_with("/lights", Json::parse(R"([{"type": "directional", "direction_to_light": [0, 1, 0],
                                                           "spectrum": {"rgb": [0, 0, 0]}}])")),
                     "lights[0].spectrum.rgb", "a component > 0");
  // A table file that does not exist is named by its path (relative to the scene's folder).
  EXPECT_SCENE_ERROR(
      error_with("/materials/white/reflectance", Json::parse(R"({"table": {"file": "a.csv", "extrapolation": "zero"}})")),
      "materials.white.reflectance.table.file", "a.csv: cannot read the spectrum table");
  EXPECT_SCENE_ERROR(
      error_with("/materials/white/reflectance", Json::parse(R"({"lines_nm": [[500, -0.5]]})")),
      "materials.white.reflectance.lines_nm[0][1]", "expected a number in [0, 1e+30], got -0.5");
  EXPECT_SCENE_ERROR(
      error_with("/materials/white/reflectance", Json::parse(R"({"lines_nm": [[-500, 0.5]]})")),
      "materials.white.reflectance.lines_nm[0][0]", "expected a number > 0, got -500");
  EXPECT_SCENE_ERROR(error_with("/materials/white/reflectance", Json::parse(R"({"lines_nm": [500, 0.5]})")),
                     "materials.white.reflectance.lines_nm[0]",
                     "expected a pair [wavelength_nm, weight], got 500");
  EXPECT_SCENE_ERROR(
      error_with("/materials/white/reflectance", Json::parse(R"({"planck": {"temperature_K": 5}})")),
      "materials.white.reflectance.planck", "cannot be a \"planck\" spectrum");
  EXPECT_SCENE_ERROR(error_with("/materials/hot", Json::parse(R"({"type": "emitter", "spectrum": -1})")),
                     "materials.hot.spectrum", "expected a number in [0, 1e+30], got -1");
  EXPECT_SCENE_ERROR(
      error_with("/materials/hot",
                 Json::parse(R"({"type": "emitter", "spectrum": {"planck": {"temperature_K": 0}}})")),
      "materials.hot.spectrum.planck.temperature_K", "expected a number > 0, got 0");
  EXPECT_SCENE_ERROR(error_with("/materials/hot",
                                Json::parse(R"({"type": "emitter", "spectrum": {"planck": {"T": 5000}}})")),
                     "materials.hot.spectrum.planck.T", "unknown key; allowed keys: temperature_K");
  EXPECT_SCENE_ERROR(
      error_with("/materials/hot", Json::parse(R"({"type": "emitter", "spectrum": {"lines_nm": [[500,
                                                                    -1]]}})")),
      "materials.hot.spectrum.lines_nm[0][1]", "expected a number in [0, 1e+30], got -1");
  EXPECT_SCENE_ERROR(error_with("/materials/hot", Json::parse(R"({"type": "emitter", "spectrum": {"planck": {
                                                                    "temperature_K": 1}, "lines_nm": []}})")),
                     "materials.hot.spectrum", "got an object with keys lines_nm planck");
  EXPECT_SCENE_ERROR(
      error_with("/materials/hot", Json::parse(R"({"type": "emitter", "spectrum": 1, "scale": -2})")),
      "materials.hot.scale", "expected a number in [0, 1e+30], got -2");
  EXPECT_SCENE_ERROR(error_with("/materials/hot", Json::parse(R"({"type": "glass"})")), "materials.hot.type",
                     "expected one of \"lambert\", \"emitter\"");
  EXPECT_SCENE_ERROR(
      error_with("/lights", Json::parse(R"([{"type": "directional", "direction_to_light": [0, 1, 0],
                                                           "spectrum": 1}])")),
      "lights[0].spectrum", "expected {\"planck\"");
  EXPECT_SCENE_ERROR(
      error_with("/lights", Json::parse(R"([{"type": "directional", "direction_to_light": [0, 1, 0],
                                                           "spectrum": {"lines_nm": [[500, 1]]}}])")),
      "lights[0].spectrum.lines_nm", "smooth spectrum");
  EXPECT_SCENE_ERROR(
      error_with("/lights", Json::parse(R"([{"type": "directional", "direction_to_light": [0, 1, 0],
                                                           "spectrum": {"planck": {"temperature_K": 3000}},
                                                           "illuminance_lux": 0}])")),
      "lights[0].illuminance_lux", "expected a number in (0, 1e+30), got 0");
  EXPECT_SCENE_ERROR(
      error_with("/lights", Json::parse(R"([{"type": "spot", "direction_to_light": [0, 1, 0]}])")),
      "lights[0].type", "expected one of \"directional\"");
  EXPECT_SCENE_ERROR(error_with("/background", Json::parse(R"({"spectrum": {"rgb": [0, -1, 1]}})")),
                     "background.spectrum.rgb[1]", "got -1");
  EXPECT_SCENE_ERROR(error_with("/background", Json::parse(R"({"scale": -1})")), "background.scale",
                     "got -1");
}

TEST(SceneErrors, RenderAndOutput) {
  EXPECT_SCENE_ERROR(error_with("/render", Json::parse(R"({"spp": 0})")), "render.spp",
                     "expected an integer in [1, 16777216], got 0");
  EXPECT_SCENE_ERROR(error_with("/render", Json::parse(R"({"spectral": {"samples": 1}})")),
                     "render.spectral.samples", "expected an integer in [2, 4096], got 1");
  EXPECT_SCENE_ERROR(error_with("/render", Json::parse(R"({"spectral": {"method": "fast"}})")),
                     "render.spectral.method", "expected one of \"auto\", \"exact\", \"quadrature\"");
  EXPECT_SCENE_ERROR(error_with("/output", Json::parse(R"({"aovs": ["depth", "normal", "depth"]})")),
                     "output.aovs[2]", "duplicate AOV \"depth\"");
  EXPECT_SCENE_ERROR(error_with("/output", Json::parse(R"({"aovs": ["albedo"]})")), "output.aovs[0]",
                     "expected one of \"doppler\", \"log_doppler\", \"depth\"");
  // Cryptomatte: the depth is 1 to 32 ranks, and only with a Cryptomatte AOV to rank.
  EXPECT_SCENE_ERROR(
      error_with("/output", Json::parse(R"({"aovs": ["cryptomatte_object"], "cryptomatte_depth": 0})")),
      "output.cryptomatte_depth", "expected an integer in [1, 32], got 0");
  EXPECT_SCENE_ERROR(error_with("/output", Json::parse(R"({"aovs": ["object_id"], "cryptomatte_depth": 4})")),
                     "output.cryptomatte_depth",
                     "needs a Cryptomatte AOV in output.aovs (cryptomatte_object or cryptomatte_material)");
  EXPECT_SCENE_ERROR(error_with("/output", Json::parse(R"({"exr": ""})")), "output.exr", "non-empty");
  EXPECT_SCENE_ERROR(error_with("/output", Json::parse(R"({"exr": 3})")), "output.exr",
                     "expected a string, got 3");
  EXPECT_SCENE_ERROR(error_with("/units", Json::parse(R"({"length_m": 0})")), "units.length_m",
                     "expected a number > 0, got 0");
}

TEST(SceneErrors, SyntaxErrorsGiveLineAndColumn) {
  const std::string msg = error_of_text("{\n  \"format\": \"relray-scene/1\"\n  \"camera\": {}\n}");
  EXPECT_EQ(msg.rfind("test.json: line 3, column 3: JSON syntax error: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("expected '}'"), std::string::npos) << msg;

  EXPECT_EQ(error_of_text("").rfind("test.json: line 1, column 1: JSON syntax error", 0), 0u);
  const std::string trailing = error_of_text("{\"format\": \"relray-scene/1\"} x");
  EXPECT_NE(trailing.find("JSON syntax error"), std::string::npos) << trailing;
}

TEST(SceneErrors, NumberOverflowIsRejectedWithPosition) {
  const std::string msg =
      error_of_text("{\n  \"format\": \"relray-scene/1\",\n  \"units\": {\"length_m\": 1e999}\n}");
  EXPECT_EQ(msg.rfind("test.json: line 3, column 25: JSON syntax error: number overflow", 0), 0u) << msg;
}

TEST(SceneErrors, DuplicateKeys) {
  const std::string msg = error_of_text(R"({"format": "relray-scene/1", "camera": {"resolution": [8, 8],
                                            "fov_deg": 30, "fov_deg": 40}})");
  EXPECT_SCENE_ERROR(msg, "camera.fov_deg", "duplicate key");
}

TEST(SceneErrors, OddKeysAreQuotedInPaths) {
  Json j = minimal_scene();
  j["materials"]["my white"] = Json::parse(R"({"type": "lambert", "reflectance": 2})");
  EXPECT_SCENE_ERROR(error_of(j), "materials[\"my white\"].reflectance", "got 2");
}

} // namespace
} // namespace relray::scene

namespace relray::scene {
namespace {

// Limits that keep every accepted scene renderable (include/relray/scene/limits.h):
// single-precision tracing and memory.
TEST(SceneLimits, SinglePrecisionAndMemoryBounds) {
  using test::error_of;
  using test::minimal_scene;
  auto with = [](const std::string& pointer, const Json& value) {
    Json j = minimal_scene();
    j[Json::json_pointer(pointer)] = value;
    return error_of(j);
  };
  EXPECT_SCENE_ERROR(with("/camera/position", Json::parse("[0, 1e20, 0]")), "camera.position[1]",
                     "magnitude <= 1e+12");
  EXPECT_SCENE_ERROR(with("/objects/0/center", Json::parse("[1e300, 0, 0]")), "objects[0].center[0]",
                     "magnitude <= 1e+12");
  EXPECT_SCENE_ERROR(with("/objects/0/radius", 1e-300), "objects[0].radius", "expected a size >=");
  EXPECT_SCENE_ERROR(with("/objects/0/radius", 1e39), "objects[0].radius", "expected a radius <= 1e+12");
  EXPECT_SCENE_ERROR(with("/camera/resolution", Json::parse("[65536, 65536]")), "camera.resolution",
                     "at most 67108864 pixels");
  EXPECT_SCENE_ERROR(with("/render", Json::parse(R"({"spectral": {"samples": 100000000}})")),
                     "render.spectral.samples", "expected an integer in [2, 4096]");
  EXPECT_SCENE_ERROR(
      with("/materials/white",
           Json::parse(R"({"type": "emitter", "spectrum": {"planck": {"temperature_K": 1e308}}})")),
      "materials.white.spectrum.planck.temperature_K", "temperature <= 1e+12");
  // A sphere that is small but well resolved at its position is fine.
  EXPECT_EQ(with("/objects/0/radius", 1e-5), "");
  // Planes multiply the cost of every ray: 64 are accepted, a 65th is refused.
  Json planes = minimal_scene();
  const Json plane =
      Json::parse(R"({"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"})");
  for (int i = 0; i < 64; ++i)
    planes["objects"].push_back(plane);
  EXPECT_EQ(error_of(planes), "");
  planes["objects"].push_back(plane);
  EXPECT_SCENE_ERROR(error_of(planes), "objects[65].type", "too many planes: at most 64 per scene");
}

TEST(SceneLimits, DeepOverrideValuesAreRejected) {
  const std::string deep = std::string(60000, '[') + std::string(60000, ']');
  const std::string msg = test::error_of(test::minimal_scene(), {"objects[0].name=" + deep});
  EXPECT_NE(msg.find("nested deeper than 64 levels"), std::string::npos) << msg.substr(0, 200);
}

TEST(SceneLimits, FeatureLimitIsScaleFree) {
  Json j = test::minimal_scene();
  j["objects"][0]["center"] = Json::parse("[0, 0, 1.5e-5]");
  j["objects"][0]["radius"] = 1e-6; // 1/15 of its distance: well resolved in float
  EXPECT_EQ(test::error_of(j), "");
  j["objects"][0]["radius"] = 1e-12; // 1e-7 of its distance: not
  EXPECT_NE(test::error_of(j).find("expected a size >="), std::string::npos);
}

TEST(SceneLimits, DeepNestingIsRejectedQuickly) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string text = R"({"format": "relray-scene/1", "zz": )" + deep + "}";
  const std::string msg = test::error_of_text(text);
  EXPECT_NE(msg.find("nested deeper than 64 levels"), std::string::npos) << msg.substr(0, 200);
}

} // namespace
} // namespace relray::scene
