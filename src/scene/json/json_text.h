// Internal to the scene module: from text to a JSON document, and --set overrides.
#pragma once

#include "json_reader.h"

#include <functional>
#include <string>

namespace relray::scene::detail {

// Parses a complete JSON document. A syntax error, a number too large for a double and a
// duplicate key (nlohmann would silently keep the last one) are SceneErrors naming
// `file` and the line and column, or the JSON path for a duplicate key.
Json parse_json_text(const std::string& text, const std::string& file);

// Called just before an override sets `key` of the object `parent`, whose JSON path is
// `parent_path`, to `value`: the format's own rules for keys that replace one another
// (the scene loader's replace_speed_keys, sections.h), which this generic code does not know.
using OverrideHook = std::function<void(const std::string& parent_path, const std::string& key,
                                        const Json& value, Json& parent)>;

// Applies one "path=value" override (the CLI's --set) to `root` and returns its
// canonical path (for error attribution). The value is parsed as JSON and, failing that,
// taken as a string. Missing parent objects are created; an array index must exist.
// `before_set`, when given, sees the last key before it is set.
AppliedOverride apply_override(Json& root, const std::string& text, const std::string& file,
                               const OverrideHook& before_set = {});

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
