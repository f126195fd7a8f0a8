// Refusals of the gltf object's instancing, lights, cameras and scene choice, through the
// real CLI: exit code 1, one line on stderr naming the scene file, the object's key, the
// glTF file and the glTF JSON path, and no output file.
#include "e2e_util.h"
#include "support/gltf_writer.h"

#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

using nlohmann::json;
using relray::test::GltfWriter;
using relray::test::quad_primitive;

struct Case {
  std::string name;
  std::function<void(GltfWriter&)> edit; // on a file with one quad node
  std::string object_keys;               // added to the gltf object
  std::string camera_keys;               // added to the camera section
  std::vector<std::string> expect;       // substrings of the one line
};

TEST(GltfRefusals, EachIsOneLineNamingTheFileAndPathWithExitOneAndNoOutput) {
  const std::vector<Case> cases = {
      {"scene_out_of_range",
       [](GltfWriter& w) { w.j["scene"] = 5; },
       "",
       "",
       {"model.gltf: scene: scene index 5 out of range (the file has 1 scenes)"}},
      {"instancing_counts",
       [](GltfWriter& w) {
         const int t = w.accessor(std::vector<float>{0, 0, 0, 1, 0, 0}, "VEC3", 5126);
         const int s = w.accessor(std::vector<float>{1, 1, 1}, "VEC3", 5126);
         w.j["nodes"][0]["extensions"] = {
             {"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", t}, {"SCALE", s}}}}}};
       },
       "",
       "",
       {"nodes[0].extensions.EXT_mesh_gpu_instancing.attributes.SCALE: expected 2 elements"}},
      {"instancing_rotation",
       [](GltfWriter& w) {
         const int r = w.accessor(std::vector<float>{0, 0, 0, 2}, "VEC4", 5126);
         w.j["nodes"][0]["extensions"] = {{"EXT_mesh_gpu_instancing", {{"attributes", {{"ROTATION", r}}}}}};
       },
       "",
       "",
       {"attributes.ROTATION: element 0 is not a unit quaternion (length 2)"}},
      {"camera_missing",
       [](GltfWriter&) {},
       R"(, "camera": "view")",
       "",
       {"objects[0].camera: expected a node with a camera", "(the scene has no camera)"}},
      {"camera_orthographic",
       [](GltfWriter& w) {
         w.j["cameras"] =
             json::array({{{"type", "orthographic"},
                           {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}}});
         w.add_node({{"name", "view"}, {"camera", 0}});
       },
       R"(, "camera": "view")",
       "",
       {"cameras[0]: only perspective cameras can be the scene camera"}},
      {"camera_and_position",
       [](GltfWriter& w) {
         w.j["cameras"] =
             json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 1}, {"znear", 0.1}}}}});
         w.add_node({{"name", "view"}, {"camera", 0}});
       },
       R"(, "camera": "view")",
       R"(, "position": [0, 0, -1])",
       {"camera.position: not allowed with a glTF camera (objects[0].camera"}},
      {"light_intensity",
       [](GltfWriter& w) {
         w.j["extensions"] = {{"KHR_lights_punctual",
                               {{"lights", json::array({{{"type", "directional"}, {"intensity", -1}}})}}}};
         w.add_node({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
       },
       R"(, "lights": true)",
       "",
       {"extensions.KHR_lights_punctual.lights[0].intensity: expected a number"}},
      {"light_index",
       [](GltfWriter& w) {
         w.j["extensions"] = {{"KHR_lights_punctual",
                               {{"lights", json::array({{{"type", "directional"}, {"intensity", 1}}})}}}};
         w.add_node({{"extensions", {{"KHR_lights_punctual", {{"light", 3}}}}}});
       },
       R"(, "lights": true)",
       "",
       {"light index 3 out of range (the file has 1 lights)"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto dir = test_dir("gltf_refusal_" + c.name);
    GltfWriter w;
    w.mesh_node(json::array({quad_primitive(w, 1, 1)}));
    c.edit(w);
    write_text(dir / "model.gltf", w.text());
    write_text(dir / "scene.json", R"({ "format": "relray-scene/1",
      "camera": { "resolution": [8, 8])" +
                                       c.camera_keys + R"( },
      "objects": [ { "type": "gltf", "file": "model.gltf")" +
                                       c.object_keys + R"( } ],
      "output": { "exr": "out.exr" } })");
    const RunResult r = run_relray("render " + (dir / "scene.json").string() + " -q");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    const std::string line = r.output.substr(0, r.output.find_last_not_of('\n') + 1);
    EXPECT_EQ(line.find('\n'), std::string::npos) << "one line: " << r.output;
    EXPECT_NE(line.find((dir / "scene.json").string()), std::string::npos) << line;
    for (const std::string& e : c.expect)
      EXPECT_NE(line.find(e), std::string::npos) << "expected \"" << e << "\" in: " << line;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.exr"));
  }
}

} // namespace
} // namespace relray::e2e
