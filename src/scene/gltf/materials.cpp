#include "materials.h"

#include "../sections.h"
#include "extensions.h"
#include "relray/spectral/rgb_upsampling.h"
#include "relray/spectral/spectrum.h"
#include "relray/util/memory_limit.h"
#include "relray/util/message_text.h"

#include <algorithm>
#include <cmath>
#include <new>

namespace relray::scene::detail::gltf {

namespace {

// sRGB transfer decoded (IEC 61966-2-1): glTF base colour and emissive textures are sRGB
// (glTF 2.0 section 3.9.2 and 3.9.3).
float srgb_to_linear(double c) {
  return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

// A number of an extension object, or `fallback` when absent; false when present but not a
// finite number.
bool ext_number(const tinygltf::Value& v, const char* key, double& out) {
  if (!v.Has(key)) return true;
  const tinygltf::Value& x = v.Get(key);
  if (!x.IsNumber()) return false;
  out = x.GetNumberAsDouble();
  return std::isfinite(out);
}
bool ext_pair(const tinygltf::Value& v, const char* key, double out[2]) {
  if (!v.Has(key)) return true;
  const tinygltf::Value& a = v.Get(key);
  if (!a.IsArray() || a.ArrayLen() != 2) return false;
  for (int k = 0; k < 2; ++k) {
    if (!a.Get(k).IsNumber()) return false;
    out[k] = a.Get(k).GetNumberAsDouble();
    if (!std::isfinite(out[k])) return false;
  }
  return true;
}

} // namespace

int Materials::material(int index, bool vertex_colours, const std::string& where) {
  if (index >= 0)
    doc_.checked(index, doc_.model().materials.size(), where + ".material", "material", "materials");
  const auto key = std::make_pair(index, vertex_colours);
  if (auto it = material_of_.find(key); it != material_of_.end()) return it->second;
  MaterialDesc m = make(index, vertex_colours, where);
  const int idx = int(scene_.materials.size());
  scene_.materials.push_back(std::move(m));
  material_of_.emplace(key, idx);
  return idx;
}

MaterialDesc Materials::make(int index, bool vertex_colours, const std::string& where) {
  MaterialDesc m;
  m.vertex_colours = vertex_colours;
  const std::string suffix = vertex_colours ? " (vertex colours)" : "";
  if (index < 0) { // glTF's default material: base colour 1 (glTF 2.0 spec, section 3.9.6)
    m.name = doc_.request().object_name + "/default" + suffix;
    m.spectrum.smooth = std::make_shared<spectral::ConstantSpectrum>(1.0);
    (void)where;
    return m;
  }
  const tinygltf::Material& gm = doc_.model().materials[std::size_t(index)];
  const std::string mp = "materials[" + std::to_string(index) + "]";
  const std::string name = gm.name.empty() ? mp : util::printable(gm.name);
  m.name = doc_.request().object_name + "/" + name + suffix;
  const auto& pbr = gm.pbrMetallicRoughness;

  // What relray's Lambert model leaves out, one warning line per kind naming the materials.
  if (pbr.metallicFactor != 0.0 || pbr.metallicRoughnessTexture.index >= 0)
    doc_.warn("metallic is ignored: rendered as Lambert", name);
  if (pbr.roughnessFactor != 1.0 || pbr.metallicRoughnessTexture.index >= 0)
    doc_.warn("roughness is ignored: rendered as Lambert", name);
  if (gm.normalTexture.index >= 0) doc_.warn("normal maps are ignored", name);
  if (gm.occlusionTexture.index >= 0) doc_.warn("occlusion maps are ignored", name);
  if (gm.alphaMode != "OPAQUE" && !gm.alphaMode.empty())
    doc_.warn("alpha modes are ignored: rendered opaque", name + " (" + gm.alphaMode + ")");
  // (An extension the file lists in extensionsUsed has its own warning line already.)
  const std::vector<std::string>& used = doc_.model().extensionsUsed;
  for (const auto& [ext, value] : gm.extensions)
    if (ext != "KHR_materials_emissive_strength" && std::find(used.begin(), used.end(), ext) == used.end())
      doc_.warn("material extensions are ignored", ext);

  // Base colour: factor x texture x COLOR_0 (glTF 2.0 section 3.9.2).
  glm::dvec3 base(1.0);
  for (std::size_t k = 0; k < 3 && k < pbr.baseColorFactor.size(); ++k)
    base[int(k)] = pbr.baseColorFactor[k];
  for (int k = 0; k < 3; ++k)
    if (!(base[k] >= 0.0 && base[k] <= 1.0))
      doc_.fail(mp + ".pbrMetallicRoughness.baseColorFactor", "expected values in [0, 1]");
  m.factor = base;
  m.texture = texture(pbr.baseColorTexture, mp + ".pbrMetallicRoughness.baseColorTexture");
  // The base colour upsampled to a reflectance spectrum (spectral/rgb_upsampling.h): once
  // here when constant; per hit otherwise (factor x texel x vertex colour, render/shading).
  if (m.per_hit_colour())
    m.spectrum.smooth = std::make_shared<spectral::ConstantSpectrum>(1.0);
  else
    m.spectrum.smooth =
        std::make_shared<spectral::RgbReflectanceSpectrum>(spectral::fit_rgb_reflectance(base), base);

  // Emission on top (glTF 2.0 section 3.9.3): emissiveFactor x emissiveTexture x
  // emissiveStrength (KHR_materials_emissive_strength), in units of the object's
  // emissive_luminance (cd/m^2 of a colour of luminance 1 at strength 1).
  glm::dvec3 emissive(0.0);
  for (std::size_t k = 0; k < 3 && k < gm.emissiveFactor.size(); ++k)
    emissive[int(k)] = gm.emissiveFactor[k];
  for (int k = 0; k < 3; ++k)
    if (!(emissive[k] >= 0.0 && emissive[k] <= 1.0) || !std::isfinite(emissive[k]))
      doc_.fail(mp + ".emissiveFactor", "expected values in [0, 1]");
  double strength = 1.0;
  if (auto it = gm.extensions.find("KHR_materials_emissive_strength"); it != gm.extensions.end())
    if (!it->second.IsObject() || !ext_number(it->second, "emissiveStrength", strength) || !(strength >= 0.0))
      doc_.fail(mp + ".extensions.KHR_materials_emissive_strength.emissiveStrength",
                "expected a number >= 0");
  const double luminance = doc_.request().emissive_luminance * strength;
  if (emissive != glm::dvec3(0.0) && luminance > 0.0) {
    SurfaceEmission e;
    e.factor = emissive;
    e.luminance = luminance;
    e.texture = texture(gm.emissiveTexture, mp + ".emissiveTexture");
    // Without a texture the colour is upsampled once (an rgb emitter's spectrum, of
    // luminance `luminance` x Y(factor)); with one, per hit (render/shading).
    if (!e.texture.used()) e.spectrum.smooth = spectral::rgb_radiance_spectrum(emissive * luminance);
    m.emission = std::move(e);
  }
  // A material `relray export` wrote keeps its relray material in extras.relray.material
  // (docs/export.md): with the object's "relray_extras": true, its spectrum (and type and
  // scale) replace the base colour's upsampling, so that a round trip is exact in colour.
  if (doc_.request().relray_extras && !m.per_hit_colour()) {
    const nlohmann::json x = relray_extra(gm.extras, "material");
    if (!x.is_null()) {
      const GltfRequest& req = doc_.request();
      const Context ctx(doc_.context().file() + ": " + req.path + ": " + req.file.string(), {},
                        req.file.parent_path());
      MaterialDesc r =
          std::move(parse_materials(ctx, nlohmann::json{{"material", x}}, mp + ".extras.relray").front());
      m.type = r.type;
      m.spectrum = std::move(r.spectrum);
      m.scale = r.scale;
      m.json = std::move(r.json);
      m.emission.reset(); // an emitter's radiance is its spectrum; glTF's emissive only mirrors it
    }
  }
  return m;
}

TextureRef Materials::texture(const tinygltf::TextureInfo& info, const std::string& where) {
  TextureRef ref;
  if (info.index < 0) return ref;
  ref.texture = decoded_texture(info.index, where + ".index");
  int texcoord = info.texCoord;
  if (auto it = info.extensions.find("KHR_texture_transform"); it != info.extensions.end()) {
    // KHR_texture_transform: uv' = T(offset) R(rotation) S(scale) uv, rotation counter-
    // clockwise in the image (u' = u cos r + v sin r, v' = v cos r - u sin r, as the
    // extension's matrix applies it with v down), and texCoord overriding the textureInfo's.
    const tinygltf::Value& v = it->second;
    const std::string tp = where + ".extensions.KHR_texture_transform";
    double offset[2] = {0, 0}, scale[2] = {1, 1}, rotation = 0;
    if (!v.IsObject() || !ext_pair(v, "offset", offset) || !ext_pair(v, "scale", scale) ||
        !ext_number(v, "rotation", rotation))
      doc_.fail(tp, "expected offset and scale as two finite numbers each and a finite rotation");
    if (v.Has("texCoord")) {
      if (!v.Get("texCoord").IsInt() || v.Get("texCoord").GetNumberAsInt() < 0)
        doc_.fail(tp + ".texCoord", "expected an integer >= 0");
      texcoord = v.Get("texCoord").GetNumberAsInt();
    }
    const double c = std::cos(rotation), s = std::sin(rotation);
    ref.transformed = true;
    ref.m[0] = scale[0] * c;  // du'/du
    ref.m[1] = -scale[0] * s; // dv'/du
    ref.m[2] = scale[1] * s;  // du'/dv
    ref.m[3] = scale[1] * c;  // dv'/dv
    ref.m[4] = offset[0];
    ref.m[5] = offset[1];
  }
  if (texcoord < 0) doc_.fail(where + ".texCoord", "expected an integer >= 0");
  if (texcoord > 1) {
    doc_.warn("texture coordinate sets beyond TEXCOORD_1 are not read: TEXCOORD_0 is used",
              "TEXCOORD_" + std::to_string(texcoord));
    texcoord = 0;
  }
  ref.texcoord = texcoord;
  return ref;
}

int Materials::decoded_texture(int index, const std::string& where) {
  if (auto it = texture_of_.find(index); it != texture_of_.end()) return it->second;
  const tinygltf::Model& model = doc_.model();
  const tinygltf::Texture& t =
      model.textures[doc_.checked(index, model.textures.size(), where, "texture", "textures")];
  const std::string xp = "textures[" + std::to_string(index) + "]";
  // The texture's image: `source`, the PNG or JPEG every loader reads. Texture-source
  // extensions (KHR_texture_basisu, EXT_texture_webp, ...) name other images that relray
  // cannot decode; their `source` is the fallback the spec provides for such loaders.
  if (t.source < 0) {
    std::string ext;
    for (const auto& [name, value] : t.extensions)
      ext += (ext.empty() ? "" : ", ") + name;
    doc_.fail(xp, ext.empty() ? std::string("the texture has no source image")
                              : "the texture has only an image for " + ext +
                                    ", which relray cannot decode, and no fallback \"source\" (PNG or JPEG)");
  }
  for (const auto& [name, value] : t.extensions)
    doc_.warn("texture-source extensions are not decoded: their fallback images are used", name);
  const DecodedImage& im = doc_.image(t.source, xp + ".source");
  const tinygltf::Image& gi = model.images[std::size_t(t.source)];
  const std::string ip = "images[" + std::to_string(t.source) + "]";
  auto tex = std::make_shared<TextureDesc>();
  // The image's glTF name, else its URI (tinygltf's uri is the placeholder document.cpp
  // gave an external image), else its JSON path.
  const std::string image_name = doc_.image_name(t.source);
  tex->name = !gi.name.empty()     ? gi.name
              : image_name.empty() ? ip
                                   : image_name.substr(1, image_name.size() - 2);
  tex->width = im.width;
  tex->height = im.height;
  const std::size_t texels = std::size_t(im.width) * std::size_t(im.height);
  try {
    tex->rgb.resize(3 * texels);
  } catch (const std::bad_alloc&) {
    // The texture's own failure, with its size (main's catch-all would blame the render's
    // resolution and AOVs).
    doc_.fail(ip, "out of memory while making the linear RGB texture of " +
                      image_label(image_name, im.width, im.height, im.channels, im.bits) + ": it needs " +
                      util::format_bytes(std::uint64_t(texels) * 12));
  }
  const std::size_t bytes_per = std::size_t(im.bits / 8);
  const double full = im.bits == 8 ? 255.0 : 65535.0;
  for (std::size_t i = 0; i < texels; ++i)
    for (int k = 0; k < 3; ++k) {
      // Grey images (one or two channels: grey, grey + alpha) give grey texels.
      const std::size_t c = std::size_t(im.channels >= 3 ? k : 0);
      const std::size_t at = (i * std::size_t(im.channels) + c) * bytes_per;
      const double v = bytes_per == 1 ? im.data[at] : (im.data[at] | (im.data[at + 1] << 8));
      tex->rgb[3 * i + std::size_t(k)] = srgb_to_linear(v / full);
    }
  if (t.sampler >= 0) {
    const tinygltf::Sampler& s =
        model
            .samplers[doc_.checked(t.sampler, model.samplers.size(), xp + ".sampler", "sampler", "samplers")];
    auto wrap = [](int w) {
      return w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? TextureDesc::Wrap::ClampToEdge
             : w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? TextureDesc::Wrap::MirroredRepeat
                                                          : TextureDesc::Wrap::Repeat;
    };
    tex->wrap_s = wrap(s.wrapS);
    tex->wrap_t = wrap(s.wrapT);
  }
  const int idx = int(scene_.textures.size());
  scene_.textures.push_back(std::move(tex));
  texture_of_.emplace(index, idx);
  return idx;
}

} // namespace relray::scene::detail::gltf
