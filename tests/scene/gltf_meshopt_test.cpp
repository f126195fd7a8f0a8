// KHR_meshopt_compression's COLOR filter (the extension's Appendix B, "Filter 4: color")
// on a stream written here byte by byte in the version-0 attribute format (Appendix A:
// every delta group stored as 16 literal bytes), independently of the decoder: YCoCg
// components chosen here, their RGB computed by hand from the spec's r = y + co - cg,
// g = y + cg, b = y - co - cg.
#include "scene_test_util.h"
#include "support/gltf_builder.h"

namespace relray::scene::test {
namespace {

// A version-0 attribute stream of `elements` (each `stride` bytes): header 0xa0, one
// block with, per byte position, one 2-bit header per group of 16 (3: literal bytes) and
// the zigzag byte deltas from the previous element (zeros before the first), then the
// tail: zero padding to 32 bytes and the zero baseline element.
std::string encode_v0(const std::vector<std::vector<unsigned char>>& elements, std::size_t stride) {
  std::string s = "\xa0";
  const std::size_t n = elements.size(), groups = (n + 15) / 16;
  for (std::size_t k = 0; k < stride; ++k) {
    s += std::string((groups + 3) / 4, '\xff'); // every group: mode 3
    for (std::size_t i = 0; i < groups * 16; ++i) {
      const unsigned char prev = i == 0 || i > n ? 0 : elements[i - 1][k];
      const unsigned char cur = i < n ? elements[i][k] : 0;
      const unsigned char d = static_cast<unsigned char>(i < n ? cur - prev : 0);
      s += char((d & 0x80) ? ~(d << 1) : (d << 1));
    }
  }
  s += std::string(stride < 32 ? 32 - stride : 0, '\0');
  s += std::string(stride, '\0');
  return s;
}

TEST(GltfMeshopt, TheColorFilterTurnsYCoCgIntoRgb) {
  // (Y, Co, Cg) -> RGB: (100, 50, -20) -> (170, 80, 70); (128, 0, 0) -> grey 128;
  // (60, -10, 30) -> (20, 90, 40). K = 8: the alpha component is 0x80 | 7-bit alpha.
  const std::vector<std::vector<unsigned char>> ycocg = {{100, 50, static_cast<unsigned char>(-20), 0xff},
                                                         {128, 0, 0, 0xff},
                                                         {60, static_cast<unsigned char>(-10), 30, 0xff}};
  const std::vector<float> want = {170, 80, 70, 128, 128, 128, 20, 90, 40};
  const std::string stream = encode_v0(ycocg, 4);
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::string buf(reinterpret_cast<const char*>(pos.data()), 36);
  buf += stream;
  Json j;
  j["asset"] = {{"version", "2.0"}};
  j["extensionsUsed"] = j["extensionsRequired"] = {"KHR_meshopt_compression"};
  j["scenes"] = Json::array({{{"nodes", {0}}}});
  j["nodes"] = Json::array({{{"mesh", 0}}});
  Json prim = {{"attributes", {{"POSITION", 0}, {"COLOR_0", 1}}}};
  j["meshes"] = Json::array({{{"primitives", Json::array({prim})}}});
  j["buffers"] = Json::array(
      {{{"byteLength", buf.size()},
        {"uri", "data:application/octet-stream;base64," + relray::test::base64(buf)}},
       {{"byteLength", 12}, {"extensions", {{"KHR_meshopt_compression", {{"fallback", true}}}}}}});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                                  {{"buffer", 1},
                                   {"byteOffset", 0},
                                   {"byteLength", 12},
                                   {"byteStride", 4},
                                   {"extensions",
                                    {{"KHR_meshopt_compression",
                                      {{"buffer", 0},
                                       {"byteOffset", 36},
                                       {"byteLength", stream.size()},
                                       {"byteStride", 4},
                                       {"count", 3},
                                       {"mode", "ATTRIBUTES"},
                                       {"filter", "COLOR"}}}}}}});
  j["accessors"] = Json::array(
      {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
       {{"bufferView", 1}, {"componentType", 5121}, {"normalized", true}, {"count", 3}, {"type", "VEC4"}}});
  Json s = minimal_scene();
  s["objects"] =
      Json::array({{{"type", "gltf"}, {"file", write_file("color_filter.gltf", j.dump()).string()}}});
  const Scene sc = load_scene_string(s.dump(), "gltf_test.json", "/");
  const std::vector<float>& got = sc.meshes[0]->primitives[0].colours;
  ASSERT_EQ(got.size(), 9u);
  for (std::size_t i = 0; i < 9; ++i)
    EXPECT_FLOAT_EQ(got[i], want[i] / 255.0f) << i;
}

} // namespace
} // namespace relray::scene::test
