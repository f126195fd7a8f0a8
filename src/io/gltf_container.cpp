#include "gltf_container.h"

#include "relray/io/exr.h"

#include <cstdint>

namespace relray::io::detail {

namespace {

void put32(std::string& s, std::uint32_t v) {
  for (int k = 0; k < 4; ++k)
    s.push_back(char((v >> (8 * k)) & 0xFF)); // little-endian (glTF 2.0 section 4.4.3)
}

} // namespace

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const std::uint32_t n =
        std::uint32_t(static_cast<unsigned char>(in[i])) << 16 |
        (i + 1 < in.size() ? std::uint32_t(static_cast<unsigned char>(in[i + 1])) << 8 : 0) |
        (i + 2 < in.size() ? std::uint32_t(static_cast<unsigned char>(in[i + 2])) : 0);
    out.push_back(t[(n >> 18) & 63]);
    out.push_back(t[(n >> 12) & 63]);
    out.push_back(i + 1 < in.size() ? t[(n >> 6) & 63] : '=');
    out.push_back(i + 2 < in.size() ? t[n & 63] : '=');
  }
  return out;
}

// The binary container: header, JSON chunk padded with spaces, BIN chunk padded with zeros.
std::string glb(std::string json, std::string bin) {
  while (json.size() % 4 != 0)
    json.push_back(' ');
  while (bin.size() % 4 != 0)
    bin.push_back('\0');
  std::string out;
  const std::size_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size());
  if (total > 0xFFFFFFFFull) throw IoError("the scene is larger than a .glb can hold (4 GiB)");
  put32(out, 0x46546C67); // "glTF"
  put32(out, 2);
  put32(out, std::uint32_t(total));
  put32(out, std::uint32_t(json.size()));
  put32(out, 0x4E4F534A); // "JSON"
  out += json;
  if (!bin.empty()) {
    put32(out, std::uint32_t(bin.size()));
    put32(out, 0x004E4942); // "BIN\0"
    out += bin;
  }
  return out;
}

} // namespace relray::io::detail
