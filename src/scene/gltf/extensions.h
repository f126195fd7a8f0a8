// Internal to the scene module: the extensions a glTF file declares (glTF 2.0 section
// 3.12: a loader refuses a file whose extensionsRequired names one it does not
// implement, and may ignore the other extensions it uses), against what relray reads.
#pragma once

#include "accessor.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

namespace relray::scene::detail::gltf {

// True when relray implements extension `name` (docs/scene-format.md, "gltf").
bool implemented_extension(const std::string& name);

// Refuses an unknown required extension by name, and KHR_texture_basisu when required
// by a texture without a fallback `source`; calls `warn(name)` for each used extension
// relray does not implement (ignored).
void check_extensions(const nlohmann::json& j, const GltfFail& fail, const GltfWarn& warn);

// A tinygltf value (extras, extensions) as JSON, for the scene's own parsers.
nlohmann::json to_json(const tinygltf::Value& v);

// The object `extras.relray.<key>` of `extras` (written by `relray export`,
// docs/export.md), or null when there is none.
nlohmann::json relray_extra(const tinygltf::Value& extras, const char* key);

} // namespace relray::scene::detail::gltf
