#include "accessor.h"

#include "draco.h"
#include "view.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

namespace relray::scene::detail {

namespace {

std::string num(std::size_t v) { return std::to_string(v); }

constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE, kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
              kShort = TINYGLTF_COMPONENT_TYPE_SHORT, kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
              kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

// The component types each attribute allows: core glTF 2.0 (section 3.7.2.1) plus
// KHR_mesh_quantization's table (integer positions and texture coordinates, normalised or
// not, and normalised signed normals); COLOR_0 is core only (the extension adds none).
const std::vector<ComponentType> kPositionTypes = {{kFloat, false}, {kByte, false},   {kByte, true},
                                                   {kUByte, false}, {kUByte, true},   {kShort, false},
                                                   {kShort, true},  {kUShort, false}, {kUShort, true}};
const std::vector<ComponentType> kNormalTypes = {{kFloat, false}, {kByte, true}, {kShort, true}};
const std::vector<ComponentType> kTexcoordTypes = kPositionTypes;
const std::vector<ComponentType> kColourTypes = {{kFloat, false}, {kUByte, true}, {kUShort, true}};
const std::vector<ComponentType> kIndexTypes = {{kUByte, false}, {kUShort, false}, {kUInt, false}};

// The accessor of attribute `name` read into `out` (`comps` floats per vertex, the first
// `comps` of the accessor's), or nothing when the primitive has no such attribute.
void read_attribute(const tinygltf::Model& model, const tinygltf::Primitive& p, const char* name,
                    const std::string& where, std::initializer_list<int> components,
                    const std::vector<ComponentType>& types, int comps, std::size_t nv,
                    std::vector<float>& out, const GltfFail& fail) {
  const auto a = p.attributes.find(name);
  if (a == p.attributes.end()) return;
  const std::string ap = where + ".attributes." + name;
  const View v(model, a->second, ap, components, types, fail);
  if (nv != 0 && v.count() != nv)
    fail(ap, "expected as many elements as POSITION has (" + num(nv) + "), got " + num(v.count()));
  out.resize(std::size_t(comps) * v.count());
  for (std::size_t i = 0; i < v.count(); ++i)
    for (int k = 0; k < comps; ++k)
      out[std::size_t(comps) * i + std::size_t(k)] = float(v.get(i, k));
}

} // namespace

std::vector<double> read_values(const tinygltf::Model& model, int index, const std::string& where,
                                std::initializer_list<int> components,
                                std::initializer_list<int> component_types, int& got, const GltfFail& fail) {
  // Integer types here are the normalised ones (EXT_mesh_gpu_instancing's rotations).
  std::vector<ComponentType> types;
  for (int t : component_types)
    types.push_back({t, t != kFloat});
  const View v(model, index, where, components, types, fail);
  got = v.components();
  std::vector<double> out(v.count() * std::size_t(got));
  for (std::size_t i = 0; i < v.count(); ++i)
    for (int k = 0; k < got; ++k)
      out[i * std::size_t(got) + std::size_t(k)] = v.get(i, k);
  return out;
}

bool read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& p, const std::string& where,
                    MeshPrimitive& out, const GltfFail& fail, const GltfWarn& warn) {
  int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE || mode == TINYGLTF_MODE_LINE_LOOP ||
      mode == TINYGLTF_MODE_LINE_STRIP) {
    warn("points and lines are skipped: only triangles are rendered");
    return false;
  }
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN)
    fail(where + ".mode", "unknown primitive mode " + std::to_string(mode));
  if (p.attributes.find("POSITION") == p.attributes.end()) fail(where + ".attributes", "missing POSITION");
  // The vertex sequence: the indices, or 0 .. nv - 1 (section 3.7.2.1).
  std::vector<std::uint32_t> seq;
  const std::string pos_where = "accessors[" + std::to_string(p.attributes.at("POSITION")) + "]";
  std::unique_ptr<DracoPrimitive> draco;
  if (const auto d = p.extensions.find("KHR_draco_mesh_compression"); d != p.extensions.end()) {
    // The extension's attributes and the indices come from the Draco bitstream, decoded
    // first (draco.h); the primitive's other attributes are read as usual. Draco decodes
    // to triangles for both modes the extension allows.
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP)
      fail(where + ".mode", "expected TRIANGLES (4) or TRIANGLE_STRIP (5) for a KHR_draco_mesh_compression "
                            "primitive, got " +
                                std::to_string(mode));
    draco = std::make_unique<DracoPrimitive>(model, p, d->second, where, fail);
    mode = TINYGLTF_MODE_TRIANGLES;
  }
  const auto attribute = [&](const char* name, std::initializer_list<int> components,
                             const std::vector<ComponentType>& types, int comps, std::size_t n,
                             std::vector<float>& v) {
    if (draco && draco->has(name))
      v = draco->attribute(name, comps);
    else
      read_attribute(model, p, name, where, components, types, comps, n, v, fail);
  };
  attribute("POSITION", {3}, kPositionTypes, 3, draco ? draco->vertex_count() : 0, out.positions);
  const std::size_t n = out.positions.size() / 3;
  attribute("NORMAL", {3}, kNormalTypes, 3, n, out.normals);
  attribute("TEXCOORD_0", {2}, kTexcoordTypes, 2, n, out.uv0);
  attribute("TEXCOORD_1", {2}, kTexcoordTypes, 2, n, out.uv1);
  attribute("COLOR_0", {3, 4}, kColourTypes, 3, n, out.colours);
  if (draco) {
    seq = draco->triangles();
  } else if (p.indices >= 0) {
    const View vi(model, p.indices, where + ".indices", {1}, kIndexTypes, fail);
    seq.resize(vi.count());
    for (std::size_t i = 0; i < vi.count(); ++i)
      seq[i] = vi.index(i);
  } else {
    seq.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      seq[i] = std::uint32_t(i);
  }
  const std::size_t nv = out.positions.size() / 3;
  if (nv > std::numeric_limits<std::uint32_t>::max()) fail(where, "too many vertices");
  for (std::size_t i = 0; i < 3 * nv; ++i)
    if (!std::isfinite(out.positions[i]))
      fail(pos_where, "vertex " + num(i / 3) + " of " + where + " has a non-finite position (" +
                          std::to_string(out.positions[i]) + ")");
  out.positions.push_back(0.0f); // Embree's 16-byte load of the last vertex
  // A zero or non-finite normal cannot shade: that vertex falls back on the face's
  // geometric normal (a zero vector marks it; shading tests for it). Quantised normals
  // are not unit length either (KHR_mesh_quantization): all are normalised here.
  for (std::size_t i = 0; i < out.normals.size(); i += 3) {
    const double v[3] = {out.normals[i], out.normals[i + 1], out.normals[i + 2]};
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k)
      out.normals[i + std::size_t(k)] = len > 0.0 && std::isfinite(len) ? float(v[k] / len) : 0.0f;
  }
  // A non-finite texture coordinate is looked up at 0.
  for (std::vector<float>* uv : {&out.uv0, &out.uv1})
    for (float& x : *uv)
      x = std::isfinite(x) ? x : 0.0f;
  // Vertex colours: linear RGB or RGBA (alpha, like every alpha, ignored); they multiply
  // the base colour (section 3.9.2). Clamped to [0, 1], the range the spec allows.
  for (float& x : out.colours)
    x = x >= 0.0f ? std::min(x, 1.0f) : 0.0f; // NaN -> 0
  for (std::size_t i = 0; i < seq.size(); ++i)
    if (seq[i] >= nv)
      fail(where + ".indices", "index " + std::to_string(seq[i]) + " (element " + num(i) +
                                   ") out of range: the primitive has " + num(nv) + " vertices");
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
