#include "meshopt.h"

#include "meshopt_v1.h"

#include <meshoptimizer.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace relray::scene::detail::gltf {

namespace {

std::string num(std::size_t v) { return std::to_string(v); }

std::string hex_byte(unsigned char c) {
  const char* d = "0123456789abcdef";
  return std::string("0x") + d[c >> 4] + d[c & 15];
}

// A non-negative integer member of an extension object (`fallback` when absent).
std::size_t member(const tinygltf::Value& v, const char* key, const std::string& ep, bool required,
                   std::size_t fallback, const GltfFail& fail) {
  if (!v.Has(key)) {
    if (required) fail(ep, std::string("expected \"") + key + "\"");
    return fallback;
  }
  const tinygltf::Value& x = v.Get(key);
  const double d = x.IsNumber() ? x.GetNumberAsDouble() : -1.0;
  if (!(d >= 0.0 && d <= 9.0e15 && d == std::floor(d))) fail(ep + "." + key, "expected an integer >= 0");
  return std::size_t(d);
}

std::string text_member(const tinygltf::Value& v, const char* key, const std::string& ep,
                        const char* fallback, const GltfFail& fail) {
  if (!v.Has(key)) {
    if (!fallback) fail(ep, std::string("expected \"") + key + "\"");
    return fallback;
  }
  if (!v.Get(key).IsString()) fail(ep + "." + key, "expected a string");
  return v.Get(key).Get<std::string>();
}

struct Decoded {
  std::size_t view;
  std::vector<unsigned char> bytes;
};

// One compressed view decoded (the validity rules of the extensions' "JSON schema
// updates", checked before meshoptimizer's decoders, which assert them).
Decoded decode_view(const tinygltf::Model& m, std::size_t vi, const tinygltf::Value& e, const std::string& ep,
                    bool khr, const GltfFail& fail) {
  const tinygltf::BufferView& bv = m.bufferViews[vi];
  if (!e.IsObject()) fail(ep, "expected an object");
  const std::size_t buffer = member(e, "buffer", ep, true, 0, fail);
  const std::size_t offset = member(e, "byteOffset", ep, false, 0, fail);
  const std::size_t length = member(e, "byteLength", ep, true, 0, fail);
  const std::size_t stride = member(e, "byteStride", ep, true, 0, fail);
  const std::size_t count = member(e, "count", ep, true, 0, fail);
  const std::string mode = text_member(e, "mode", ep, nullptr, fail);
  const std::string filter = text_member(e, "filter", ep, "NONE", fail);
  if (buffer >= m.buffers.size())
    fail(ep + ".buffer", "buffer index " + num(buffer) + " out of range (the file has " +
                             num(m.buffers.size()) + " buffers)");
  const std::vector<unsigned char>& src = m.buffers[buffer].data;
  if (offset > src.size() || length > src.size() - offset)
    fail(ep, "the compressed bytes (offset " + num(offset) + ", length " + num(length) +
                 ") lie beyond buffer " + num(buffer) + " of " + num(src.size()) + " bytes");
  if (count == 0 || stride == 0 || count > bv.byteLength / stride || count * stride != bv.byteLength)
    fail(ep, "expected count x byteStride (" + num(count) + " x " + num(stride) +
                 ") to be the view's byteLength " + num(bv.byteLength));
  // The decoded bytes go to the view's own range of its buffer, checked before allocating.
  if (bv.buffer < 0 || std::size_t(bv.buffer) >= m.buffers.size())
    fail(ep.substr(0, ep.find(".extensions")) + ".buffer", "buffer index " + std::to_string(bv.buffer) +
                                                               " out of range (the file has " +
                                                               num(m.buffers.size()) + " buffers)");
  const std::size_t dst = m.buffers[std::size_t(bv.buffer)].data.size();
  if (bv.byteOffset > dst || bv.byteLength > dst - bv.byteOffset)
    fail(ep.substr(0, ep.find(".extensions")), "the buffer view (offset " + num(bv.byteOffset) + ", length " +
                                                   num(bv.byteLength) + ") lies beyond its buffer of " +
                                                   num(dst) + " bytes");
  const unsigned char* in = src.data() + offset;
  Decoded d{vi, std::vector<unsigned char>(bv.byteLength)};
  int rc = 0;
  if (mode == "ATTRIBUTES") {
    if (stride % 4 != 0 || stride > 256)
      fail(ep + ".byteStride", "expected a multiple of 4 up to 256 for ATTRIBUTES");
    // Header 0xa0: version 0, EXT's only one, decoded by meshoptimizer; 0xa1: KHR's
    // version 1, newer than Debian bookworm's meshoptimizer 0.18, decoded by meshopt_v1.h.
    const int version = length > 0 && (in[0] & 0xF0) == 0xA0 ? in[0] & 0x0F : -1;
    if (version == 1 && khr) {
      const std::string why = decode_meshopt_attributes_v1(d.bytes.data(), count, stride, in, length);
      if (!why.empty()) fail(ep, "the version-1 ATTRIBUTES bitstream does not decode: " + why);
    } else {
      if (version > 0)
        fail(ep, "the attribute bitstream is version " + std::to_string(version) + " (header byte " +
                     hex_byte(in[0]) + "), expected version 0" +
                     (khr ? " or 1" : " (EXT_meshopt_compression's only)"));
      rc = meshopt_decodeVertexBuffer(d.bytes.data(), count, stride, in, length);
    }
  } else if (mode == "TRIANGLES" || mode == "INDICES") {
    if (stride != 2 && stride != 4) fail(ep + ".byteStride", "expected 2 or 4 for " + mode);
    if (filter != "NONE") fail(ep + ".filter", "expected NONE (or none) for " + mode);
    if (mode == "TRIANGLES" && count % 3 != 0) fail(ep + ".count", "expected a multiple of 3 for TRIANGLES");
    rc = mode == "TRIANGLES" ? meshopt_decodeIndexBuffer(d.bytes.data(), count, stride, in, length)
                             : meshopt_decodeIndexSequence(d.bytes.data(), count, stride, in, length);
  } else {
    fail(ep + ".mode", "expected ATTRIBUTES, TRIANGLES or INDICES, got \"" + mode + "\"");
  }
  if (rc != 0)
    fail(ep, "the " + mode + " bitstream does not decode (meshoptimizer error " + std::to_string(rc) + ")");
  // Filters (Appendix B of both), applied in place after the attribute decoder.
  if (filter == "OCTAHEDRAL") {
    if (stride != 4 && stride != 8) fail(ep + ".byteStride", "expected 4 or 8 for the OCTAHEDRAL filter");
    meshopt_decodeFilterOct(d.bytes.data(), count, stride);
  } else if (filter == "QUATERNION") {
    if (stride != 8) fail(ep + ".byteStride", "expected 8 for the QUATERNION filter");
    meshopt_decodeFilterQuat(d.bytes.data(), count, stride);
  } else if (filter == "EXPONENTIAL") {
    if (stride % 4 != 0) fail(ep + ".byteStride", "expected a multiple of 4 for the EXPONENTIAL filter");
    meshopt_decodeFilterExp(d.bytes.data(), count, stride);
  } else if (filter == "COLOR" && khr) {
    if (stride != 4 && stride != 8) fail(ep + ".byteStride", "expected 4 or 8 for the COLOR filter");
    decode_meshopt_filter_color(d.bytes.data(), count, stride);
  } else if (filter != "NONE") {
    fail(ep + ".filter", std::string("expected NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL") +
                             (khr ? " or COLOR" : " (or COLOR for KHR_meshopt_compression)") + ", got \"" +
                             filter + "\"");
  }
  return d;
}

} // namespace

bool meshopt_fallback(const nlohmann::json& b) {
  if (!b.is_object() || !b.contains("extensions") || !b["extensions"].is_object()) return false;
  for (const char* name : kMeshoptExtensions) {
    const auto e = b["extensions"].find(name);
    if (e != b["extensions"].end() && e->is_object() && e->value("fallback", false) == true) return true;
  }
  return false;
}

void decode_meshopt(tinygltf::Model& model, const GltfFail& fail) {
  // Every view is decoded before any is written: a view's compressed source may lie in a
  // buffer that another view decodes into.
  std::vector<Decoded> out;
  for (std::size_t vi = 0; vi < model.bufferViews.size(); ++vi) {
    const tinygltf::BufferView& bv = model.bufferViews[vi];
    const auto ext = bv.extensions.find(kMeshoptExtensions[0]),
               khr = bv.extensions.find(kMeshoptExtensions[1]);
    const std::string vp = "bufferViews[" + num(vi) + "]";
    if (ext != bv.extensions.end() && khr != bv.extensions.end())
      fail(vp + ".extensions", "expected EXT_meshopt_compression or KHR_meshopt_compression, not both");
    const bool is_khr = khr != bv.extensions.end();
    if (ext == bv.extensions.end() && !is_khr) continue;
    const tinygltf::Value& e = is_khr ? khr->second : ext->second;
    out.push_back(
        decode_view(model, vi, e, vp + ".extensions." + kMeshoptExtensions[is_khr ? 1 : 0], is_khr, fail));
  }
  for (Decoded& d : out) { // (the ranges were checked by decode_view)
    const tinygltf::BufferView& bv = model.bufferViews[d.view];
    std::memcpy(model.buffers[std::size_t(bv.buffer)].data.data() + bv.byteOffset, d.bytes.data(),
                d.bytes.size());
  }
}

} // namespace relray::scene::detail::gltf
