#include "view.h"

#include "relray/util/memory_limit.h"

#include <tiny_gltf.h>

#include <cstring>
#include <limits>

namespace relray::scene::detail {

namespace {

std::string num(std::size_t v) { return std::to_string(v); }

int component_bytes(int type) {
  switch (type) {
  case TINYGLTF_COMPONENT_TYPE_BYTE:
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
    return 1;
  case TINYGLTF_COMPONENT_TYPE_SHORT:
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
    return 2;
  case TINYGLTF_COMPONENT_TYPE_INT:
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
  case TINYGLTF_COMPONENT_TYPE_FLOAT:
    return 4;
  default:
    return 0;
  }
}

int type_components(int type) {
  switch (type) {
  case TINYGLTF_TYPE_SCALAR:
    return 1;
  case TINYGLTF_TYPE_VEC2:
    return 2;
  case TINYGLTF_TYPE_VEC3:
    return 3;
  case TINYGLTF_TYPE_VEC4:
    return 4;
  default:
    return 0;
  }
}

const char* type_name(int type) {
  switch (type) {
  case TINYGLTF_COMPONENT_TYPE_BYTE:
    return "BYTE";
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
    return "UNSIGNED_BYTE";
  case TINYGLTF_COMPONENT_TYPE_SHORT:
    return "SHORT";
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
    return "UNSIGNED_SHORT";
  case TINYGLTF_COMPONENT_TYPE_INT:
    return "INT";
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    return "UNSIGNED_INT";
  case TINYGLTF_COMPONENT_TYPE_FLOAT:
    return "FLOAT";
  default:
    return "unknown";
  }
}

std::string type_label(int components) {
  return components == 1 ? "SCALAR" : "VEC" + std::to_string(components);
}

std::string describe(int type, bool normalized) {
  return std::string(type_name(type)) +
         (normalized && type != TINYGLTF_COMPONENT_TYPE_FLOAT ? " normalized" : "");
}

} // namespace

View::View(const tinygltf::Model& m, int index, const std::string& where,
           std::initializer_list<int> want_components, const std::vector<ComponentType>& types,
           const GltfFail& fail) {
  const std::string ap = "accessors[" + std::to_string(index) + "]";
  if (index < 0 || std::size_t(index) >= m.accessors.size())
    fail(where, "accessor index " + std::to_string(index) + " out of range (the file has " +
                    num(m.accessors.size()) + " accessors)");
  const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
  type_ = a.componentType;
  normalized_ = a.normalized && type_ != TINYGLTF_COMPONENT_TYPE_FLOAT;
  comps_ = type_components(a.type);
  bool type_ok = false, comps_ok = false;
  std::string allowed;
  for (const ComponentType& t : types) {
    const bool norm = t.normalized && t.type != TINYGLTF_COMPONENT_TYPE_FLOAT;
    type_ok = type_ok || (t.type == type_ && norm == normalized_);
    allowed += (allowed.empty() ? "" : ", ") + describe(t.type, t.normalized);
  }
  for (int c : want_components)
    comps_ok = comps_ok || c == comps_;
  if (!comps_ok) {
    std::string want;
    for (int c : want_components)
      want += (want.empty() ? "" : " or ") + type_label(c);
    fail(ap + ".type", "expected " + want + " for " + where + ", got " +
                           (comps_ ? type_label(comps_) : "type " + std::to_string(a.type)));
  }
  if (!type_ok)
    fail(ap + ".componentType", "expected " + allowed + " for " + where + ", got " +
                                    describe(type_, normalized_) + " (" + std::to_string(type_) + ")");
  bytes_ = component_bytes(type_);
  count_ = a.count;
  if (count_ == 0) fail(ap + ".count", "expected at least one element");
  const std::size_t elem = std::size_t(bytes_) * std::size_t(comps_);
  if (a.bufferView >= 0) {
    if (std::size_t(a.bufferView) >= m.bufferViews.size())
      fail(ap + ".bufferView", "buffer view index " + std::to_string(a.bufferView) +
                                   " out of range (the file has " + num(m.bufferViews.size()) +
                                   " buffer views)");
    const tinygltf::BufferView& bv = m.bufferViews[std::size_t(a.bufferView)];
    const std::string bp = "bufferViews[" + std::to_string(a.bufferView) + "]";
    stride_ = bv.byteStride == 0 ? elem : bv.byteStride;
    if (stride_ < elem) fail(bp + ".byteStride", "the stride is smaller than one element");
    // The last element ends at byteOffset + stride (count - 1) + elem (section 3.6.2.4).
    const std::size_t len = bv.byteLength;
    if (a.byteOffset > len || count_ - 1 > (len - a.byteOffset) / stride_ ||
        a.byteOffset + stride_ * (count_ - 1) + elem > len)
      fail(ap, "the accessor (offset " + num(a.byteOffset) + ", " + num(count_) + " elements of " +
                   num(elem) + " bytes, stride " + num(stride_) + ") reaches beyond its buffer view of " +
                   num(len) + " bytes");
    base_ = view_bytes(m, a.bufferView, 0, len, bp, fail) + a.byteOffset;
  }
  // Sparse accessors, and those without a buffer view (every element zero, section
  // 3.6.2.3), are decoded into memory: their count is then not bounded by any buffer's
  // size, so it is bounded by memory before allocating.
  if (a.bufferView < 0 || a.sparse.isSparse) {
    const std::uint64_t need = std::uint64_t(count_) * std::uint64_t(comps_) * sizeof(double);
    const util::MemoryLimit lim = util::available_memory();
    if (count_ > std::numeric_limits<std::uint32_t>::max() || (lim.bytes != 0 && need > lim.bytes))
      fail(ap + ".count", num(count_) + " elements need " + util::format_bytes(need) +
                              (lim.bytes ? ", more than the " + util::format_bytes(lim.bytes) +
                                               " available (" + lim.source + ")"
                                         : ""));
    dense_.assign(count_ * std::size_t(comps_), 0.0);
    if (base_)
      for (std::size_t i = 0; i < count_; ++i)
        for (int k = 0; k < comps_; ++k)
          dense_[i * std::size_t(comps_) + std::size_t(k)] =
              decode(base_ + i * stride_ + std::size_t(k) * std::size_t(bytes_));
    if (a.sparse.isSparse) read_sparse(m, a.sparse, ap, fail);
  }
}

double View::decode(const unsigned char* p) const {
  switch (type_) {
  case TINYGLTF_COMPONENT_TYPE_FLOAT: {
    float f;
    std::memcpy(&f, p, 4);
    return f;
  }
  case TINYGLTF_COMPONENT_TYPE_BYTE: {
    const double c = double(std::int8_t(*p));
    return normalized_ ? std::max(c / 127.0, -1.0) : c;
  }
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
    return normalized_ ? *p / 255.0 : *p;
  case TINYGLTF_COMPONENT_TYPE_SHORT: {
    std::int16_t v;
    std::memcpy(&v, p, 2);
    return normalized_ ? std::max(v / 32767.0, -1.0) : v;
  }
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
    std::uint16_t v;
    std::memcpy(&v, p, 2);
    return normalized_ ? v / 65535.0 : v;
  }
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
  }
  case TINYGLTF_COMPONENT_TYPE_INT: {
    std::int32_t v;
    std::memcpy(&v, p, 4);
    return v;
  }
  default:
    return 0.0; // not reached: the constructor admits only the types above
  }
}

const unsigned char* View::view_bytes(const tinygltf::Model& m, int bvi, std::size_t offset,
                                      std::size_t length, const std::string& what,
                                      const GltfFail& fail) const {
  if (bvi < 0 || std::size_t(bvi) >= m.bufferViews.size())
    fail(what, "buffer view index " + std::to_string(bvi) + " out of range (the file has " +
                   num(m.bufferViews.size()) + " buffer views)");
  const tinygltf::BufferView& bv = m.bufferViews[std::size_t(bvi)];
  const std::string bp = "bufferViews[" + std::to_string(bvi) + "]";
  if (bv.buffer < 0 || std::size_t(bv.buffer) >= m.buffers.size())
    fail(bp + ".buffer", "buffer index " + std::to_string(bv.buffer) + " out of range (the file has " +
                             num(m.buffers.size()) + " buffers)");
  const std::vector<unsigned char>& buf = m.buffers[std::size_t(bv.buffer)].data;
  if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset)
    fail(bp, "the buffer view (offset " + num(bv.byteOffset) + ", length " + num(bv.byteLength) +
                 ") lies beyond its buffer of " + num(buf.size()) + " bytes");
  if (offset > bv.byteLength || length > bv.byteLength - offset)
    fail(what, "bytes " + num(offset) + " to " + num(offset + length) + " lie beyond buffer view " +
                   std::to_string(bvi) + " of " + num(bv.byteLength) + " bytes");
  return buf.data() + bv.byteOffset + offset;
}

// Sparse substitution (glTF 2.0 section 3.6.2.3): `count` strictly increasing indices of
// the elements to replace, and as many tightly packed values of the accessor's type.
void View::read_sparse(const tinygltf::Model& m, const Sparse& s, const std::string& ap,
                       const GltfFail& fail) {
  const std::string sp = ap + ".sparse";
  if (s.count < 1 || std::size_t(s.count) > count_)
    fail(sp + ".count",
         "expected 1 to " + num(count_) + " (the accessor's count), got " + std::to_string(s.count));
  const std::size_t n = std::size_t(s.count);
  const int it = s.indices.componentType;
  if (it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    fail(sp + ".indices.componentType",
         "expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, got " + std::to_string(it));
  if (s.indices.byteOffset < 0) fail(sp + ".indices.byteOffset", "expected an offset >= 0");
  if (s.values.byteOffset < 0) fail(sp + ".values.byteOffset", "expected an offset >= 0");
  const std::size_t ib = std::size_t(component_bytes(it));
  const std::size_t elem = std::size_t(bytes_) * std::size_t(comps_);
  const unsigned char* idx =
      view_bytes(m, s.indices.bufferView, std::size_t(s.indices.byteOffset), n * ib, sp + ".indices", fail);
  const unsigned char* val =
      view_bytes(m, s.values.bufferView, std::size_t(s.values.byteOffset), n * elem, sp + ".values", fail);
  std::uint64_t prev = 0;
  for (std::size_t j = 0; j < n; ++j) {
    std::uint32_t i = 0;
    if (ib == 1) {
      i = idx[j];
    } else if (ib == 2) {
      std::uint16_t v;
      std::memcpy(&v, idx + 2 * j, 2);
      i = v;
    } else {
      std::memcpy(&i, idx + 4 * j, 4);
    }
    if (i >= count_)
      fail(sp + ".indices", "index " + std::to_string(i) + " (element " + num(j) +
                                ") out of range: the accessor has " + num(count_) + " elements");
    if (j > 0 && i <= prev)
      fail(sp + ".indices", "expected strictly increasing indices, got " + std::to_string(i) + " after " +
                                std::to_string(prev) + " (element " + num(j) + ")");
    prev = i;
    for (int k = 0; k < comps_; ++k)
      dense_[std::size_t(i) * std::size_t(comps_) + std::size_t(k)] =
          decode(val + j * elem + std::size_t(k) * std::size_t(bytes_));
  }
}

} // namespace relray::scene::detail
