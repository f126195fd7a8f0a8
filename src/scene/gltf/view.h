// Internal to the scene module: one glTF accessor's elements, every byte read checked
// against its buffer view and buffer (glTF 2.0 spec, section 3.6.2), sparse accessors
// (section 3.6.2.3) and accessors without a buffer view (all zeros) included.
#pragma once

#include "accessor.h"

#include <tiny_gltf.h>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace relray::scene::detail {

// A component type an attribute allows, normalised or not (KHR_mesh_quantization's table
// lists the pairs; core glTF 2.0 section 3.7.2.1 the float and normalised ones).
struct ComponentType {
  int type;        // TINYGLTF_COMPONENT_TYPE_*
  bool normalized; // for FLOAT: ignored
};

class View {
public:
  // Accessor `index` (named by `where`, the JSON path that refers to it), of one of
  // `want_components` components per element and one of `types`; `fail` (which throws)
  // otherwise, or when any element lies outside its buffer view or buffer.
  View(const tinygltf::Model& m, int index, const std::string& where,
       std::initializer_list<int> want_components, const std::vector<ComponentType>& types,
       const GltfFail& fail);

  std::size_t count() const { return count_; }
  int components() const { return comps_; }
  // Element i, component k as a double: integers as they are, normalised ones mapped to
  // [0, 1] or [-1, 1] (glTF 2.0 section 3.11: f = max(c / 127.0, -1.0) for BYTE, ...).
  double get(std::size_t i, int k) const {
    if (!dense_.empty()) return dense_[i * std::size_t(comps_) + std::size_t(k)];
    return decode(base_ + i * stride_ + std::size_t(k) * std::size_t(bytes_));
  }
  std::uint32_t index(std::size_t i) const { return std::uint32_t(get(i, 0)); }

private:
  double decode(const unsigned char* p) const;
  // The bytes [offset, offset + length) of buffer view `bv`, checked against its buffer.
  const unsigned char* view_bytes(const tinygltf::Model& m, int bv, std::size_t offset, std::size_t length,
                                  const std::string& what, const GltfFail& fail) const;
  using Sparse = decltype(tinygltf::Accessor::sparse);
  void read_sparse(const tinygltf::Model& m, const Sparse& s, const std::string& ap, const GltfFail& fail);

  const unsigned char* base_ = nullptr;
  std::size_t count_ = 0, stride_ = 0;
  int type_ = 0, comps_ = 0, bytes_ = 0;
  bool normalized_ = false;
  std::vector<double> dense_; // sparse or bufferless accessors: every element, decoded
};

} // namespace relray::scene::detail
