// glTF 2.0 through Debian's shared tinygltf (2.7, built with stb_image and nlohmann-json:
// no implementation macros here, ../DEPENDENCIES). tinygltf parses the JSON, the GLB
// container and the images; everything it hands over is checked here before use (indices
// against their arrays, accessors against their buffer views and buffers, positions
// finite), so that a malformed file gives one line naming it and never reads out of bounds.
#include "gltf_loader.h"

#include "gltf_accessor.h"
#include "relray/scene/limits.h"
#include "relray/scene/message_text.h"
#include "relray/spectral/rgb_upsampling.h"
#include "relray/spectral/spectrum.h"
#include "text_file.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <set>

namespace relray::scene::detail {

namespace {

// sRGB transfer decoded (IEC 61966-2-1): glTF base colour and emissive textures are sRGB.
float srgb_to_linear(double c) {
  return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

// File access for tinygltf: bounded reads of regular files only (like the scene file
// itself), no shell expansion of names, and no writing.
bool fs_exists(const std::string& name, void*) {
  std::error_code ec;
  return std::filesystem::is_regular_file(name, ec);
}
std::string fs_expand(const std::string& name, void*) { return name; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& name, void*) {
  std::string bytes;
  const std::string why = read_text_file(name, kMaxInputFileBytes, bytes);
  if (!why.empty()) {
    if (err) *err += "cannot read \"" + name + "\": " + why;
    return false;
  }
  out->assign(bytes.begin(), bytes.end());
  return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not supported";
  return false;
}

// Image decoding for tinygltf: its own loader (stb_image), but only on bytes that lie in
// their buffer. tinygltf 2.7 hands an image's buffer view to the decoder without checking
// the view against its buffer (ParseImage in tiny_gltf.h checks only the indices), so a
// view longer than its buffer made stb_image read past it (found by fuzz/gltf_loader).
// `model` is the model being parsed: its buffers and views are read before its images.
bool load_checked_image(tinygltf::Image* image, const int index, std::string* err, std::string* warn,
                        int width, int height, const unsigned char* bytes, int size, void* model) {
  if (image->bufferView >= 0) {
    const tinygltf::Model& m = *static_cast<const tinygltf::Model*>(model);
    // (tinygltf has checked both indices before the call; checked again, as everything it hands over.)
    const auto fail = [&](const std::string& what) {
      if (err) *err += "images[" + std::to_string(index) + "]: " + what;
      return false;
    };
    if (std::size_t(image->bufferView) >= m.bufferViews.size()) return fail("buffer view out of range");
    const tinygltf::BufferView& bv = m.bufferViews[std::size_t(image->bufferView)];
    if (bv.buffer < 0 || std::size_t(bv.buffer) >= m.buffers.size()) return fail("buffer out of range");
    const std::size_t n = m.buffers[std::size_t(bv.buffer)].data.size();
    if (bv.byteOffset > n || bv.byteLength > n - bv.byteOffset || size < 0 ||
        std::size_t(size) != bv.byteLength)
      return fail("its buffer view (offset " + std::to_string(bv.byteOffset) + ", length " +
                  std::to_string(bv.byteLength) + ") lies beyond its buffer of " + std::to_string(n) +
                  " bytes");
  }
  // tinygltf's default: no options (RGBA, as without a custom loader).
  return tinygltf::LoadImageData(image, index, err, warn, width, height, bytes, size, nullptr);
}

// One line out of tinygltf's messages (they may hold several, and any byte).
std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
    s.pop_back();
  for (std::size_t i = 0; (i = s.find('\n', i)) != std::string::npos;)
    s.replace(i, 1, "; ");
  return printable(s);
}

class Loader {
public:
  Loader(const Context& ctx, const GltfRequest& req, Scene& scene, ObjectDesc& obj)
      : ctx_(ctx), req_(req), scene_(scene), obj_(obj) {}

  void run() {
    parse();
    const int si = choose_scene();
    // Materials and meshes are made when first used by a node of the chosen scene.
    material_of_.assign(model_.materials.size(), -1);
    mesh_of_.assign(model_.meshes.size(), -1);
    texture_of_.assign(model_.textures.size(), -1);
    std::set<int> on_path;
    for (std::size_t i = 0; i < model_.scenes[std::size_t(si)].nodes.size(); ++i)
      visit(model_.scenes[std::size_t(si)].nodes[i], req_.transform, on_path,
            "scenes[" + std::to_string(si) + "].nodes[" + std::to_string(i) + "]");
    if (obj_.instances.empty()) fail("", "the scene has no mesh with triangles");
    warn_once();
  }

private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    ctx_.fail(req_.path, req_.file.string() + ": " + (where.empty() ? "" : where + ": ") + what);
  }
  void warn(const std::string& what) { warnings_.insert(what); }
  void warn_once() {
    for (const std::string& w : warnings_)
      scene_.warnings.push_back(req_.file.string() + ": " + w);
  }

  void parse() {
    std::string bytes;
    const std::string why = read_text_file(req_.file, kMaxInputFileBytes, bytes);
    if (!why.empty()) fail("", "cannot open the glTF file: " + why);
    tinygltf::TinyGLTF gltf;
    tinygltf::FsCallbacks fs{&fs_exists, &fs_expand, &fs_read, &fs_write, nullptr};
    gltf.SetFsCallbacks(fs);
    gltf.SetImageLoader(&load_checked_image, &model_);
    std::string err, warn;
    const std::string base = req_.file.parent_path().string();
    bool ok;
    // A binary glTF starts with the magic "glTF" (glTF 2.0 spec, section 4.4.3.1).
    if (bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0) {
      ok = gltf.LoadBinaryFromMemory(&model_, &err, &warn,
                                     reinterpret_cast<const unsigned char*>(bytes.data()),
                                     unsigned(bytes.size()), base);
    } else {
      const std::string ext = req_.file.extension().string();
      if (ext == ".glb" || ext == ".GLB")
        fail("", "not a binary glTF: the file does not start with the magic \"glTF\"");
      ok = gltf.LoadASCIIFromString(&model_, &err, &warn, bytes.data(), unsigned(bytes.size()), base);
    }
    if (!ok)
      fail("", "cannot read the glTF: " + (err.empty() ? std::string("tinygltf failed") : one_line(err)));
    if (model_.scenes.empty()) fail("scenes", "the file has no scene");
  }

  int choose_scene() const {
    const int n = int(model_.scenes.size());
    if (req_.scene_index) {
      if (*req_.scene_index >= n)
        ctx_.fail(key_path(parent_path(), "scene"), "expected a scene index in [0, " + std::to_string(n - 1) +
                                                        "] of " + req_.file.string() + ", got " +
                                                        std::to_string(*req_.scene_index));
      return int(*req_.scene_index);
    }
    if (req_.scene_name) {
      std::string names;
      for (int i = 0; i < n; ++i) {
        if (model_.scenes[std::size_t(i)].name == *req_.scene_name) return i;
        names += (names.empty() ? "\"" : ", \"") + model_.scenes[std::size_t(i)].name + "\"";
      }
      ctx_.fail(key_path(parent_path(), "scene"), "no scene named \"" + *req_.scene_name + "\" in " +
                                                      req_.file.string() + "; its scenes: " + names);
    }
    return model_.defaultScene >= 0 && model_.defaultScene < n ? model_.defaultScene : 0;
  }
  std::string parent_path() const { return req_.path.substr(0, req_.path.rfind('.')); }

  static glm::dmat4 node_matrix(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) return glm::make_mat4(n.matrix.data()); // column-major, as glTF
    glm::dmat4 m(1.0);
    if (n.translation.size() == 3)
      m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    if (n.rotation.size() == 4) // glTF quaternions are [x, y, z, w]
      m = m * glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
    if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return m; // T * R * S (glTF 2.0 spec, section 3.5.3)
  }

  void visit(int ni, const glm::dmat4& parent, std::set<int>& on_path, const std::string& where) {
    if (ni < 0 || std::size_t(ni) >= model_.nodes.size())
      fail(where, "node index " + std::to_string(ni) + " out of range (the file has " +
                      std::to_string(model_.nodes.size()) + " nodes)");
    if (!on_path.insert(ni).second) fail(where, "node " + std::to_string(ni) + " is its own ancestor");
    const tinygltf::Node& n = model_.nodes[std::size_t(ni)];
    const std::string np = "nodes[" + std::to_string(ni) + "]";
    for (double x : n.matrix)
      if (!std::isfinite(x)) fail(np + ".matrix", "expected finite numbers");
    for (const auto* v : {&n.translation, &n.rotation, &n.scale})
      for (double x : *v)
        if (!std::isfinite(x)) fail(np, "expected finite translation, rotation and scale");
    const glm::dmat4 world = parent * node_matrix(n);
    if (n.skin >= 0) warn("skins are ignored: meshes are rendered in their bind pose (static)");
    if (n.mesh >= 0) {
      if (std::size_t(n.mesh) >= model_.meshes.size())
        fail(np + ".mesh", "mesh index " + std::to_string(n.mesh) + " out of range (the file has " +
                               std::to_string(model_.meshes.size()) + " meshes)");
      const double det = glm::determinant(glm::dmat3(world));
      if (!(std::abs(det) > 0.0) || !std::isfinite(det))
        fail(np,
             "the node's world transform is singular or not finite (determinant " + format_double(det) + ")");
      const int mi = mesh(n.mesh);
      if (mi >= 0) {
        InstanceDesc inst;
        inst.mesh = mi;
        inst.transform = world;
        inst.node = n.name.empty() ? np : n.name;
        check_bounds(*scene_.meshes[std::size_t(mi)], world, np);
        obj_.instances.push_back(std::move(inst));
      }
    }
    for (std::size_t c = 0; c < n.children.size(); ++c)
      visit(n.children[c], world, on_path, np + ".children[" + std::to_string(c) + "]");
    on_path.erase(ni);
  }

  // Rays are traced in single precision: placed vertices must stay within kMaxCoordinate.
  void check_bounds(const MeshDesc& m, const glm::dmat4& world, const std::string& np) const {
    for (const MeshPrimitive& p : m.primitives)
      for (std::size_t v = 0; v < p.vertex_count(); ++v) {
        const glm::dvec4 w =
            world * glm::dvec4(p.positions[3 * v], p.positions[3 * v + 1], p.positions[3 * v + 2], 1);
        for (int k = 0; k < 3; ++k)
          if (!(std::abs(w[k]) <= kMaxCoordinate))
            fail(np, "a vertex placed by this node lies at " + format_double(w[k]) + ", beyond " +
                         format_double(kMaxCoordinate) +
                         " scene units (rays are traced in single precision)");
      }
  }

  // The scene's mesh index of glTF mesh `gi` (made on first use), or -1 when it has no
  // triangles.
  int mesh(int gi) {
    if (mesh_of_[std::size_t(gi)] != -1) return mesh_of_[std::size_t(gi)];
    const tinygltf::Mesh& gm = model_.meshes[std::size_t(gi)];
    auto out = std::make_shared<MeshDesc>();
    out->name = gm.name.empty() ? "meshes[" + std::to_string(gi) + "]" : gm.name;
    for (std::size_t pi = 0; pi < gm.primitives.size(); ++pi) {
      const std::string pp = "meshes[" + std::to_string(gi) + "].primitives[" + std::to_string(pi) + "]";
      const tinygltf::Primitive& p = gm.primitives[pi];
      if (!p.targets.empty()) warn("morph targets are ignored: meshes are rendered without them");
      MeshPrimitive prim;
      if (!read_primitive(
              model_, p, pp, prim, [&](const std::string& w, const std::string& what) { fail(w, what); },
              [&](const std::string& what) { warn(what); }))
        continue; // points or lines
      prim.material = material(p.material, pp);
      out->primitives.push_back(std::move(prim));
    }
    int idx = -2;
    if (!out->primitives.empty()) {
      idx = int(scene_.meshes.size());
      scene_.meshes.push_back(std::move(out));
    }
    mesh_of_[std::size_t(gi)] = idx;
    return idx < 0 ? -1 : idx;
  }

  // The scene's material index of glTF material `gi` (-1: the glTF default material).
  int material(int gi, const std::string& pp) {
    if (gi >= int(model_.materials.size()))
      fail(pp + ".material", "material index " + std::to_string(gi) + " out of range (the file has " +
                                 std::to_string(model_.materials.size()) + " materials)");
    if (gi < 0) {
      if (default_material_ < 0) {
        MaterialDesc m; // glTF default material: base colour 1 (glTF 2.0 spec, section 3.9.6)
        m.name = req_.object_name + "/default";
        m.spectrum.smooth = std::make_shared<spectral::ConstantSpectrum>(1.0);
        default_material_ = int(scene_.materials.size());
        scene_.materials.push_back(std::move(m));
      }
      return default_material_;
    }
    if (material_of_[std::size_t(gi)] >= 0) return material_of_[std::size_t(gi)];
    const tinygltf::Material& gm = model_.materials[std::size_t(gi)];
    const std::string mp = "materials[" + std::to_string(gi) + "]";
    const std::string name = gm.name.empty() ? mp : gm.name;
    MaterialDesc m;
    m.name = req_.object_name + "/" + name;
    const auto& pbr = gm.pbrMetallicRoughness;
    std::vector<std::string> ignored;
    if (pbr.metallicFactor != 0.0 || pbr.metallicRoughnessTexture.index >= 0) ignored.push_back("metallic");
    if (pbr.roughnessFactor != 1.0 || pbr.metallicRoughnessTexture.index >= 0) ignored.push_back("roughness");
    if (gm.normalTexture.index >= 0) ignored.push_back("normal map");
    if (gm.occlusionTexture.index >= 0) ignored.push_back("occlusion map");
    for (const auto& [ext, value] : gm.extensions)
      if (ext != "KHR_materials_emissive_strength") ignored.push_back(ext);
    if (gm.alphaMode != "OPAQUE" && !gm.alphaMode.empty()) ignored.push_back("alpha mode " + gm.alphaMode);
    if (!ignored.empty()) {
      std::string list;
      for (const std::string& s : ignored)
        list += (list.empty() ? "" : ", ") + s;
      warn("material \"" + printable(name) + "\": ignored " + list + " (rendered as Lambert)");
    }
    glm::dvec3 emissive(0.0);
    for (std::size_t k = 0; k < 3 && k < gm.emissiveFactor.size(); ++k)
      emissive[int(k)] = gm.emissiveFactor[k];
    double strength = 1.0;
    if (auto it = gm.extensions.find("KHR_materials_emissive_strength"); it != gm.extensions.end())
      if (it->second.IsObject() && it->second.Has("emissiveStrength") &&
          it->second.Get("emissiveStrength").IsNumber())
        strength = it->second.Get("emissiveStrength").GetNumberAsDouble();
    if (!(strength >= 0.0) || !std::isfinite(strength)) fail(mp, "expected emissiveStrength >= 0");
    if (emissive != glm::dvec3(0.0) && strength > 0.0) {
      // Emitter: equal-energy spectral radiance of luminance emissive_luminance per unit
      // of Y(emissive) x strength (docs/scene-format.md); K_m times the integral of the
      // CIE 1931 ybar (106.857 nm) turns luminance into that flat radiance.
      m.type = MaterialDesc::Type::Emitter;
      const int tex = texture(gm.emissiveTexture, mp + ".emissiveTexture");
      m.texture = tex;
      m.factor = glm::clamp(emissive, 0.0, 1.0);
      if (tex >= 0) { // grey per hit: Y of factor x texel times the flat radiance
        m.scale = req_.emissive_luminance * strength / (683.0 * 106.857e-9);
        m.spectrum.smooth = std::make_shared<spectral::ConstantSpectrum>(1.0);
      } else { // the colour, upsampled: luminance emissive_luminance x strength x Y(factor)
        m.spectrum.smooth = spectral::rgb_radiance_spectrum(m.factor * (req_.emissive_luminance * strength));
      }
      if (gm.pbrMetallicRoughness.baseColorTexture.index >= 0 ||
          pbr.baseColorFactor != std::vector<double>{1, 1, 1, 1})
        warn("material \"" + printable(name) +
             "\": emissive, rendered as an emitter only (its base colour is not reflected)");
    } else {
      glm::dvec3 base(1.0);
      for (std::size_t k = 0; k < 3 && k < pbr.baseColorFactor.size(); ++k)
        base[int(k)] = pbr.baseColorFactor[k];
      for (int k = 0; k < 3; ++k)
        if (!(base[k] >= 0.0 && base[k] <= 1.0))
          fail(mp + ".pbrMetallicRoughness.baseColorFactor", "expected values in [0, 1]");
      m.factor = base;
      m.texture = texture(pbr.baseColorTexture, mp + ".pbrMetallicRoughness.baseColorTexture");
      // The base colour upsampled to a reflectance spectrum (spectral/rgb_upsampling.h): once
      // here when constant; with a texture, reflectance 1 here and the hit's colour upsampled
      // per hit (render/integrator.cpp).
      if (m.texture >= 0)
        m.spectrum.smooth = std::make_shared<spectral::ConstantSpectrum>(1.0);
      else
        m.spectrum.smooth =
            std::make_shared<spectral::RgbReflectanceSpectrum>(spectral::fit_rgb_reflectance(base), base);
    }
    const int idx = int(scene_.materials.size());
    scene_.materials.push_back(std::move(m));
    material_of_[std::size_t(gi)] = idx;
    return idx;
  }

  // The scene's texture index for a material's texture reference (-1: none).
  int texture(const tinygltf::TextureInfo& info, const std::string& tp) {
    if (info.index < 0) return -1;
    if (std::size_t(info.index) >= model_.textures.size())
      fail(tp + ".index", "texture index " + std::to_string(info.index) + " out of range (the file has " +
                              std::to_string(model_.textures.size()) + " textures)");
    if (info.texCoord != 0) warn("texture coordinate sets other than 0 are not supported: UV 0 is used");
    if (info.extensions.count("KHR_texture_transform"))
      warn("KHR_texture_transform is ignored: textures are mapped by UV 0 as given");
    int& cached = texture_of_[std::size_t(info.index)];
    if (cached >= 0) return cached;
    const tinygltf::Texture& t = model_.textures[std::size_t(info.index)];
    const std::string xp = "textures[" + std::to_string(info.index) + "]";
    if (t.source < 0 || std::size_t(t.source) >= model_.images.size())
      fail(xp + ".source", "image index " + std::to_string(t.source) + " out of range (the file has " +
                               std::to_string(model_.images.size()) + " images)");
    const tinygltf::Image& im = model_.images[std::size_t(t.source)];
    const std::string ip = "images[" + std::to_string(t.source) + "]";
    if (im.width < 1 || im.height < 1 || (im.bits != 8 && im.bits != 16) || im.component < 1 ||
        im.component > 4)
      fail(ip, "the image was not decoded (size " + std::to_string(im.width) + "x" +
                   std::to_string(im.height) + ")");
    const std::size_t bytes_per = std::size_t(im.bits / 8),
                      texels = std::size_t(im.width) * std::size_t(im.height);
    if (im.image.size() < texels * std::size_t(im.component) * bytes_per)
      fail(ip, "decoded image data is too short");
    auto tex = std::make_shared<TextureDesc>();
    tex->name = im.name.empty() ? (im.uri.empty() || im.uri.rfind("data:", 0) == 0 ? ip : im.uri) : im.name;
    tex->width = im.width;
    tex->height = im.height;
    tex->rgb.resize(3 * texels);
    const double full = im.bits == 8 ? 255.0 : 65535.0;
    for (std::size_t i = 0; i < texels; ++i)
      for (int k = 0; k < 3; ++k) {
        const std::size_t c = std::size_t(im.component >= 3 ? k : 0); // grey images: one channel
        const std::size_t at = (i * std::size_t(im.component) + c) * bytes_per;
        const double v = bytes_per == 1 ? im.image[at] : (im.image[at] | (im.image[at + 1] << 8));
        tex->rgb[3 * i + std::size_t(k)] = srgb_to_linear(v / full);
      }
    if (t.sampler >= 0) {
      if (std::size_t(t.sampler) >= model_.samplers.size())
        fail(xp + ".sampler", "sampler index " + std::to_string(t.sampler) + " out of range");
      auto wrap = [](int w) {
        return w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? TextureDesc::Wrap::ClampToEdge
               : w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? TextureDesc::Wrap::MirroredRepeat
                                                            : TextureDesc::Wrap::Repeat;
      };
      tex->wrap_s = wrap(model_.samplers[std::size_t(t.sampler)].wrapS);
      tex->wrap_t = wrap(model_.samplers[std::size_t(t.sampler)].wrapT);
    }
    cached = int(scene_.textures.size());
    scene_.textures.push_back(std::move(tex));
    return cached;
  }

  const Context& ctx_;
  const GltfRequest& req_;
  Scene& scene_;
  ObjectDesc& obj_;
  tinygltf::Model model_;
  std::vector<int> material_of_, mesh_of_, texture_of_;
  int default_material_ = -1;
  std::set<std::string> warnings_;
};

} // namespace

void load_gltf(const Context& ctx, const GltfRequest& request, Scene& scene, ObjectDesc& obj) {
  Loader(ctx, request, scene, obj).run();
}

} // namespace relray::scene::detail
