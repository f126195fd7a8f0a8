// Internal to the scene module: buffer views compressed by EXT_meshopt_compression or
// its successor KHR_meshopt_compression, decoded through Debian's meshoptimizer (and
// meshopt_v1.h for what KHR adds to it) into the buffers their views name, before
// anything reads them (both extensions' READMEs, "Specifying compressed views": the
// extension object names the compressed bytes; the view itself describes the decoded ones).
#pragma once

#include "accessor.h"

#include <nlohmann/json.hpp>

namespace relray::scene::detail::gltf {

// The two extensions' names, in the order they are looked for.
inline constexpr const char* kMeshoptExtensions[2] = {"EXT_meshopt_compression", "KHR_meshopt_compression"};

// True when buffer `b` of the JSON is marked as a fallback ("extensions": {"<ext>":
// {"fallback": true}}): only compressed views refer to it and its bytes need no file.
bool meshopt_fallback(const nlohmann::json& b);

// Decodes each compressed view of `model` (after tinygltf has parsed it, fallback buffers
// holding zeros of their byteLength) into its bytes of its own buffer. Every failure goes
// through `fail` (which throws).
void decode_meshopt(tinygltf::Model& model, const GltfFail& fail);

} // namespace relray::scene::detail::gltf
