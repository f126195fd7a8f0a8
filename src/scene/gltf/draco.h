// Internal to the scene module: a primitive's KHR_draco_mesh_compression bitstream decoded
// through Debian's libdraco (the extension's README, "Conformance": the Draco geometry is
// decoded first, and the primitive's accessors then describe it instead of buffer data).
#pragma once

#include "accessor.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace draco {
class Mesh;
}
namespace tinygltf {
class Value;
}

namespace relray::scene::detail {

class DracoPrimitive {
public:
  // Decodes the buffer view that `ext` (the primitive's extension object) names; `where`
  // is the primitive's JSON path. Every failure goes through `fail` (which throws).
  DracoPrimitive(const tinygltf::Model& model, const tinygltf::Primitive& p, const tinygltf::Value& ext,
                 const std::string& where, const GltfFail& fail);
  ~DracoPrimitive();
  DracoPrimitive(const DracoPrimitive&) = delete;
  DracoPrimitive& operator=(const DracoPrimitive&) = delete;

  // Whether the extension's "attributes" maps glTF attribute `semantic` (POSITION, ...).
  bool has(const std::string& semantic) const;
  std::size_t vertex_count() const;
  // Attribute `semantic`: `comps` floats per vertex (of at least `comps` in the
  // bitstream), integers normalised as the primitive's accessor says (glTF 2.0 section
  // 3.11). The accessor's count must be the decoded vertex count (the extension's
  // "accessors": they "must match the decompressed data").
  std::vector<float> attribute(const std::string& semantic, int comps) const;
  // The decoded faces as a triangle list (three vertex indices each).
  std::vector<std::uint32_t> triangles() const;

private:
  const tinygltf::Model& model_;
  const tinygltf::Primitive& p_;
  std::string where_;
  const GltfFail& fail_;
  std::unique_ptr<draco::Mesh> mesh_;
  std::vector<std::pair<std::string, int>> ids_; // glTF semantic -> Draco unique attribute id
};

} // namespace relray::scene::detail
