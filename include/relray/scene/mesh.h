// Triangle meshes and textures loaded from glTF files (docs/scene-format.md, "gltf"): the
// data a `gltf` object's instances refer to. The arrays are in the single precision Embree
// traces in, so that geometry can hand them to Embree without a copy; they are shared
// (shared_ptr) by the scene, the Embree geometry and the shading that interpolates them.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

namespace relray::scene {

// One glTF primitive in TRIANGLES form (strips and fans converted), in the mesh's own
// coordinates. Invariants: every index < vertex_count(); positions finite.
struct MeshPrimitive {
  // x, y, z per vertex, then one padding float: Embree reads the last vertex with a
  // 16-byte load (../DEPENDENCIES: vertex buffers need padding).
  std::vector<float> positions;
  std::vector<float> normals;         // x, y, z per vertex (unit), or empty: geometric normals
  std::vector<float> uv0;             // u, v per vertex (TEXCOORD_0), or empty
  std::vector<float> uv1;             // u, v per vertex (TEXCOORD_1), or empty
  std::vector<float> colours;         // linear r, g, b per vertex (COLOR_0; alpha dropped), or empty
  std::vector<std::uint32_t> indices; // three per triangle
  int material = -1;                  // index into Scene::materials
  // glTF's doubleSided (default false): a single-sided primitive is not seen from behind
  // by camera rays (glTF 2.0 section 3.9.5: back faces culled; the front is the side its
  // counter-clockwise winding faces, reversed under a mirroring transform). Shadow rays
  // see both sides: a closed mesh still shadows itself from within.
  bool double_sided = true;
  std::size_t vertex_count() const { return positions.size() / 3; }
  std::size_t triangle_count() const { return indices.size() / 3; }
};

// A glTF mesh: its primitives, one Embree geometry each, in one Embree scene that every
// node using the mesh instances.
struct MeshDesc {
  std::string name;
  std::vector<MeshPrimitive> primitives;
  std::size_t triangle_count() const {
    std::size_t n = 0;
    for (const MeshPrimitive& p : primitives)
      n += p.triangle_count();
    return n;
  }
};

using MeshPtr = std::shared_ptr<const MeshDesc>;

// A node that places a mesh: the mesh and its mesh-to-world matrix (the object's transform
// times the node's world matrix). Its determinant is non-zero.
struct InstanceDesc {
  int mesh = -1; // index into Scene::meshes
  glm::dmat4 transform{1.0};
  std::string node; // the node's name or "nodes[i]", for relray info
};

// A decoded texture: linear RGB (the sRGB transfer of base colour and emissive images
// undone), row-major from the image's top row, sampled bilinearly with its wrap modes.
struct TextureDesc {
  enum class Wrap { Repeat, ClampToEdge, MirroredRepeat };
  std::string name;
  int width = 0, height = 0; // >= 1
  std::vector<float> rgb;    // 3 per texel
  Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
};

using TexturePtr = std::shared_ptr<const TextureDesc>;

} // namespace relray::scene
