// Internal to the scene module: a glTF primitive's accessors read into a MeshPrimitive,
// every access checked against its buffer view and buffer (glTF 2.0 spec, section 3.6).
#pragma once

#include "relray/scene/mesh.h"

#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

namespace tinygltf {
class Model;
struct Primitive;
} // namespace tinygltf

namespace relray::scene::detail {

using GltfFail = std::function<void(const std::string& where, const std::string& what)>; // must throw
using GltfWarn = std::function<void(const std::string& what)>;

// Reads positions, normals, UV 0 and 1, COLOR_0 and the triangles (strips and fans converted) of `p`:
// from its accessors (KHR_mesh_quantization's component types and sparse accessors
// included, view.h) or, for a KHR_draco_mesh_compression primitive, from its Draco
// bitstream (draco.h). Returns false, after one warning, for points and lines. `where` is
// the primitive's glTF JSON path ("meshes[0].primitives[1]").
bool read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& p, const std::string& where,
                    MeshPrimitive& out, const GltfFail& fail, const GltfWarn& warn);

// The elements of accessor `index` as doubles, `components` per element (one of
// `components`' allowed counts, returned in `got`), normalised integers mapped to [0, 1] or
// [-1, 1] (glTF 2.0 section 3.11); for EXT_mesh_gpu_instancing's TRS columns and the like.
// The integer types of `component_types` must be normalised (as EXT_mesh_gpu_instancing's
// rotations are). `where` is the JSON path that names the accessor.
std::vector<double> read_values(const tinygltf::Model& model, int index, const std::string& where,
                                std::initializer_list<int> components,
                                std::initializer_list<int> component_types, int& got, const GltfFail& fail);

} // namespace relray::scene::detail
