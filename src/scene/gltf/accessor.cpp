#include "accessor.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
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

// A checked view of one accessor's elements: element i, component k as a double
// (normalized integers mapped to [0, 1] or [-1, 1] as glTF 2.0 section 3.11 says).
class View {
public:
  View(const tinygltf::Model& m, int index, const std::string& where, std::initializer_list<int> want_components,
       std::initializer_list<int> component_types, const GltfFail& fail) {
    const std::string ap = "accessors[" + std::to_string(index) + "]";
    if (index < 0 || std::size_t(index) >= m.accessors.size())
      fail(where, "accessor index " + std::to_string(index) + " out of range (the file has " +
                      num(m.accessors.size()) + " accessors)");
    const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
    if (a.sparse.isSparse) fail(ap, "sparse accessors are not supported");
    bool type_ok = false;
    for (int t : component_types)
      type_ok = type_ok || t == a.componentType;
    comps_ = type_components(a.type);
    bool comps_ok = false;
    for (int c : want_components)
      comps_ok = comps_ok || c == comps_;
    if (!type_ok || !comps_ok)
      fail(ap, "unexpected accessor type for " + where + " (component type " +
                   std::to_string(a.componentType) + ", " + std::to_string(comps_) + " components)");
    type_ = a.componentType;
    normalized_ = a.normalized;
    count_ = a.count;
    if (a.bufferView < 0 || std::size_t(a.bufferView) >= m.bufferViews.size())
      fail(ap + ".bufferView", "buffer view index " + std::to_string(a.bufferView) +
                                   " out of range (the file has " + num(m.bufferViews.size()) +
                                   " buffer views)");
    const tinygltf::BufferView& bv = m.bufferViews[std::size_t(a.bufferView)];
    const std::string bp = "bufferViews[" + std::to_string(a.bufferView) + "]";
    if (bv.buffer < 0 || std::size_t(bv.buffer) >= m.buffers.size())
      fail(bp + ".buffer", "buffer index " + std::to_string(bv.buffer) + " out of range (the file has " +
                               num(m.buffers.size()) + " buffers)");
    const std::vector<unsigned char>& buf = m.buffers[std::size_t(bv.buffer)].data;
    if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset)
      fail(bp, "the buffer view (offset " + num(bv.byteOffset) + ", length " + num(bv.byteLength) +
                   ") lies beyond its buffer of " + num(buf.size()) + " bytes");
    const std::size_t elem = std::size_t(component_bytes(type_)) * std::size_t(comps_);
    stride_ = bv.byteStride == 0 ? elem : bv.byteStride;
    if (stride_ < elem) fail(bp + ".byteStride", "the stride is smaller than one element");
    // The last element ends at byteOffset + stride (count - 1) + elem (section 3.6.2.4).
    const std::size_t len = bv.byteLength;
    if (count_ == 0) fail(ap + ".count", "expected at least one element");
    if (a.byteOffset > len || count_ - 1 > (len - a.byteOffset) / stride_ ||
        a.byteOffset + stride_ * (count_ - 1) + elem > len)
      fail(ap, "the accessor (offset " + num(a.byteOffset) + ", " + num(count_) + " elements of " +
                   num(elem) + " bytes, stride " + num(stride_) + ") reaches beyond its buffer view of " +
                   num(len) + " bytes");
    base_ = buf.data() + bv.byteOffset + a.byteOffset;
  }

  std::size_t count() const { return count_; }
  int components() const { return comps_; }
  double get(std::size_t i, int k) const {
    const unsigned char* p = base_ + i * stride_ + std::size_t(k * component_bytes(type_));
    switch (type_) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized_ ? *p / 255.0 : *p;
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
    default:
      return 0.0;
    }
  }
  std::uint32_t index(std::size_t i) const { return std::uint32_t(get(i, 0)); }

private:
  const unsigned char* base_ = nullptr;
  std::size_t count_ = 0, stride_ = 0;
  int type_ = 0, comps_ = 0;
  bool normalized_ = false;
};

} // namespace

std::vector<double> read_values(const tinygltf::Model& model, int index, const std::string& where,
                                std::initializer_list<int> components, std::initializer_list<int> component_types,
                                int& got, const GltfFail& fail) {
  const View v(model, index, where, components, component_types, fail);
  got = v.components();
  std::vector<double> out(v.count() * std::size_t(got));
  for (std::size_t i = 0; i < v.count(); ++i)
    for (int k = 0; k < got; ++k)
      out[i * std::size_t(got) + std::size_t(k)] = v.get(i, k);
  return out;
}

bool read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& p, const std::string& where,
                    MeshPrimitive& out, const GltfFail& fail, const GltfWarn& warn) {
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE || mode == TINYGLTF_MODE_LINE_LOOP ||
      mode == TINYGLTF_MODE_LINE_STRIP) {
    warn("points and lines are skipped: only triangles are rendered");
    return false;
  }
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN)
    fail(where + ".mode", "unknown primitive mode " + std::to_string(mode));
  const auto pos = p.attributes.find("POSITION");
  if (pos == p.attributes.end()) fail(where + ".attributes", "missing POSITION");
  const View vp(model, pos->second, where + ".attributes.POSITION", {3}, {TINYGLTF_COMPONENT_TYPE_FLOAT}, fail);
  const std::size_t nv = vp.count();
  if (nv > std::numeric_limits<std::uint32_t>::max()) fail(where, "too many vertices");
  out.positions.resize(3 * nv + 1, 0.0f); // + 1: Embree's 16-byte load of the last vertex
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) {
      const double x = vp.get(i, k);
      if (!std::isfinite(x))
        fail("accessors[" + std::to_string(pos->second) + "]",
             "vertex " + num(i) + " of " + where + " has a non-finite position (" + std::to_string(x) + ")");
      out.positions[3 * i + std::size_t(k)] = float(x);
    }
  if (const auto n = p.attributes.find("NORMAL"); n != p.attributes.end()) {
    const View vn(model, n->second, where + ".attributes.NORMAL", {3}, {TINYGLTF_COMPONENT_TYPE_FLOAT}, fail);
    if (vn.count() != nv) fail(where + ".attributes.NORMAL", "expected as many normals as positions");
    out.normals.resize(3 * nv);
    for (std::size_t i = 0; i < nv; ++i) {
      double v[3] = {vn.get(i, 0), vn.get(i, 1), vn.get(i, 2)};
      const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      // A zero or non-finite normal cannot shade: that vertex falls back on the face's
      // geometric normal (a zero vector marks it; shading tests for it).
      for (int k = 0; k < 3; ++k)
        out.normals[3 * i + std::size_t(k)] = len > 0.0 && std::isfinite(len) ? float(v[k] / len) : 0.0f;
    }
  }
  // Texture coordinates: float, or normalised unsigned byte or short (glTF 2.0 section
  // 3.7.2.1); a non-finite one is looked up at 0.
  const auto read_uv = [&](const char* name, std::vector<float>& uv) {
    const auto t = p.attributes.find(name);
    if (t == p.attributes.end()) return;
    const std::string ap = where + ".attributes." + name;
    const View vt(model, t->second, ap, {2},
                  {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                  fail);
    if (vt.count() != nv) fail(ap, "expected as many texture coordinates as positions");
    uv.resize(2 * nv);
    for (std::size_t i = 0; i < nv; ++i)
      for (int k = 0; k < 2; ++k) {
        const double x = vt.get(i, k);
        uv[2 * i + std::size_t(k)] = std::isfinite(x) ? float(x) : 0.0f;
      }
  };
  read_uv("TEXCOORD_0", out.uv0);
  read_uv("TEXCOORD_1", out.uv1);
  // Vertex colours: linear RGB or RGBA (alpha, like every alpha, ignored), float or
  // normalised unsigned byte or short (section 3.7.2.1); they multiply the base colour
  // (section 3.9.2). Clamped to [0, 1], the range the spec allows.
  if (const auto c = p.attributes.find("COLOR_0"); c != p.attributes.end()) {
    const std::string ap = where + ".attributes.COLOR_0";
    const View vc(model, c->second, ap, {3, 4},
                  {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                  fail);
    if (vc.count() != nv) fail(ap, "expected as many colours as positions");
    out.colours.resize(3 * nv);
    for (std::size_t i = 0; i < nv; ++i)
      for (int k = 0; k < 3; ++k) {
        const double x = vc.get(i, k);
        out.colours[3 * i + std::size_t(k)] = x >= 0.0 ? float(std::min(x, 1.0)) : 0.0f; // NaN -> 0
      }
  }
  // The vertex sequence: the indices, or 0 .. nv - 1 (section 3.7.2.1).
  std::vector<std::uint32_t> seq;
  if (p.indices >= 0) {
    const View vi(model, p.indices, where + ".indices", {1},
                  {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                  fail);
    seq.resize(vi.count());
    for (std::size_t i = 0; i < vi.count(); ++i) {
      seq[i] = vi.index(i);
      if (seq[i] >= nv)
        fail(where + ".indices", "index " + std::to_string(seq[i]) + " (element " + num(i) +
                                     ") out of range: the primitive has " + num(nv) + " vertices");
    }
  } else {
    seq.resize(nv);
    for (std::size_t i = 0; i < nv; ++i)
      seq[i] = std::uint32_t(i);
  }
  // Triangles from the sequence (section 3.7.2.1): lists by threes, strips with every
  // other triangle reversed so that all keep the strip's winding, fans around vertex 0.
  auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    out.indices.push_back(a);
    out.indices.push_back(b);
    out.indices.push_back(c);
  };
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (seq.size() % 3 != 0)
      fail(where, "a triangle list of " + num(seq.size()) + " vertices (not a multiple of 3)");
    out.indices = std::move(seq);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t i = 0; i + 2 < seq.size(); ++i)
      add(seq[i], seq[i + 1 + i % 2], seq[i + 2 - i % 2]);
  } else {
    for (std::size_t i = 1; i + 1 < seq.size(); ++i)
      add(seq[i], seq[i + 1], seq[0]);
  }
  if (out.indices.empty()) fail(where, "the primitive has no triangle");
  return true;
}

} // namespace relray::scene::detail
