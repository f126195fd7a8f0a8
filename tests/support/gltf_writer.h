// glTF 2.0 files of any shape for tests, written independently of relray's loader: typed
// arrays appended to one buffer (each its own 4-byte aligned buffer view and accessor) and
// the JSON that describes them, which the test extends as it likes (materials, nodes,
// extensions). The buffer is embedded as a base64 data URI.
#pragma once

#include "gltf_builder.h" // base64

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace relray::test {

struct GltfWriter {
  nlohmann::json j;
  std::string bin;

  GltfWriter() {
    j["asset"] = {{"version", "2.0"}};
    j["bufferViews"] = nlohmann::json::array();
    j["accessors"] = nlohmann::json::array();
  }

  // Appends `values` (components of one type, `type` "SCALAR", "VEC2", ...) and returns the
  // accessor index. componentType: 5120 byte, 5121 ubyte, 5122 short, 5123 ushort,
  // 5125 uint, 5126 float; T must match it.
  template <class T>
  int accessor(const std::vector<T>& values, const char* type, int component_type, bool normalized = false) {
    while (bin.size() % 4)
      bin += '\0';
    const std::size_t offset = bin.size();
    bin.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T)); // little-endian
    const int comps = std::string(type) == "SCALAR" ? 1
                      : std::string(type) == "VEC2" ? 2
                      : std::string(type) == "VEC3" ? 3
                                                    : 4;
    j["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
    nlohmann::json a = {{"bufferView", j["bufferViews"].size() - 1},
                        {"componentType", component_type},
                        {"count", values.size() / std::size_t(comps)},
                        {"type", type}};
    if (normalized) a["normalized"] = true;
    if (std::string(type) == "VEC3" && component_type == 5126 && values.size() >= 3) {
      // POSITION accessors need min and max (glTF 2.0 section 3.6.2.5).
      std::vector<double> lo(3, 1e300), hi(3, -1e300);
      for (std::size_t i = 0; i < values.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], double(values[i]));
        hi[i % 3] = std::max(hi[i % 3], double(values[i]));
      }
      a["min"] = lo;
      a["max"] = hi;
    }
    j["accessors"].push_back(a);
    return int(j["accessors"].size() - 1);
  }

  // One mesh of the given primitives, one node placing it (extra node fields merged in),
  // and the node in scene 0. Returns the node index.
  int mesh_node(const nlohmann::json& primitives,
                const nlohmann::json& node_fields = nlohmann::json::object()) {
    if (!j.contains("meshes")) j["meshes"] = nlohmann::json::array();
    j["meshes"].push_back({{"primitives", primitives}});
    nlohmann::json node = node_fields;
    node["mesh"] = j["meshes"].size() - 1;
    return add_node(node);
  }
  int add_node(const nlohmann::json& node, bool in_scene = true) {
    if (!j.contains("nodes")) j["nodes"] = nlohmann::json::array();
    j["nodes"].push_back(node);
    const int n = int(j["nodes"].size() - 1);
    if (!j.contains("scenes")) {
      j["scenes"] = nlohmann::json::array({{{"nodes", nlohmann::json::array()}}});
      j["scene"] = 0;
    }
    if (in_scene) j["scenes"][0]["nodes"].push_back(n);
    return n;
  }

  std::string text() const {
    nlohmann::json out = j;
    out["buffers"] = nlohmann::json::array(
        {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    return out.dump();
  }
};

// A PNG of 8-bit RGB texels (row-major from the top row), encoded here without a library:
// stored (uncompressed) deflate blocks in a zlib stream (RFC 1950/1951), chunk CRCs by
// the PNG specification's CRC-32.
inline std::string png_rgb8(int width, int height, const std::vector<std::uint8_t>& rgb) {
  auto crc32 = [](const std::string& data) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : data) {
      c ^= b;
      for (int k = 0; k < 8; ++k)
        c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
  };
  auto be32 = [](std::uint32_t v) {
    return std::string{char(v >> 24), char((v >> 16) & 255), char((v >> 8) & 255), char(v & 255)};
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be32(std::uint32_t(data.size())) + type + data + be32(crc32(type + data));
  };
  std::string raw; // filter byte 0 per row
  for (int y = 0; y < height; ++y) {
    raw += '\0';
    raw.append(reinterpret_cast<const char*>(rgb.data()) + std::size_t(y) * std::size_t(width) * 3,
               std::size_t(width) * 3);
  }
  std::string z = "\x78\x01";
  std::uint32_t a = 1, b = 0; // Adler-32
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  for (std::size_t at = 0; at < raw.size() || at == 0; at += 65535) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    const bool last = at + n >= raw.size();
    z += char(last ? 1 : 0);
    z += char(n & 255);
    z += char(n >> 8);
    z += char(~n & 255);
    z += char((~n >> 8) & 255);
    z += raw.substr(at, n);
    if (last) break;
  }
  z += be32((b << 16) | a);
  const std::string ihdr =
      be32(std::uint32_t(width)) + be32(std::uint32_t(height)) + std::string("\x08\x02\x00\x00\x00", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", z) + chunk("IEND", "");
}

inline std::string tiny_png() { return png_rgb8(1, 1, {200, 100, 50}); }

// A quad in the plane z = `z` spanning [-h, h]^2, facing -z, with UVs (0, 0) at (+h, +h) so
// that a camera at the origin looking along +z sees the texture upright (image +x is world
// -x: docs/camera.md). Returns the primitive's JSON (attributes and indices).
inline nlohmann::json quad_primitive(GltfWriter& w, float h, float z) {
  const std::vector<float> pos = {h, h, z, -h, h, z, -h, -h, z, h, -h, z};
  const std::vector<float> nrm = {0, 0, -1, 0, 0, -1, 0, 0, -1, 0, 0, -1};
  const std::vector<float> uv = {0, 0, 1, 0, 1, 1, 0, 1};
  const std::vector<std::uint16_t> idx = {0, 2, 1, 0, 3, 2}; // counter-clockwise from -z: the front faces -z
  nlohmann::json p;
  p["attributes"] = {{"POSITION", w.accessor(pos, "VEC3", 5126)},
                     {"NORMAL", w.accessor(nrm, "VEC3", 5126)},
                     {"TEXCOORD_0", w.accessor(uv, "VEC2", 5126)}};
  p["indices"] = w.accessor(idx, "SCALAR", 5123);
  return p;
}

} // namespace relray::test
