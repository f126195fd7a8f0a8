#include "extensions.h"

#include "relray/util/message_text.h"

#include <array>
#include <string_view>

namespace relray::scene::detail::gltf {

namespace {

// What relray reads (each extension's section in docs/scene-format.md). KHR_texture_basisu
// only through the fallback `source` PNG or JPEG of each texture (materials.cpp).
constexpr std::array<std::string_view, 9> kImplemented = {
    "KHR_mesh_quantization",   "KHR_draco_mesh_compression", "EXT_meshopt_compression",
    "KHR_meshopt_compression", "KHR_texture_transform",      "KHR_materials_emissive_strength",
    "EXT_mesh_gpu_instancing", "KHR_lights_punctual",        "KHR_texture_basisu"};

// The names of array `key` of `j`, each checked to be a string.
std::vector<std::string> names(const nlohmann::json& j, const char* key, const GltfFail& fail) {
  std::vector<std::string> out;
  const auto a = j.find(key);
  if (a == j.end()) return out;
  if (!a->is_array()) fail(key, "expected an array of extension names");
  for (std::size_t i = 0; i < a->size(); ++i) {
    if (!(*a)[i].is_string())
      fail(std::string(key) + "[" + std::to_string(i) + "]", "expected an extension name (a string)");
    out.push_back((*a)[i].get<std::string>());
  }
  return out;
}

} // namespace

bool implemented_extension(const std::string& name) {
  for (std::string_view e : kImplemented)
    if (e == name) return true;
  return false;
}

void check_extensions(const nlohmann::json& j, const GltfFail& fail, const GltfWarn& warn) {
  const std::vector<std::string> required = names(j, "extensionsRequired", fail);
  for (std::size_t i = 0; i < required.size(); ++i) {
    const std::string& e = required[i];
    const std::string where = "extensionsRequired[" + std::to_string(i) + "]";
    if (!implemented_extension(e))
      fail(where,
           "the file requires the extension " + util::printable(e) + ", which relray does not implement");
    if (e != "KHR_texture_basisu") continue;
    // Required basisu means that some texture may have only a KTX2 image; relray reads
    // the file only if every such texture still names a fallback `source`.
    const auto t = j.find("textures");
    if (t == j.end() || !t->is_array()) continue;
    for (std::size_t k = 0; k < t->size(); ++k) {
      const nlohmann::json& tex = (*t)[k];
      if (!tex.is_object() || !tex.contains("extensions") || !tex["extensions"].is_object() ||
          !tex["extensions"].contains("KHR_texture_basisu") || tex.contains("source"))
        continue;
      fail("textures[" + std::to_string(k) + "]",
           "the file requires KHR_texture_basisu and this texture has only a KTX2 image, which relray cannot "
           "decode, and no fallback \"source\" (PNG or JPEG)");
    }
  }
  for (const std::string& e : names(j, "extensionsUsed", fail))
    if (!implemented_extension(e)) warn(util::printable(e));
}

nlohmann::json to_json(const tinygltf::Value& v) {
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsInt()) return v.GetNumberAsInt();
  if (v.IsNumber()) return v.GetNumberAsDouble();
  if (v.IsString()) return v.Get<std::string>();
  if (v.IsArray()) {
    nlohmann::json out = nlohmann::json::array();
    for (int i = 0; i < int(v.ArrayLen()); ++i)
      out.push_back(to_json(v.Get(i)));
    return out;
  }
  if (v.IsObject()) {
    nlohmann::json out = nlohmann::json::object();
    for (const std::string& k : v.Keys())
      out[k] = to_json(v.Get(k));
    return out;
  }
  return nullptr;
}

nlohmann::json relray_extra(const tinygltf::Value& extras, const char* key) {
  if (!extras.IsObject() || !extras.Has("relray")) return nullptr;
  const tinygltf::Value& r = extras.Get("relray");
  if (!r.IsObject() || !r.Has(key)) return nullptr;
  return to_json(r.Get(key));
}

} // namespace relray::scene::detail::gltf
