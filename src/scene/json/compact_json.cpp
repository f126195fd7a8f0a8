// The scene as the output header records it (docs/outputs.md, "The scene in the header"):
// the effective JSON, compact, with long numeric arrays (inline mesh vertices and
// triangles) replaced by a summary, so that the header grows with the scene's structure,
// not with its meshes (issue 10 point 4).
#include "../inline_mesh_text.h"
#include "json_text.h"

#include "relray/util/sha256.h"

namespace relray::scene::detail {

namespace {

// The count of numbers in `j` if it is a numeric array (numbers, or arrays that are
// themselves numeric, such as a list of vec3), else -1.
long long numeric_count(const Json& j) {
  if (!j.is_array()) return -1;
  long long n = 0;
  for (const Json& e : j) {
    if (e.is_number()) {
      ++n;
      continue;
    }
    const long long m = numeric_count(e);
    if (m < 0) return -1;
    n += m;
  }
  return n;
}

Json summary(std::size_t length, long long numbers, const std::string& sha256) {
  return Json{{"elided", "numeric array"}, {"length", length}, {"numbers", numbers}, {"sha256", sha256}};
}

Json summarise(const Json& j) {
  if (j.is_object()) {
    Json out = Json::object();
    for (auto it = j.begin(); it != j.end(); ++it)
      out[it.key()] = summarise(it.value());
    return out;
  }
  if (!j.is_array()) return j;
  const long long numbers = numeric_count(j);
  if (numbers > kMaxInlineNumbers) {
    return summary(j.size(), numbers, util::sha256_hex(j.dump()));
  }
  Json out = Json::array();
  for (const Json& e : j)
    out.push_back(summarise(e));
  return out;
}

} // namespace

std::string compact_scene_json(const Json& root, const InlineMeshes* fast) {
  Json out = summarise(root);
  if (fast)
    for (const MeshArray& a : fast->arrays) // each a list of triples (3 numbers an element)
      out["objects"][a.span.object][a.span.vertices ? "vertices" : "triangles"] =
          summary(a.span.length, 3 * static_cast<long long>(a.span.length), a.sha256);
  // Invalid UTF-8 can only come from a --set string; replace it rather than fail on it.
  return out.dump(-1, ' ', false, Json::error_handler_t::replace);
}

} // namespace relray::scene::detail
