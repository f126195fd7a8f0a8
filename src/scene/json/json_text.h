// Internal to the scene module: from text to a JSON document, and --set overrides.
#pragma once

#include "json_reader.h"

#include <string>

namespace relray::scene::detail {

// Parses a complete JSON document. A syntax error, a number too large for a double and a
// duplicate key (nlohmann would silently keep the last one) are SceneErrors naming
// `file` and the line and column, or the JSON path for a duplicate key.
Json parse_json_text(const std::string& text, const std::string& file);

// Applies one "path=value" override (the CLI's --set) to `root` and returns its
// canonical path (for error attribution). The value is parsed as JSON and, failing that,
// taken as a string. Missing parent objects are created; an array index must exist.
// Setting one of camera.velocity's speed keys removes the other speed keys, and a
// vector proper_velocity also removes the direction (the vector carries it).
AppliedOverride apply_override(Json& root, const std::string& text, const std::string& file);

// Numeric arrays with more numbers than this are summarised in compact_scene_json.
inline constexpr long long kMaxInlineNumbers = 64;

// The effective scene for the output header: compact JSON (no spaces or line breaks)
// in which every numeric array (numbers, or nested arrays of numbers such as a mesh's
// vertices or triangles) of more than kMaxInlineNumbers numbers is replaced by
// {"elided": "numeric array", "length": L, "numbers": N, "sha256": H}, H the SHA-256 of
// the array's own compact JSON text as this function would print it unsummarised.
// `fast` holds the mesh arrays the fast path read (inline_mesh_text.h), which `root` has as
// [] placeholders: each is summarised from the length and digest taken while reading it.
std::string compact_scene_json(const Json& root, const InlineMeshes* fast = nullptr);

} // namespace relray::scene::detail
