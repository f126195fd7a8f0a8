// Internal to the scene module: the fast path for inline meshes (issue 10 point 5). An
// inline mesh's "vertices" and "triangles" are millions of tiny arrays; as an nlohmann
// document each number is a 16-byte node and each triple a heap array (about 100 bytes per
// value), and building and walking that document cost 3 us per triangle. So the loader
// first finds the large numeric arrays of `objects[i].vertices` and `objects[i].triangles`
// in the text and reads them straight into the vectors the scene keeps (std::from_chars,
// which rounds exactly as nlohmann's strtod does), and nlohmann parses the rest of the text,
// in which each such array is replaced by `[]`.
//
// The fast path only ever takes arrays it reads completely and exactly as the generic path
// would accept them: anything unusual (another arity, a value out of range, a token it does
// not read) leaves that array to nlohmann, and a failed check after reading (an index out
// of range, a degenerate triangle) or a syntax error anywhere makes the loader read the
// whole file again the generic way (FastPathRetry), so that every message is the generic
// path's, word for word (scene_loader.cpp).
#pragma once

#include "json/json_reader.h"

#include <cstddef>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace relray::scene::detail {

// Thrown (never escaping the loader) when a mesh read by the fast path fails a check: the
// loader then reads the file the generic way, which reports the error.
struct FastPathRetry {};

// Arrays with fewer elements stay in the document: they are cheap there, and the header's
// compact scene keeps arrays of at most kMaxInlineNumbers numbers (json_text.h) in full,
// so every array taken here is one it summarises (22 x 3 = 66 > 64 numbers).
inline constexpr std::size_t kMinFastArrayLength = 22;

// Where a candidate array is in the text.
struct MeshArraySpan {
  std::size_t object = 0;         // index in the top-level "objects" array
  bool vertices = true;           // "vertices" (else "triangles")
  std::size_t begin = 0, end = 0; // [begin, end): from '[' to one past the matching ']'
  std::size_t length = 0;         // its elements (the '[' one level down)
};

// Finds the "vertices" and "triangles" arrays of >= kMinFastArrayLength elements, holding
// only number-like characters, of the objects in the top-level "objects" array. Scans
// only the structure; returns nothing if the text is not laid out as a scene it can follow
// (the generic parser then reports what is wrong).
std::vector<MeshArraySpan> locate_mesh_arrays(const std::string& text);

// One array read by the fast path.
struct MeshArray {
  MeshArraySpan span;
  std::string path;                  // "objects[6].vertices"
  std::vector<glm::dvec3> vertices;  // when span.vertices
  std::vector<glm::ivec3> triangles; // otherwise; indices >= 0, not yet checked against the vertices
  // SHA-256 of the array's compact JSON text as nlohmann prints it (the header's summary,
  // docs/outputs.md "The scene in the header"), computed while reading.
  std::string sha256;
  bool taken = false; // moved into the scene
};

struct InlineMeshes {
  std::vector<MeshArray> arrays; // those read; the others were left in `rest`
  std::string rest;              // the text with each read array replaced by []
  // The array at `path` ("objects[6].vertices") if the fast path read it, else nullptr.
  MeshArray* find(const std::string& path);
};

// Reads the arrays of `spans` that it can (see above), and builds the remaining text.
InlineMeshes read_mesh_arrays(const std::string& text, const std::vector<MeshArraySpan>& spans);

} // namespace relray::scene::detail
