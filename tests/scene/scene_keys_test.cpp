// Unknown keys (json_reader.h): every object kind reads its own keys, and finish() reports
// the first one nobody read, listing the keys that kind read as the allowed ones. The lists
// below are written out by hand from docs/scene-format.md, so a parser that forgets to read
// a documented key, or to call finish(), fails here.
#include "scene_test_util.h"

namespace relray::scene {
namespace {

using test::error_of;
using test::Json;
using test::minimal_scene;

// A scene with one object of every kind, a light, both material types and every section.
Json full_scene() {
  return Json::parse(R"({
    "format": "relray-scene/1",
    "units": { "length_m": 1 },
    "camera": { "resolution": [8, 8], "velocity": { "beta": 0.5, "direction": [0, 0, 1] } },
    "lights": [ { "type": "directional", "direction_to_light": [0, 1, 0],
                  "spectrum": { "planck": { "temperature_K": 3000 } } } ],
    "materials": { "white": { "type": "lambert", "reflectance": 0.8 },
                   "hot": { "type": "emitter", "spectrum": { "rayleigh_jeans": { "temperature_K": 5000 } } } },
    "objects": [
      { "type": "sphere", "center": [0, 0, 5], "radius": 1, "material": "white" },
      { "type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "white",
        "checker": { "material": "hot" } },
      { "type": "box", "min": [1, 1, 5], "max": [2, 2, 6], "material": "hot" },
      { "type": "mesh", "vertices": [[0, 0, 9], [1, 0, 9], [0, 1, 9]], "triangles": [[0, 1, 2]],
        "material": "white" } ],
    "background": { "spectrum": 0.5 },
    "render": { "effects": { "doppler": true }, "spectral": { "samples": 16 } },
    "output": { "exr": "x.exr" }
  })");
}

// The message for `full_scene()` with an extra key "zzz" in the object at `pointer`.
std::string with_unknown_key(const std::string& pointer) {
  Json j = full_scene();
  j[Json::json_pointer(pointer + "/zzz")] = 1;
  return error_of(j);
}

TEST(SceneKeys, TheFullSceneLoads) { EXPECT_EQ(error_of(full_scene()), ""); }

TEST(SceneKeys, EveryObjectKindListsExactlyItsOwnKeys) {
  struct Case {
    const char* pointer;
    const char* path;
    const char* keys;
  };
  const Case cases[] = {
      {"", "zzz", "format, units, camera, lights, materials, objects, background, render, output"},
      {"/units", "units.zzz", "length_m"},
      {"/camera", "camera.zzz",
       "model, fov_deg, fov_axis, resolution, position, time, forward, up, velocity"},
      {"/camera/velocity", "camera.velocity.zzz", "beta, gamma, rapidity, proper_velocity, direction"},
      {"/lights/0", "lights[0].zzz", "type, direction_to_light, spectrum, illuminance_lux"},
      {"/lights/0/spectrum/planck", "lights[0].spectrum.planck.zzz", "temperature_K"},
      {"/materials/white", "materials.white.zzz", "type, reflectance"},
      {"/materials/hot", "materials.hot.zzz", "type, spectrum, scale"},
      {"/materials/hot/spectrum/rayleigh_jeans", "materials.hot.spectrum.rayleigh_jeans.zzz",
       "temperature_K"},
      {"/objects/0", "objects[0].zzz", "type, name, material, center, radius"},
      {"/objects/1", "objects[1].zzz", "type, name, material, point, normal, checker"},
      {"/objects/1/checker", "objects[1].checker.zzz", "size, material"},
      {"/objects/2", "objects[2].zzz", "type, name, material, min, max"},
      {"/objects/3", "objects[3].zzz", "type, name, material, vertices, triangles"},
      {"/background", "background.zzz", "spectrum, scale"},
      {"/render", "render.zzz", "spp, replicas, seed, effects, spectral, observer"},
      {"/render/effects", "render.effects.zzz", "aberration, doppler, searchlight"},
      {"/render/spectral", "render.spectral.zzz", "method, samples"},
      {"/output", "output.zzz",
       "exr, colorspace, aovs, compression, lossy, half_aovs, cryptomatte_depth, spectral_exr, "
       "spectral_wavelengths"},
  };
  for (const Case& c : cases) {
    const std::string msg = with_unknown_key(c.pointer);
    EXPECT_EQ(msg, std::string("test.json: ") + c.path + ": unknown key; allowed keys: " + c.keys)
        << "object at \"" << c.pointer << "\"";
  }
}

// The keys of one model are unknown on another, and suggestions come only from the keys
// of the object's own model.
TEST(SceneKeys, KeysBelongToTheirModel) {
  Json j = minimal_scene();
  j["objects"][0]["normal"] = Json::array({0, 1, 0}); // a plane's key on a sphere
  EXPECT_EQ(error_of(j), "test.json: objects[0].normal: unknown key; allowed keys: type, name, material, "
                         "center, radius");

  j = minimal_scene();
  j["objects"][0] = Json::parse(R"({"type": "box", "min": [0, 0, 5], "max": [1, 1, 6], "radius": 1,
                                    "material": "white"})");
  EXPECT_SCENE_ERROR(error_of(j), "objects[0].radius",
                     "unknown key; allowed keys: type, name, material, min, max");

  j = minimal_scene();
  j["materials"]["white"] = Json::parse(R"({"type": "emitter", "spectrum": 1, "reflectance": 0.5})");
  EXPECT_SCENE_ERROR(error_of(j), "materials.white.reflectance",
                     "unknown key; allowed keys: type, spectrum, scale");

  // "centre" is one edit from a sphere's "center"; "norml" is close to no sphere key.
  j = minimal_scene();
  j["objects"][0]["centre"] = j["objects"][0]["center"];
  j["objects"][0].erase("center");
  EXPECT_SCENE_ERROR(error_of(j), "objects[0].centre", "unknown key (did you mean \"center\"?)");
  j = minimal_scene();
  j["objects"][0]["norml"] = Json::array({0, 1, 0});
  EXPECT_EQ(error_of(j), "test.json: objects[0].norml: unknown key; allowed keys: type, name, material, "
                         "center, radius");
}

// A misspelt required key is reported as the unknown key it is (with the suggestion), not
// as the missing key; with nothing unread the missing key is the error.
TEST(SceneKeys, MisspeltRequiredKeysAreUnknownKeys) {
  Json j = minimal_scene();
  j["objects"][0].erase("radius");
  j["objects"][0]["raduis"] = 1;
  EXPECT_SCENE_ERROR(error_of(j), "objects[0].raduis", "unknown key (did you mean \"radius\"?)");
  j["objects"][0].erase("raduis");
  EXPECT_EQ(error_of(j), "test.json: objects[0].radius: missing required key (expected a number > 0)");

  j = minimal_scene();
  j["camera"] = Json::parse(R"({"resolutoin": [8, 8]})");
  EXPECT_SCENE_ERROR(error_of(j), "camera.resolutoin", "unknown key (did you mean \"resolution\"?)");
  j = minimal_scene();
  j.erase("camera");
  j["camrea"] = Json::parse(R"({"resolution": [8, 8]})");
  EXPECT_SCENE_ERROR(error_of(j), "camrea", "unknown key (did you mean \"camera\"?)");
}

// Keys the format reserves for later versions have their own message, with the keys that
// are allowed now.
TEST(SceneKeys, PlannedKeysSaySo) {
  Json j = minimal_scene();
  j["output"] = Json::parse(R"({"exr": "a.exr", "display": {"png": "a.png"}})");
  EXPECT_EQ(error_of(j), "test.json: output.display: display images are not supported yet; allowed keys: "
                         "exr, colorspace, aovs, compression, lossy, half_aovs, cryptomatte_depth, "
                         "spectral_exr, spectral_wavelengths");
}

// The loader builds the spectrum objects at unit scale: emitters, lights and the
// background apply their own scale (render/shading.cpp), and a light's prepared forms
// are the unit shape scaled once.
TEST(SceneKeys, SpectraAreBuiltAtUnitScale) {
  const Scene s = test::load(full_scene());
  const auto* light = dynamic_cast<const spectral::PlanckSpectrum*>(s.lights[0].spectrum.smooth.get());
  ASSERT_NE(light, nullptr);
  EXPECT_EQ(light->scale(), 1.0);
  EXPECT_EQ(light->temperature(), 3000.0);
  const MaterialDesc& hot = s.materials[0].name == "hot" ? s.materials[0] : s.materials[1];
  const auto* rj = dynamic_cast<const spectral::RayleighJeansSpectrum*>(hot.spectrum.smooth.get());
  ASSERT_NE(rj, nullptr);
  EXPECT_EQ(rj->scale(), 1.0);
  ASSERT_TRUE(s.background.spectrum.has_value());
  EXPECT_EQ(s.background.spectrum->smooth->constant_value(), 0.5);
  // describe_scene shows each spectrum's own description.
  const std::string d = describe_scene(s);
  for (const char* part : {"planck T=3000 K", "rayleigh-jeans T=5000 K", "reflectance constant 0.8",
                           "background: constant 0.5 x 1"})
    EXPECT_NE(d.find(part), std::string::npos) << "missing \"" << part << "\" in:\n" << d;
}

// A scene built in C++ may hold a spectrum kind the loader does not know.
class TestSpectrum final : public spectral::SmoothSpectrum {
public:
  double value(double) const override { return 0.25; }
  std::string describe() const override { return "test kind"; }
};

TEST(SceneKeys, ADescriptionMayHoldAnySpectrumKind) {
  Scene s = test::load(minimal_scene());
  s.materials[0].spectrum.smooth = std::make_shared<TestSpectrum>();
  EXPECT_FALSE(s.materials[0].spectrum.is_lines());
  EXPECT_NE(describe_scene(s).find("white: lambert, reflectance test kind"), std::string::npos)
      << describe_scene(s);
}

} // namespace
} // namespace relray::scene
