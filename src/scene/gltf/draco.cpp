#include "draco.h"

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <limits>
#include <new>

namespace relray::scene::detail {

namespace {

std::string num(std::size_t v) { return std::to_string(v); }

// glTF's int-to-float mapping of a normalised integer of Draco type `t` (glTF 2.0 section
// 3.11; Draco's own divides signed values by their maximum without the clamp at -1).
double normalise(double c, draco::DataType t) {
  switch (t) {
  case draco::DT_INT8:
    return std::max(c / 127.0, -1.0);
  case draco::DT_UINT8:
    return c / 255.0;
  case draco::DT_INT16:
    return std::max(c / 32767.0, -1.0);
  case draco::DT_UINT16:
    return c / 65535.0;
  default:
    return c; // floats, and 32-bit integers, which glTF never normalises
  }
}

} // namespace

DracoPrimitive::DracoPrimitive(const tinygltf::Model& model, const tinygltf::Primitive& p,
                               const tinygltf::Value& ext, const std::string& where, const GltfFail& fail)
    : model_(model), p_(p), where_(where), fail_(fail) {
  const std::string ep = where + ".extensions.KHR_draco_mesh_compression";
  if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Get("bufferView").IsInt() || !ext.Has("attributes") ||
      !ext.Get("attributes").IsObject())
    fail(ep, "expected {\"bufferView\": index, \"attributes\": {name: Draco attribute id, ...}}");
  const tinygltf::Value& at = ext.Get("attributes");
  for (const std::string& name : at.Keys()) {
    const tinygltf::Value& id = at.Get(name);
    if (!id.IsInt() || id.GetNumberAsInt() < 0)
      fail(ep + ".attributes." + name, "expected a Draco attribute id (an integer >= 0)");
    // The extension's attributes are a subset of the primitive's (its "attributes").
    if (p.attributes.find(name) == p.attributes.end())
      fail(ep + ".attributes." + name, "the primitive has no attribute " + name);
    ids_.emplace_back(name, id.GetNumberAsInt());
  }
  const int bvi = ext.Get("bufferView").GetNumberAsInt();
  const std::string bp = ep + ".bufferView";
  if (bvi < 0 || std::size_t(bvi) >= model.bufferViews.size())
    fail(bp, "buffer view index " + std::to_string(bvi) + " out of range (the file has " +
                 num(model.bufferViews.size()) + " buffer views)");
  const tinygltf::BufferView& bv = model.bufferViews[std::size_t(bvi)];
  if (bv.buffer < 0 || std::size_t(bv.buffer) >= model.buffers.size())
    fail("bufferViews[" + std::to_string(bvi) + "].buffer", "buffer index " + std::to_string(bv.buffer) +
                                                                " out of range (the file has " +
                                                                num(model.buffers.size()) + " buffers)");
  const std::vector<unsigned char>& buf = model.buffers[std::size_t(bv.buffer)].data;
  if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset)
    fail("bufferViews[" + std::to_string(bvi) + "]",
         "the buffer view (offset " + num(bv.byteOffset) + ", length " + num(bv.byteLength) +
             ") lies beyond its buffer of " + num(buf.size()) + " bytes");
  draco::DecoderBuffer in;
  in.Init(reinterpret_cast<const char*>(buf.data() + bv.byteOffset), bv.byteLength);
  draco::Decoder decoder;
  try {
    auto decoded = decoder.DecodeMeshFromBuffer(&in);
    if (!decoded.ok())
      fail(bp, "the Draco bitstream does not decode: " + decoded.status().error_msg_string());
    mesh_ = std::move(decoded).value();
  } catch (const std::bad_alloc&) {
    // A corrupt bitstream can claim any number of points.
    fail(bp, "the Draco bitstream does not decode: out of memory");
  } catch (const std::length_error&) {
    fail(bp, "the Draco bitstream does not decode: a length beyond any buffer");
  }
  if (!mesh_ || mesh_->num_points() == 0 || mesh_->num_faces() == 0)
    fail(bp, "the Draco bitstream holds no triangle mesh");
  if (p.indices >= 0) {
    if (std::size_t(p.indices) >= model.accessors.size())
      fail(where + ".indices", "accessor index " + std::to_string(p.indices) +
                                   " out of range (the file has " + num(model.accessors.size()) +
                                   " accessors)");
    const std::size_t n = model.accessors[std::size_t(p.indices)].count;
    if (n != 3 * std::size_t(mesh_->num_faces()))
      fail("accessors[" + std::to_string(p.indices) + "].count",
           "expected " + num(3 * std::size_t(mesh_->num_faces())) + " (the Draco mesh's " +
               num(mesh_->num_faces()) + " triangles), got " + num(n));
  }
}

DracoPrimitive::~DracoPrimitive() = default;

bool DracoPrimitive::has(const std::string& semantic) const {
  return std::any_of(ids_.begin(), ids_.end(), [&](const auto& e) { return e.first == semantic; });
}

std::size_t DracoPrimitive::vertex_count() const { return mesh_->num_points(); }

std::vector<float> DracoPrimitive::attribute(const std::string& semantic, int comps) const {
  const auto it = std::find_if(ids_.begin(), ids_.end(), [&](const auto& e) { return e.first == semantic; });
  const std::string ap = where_ + ".extensions.KHR_draco_mesh_compression.attributes." + semantic;
  const int ai = mesh_->GetAttributeIdByUniqueId(std::uint32_t(it->second));
  if (ai < 0) fail_(ap, "the Draco bitstream has no attribute of id " + std::to_string(it->second));
  draco::PointAttribute* a = mesh_->attribute(ai);
  if (a->num_components() < comps)
    fail_(ap, "expected at least " + std::to_string(comps) + " components, the Draco attribute has " +
                  std::to_string(int(a->num_components())));
  const int acc = p_.attributes.at(semantic);
  if (acc < 0 || std::size_t(acc) >= model_.accessors.size())
    fail_(where_ + ".attributes." + semantic, "accessor index " + std::to_string(acc) +
                                                  " out of range (the file has " +
                                                  num(model_.accessors.size()) + " accessors)");
  const tinygltf::Accessor& gacc = model_.accessors[std::size_t(acc)];
  const std::size_t nv = mesh_->num_points();
  if (gacc.count != nv)
    fail_("accessors[" + std::to_string(acc) + "].count", "expected " + num(nv) +
                                                              " (the Draco mesh's vertices for " + semantic +
                                                              "), got " + num(gacc.count));
  // Raw values from Draco, normalised here by glTF's rule when the accessor (or the
  // bitstream) says the integers are normalised.
  const bool normalized = gacc.normalized || a->normalized();
  const draco::DataType type = a->data_type();
  a->set_normalized(false);
  std::vector<float> out(nv * std::size_t(comps));
  double v[4];
  for (std::size_t i = 0; i < nv; ++i) {
    const draco::AttributeValueIndex avi = a->mapped_index(draco::PointIndex(std::uint32_t(i)));
    if (avi.value() >= a->size() || !a->ConvertValue<double>(avi, std::int8_t(comps), v))
      fail_(ap, "vertex " + num(i) + " has no value in the Draco attribute");
    for (int k = 0; k < comps; ++k)
      out[i * std::size_t(comps) + std::size_t(k)] = float(normalized ? normalise(v[k], type) : v[k]);
  }
  return out;
}

std::vector<std::uint32_t> DracoPrimitive::triangles() const {
  std::vector<std::uint32_t> seq;
  seq.reserve(3 * std::size_t(mesh_->num_faces()));
  for (draco::FaceIndex f(0); f < mesh_->num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      seq.push_back(mesh_->face(f)[k].value()); // checked against the vertex count by the caller
  return seq;
}

} // namespace relray::scene::detail
