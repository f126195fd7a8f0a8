// Internal to the scene module: the extensions a glTF file declares (glTF 2.0 section
// 3.12: a loader refuses a file whose extensionsRequired names one it does not
// implement, and may ignore the other extensions it uses), against what relray reads.
#pragma once

#include "accessor.h"

#include <nlohmann/json.hpp>

namespace relray::scene::detail::gltf {

// True when relray implements extension `name` (docs/scene-format.md, "gltf").
bool implemented_extension(const std::string& name);

// Refuses an unknown required extension by name, and KHR_texture_basisu when required
// by a texture without a fallback `source`; calls `warn(name)` for each used extension
// relray does not implement (ignored).
void check_extensions(const nlohmann::json& j, const GltfFail& fail, const GltfWarn& warn);

} // namespace relray::scene::detail::gltf
