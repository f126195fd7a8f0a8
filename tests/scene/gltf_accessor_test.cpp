// Accessors as KHR_mesh_quantization and sparse storage (glTF 2.0 section 3.6.2.3) write
// them, built byte by byte here: every component type each attribute allows, normalised
// or not, decoded by glTF's formulas (section 3.11: max(c / 127.0, -1.0), c / 255.0, ...)
// computed here independently; sparse substitution on a buffer view and on zeros; and
// one-line refusals of the types an attribute does not allow and of bad sparse data.
#include "scene_test_util.h"
#include "support/gltf_builder.h"

#include "relray/scene/scene_error.h"

#include <cstdint>

namespace relray::scene::test {
namespace {

constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

// A little-endian integer or float of component type `type`.
std::string component(int type, double v) {
  std::string b;
  auto put = [&](auto x) { b.append(reinterpret_cast<const char*>(&x), sizeof x); };
  switch (type) {
  case kByte:
    put(std::int8_t(v));
    break;
  case kUByte:
    put(std::uint8_t(v));
    break;
  case kShort:
    put(std::int16_t(v));
    break;
  case kUShort:
    put(std::uint16_t(v));
    break;
  case kUInt:
    put(std::uint32_t(v));
    break;
  default:
    put(float(v));
    break;
  }
  return b;
}

// glTF's int-to-float of a normalised component (section 3.11), or the value itself.
double decoded(int type, bool normalized, double c) {
  if (!normalized || type == kFloat) return c;
  switch (type) {
  case kByte:
    return std::max(c / 127.0, -1.0);
  case kUByte:
    return c / 255.0;
  case kShort:
    return std::max(c / 32767.0, -1.0);
  default:
    return c / 65535.0;
  }
}

// A glTF of one triangle primitive with the given attribute accessors (each element
// padded to 4 bytes, as section 3.6.2.4 aligns vertex attributes), all in one buffer.
struct Attr {
  std::string name;
  int type;
  bool normalized;
  int comps;
  std::vector<double> values; // comps per vertex
};

Json gltf_with(const std::vector<Attr>& attrs) {
  std::string buf;
  Json views = Json::array(), accessors = Json::array(), at = Json::object();
  for (const Attr& a : attrs) {
    const std::size_t start = buf.size();
    const std::size_t n = a.values.size() / std::size_t(a.comps);
    std::size_t stride = 0;
    for (std::size_t i = 0; i < n; ++i) {
      std::string e;
      for (int k = 0; k < a.comps; ++k)
        e += component(a.type, a.values[i * std::size_t(a.comps) + std::size_t(k)]);
      while (e.size() % 4)
        e += '\0';
      stride = e.size();
      buf += e;
    }
    views.push_back(
        {{"buffer", 0}, {"byteOffset", start}, {"byteLength", buf.size() - start}, {"byteStride", stride}});
    Json acc = {{"bufferView", views.size() - 1},
                {"componentType", a.type},
                {"count", n},
                {"type", a.comps == 1 ? "SCALAR" : "VEC" + std::to_string(a.comps)}};
    if (a.normalized) acc["normalized"] = true;
    accessors.push_back(acc);
    at[a.name] = accessors.size() - 1;
  }
  Json j;
  j["asset"] = {{"version", "2.0"}};
  j["extensionsUsed"] = {"KHR_mesh_quantization"};
  j["extensionsRequired"] = {"KHR_mesh_quantization"};
  j["scenes"] = Json::array({{{"nodes", {0}}}});
  j["nodes"] = Json::array({{{"mesh", 0}}});
  Json prim = {{"attributes", at}};
  j["meshes"] = Json::array({{{"primitives", Json::array({prim})}}});
  j["bufferViews"] = views;
  j["accessors"] = accessors;
  j["buffers"] =
      Json::array({{{"byteLength", buf.size()},
                    {"uri", "data:application/octet-stream;base64," + relray::test::base64(buf)}}});
  return j;
}

Scene load_json(const Json& j, const std::string& name) {
  Json s = minimal_scene();
  s["objects"] = Json::array({{{"type", "gltf"}, {"file", write_file(name, j.dump()).string()}}});
  return load_scene_string(s.dump(), "gltf_test.json", "/");
}

std::string error_of_gltf(const Json& j, const std::string& name) {
  try {
    load_json(j, name);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

// Raw components of a triangle that every integer type holds, extremes included.
std::vector<double> raw_triangle(int type) {
  const bool is_signed = type == kByte || type == kShort;
  const double top = type == kByte ? 127 : type == kUByte ? 255 : type == kShort ? 32767 : 65535;
  const double low = is_signed ? -top - 1 : 0;
  return {low, 0, 1, top, 2, low, 3, top, top};
}

TEST(GltfAccessor, QuantizedPositionsAndTexcoordsOfEveryComponentTypeDecodeAsGltfSays) {
  for (int type : {kByte, kUByte, kShort, kUShort, kFloat})
    for (bool norm : {false, true}) {
      if (type == kFloat && norm) continue;
      SCOPED_TRACE(std::to_string(type) + (norm ? " normalized" : ""));
      const std::vector<double> pos =
          type == kFloat ? std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0} : raw_triangle(type);
      const std::vector<double> uv = {pos[0], pos[1], pos[3], pos[4], pos[6], pos[7]};
      const Scene sc = load_json(gltf_with({{"POSITION", type, norm, 3, pos},
                                            {"TEXCOORD_0", type, norm, 2, uv},
                                            {"TEXCOORD_1", type, norm, 2, uv}}),
                                 "quantized.gltf");
      const MeshPrimitive& p = sc.meshes[0]->primitives[0];
      ASSERT_EQ(p.vertex_count(), 3u);
      for (std::size_t i = 0; i < 9; ++i)
        EXPECT_FLOAT_EQ(p.positions[i], float(decoded(type, norm, pos[i]))) << i;
      for (std::size_t i = 0; i < 6; ++i) {
        EXPECT_FLOAT_EQ(p.uv0[i], float(decoded(type, norm, uv[i]))) << i;
        EXPECT_FLOAT_EQ(p.uv1[i], float(decoded(type, norm, uv[i]))) << i;
      }
    }
}

TEST(GltfAccessor, QuantizedNormalsAndColoursDecodeAsGltfSays) {
  const std::vector<double> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  // Normals: BYTE or SHORT normalised (KHR_mesh_quantization), normalised to unit length
  // after decoding; -128 decodes to -1 like -127 (the clamp of section 3.11).
  for (int type : {kByte, kShort}) {
    const double top = type == kByte ? 127 : 32767;
    const std::vector<double> n = {-top - 1, 0, 0, 0, top, 0, 0, 0, -top};
    const Scene sc =
        load_json(gltf_with({{"POSITION", kFloat, false, 3, pos}, {"NORMAL", type, true, 3, n}}), "qn.gltf");
    const std::vector<float> want = {-1, 0, 0, 0, 1, 0, 0, 0, -1};
    EXPECT_EQ(sc.meshes[0]->primitives[0].normals, want) << type;
  }
  // COLOR_0: UNSIGNED_BYTE or UNSIGNED_SHORT normalised (core glTF), RGB or RGBA.
  for (int type : {kUByte, kUShort})
    for (int comps : {3, 4}) {
      const double top = type == kUByte ? 255 : 65535;
      std::vector<double> c;
      for (int v = 0; v < 3; ++v)
        for (int k = 0; k < comps; ++k)
          c.push_back(k == v ? top : k == 3 ? top : double(17 * (v + 1)));
      const Scene sc = load_json(
          gltf_with({{"POSITION", kFloat, false, 3, pos}, {"COLOR_0", type, true, comps, c}}), "qc.gltf");
      const std::vector<float>& got = sc.meshes[0]->primitives[0].colours;
      ASSERT_EQ(got.size(), 9u);
      for (int v = 0; v < 3; ++v)
        for (int k = 0; k < 3; ++k)
          EXPECT_FLOAT_EQ(got[std::size_t(3 * v + k)], float(c[std::size_t(comps * v + k)] / top))
              << type << comps;
    }
}

TEST(GltfAccessor, ComponentTypesAnAttributeDoesNotAllowAreRefusedByName) {
  const std::vector<double> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  struct Case {
    Attr attr;
    const char* expect;
  };
  const Case cases[] = {
      {{"NORMAL", kByte, false, 3, pos},
       "accessors[1].componentType: expected FLOAT, BYTE normalized, SHORT normalized"},
      {{"NORMAL", kUShort, true, 3, pos}, "got UNSIGNED_SHORT normalized"},
      {{"COLOR_0", kByte, true, 3, pos},
       "expected FLOAT, UNSIGNED_BYTE normalized, UNSIGNED_SHORT normalized"},
      {{"COLOR_0", kUByte, false, 3, pos}, "got UNSIGNED_BYTE (5121)"},
      {{"TEXCOORD_0", kUInt, false, 2, {0, 0, 1, 0, 0, 1}}, "got UNSIGNED_INT"},
      {{"TEXCOORD_0", kFloat, false, 3, pos}, "accessors[1].type: expected VEC2"},
  };
  for (const Case& c : cases) {
    const std::string msg =
        error_of_gltf(gltf_with({{"POSITION", kFloat, false, 3, pos}, c.attr}), "badtype.gltf");
    EXPECT_NE(msg.find("badtype.gltf: accessors[1]"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

// A sparse accessor of 4 VEC3 positions replacing elements 1 and 3, on top of a buffer
// view (`with_base`) or of zeros.
Json sparse_gltf(bool with_base) {
  std::string buf;
  const std::vector<float> base = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  const std::vector<float> values = {5, 0, 0, 0, 5, 0};
  const std::uint16_t idx[2] = {1, 3};
  buf.append(reinterpret_cast<const char*>(base.data()), 48);
  buf.append(reinterpret_cast<const char*>(idx), 4);
  buf.append(reinterpret_cast<const char*>(values.data()), 24);
  Json j = gltf_with({{"POSITION", kFloat, false, 3, {0, 0, 0, 1, 0, 0, 0, 1, 0}}});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                                  {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 4}},
                                  {{"buffer", 0}, {"byteOffset", 52}, {"byteLength", 24}}});
  Json acc = {{"componentType", kFloat}, {"count", 4}, {"type", "VEC3"}};
  if (with_base) acc["bufferView"] = 0;
  acc["sparse"] = {{"count", 2},
                   {"indices", {{"bufferView", 1}, {"componentType", kUShort}}},
                   {"values", {{"bufferView", 2}}}};
  j["accessors"] = Json::array({acc});
  j["meshes"][0]["primitives"][0]["mode"] = 6; // a fan of the four
  j["buffers"][0] = {{"byteLength", buf.size()},
                     {"uri", "data:application/octet-stream;base64," + relray::test::base64(buf)}};
  return j;
}

TEST(GltfAccessor, SparseAccessorsSubstituteTheirValuesOnABufferViewOrOnZeros) {
  const std::vector<float> on_view = {0, 0, 0, 5, 0, 0, 0, 1, 0, 0, 5, 0, 0};
  const std::vector<float> on_zeros = {0, 0, 0, 5, 0, 0, 0, 0, 0, 0, 5, 0, 0};
  EXPECT_EQ(load_json(sparse_gltf(true), "sparse.gltf").meshes[0]->primitives[0].positions, on_view);
  EXPECT_EQ(load_json(sparse_gltf(false), "sparse0.gltf").meshes[0]->primitives[0].positions, on_zeros);
}

TEST(GltfAccessor, BadSparseDataIsRefusedInOneLine) {
  struct Case {
    std::function<void(Json&)> edit;
    const char* expect;
  };
  const Case cases[] = {
      {[](Json& j) { j["accessors"][0]["sparse"]["count"] = 5; },
       "accessors[0].sparse.count: expected 1 to 4"},
      {[](Json& j) { j["accessors"][0]["sparse"]["count"] = 3; },
       "accessors[0].sparse.indices: bytes 0 to 6 lie beyond"},
      {[](Json& j) { j["accessors"][0]["sparse"]["values"]["byteOffset"] = 4; },
       "accessors[0].sparse.values: bytes 4 to 28"},
      {[](Json& j) { j["accessors"][0]["sparse"]["indices"]["componentType"] = kFloat; },
       "sparse.indices.componentType: expected UNSIGNED_BYTE"},
      {[](Json& j) { j["accessors"][0]["sparse"]["indices"]["bufferView"] = 9; },
       "buffer view index 9 out of range"},
  };
  for (const Case& c : cases) {
    Json j = sparse_gltf(true);
    c.edit(j);
    const std::string msg = error_of_gltf(j, "badsparse.gltf");
    EXPECT_NE(msg.find("badsparse.gltf: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // Indices not strictly increasing, or beyond the count: the values bytes are patched.
  for (const auto& [a, b, expect] : {std::tuple<int, int, const char*>{3, 1, "strictly increasing"},
                                     {1, 4, "index 4 (element 1) out of range: the accessor has 4"}}) {
    Json j = sparse_gltf(true);
    std::string buf;
    const std::vector<float> base = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, values = {5, 0, 0, 0, 5, 0};
    const std::uint16_t idx[2] = {std::uint16_t(a), std::uint16_t(b)};
    buf.append(reinterpret_cast<const char*>(base.data()), 48);
    buf.append(reinterpret_cast<const char*>(idx), 4);
    buf.append(reinterpret_cast<const char*>(values.data()), 24);
    j["buffers"][0]["uri"] = "data:application/octet-stream;base64," + relray::test::base64(buf);
    const std::string msg = error_of_gltf(j, "badsparse2.gltf");
    EXPECT_NE(msg.find("accessors[0].sparse.indices: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(expect), std::string::npos) << msg;
  }
}

} // namespace
} // namespace relray::scene::test
