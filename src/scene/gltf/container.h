// Internal to the scene module: a glTF file's JSON and, for a .glb, its binary chunk, taken
// apart before tinygltf sees them (glTF 2.0 section 4.4, "GLB File Format
// Specification"), and the JSON's asset version checked (section 3.2). relray hands
// tinygltf a rewritten JSON (document.cpp), so it parses the JSON itself first.
#pragma once

#include "accessor.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace relray::scene::detail::gltf {

struct Container {
  nlohmann::json json;
  bool binary = false;            // a .glb
  std::vector<unsigned char> bin; // the .glb's BIN chunk (empty when it has none)
};

// `bytes` (the whole file) as JSON text or a GLB container; `glb_name` tells whether the
// file is named .glb. Every failure goes through `fail` (which throws).
Container open_container(const std::string& bytes, bool glb_name, const GltfFail& fail);

// asset.version must be 2.x and asset.minVersion, when given, at most 2.0 (section 3.2:
// a 2.0 loader reads files of a later minor version unless their minVersion is above
// 2.0). A version above 2.0 is read with one warning.
void check_version(const nlohmann::json& j, const GltfFail& fail, const GltfWarn& warn);

} // namespace relray::scene::detail::gltf
