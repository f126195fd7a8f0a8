// Internal to the scene module: glTF materials and textures turned into relray's
// (glTF 2.0 section 3.9): Lambert reflection of the base colour, emission on top of it,
// textures with their UV set and KHR_texture_transform, COLOR_0 multiplying the base colour.
#pragma once

#include "document.h"

#include <map>
#include <utility>
#include <vector>

namespace relray::scene::detail::gltf {

class Materials {
public:
  Materials(Document& doc, Scene& scene) : doc_(doc), scene_(scene) {}

  // The scene's material index for glTF material `index` (-1: glTF's default material) on
  // a primitive with (`vertex_colours`) or without COLOR_0; made on first use. `where` is
  // the primitive's JSON path.
  int material(int index, bool vertex_colours, const std::string& where);

private:
  MaterialDesc make(int index, bool vertex_colours, const std::string& where);
  // A material's texture reference (index, UV set, transform); the texture decoded on
  // first use. `where`: the textureInfo's JSON path.
  TextureRef texture(const tinygltf::TextureInfo& info, const std::string& where);
  int decoded_texture(int index, const std::string& where);

  Document& doc_;
  Scene& scene_;
  std::map<std::pair<int, bool>, int> material_of_; // (glTF material, vertex colours) -> scene's
  std::map<int, int> texture_of_;                   // glTF texture -> scene's
};

} // namespace relray::scene::detail::gltf
