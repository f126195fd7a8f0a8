// Internal to src/io (gltf_export.cpp): glTF's two containers (glTF 2.0 sections 2.8 and
// 4.4): a buffer as a base64 data URI for .gltf, and the binary .glb.
#pragma once

#include <string>

namespace relray::io::detail {

// RFC 4648 base64 with padding.
std::string base64(const std::string& in);

// The .glb: its 12-byte header, the JSON chunk padded with spaces and, when `bin` is not
// empty, the BIN chunk padded with zeros, lengths little-endian. Throws IoError past 4 GiB.
std::string glb(std::string json, std::string bin);

} // namespace relray::io::detail
