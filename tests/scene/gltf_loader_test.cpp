// The gltf object on the real Khronos sample models (scenes/assets) and on malformed
// files built here: counts, bounds through the node hierarchy computed independently
// from the file's JSON, .gltf against .glb, and one-line errors naming the file.
#include "scene_test_util.h"
#include "support/gltf_builder.h"

#include "relray/scene/scene_error.h"

#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <limits>

namespace relray::scene::test {
namespace {

const std::filesystem::path kAssets = std::filesystem::path(RELRAY_SOURCE_DIR) / "scenes" / "assets";

// A scene with one gltf object; `extra` adds keys to the object.
Scene load_gltf_scene(const std::filesystem::path& file, const Json& extra = Json::object()) {
  Json s = minimal_scene();
  Json o = {{"type", "gltf"}, {"file", file.string()}};
  o.update(extra);
  s["objects"] = Json::array({o});
  return load_scene_string(s.dump(), "gltf_test.json", "/");
}

std::string load_error(const std::filesystem::path& file) {
  try {
    load_gltf_scene(file);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

// Every placed vertex of the scene's gltf instances, in world coordinates.
std::vector<glm::dvec3> placed_vertices(const Scene& sc) {
  std::vector<glm::dvec3> out;
  for (const ObjectDesc& o : sc.objects)
    for (const InstanceDesc& in : o.instances)
      for (const MeshPrimitive& p : sc.meshes[std::size_t(in.mesh)]->primitives)
        for (std::uint32_t i : p.indices) {
          const glm::dvec4 w = in.transform * glm::dvec4(p.positions[3 * i], p.positions[3 * i + 1],
                                                         p.positions[3 * i + 2], 1.0);
          out.emplace_back(w);
        }
  return out;
}

std::size_t placed_triangles(const Scene& sc) {
  std::size_t n = 0;
  for (const ObjectDesc& o : sc.objects)
    for (const InstanceDesc& in : o.instances)
      n += sc.meshes[std::size_t(in.mesh)]->triangle_count();
  return n;
}

TEST(GltfLoader, BoxHas12TrianglesAndTheAccessorBoundsAfterTheNodeTransforms) {
  const std::filesystem::path file = kAssets / "Box" / "Box.gltf";
  const Scene sc = load_gltf_scene(file, {{"translate", {1, 2, 3}}, {"scale", {2, 1, 0.5}}});
  ASSERT_EQ(sc.objects.size(), 1u);
  EXPECT_EQ(sc.objects[0].instances.size(), 1u);
  EXPECT_EQ(placed_triangles(sc), 12u);
  EXPECT_FALSE(sc.meshes[0]->primitives[0].normals.empty());

  // Independently: the file's node chain (root matrix, then the mesh node's) applied to the
  // 8 corners of the POSITION accessor's min/max, then the object's scale and translation.
  std::ifstream in(file);
  const Json j = Json::parse(in);
  auto mat = [&](int n) {
    std::vector<double> m = j["nodes"][n]["matrix"].get<std::vector<double>>();
    return glm::make_mat4(m.data());
  };
  ASSERT_EQ(j["nodes"][0]["children"][0], 1);
  const glm::dmat4 chain = mat(0) * mat(1);
  const Json& acc = j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>()];
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (int c = 0; c < 8; ++c) {
    glm::dvec4 p(1.0);
    for (int k = 0; k < 3; ++k)
      p[k] = (c >> k & 1 ? acc["max"] : acc["min"])[std::size_t(k)].get<double>();
    glm::dvec3 w(chain * p);
    w = w * glm::dvec3(2, 1, 0.5) + glm::dvec3(1, 2, 3);
    lo = glm::min(lo, w);
    hi = glm::max(hi, w);
  }
  glm::dvec3 vlo(INFINITY), vhi(-INFINITY);
  for (const glm::dvec3& v : placed_vertices(sc)) {
    vlo = glm::min(vlo, v);
    vhi = glm::max(vhi, v);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(vlo[k], lo[k], 1e-6) << k;
    EXPECT_NEAR(vhi[k], hi[k], 1e-6) << k;
  }
}

void expect_same_geometry(const Scene& a, const Scene& b) {
  const std::vector<glm::dvec3> va = placed_vertices(a), vb = placed_vertices(b);
  ASSERT_EQ(va.size(), vb.size());
  for (std::size_t i = 0; i < va.size(); ++i)
    ASSERT_EQ(va[i], vb[i]) << i;
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (std::size_t m = 0; m < a.meshes.size(); ++m)
    for (std::size_t p = 0; p < a.meshes[m]->primitives.size(); ++p) {
      EXPECT_EQ(a.meshes[m]->primitives[p].uv0, b.meshes[m]->primitives[p].uv0);
      EXPECT_EQ(a.meshes[m]->primitives[p].normals, b.meshes[m]->primitives[p].normals);
    }
}

TEST(GltfLoader, BoxTexturedGltfAndGlbHaveTheSameGeometry) {
  const Scene a = load_gltf_scene(kAssets / "BoxTextured" / "BoxTextured.gltf");
  const Scene b = load_gltf_scene(kAssets / "BoxTextured" / "BoxTextured.glb");
  EXPECT_EQ(placed_triangles(a), 12u);
  expect_same_geometry(a, b);
  ASSERT_EQ(a.textures.size(), 1u);
  ASSERT_EQ(b.textures.size(), 1u);
  EXPECT_EQ(a.textures[0]->rgb, b.textures[0]->rgb); // the same embedded PNG
}

TEST(GltfLoader, DuckGltfAndGlbHaveTheSameGeometryOf4212Triangles) {
  const Scene a = load_gltf_scene(kAssets / "Duck" / "Duck.gltf");
  const Scene b = load_gltf_scene(kAssets / "Duck" / "Duck.glb");
  EXPECT_EQ(placed_triangles(a), 4212u);
  EXPECT_EQ(placed_triangles(b), 4212u);
  expect_same_geometry(a, b);
  // The root node scales by 0.01: the duck is about 1.6 units tall, not 160.
  double top = -INFINITY;
  for (const glm::dvec3& v : placed_vertices(a))
    top = std::max(top, v.y);
  EXPECT_NEAR(top, 1.6397, 1e-3);
}

TEST(GltfLoader, FoxHas576TrianglesWithoutIndicesGeometricNormalsAndOneSkinWarning) {
  const Scene sc = load_gltf_scene(kAssets / "Fox" / "Fox.gltf");
  EXPECT_EQ(placed_triangles(sc), 576u);
  ASSERT_EQ(sc.meshes.size(), 1u);
  EXPECT_TRUE(sc.meshes[0]->primitives[0].normals.empty()); // geometric normals at render
  EXPECT_EQ(sc.meshes[0]->primitives[0].vertex_count(), 1728u);
  const auto skins = std::count_if(sc.warnings.begin(), sc.warnings.end(),
                                   [](const std::string& w) { return w.find("skin") != std::string::npos; });
  EXPECT_EQ(skins, 1);
}

TEST(GltfLoader, TransformRotationsAndSceneChoice) {
  const std::filesystem::path file = kAssets / "Box" / "Box.gltf";
  // 90 degrees about z as axis-angle and as a quaternion: the same placement.
  const Scene a = load_gltf_scene(file, {{"rotate", {{"axis", {0, 0, 1}}, {"angle_deg", 90}}}, {"scene", 0}});
  const double h = std::sqrt(0.5);
  const Scene b = load_gltf_scene(file, {{"rotate", {{"quaternion", {0, 0, h, h}}}}});
  const auto va = placed_vertices(a), vb = placed_vertices(b);
  ASSERT_EQ(va.size(), vb.size());
  for (std::size_t i = 0; i < va.size(); ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(va[i][k], vb[i][k], 1e-12);
  // The transform rotates the node's world placement: (1, 0, 0) -> (0, 1, 0).
  EXPECT_NEAR(a.objects[0].instances[0].transform[0][1], 1.0, 1e-12);
  try {
    load_gltf_scene(file, {{"scene", "nope"}});
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("objects[0].scene"), std::string::npos) << e.what();
  }
  try {
    load_gltf_scene(file, {{"scene", 3}});
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("[0, 0]"), std::string::npos) << e.what();
  }
}

relray::test::GltfBuilder one_triangle() {
  relray::test::GltfBuilder g;
  g.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  g.indices = {0, 1, 2};
  return g;
}

TEST(GltfLoader, StripsAndFansBecomeTrianglesAndEveryIndexTypeReads) {
  for (int component : {5121, 5123, 5125}) {
    for (int mode : {5, 6}) {
      relray::test::GltfBuilder g;
      // A strip zigzags across the square; a fan goes round it from vertex 0.
      g.positions = mode == 5 ? std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}
                              : std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
      g.indices = {0, 1, 2, 3};
      g.index_component = component;
      g.mode = mode;
      const std::filesystem::path f = write_file("strip.gltf", g.json().dump());
      const Scene sc = load_gltf_scene(f);
      const MeshPrimitive& p = sc.meshes[0]->primitives[0];
      // Strip {0,1,2},{2,1,3} (every other reversed, glTF 3.7.2.1); fan {1,2,0},{2,3,0}.
      const std::vector<std::uint32_t> want = mode == 5 ? std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2}
                                                        : std::vector<std::uint32_t>{1, 2, 0, 2, 3, 0};
      EXPECT_EQ(p.indices, want) << component << " " << mode;
      // Both triangles wind the same way: their normals agree.
      auto normal_z = [&](int t) {
        auto v = [&](int k) {
          const std::uint32_t i = p.indices[std::size_t(3 * t + k)];
          return glm::dvec2(p.positions[3 * i], p.positions[3 * i + 1]);
        };
        const glm::dvec2 e1 = v(1) - v(0), e2 = v(2) - v(0);
        return e1.x * e2.y - e1.y * e2.x;
      };
      EXPECT_GT(normal_z(0) * normal_z(1), 0.0);
    }
  }
  // Lines in a second mesh, placed twice: skipped, with one warning.
  Json j = one_triangle().json();
  j["meshes"].push_back(j["meshes"][0]);
  j["meshes"][1]["primitives"][0]["mode"] = 1;
  j["nodes"].push_back({{"mesh", 1}});
  j["nodes"].push_back({{"mesh", 1}});
  j["scenes"][0]["nodes"] = {0, 1, 2};
  const Scene sc = load_gltf_scene(write_file("lines.gltf", j.dump()));
  EXPECT_EQ(placed_triangles(sc), 1u);
  EXPECT_EQ(std::count_if(sc.warnings.begin(), sc.warnings.end(),
                          [](const std::string& w) { return w.find("lines") != std::string::npos; }),
            1);
}

TEST(GltfLoader, AMeshUsedByManyNodesIsStoredOnce) {
  relray::test::GltfBuilder g = one_triangle();
  g.nodes = Json::array();
  for (int i = 0; i < 5; ++i)
    g.nodes.push_back({{"mesh", 0}, {"translation", {2.0 * i, 0, 0}}});
  const Scene sc = load_gltf_scene(write_file("many.gltf", g.json().dump()));
  EXPECT_EQ(sc.meshes.size(), 1u);
  EXPECT_EQ(sc.objects[0].instances.size(), 5u);
  EXPECT_DOUBLE_EQ(sc.objects[0].instances[4].transform[3][0], 8.0);
}

void expect_one_line_error(const std::string& msg, const std::string& file, const std::string& what) {
  SCOPED_TRACE(msg);
  EXPECT_EQ(msg.find('\n'), std::string::npos);
  EXPECT_NE(msg.find(file), std::string::npos);
  EXPECT_NE(msg.find(what), std::string::npos);
}

TEST(GltfLoader, MalformedFilesGiveOneLineErrorsNamingTheFile) {
  const relray::test::GltfBuilder g = one_triangle();
  const std::string glb = g.glb();
  // Sanity: the well-formed .glb loads.
  const std::filesystem::path good = write_file("good.glb", glb);
  EXPECT_EQ(placed_triangles(load_gltf_scene(good)), 1u);

  const std::filesystem::path trunc = write_file("truncated.glb", glb.substr(0, glb.size() - 20));
  expect_one_line_error(load_error(trunc), trunc.string(), "cannot read the glTF");
  const std::filesystem::path magic = write_file("magic.glb", "glTX" + glb.substr(4));
  expect_one_line_error(load_error(magic), magic.string(), "magic");

  const std::filesystem::path missing = write_file("missing.gltf", g.json("no_such.bin").dump());
  expect_one_line_error(load_error(missing), missing.string(), "no_such.bin");

  relray::test::GltfBuilder bad_index = one_triangle();
  bad_index.indices = {0, 1, 7};
  const std::filesystem::path idx = write_file("index.gltf", bad_index.json().dump());
  expect_one_line_error(load_error(idx), idx.string(), "meshes[0].primitives[0].indices: index 7");

  Json beyond = g.json();
  beyond["accessors"][0]["count"] = 4; // 4 vec3 in a 36-byte view
  const std::filesystem::path acc = write_file("beyond.gltf", beyond.dump());
  expect_one_line_error(load_error(acc), acc.string(), "accessors[0]: the accessor");

  relray::test::GltfBuilder nan = one_triangle();
  nan.positions[4] = std::numeric_limits<float>::quiet_NaN();
  const std::filesystem::path np = write_file("nan.gltf", nan.json().dump());
  expect_one_line_error(load_error(np), np.string(), "non-finite position");

  // An image in a buffer view longer than its buffer, or starting past its end: an error
  // before any decoder reads it (tinygltf itself does not check the view).
  for (const auto& [offset, extra] : {std::pair<std::size_t, std::size_t>{0, 100}, {8, 0}}) {
    Json img = g.json();
    const std::size_t n = img["buffers"][0]["byteLength"].get<std::size_t>();
    img["bufferViews"].push_back({{"buffer", 0},
                                  {"byteOffset", offset == 0 ? 0 : n + offset},
                                  {"byteLength", offset == 0 ? n + extra : 4}});
    img["images"] = Json::array({{{"bufferView", img["bufferViews"].size() - 1}, {"mimeType", "image/png"}}});
    const std::filesystem::path ip = write_file("image_view.gltf", img.dump());
    expect_one_line_error(load_error(ip), ip.string(), "images[0]: its buffer view");
  }

  const std::filesystem::path none = temp_dir() / "does_not_exist.gltf";
  expect_one_line_error(load_error(none), none.string(), "cannot open the glTF file");
}

} // namespace
} // namespace relray::scene::test
