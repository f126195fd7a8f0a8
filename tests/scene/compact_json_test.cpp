// The scene JSON the EXR header records (Scene::source_json): compact, with numeric
// arrays of more than 64 numbers summarised by length, count and the SHA-256 of their
// compact text, computed here from the arrays the test built.
#include "relray/util/sha256.h"
#include "scene_test_util.h"

namespace relray::scene::test {
namespace {

// A mesh fan of `n` triangles over n + 2 vertices.
Json fan(int n) {
  Json v = Json::array(), t = Json::array();
  for (int i = 0; i < n + 2; ++i)
    v.push_back({std::cos(0.1 * i), std::sin(0.1 * i), 5.0});
  for (int i = 0; i < n; ++i)
    t.push_back({0, i + 1, i + 2});
  return {{"type", "mesh"}, {"material", "white"}, {"vertices", v}, {"triangles", t}};
}

TEST(CompactSceneJson, LongNumericArraysAreSummarisedShortOnesKept) {
  Json s = minimal_scene();
  s["objects"].push_back(fan(19)); // 21 vertices = 63 numbers, 19 triangles = 57: both kept
  s["objects"].push_back(fan(20)); // 22 vertices = 66 numbers, 20 triangles = 60
  const Json j = Json::parse(load_scene_string(s.dump(), "s.json", temp_dir()).source_json);
  EXPECT_EQ(j["objects"][1], fan(19));
  const Json& v = j["objects"][2]["vertices"];
  EXPECT_EQ(v["elided"], "numeric array");
  EXPECT_EQ(v["length"], 22);
  EXPECT_EQ(v["numbers"], 66);
  EXPECT_EQ(v["sha256"], util::sha256_hex(fan(20)["vertices"].dump()));
  EXPECT_EQ(j["objects"][2]["triangles"], fan(20)["triangles"]); // 60 numbers: kept
  EXPECT_EQ(j["objects"][0]["center"], Json({0, 0, 5}));
}

TEST(CompactSceneJson, MixedArraysAreNotNumericAndKeepTheirNumbers) {
  Json s = minimal_scene();
  // 70 objects: an array of 70 objects, each with a short numeric centre.
  for (int i = 0; i < 69; ++i)
    s["objects"].push_back(
        {{"type", "sphere"}, {"center", {i, 0, 9}}, {"radius", 0.1}, {"material", "white"}});
  const std::string text = load_scene_string(s.dump(), "s.json", temp_dir()).source_json;
  EXPECT_EQ(Json::parse(text), s);
  EXPECT_EQ(text, s.dump()); // compact: nlohmann's own compact form, keys sorted
}

} // namespace
} // namespace relray::scene::test
