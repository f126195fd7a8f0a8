// Texture lookups for glTF materials: UV sets and vertex colours interpolated at a hit, and bilinear
// filtering of a decoded texture with its sampler's wrap modes (glTF 2.0 spec, section 3.8.4).
#pragma once

#include "relray/geometry/ray.h"
#include "relray/scene/mesh.h"
#include "relray/scene/scene.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace relray::render {

// Texture coordinates of set `set` (0: TEXCOORD_0, 1: TEXCOORD_1) at the hit (barycentric
// interpolation of the triangle's vertices); (0, 0) when the primitive has none.
glm::dvec2 hit_uv(const geometry::Hit& hit, int set);
inline glm::dvec2 hit_uv0(const geometry::Hit& hit) { return hit_uv(hit, 0); }

// COLOR_0 at the hit (linear RGB, interpolated like the UVs); (1, 1, 1) when the primitive
// has none (glTF 2.0 section 3.9.2: a missing COLOR_0 multiplies by 1).
glm::dvec3 hit_colour(const geometry::Hit& hit);

// Bilinear lookup of linear RGB at texture coordinates uv: texel centres at
// ((i + 0.5) / width, (j + 0.5) / height), row j = 0 the image's top row (glTF's UV origin
// is the top-left corner), neighbours beyond the edge by the wrap modes.
glm::dvec3 sample_bilinear(const scene::TextureDesc& texture, const glm::dvec2& uv);

// A texture as a material uses it: the texel at the hit, looked up at the reference's UV
// set after its KHR_texture_transform (scene::TextureRef).
struct BoundTexture {
  scene::TexturePtr texture; // null: none
  scene::TextureRef ref;
  glm::dvec3 at(const geometry::Hit& hit) const;
};

// A glTF colour per hit: factor x texel x (when vertex_colours) COLOR_0.
struct HitColour {
  glm::dvec3 factor{1.0};
  BoundTexture texture;
  bool vertex_colours = false;
  glm::dvec3 at(const geometry::Hit& hit) const;
};

} // namespace relray::render
