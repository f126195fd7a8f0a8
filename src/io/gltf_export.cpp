// `relray export` (docs/export.md): the scene as one glTF 2.0 document, built as JSON with
// nlohmann-json and one binary buffer, written as .glb (the binary container, glTF 2.0
// section 4.4) or .gltf (the buffer embedded as a base64 data URI).
#include "relray/io/gltf_export.h"

#include "file_output.h"
#include "gltf_colour.h"
#include "gltf_container.h"
#include "gltf_geometry.h"
#include "gltf_texture.h"
#include "relray/io/exr.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

namespace relray::io {

namespace {

using Json = nlohmann::json;
using detail::TriMesh;

constexpr double kPi = 3.14159265358979323846;
// glTF emissive colours are written for a gltf object's default emissive_luminance: cd/m^2
// of an emissive colour of luminance 1 at strength 1 (docs/scene-format.md, "gltf").
constexpr double kEmissiveLuminance = 1000.0;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kFloat = 5126, kUnsignedInt = 5125;

Json vec(const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); }

// The rotation whose columns are the images of local x, y, z, as glTF's [x, y, z, w].
Json rotation(const glm::dvec3& x, const glm::dvec3& y, const glm::dvec3& z) {
  const glm::dquat q = glm::normalize(glm::quat_cast(glm::dmat3(x, y, z)));
  return Json::array({q.x, q.y, q.z, q.w});
}

// Some unit vector perpendicular to unit `d`.
glm::dvec3 perpendicular(const glm::dvec3& d) {
  const glm::dvec3 a = std::abs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(a - glm::dot(a, d) * d);
}

Json parsed(const std::string& json) { return json.empty() ? Json() : Json::parse(json); }

class Builder {
public:
  Builder(const scene::Scene& sc, const GltfExportOptions& opt, GltfExportStats& stats)
      : sc_(sc), opt_(opt), stats_(stats) {}

  Json build() {
    Json roots = Json::array();
    const double size = scene_size();
    for (std::size_t i = 0; i < sc_.objects.size(); ++i)
      for (const Json& n : object(sc_.objects[i], i, size))
        roots.push_back(add_node(n));
    for (std::size_t i = 0; i < sc_.lights.size(); ++i)
      roots.push_back(add_node(light(sc_.lights[i], i)));
    const int camera_node = int(add_node(camera()));
    roots.push_back(camera_node);

    Json doc;
    doc["asset"] = {{"version", "2.0"}, {"generator", "relray " RELRAY_VERSION " export"}};
    doc["asset"]["extras"]["relray"] = asset_extras(camera_node);
    doc["scene"] = 0;
    doc["scenes"] = Json::array({{{"name", scene_name()}, {"nodes", roots}}});
    doc["nodes"] = nodes_;
    if (!meshes_.empty()) doc["meshes"] = meshes_;
    if (!materials_.empty()) doc["materials"] = materials_;
    doc["cameras"] = cameras_;
    if (!accessors_.empty()) {
      doc["accessors"] = accessors_;
      doc["bufferViews"] = views_;
    }
    std::vector<std::string> used;
    if (!lights_.empty()) {
      doc["extensions"]["KHR_lights_punctual"]["lights"] = lights_;
      used.push_back("KHR_lights_punctual");
    }
    if (emissive_strength_) used.push_back("KHR_materials_emissive_strength");
    if (texture_transform_) used.push_back("KHR_texture_transform");
    if (!textures_.empty()) {
      doc["textures"] = textures_;
      doc["images"] = images_;
      doc["samplers"] = samplers_;
    }
    if (!used.empty()) doc["extensionsUsed"] = used;
    stats_.nodes = nodes_.size();
    stats_.meshes = meshes_.size();
    stats_.materials = materials_.size();
    stats_.lights = lights_.size();
    return doc;
  }

  std::string& binary() { return bin_; }

private:
  std::string scene_name() const { return sc_.file.empty() ? "relray scene" : sc_.file.filename().string(); }

  // The diagonal of the bounds of the finite objects and the camera, at least 1.
  double scene_size() const {
    glm::dvec3 lo = sc_.camera.position, hi = sc_.camera.position;
    const auto grow = [&](const glm::dvec3& p) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    };
    for (const scene::ObjectDesc& o : sc_.objects) {
      switch (o.type) {
      case scene::ObjectDesc::Type::Sphere:
        grow(o.center - o.radius);
        grow(o.center + o.radius);
        break;
      case scene::ObjectDesc::Type::Box:
        grow(o.box_min);
        grow(o.box_max);
        break;
      case scene::ObjectDesc::Type::Mesh:
        for (const glm::dvec3& v : o.vertices)
          grow(v);
        break;
      case scene::ObjectDesc::Type::Gltf:
        grow(o.bounds_min);
        grow(o.bounds_max);
        break;
      case scene::ObjectDesc::Type::Plane:
        grow(o.point);
        break;
      }
    }
    return std::max(1.0, glm::length(hi - lo));
  }

  std::size_t add_node(const Json& n) {
    nodes_.push_back(n);
    return nodes_.size() - 1;
  }

  int add_view(const void* data, std::size_t bytes, int target) {
    while (bin_.size() % 4 != 0)
      bin_.push_back('\0');
    Json v = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}, {"target", target}};
    bin_.append(static_cast<const char*>(data), bytes);
    views_.push_back(v);
    return int(views_.size() - 1);
  }

  int add_vec3(const std::vector<float>& v, bool bounds) {
    const std::size_t count = v.size() / 3;
    Json a = {{"bufferView", add_view(v.data(), 3 * count * sizeof(float), kArrayBuffer)},
              {"componentType", kFloat},
              {"count", count},
              {"type", "VEC3"}};
    if (bounds) { // required for POSITION (glTF 2.0 section 5.1.1)
      std::vector<float> lo(3, std::numeric_limits<float>::infinity()), hi(3, -lo[0]);
      for (std::size_t i = 0; i < count; ++i)
        for (std::size_t k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], v[3 * i + k]);
          hi[k] = std::max(hi[k], v[3 * i + k]);
        }
      a["min"] = lo;
      a["max"] = hi;
    }
    accessors_.push_back(a);
    return int(accessors_.size() - 1);
  }

  int add_vec2(const std::vector<float>& v) {
    accessors_.push_back({{"bufferView", add_view(v.data(), v.size() * sizeof(float), kArrayBuffer)},
                          {"componentType", kFloat},
                          {"count", v.size() / 2},
                          {"type", "VEC2"}});
    return int(accessors_.size() - 1);
  }

  // The glTF texture of scene texture `ti`: the PNG in a buffer view, its wrap modes and
  // bilinear filtering (as relray samples it).
  int texture(int ti) {
    if (auto it = texture_of_.find(ti); it != texture_of_.end()) return it->second;
    const scene::TextureDesc& t = *sc_.textures[std::size_t(ti)];
    const std::string png = detail::png_bytes(t);
    while (bin_.size() % 4 != 0)
      bin_.push_back('\0');
    views_.push_back({{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", png.size()}});
    bin_ += png;
    images_.push_back({{"name", t.name}, {"mimeType", "image/png"}, {"bufferView", views_.size() - 1}});
    const auto wrap = [](scene::TextureDesc::Wrap w) {
      return w == scene::TextureDesc::Wrap::ClampToEdge      ? 33071
             : w == scene::TextureDesc::Wrap::MirroredRepeat ? 33648
                                                             : 10497;
    };
    samplers_.push_back(
        {{"magFilter", 9729}, {"minFilter", 9729}, {"wrapS", wrap(t.wrap_s)}, {"wrapT", wrap(t.wrap_t)}});
    textures_.push_back(
        {{"name", t.name}, {"sampler", samplers_.size() - 1}, {"source", images_.size() - 1}});
    const int idx = int(textures_.size() - 1);
    texture_of_.emplace(ti, idx);
    return idx;
  }

  // A textureInfo: the texture, its UV set and its KHR_texture_transform (decomposed from
  // the matrix the loader made: m = (sx cos r, -sx sin r, sy sin r, sy cos r, ox, oy)).
  Json texture_info(const scene::TextureRef& ref) {
    Json info = {{"index", texture(ref.texture)}, {"texCoord", ref.texcoord}};
    if (ref.transformed) {
      const double sx = std::hypot(ref.m[0], ref.m[1]);
      const double c = sx > 0.0 ? ref.m[0] / sx : 1.0, s = sx > 0.0 ? -ref.m[1] / sx : 0.0;
      const double sy = ref.m[2] * s + ref.m[3] * c;
      info["extensions"]["KHR_texture_transform"] = {{"offset", {ref.m[4], ref.m[5]}},
                                                     {"rotation", std::atan2(s, c)},
                                                     {"scale", {sx, sy}},
                                                     {"texCoord", ref.texcoord}};
      texture_transform_ = true;
    }
    return info;
  }

  int add_indices(const std::vector<std::uint32_t>& idx) {
    accessors_.push_back({{"bufferView", add_view(idx.data(), idx.size() * 4, kElementArrayBuffer)},
                          {"componentType", kUnsignedInt},
                          {"count", idx.size()},
                          {"type", "SCALAR"}});
    return int(accessors_.size() - 1);
  }

  // `shared_positions` >= 0: the POSITION accessor of another primitive on the same vertices.
  Json primitive(const TriMesh& m, int material, const std::vector<float>* colours = nullptr,
                 int shared_positions = -1, const scene::MeshPrimitive* uvs = nullptr) {
    Json attr = {{"POSITION", shared_positions >= 0 ? shared_positions : add_vec3(m.positions, true)}};
    if (!m.normals.empty()) attr["NORMAL"] = add_vec3(m.normals, false);
    if (colours && !colours->empty()) attr["COLOR_0"] = add_vec3(*colours, false);
    if (uvs && !uvs->uv0.empty()) attr["TEXCOORD_0"] = add_vec2(uvs->uv0);
    if (uvs && !uvs->uv1.empty()) attr["TEXCOORD_1"] = add_vec2(uvs->uv1);
    stats_.primitives += 1;
    stats_.triangles += m.indices.size() / 3;
    stats_.vertices += m.vertex_count();
    return {{"attributes", attr}, {"indices", add_indices(m.indices)}, {"material", material}, {"mode", 4}};
  }

  int add_mesh(const std::string& name, Json primitives) {
    meshes_.push_back({{"name", name}, {"primitives", std::move(primitives)}});
    return int(meshes_.size() - 1);
  }

  void note(const std::string& line) {
    if (std::find(stats_.notes.begin(), stats_.notes.end(), line) == stats_.notes.end())
      stats_.notes.push_back(line);
  }

  // The glTF material of relray material `mi` (one per material and sidedness).
  int material(int mi, bool double_sided) {
    const auto key = std::make_pair(mi, double_sided);
    if (auto it = material_of_.find(key); it != material_of_.end()) return it->second;
    const scene::MaterialDesc& m = sc_.materials[std::size_t(mi)];
    Json g = {{"name", m.name}, {"doubleSided", double_sided}};
    glm::dvec3 base(0.0), emissive(0.0);
    double strength = 1.0;
    if (m.type == scene::MaterialDesc::Type::Emitter) {
      // Black base colour; the emissive colour the radiance's chromaticity, of luminance
      // kEmissiveLuminance x strength x Y(colour) = the emitter's luminance.
      const glm::dvec3 rgb = detail::radiance_rgb(m.spectrum) * m.scale;
      emissive = detail::chromaticity_rgb(rgb);
      strength = detail::luminance(rgb) / (kEmissiveLuminance * detail::luminance(emissive));
      if (!(detail::luminance(rgb) > 0.0)) emissive = glm::dvec3(0.0), strength = 1.0;
    } else {
      base = m.json.empty() ? m.factor : detail::reflectance_rgb(m.spectrum);
      if (m.texture.used()) g["pbrMetallicRoughness"]["baseColorTexture"] = texture_info(m.texture);
      if (m.emission) {
        emissive = m.emission->factor;
        strength = m.emission->luminance / kEmissiveLuminance;
        if (m.emission->texture.used()) g["emissiveTexture"] = texture_info(m.emission->texture);
      }
    }
    g["pbrMetallicRoughness"]["baseColorFactor"] = {base.r, base.g, base.b, 1.0};
    g["pbrMetallicRoughness"]["metallicFactor"] = 0.0;
    g["pbrMetallicRoughness"]["roughnessFactor"] = 1.0;
    if (emissive != glm::dvec3(0.0)) {
      g["emissiveFactor"] = vec(emissive);
      if (strength != 1.0) {
        g["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = strength;
        emissive_strength_ = true;
      }
    }
    if (!m.json.empty()) g["extras"]["relray"]["material"] = parsed(m.json);
    materials_.push_back(g);
    const int idx = int(materials_.size() - 1);
    material_of_.emplace(key, idx);
    return idx;
  }

  Json node(const std::string& name, int mesh, Json extras) {
    Json n = {{"name", name}, {"mesh", mesh}};
    n["extras"]["relray"]["object"] = std::move(extras);
    return n;
  }

  // The nodes of object `o`; relray's own objects are two-sided.
  std::vector<Json> object(const scene::ObjectDesc& o, std::size_t i, double size) {
    using T = scene::ObjectDesc::Type;
    const std::string name = o.name.empty() ? "objects[" + std::to_string(i) + "]" : o.name;
    const std::string mat = o.material >= 0 ? sc_.materials[std::size_t(o.material)].name : "";
    switch (o.type) {
    case T::Sphere: {
      const int seg = detail::sphere_segments(opt_.sphere_tolerance);
      const int mesh = add_mesh(name, Json::array({primitive(detail::sphere_mesh(o.center, o.radius, seg),
                                                             material(o.material, true))}));
      return {node(name, mesh,
                   {{"type", "sphere"},
                    {"center", vec(o.center)},
                    {"radius", o.radius},
                    {"material", mat},
                    {"segments", seg},
                    {"bands", seg / 2},
                    {"tolerance", opt_.sphere_tolerance}})};
    }
    case T::Box: {
      const int mesh = add_mesh(
          name, Json::array({primitive(detail::box_mesh(o.box_min, o.box_max), material(o.material, true))}));
      return {node(name, mesh,
                   {{"type", "box"}, {"min", vec(o.box_min)}, {"max", vec(o.box_max)}, {"material", mat}})};
    }
    case T::Plane: {
      const detail::PlaneGrid g = detail::plane_grid(o.point, o.normal);
      const glm::dvec3 foot =
          sc_.camera.position - glm::dot(sc_.camera.position - g.point, g.normal) * g.normal;
      const double checker = o.checker ? o.checker->size : 0.0;
      const detail::PlaneMeshes pm =
          detail::plane_meshes(g, foot, opt_.plane_extent * size, checker, opt_.checker_cells);
      Json prims = Json::array({primitive(pm.first, material(o.material, true))});
      if (o.checker && !pm.second.indices.empty())
        prims.push_back(primitive(pm.second, material(o.checker->material, true), nullptr,
                                  prims[0]["attributes"]["POSITION"]));
      Json x = {{"type", "plane"}, {"point", vec(o.point)},     {"normal", vec(g.normal)},
                {"material", mat}, {"half_size", pm.half_size}, {"centre", vec(foot)}};
      if (o.checker) {
        x["checker"] = {{"size", o.checker->size},
                        {"material", sc_.materials[std::size_t(o.checker->material)].name},
                        {"exact_cells", opt_.checker_cells},
                        {"rings", pm.rings}};
        if (pm.rings > 0)
          note("checker plane " + name + ": squares exact within " + std::to_string(opt_.checker_cells) +
               " squares of the camera's foot point, then " + std::to_string(pm.rings) +
               " rings of squares doubling in size");
      }
      note("plane " + name + ": a square of half-size " + format_g(pm.half_size) + " scene units");
      return {node(name, add_mesh(name, std::move(prims)), std::move(x))};
    }
    case T::Mesh: {
      TriMesh m;
      for (const glm::dvec3& v : o.vertices)
        m.positions.insert(m.positions.end(), {float(v.x), float(v.y), float(v.z)});
      for (const glm::ivec3& t : o.triangles)
        m.indices.insert(m.indices.end(), {std::uint32_t(t.x), std::uint32_t(t.y), std::uint32_t(t.z)});
      const int mesh = add_mesh(name, Json::array({primitive(m, material(o.material, true))}));
      return {node(name, mesh, {{"type", "mesh"}, {"material", mat}})};
    }
    case T::Gltf: {
      std::vector<Json> out;
      for (const scene::InstanceDesc& in : o.instances) {
        Json n = {{"name", name + "/" + in.node}, {"mesh", gltf_mesh(in.mesh)}};
        std::vector<double> m(16);
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r)
            m[std::size_t(4 * c + r)] = in.transform[c][r]; // column-major, as glTF
        n["matrix"] = m;
        // Relative to the scene's folder, so that the same scene exports to the same bytes
        // wherever the repository is checked out.
        const std::filesystem::path rel = o.gltf_file.lexically_relative(sc_.file.parent_path());
        n["extras"]["relray"]["object"] = {
            {"type", "gltf"}, {"file", (rel.empty() ? o.gltf_file : rel).generic_string()}, {"object", name}};
        out.push_back(n);
      }
      return out;
    }
    }
    return {};
  }

  static std::string format_g(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", x);
    return b;
  }

  // Scene mesh `mi` (a glTF object's), written once however many nodes place it.
  int gltf_mesh(int mi) {
    if (auto it = mesh_of_.find(mi); it != mesh_of_.end()) return it->second;
    const scene::MeshDesc& md = *sc_.meshes[std::size_t(mi)];
    Json prims = Json::array();
    for (const scene::MeshPrimitive& p : md.primitives) {
      TriMesh m;
      m.positions.assign(p.positions.begin(), p.positions.begin() + std::ptrdiff_t(3 * p.vertex_count()));
      m.normals = p.normals;
      m.indices = p.indices;
      prims.push_back(primitive(m, material(p.material, p.double_sided), &p.colours, -1, &p));
    }
    const int idx = add_mesh(md.name, std::move(prims));
    mesh_of_.emplace(mi, idx);
    return idx;
  }

  // A directional light: KHR_lights_punctual shines along its node's -Z, so the node's +Z
  // is direction_to_light; colour the light's chromaticity, intensity its illuminance (lux).
  Json light(const scene::LightDesc& l, std::size_t i) {
    const std::string name = l.name.empty() ? "lights[" + std::to_string(i) + "]" : l.name;
    const glm::dvec3 z = glm::normalize(l.direction_to_light), x = perpendicular(z);
    Json gl = {{"name", name},
               {"type", "directional"},
               {"color", vec(detail::chromaticity_rgb(detail::radiance_rgb(l.spectrum)))},
               {"intensity", l.illuminance_lux}};
    if (!l.json.empty()) gl["extras"]["relray"]["light"] = parsed(l.json);
    lights_.push_back(gl);
    return {{"name", name},
            {"rotation", rotation(x, glm::cross(z, x), z)},
            {"extensions", {{"KHR_lights_punctual", {{"light", lights_.size() - 1}}}}}};
  }

  // The camera: a glTF camera looks along its -Z with +Y up and +X right; relray's image
  // right is forward x up, so the node's axes are (forward x up, up, -forward).
  Json camera() {
    const scene::CameraDesc& c = sc_.camera;
    const glm::dvec3 f = glm::normalize(c.forward);
    const glm::dvec3 u = glm::normalize(c.up - glm::dot(c.up, f) * f);
    const double aspect = double(c.width) / double(c.height);
    double yfov = 0.0;
    if (c.model == "pinhole") {
      const double t = std::tan(0.5 * c.fov_deg * kPi / 180.0);
      yfov = c.fov_axis == 'y' ? c.fov_deg * kPi / 180.0 : 2.0 * std::atan(t / aspect);
    } else {
      yfov = std::min(c.fov_deg, 120.0) * kPi / 180.0;
      note("the " + c.model + " camera is written as a perspective camera of yfov " +
           format_g(yfov * 180.0 / kPi) + " degrees; its model is in asset.extras.relray.camera");
    }
    cameras_.push_back({{"name", "relray camera"},
                        {"type", "perspective"},
                        {"perspective", {{"yfov", yfov}, {"aspectRatio", aspect}, {"znear", 1e-3}}}});
    return {{"name", "camera"},
            {"camera", cameras_.size() - 1},
            {"translation", vec(c.position)},
            {"rotation", rotation(glm::cross(f, u), u, -f)}};
  }

  Json asset_extras(int camera_node) {
    const scene::CameraDesc& c = sc_.camera;
    Json velocity = {{"rapidity", c.velocity.rapidity()}};
    if (c.velocity.rapidity() > 0.0) velocity["direction"] = vec(c.velocity.direction());
    Json x;
    x["format"] = "relray-export/1";
    x["scene_file"] = sc_.file.filename().string(); // the name only: no machine's folders in the bytes
    x["scene_sha256"] = sc_.file_sha256;
    x["units"] = {{"length_m", sc_.length_m}};
    x["camera"] = {{"node", camera_node},
                   {"model", c.model},
                   {"fov_deg", c.fov_deg},
                   {"fov_axis", std::string(1, c.fov_axis)},
                   {"resolution", {c.width, c.height}},
                   {"position", vec(c.position)},
                   {"time", c.time},
                   {"forward", vec(c.forward)},
                   {"up", vec(c.up)},
                   {"velocity", velocity}};
    x["background"] = sc_.background.json.empty() ? Json::object() : parsed(sc_.background.json);
    const Json source = sc_.source_json.empty() ? Json::object() : Json::parse(sc_.source_json);
    x["render"] = source.contains("render") ? source["render"] : Json::object();
    x["scene"] = source;
    x["notes"] = stats_.notes;
    return x;
  }

  const scene::Scene& sc_;
  const GltfExportOptions& opt_;
  GltfExportStats& stats_;
  std::string bin_;
  Json accessors_ = Json::array(), views_ = Json::array(), meshes_ = Json::array(), nodes_ = Json::array();
  Json materials_ = Json::array(), lights_ = Json::array(), cameras_ = Json::array();
  std::map<std::pair<int, bool>, int> material_of_;
  Json textures_ = Json::array(), images_ = Json::array(), samplers_ = Json::array();
  std::map<int, int> mesh_of_, texture_of_;
  bool emissive_strength_ = false, texture_transform_ = false;
};

} // namespace

GltfExportStats export_gltf(const scene::Scene& scene, const std::filesystem::path& out,
                            const GltfExportOptions& options) {
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".glb" && ext != ".gltf")
    throw IoError(out.string() + ": expected a file name ending in .glb or .gltf");
  check_file_name_length(out);
  GltfExportStats stats;
  Builder b(scene, options, stats);
  Json doc = b.build();
  std::string& bin = b.binary();
  if (!bin.empty()) {
    while (bin.size() % 4 != 0)
      bin.push_back('\0');
    doc["buffers"] = Json::array({{{"byteLength", bin.size()}}});
    if (ext == ".gltf")
      doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + detail::base64(bin);
  }
  const std::string json = doc.dump(ext == ".gltf" ? 1 : -1, ' ', false, Json::error_handler_t::replace);
  const std::string bytes = ext == ".glb" ? detail::glb(json, bin) : json + "\n";
  stats.json_bytes = json.size();
  stats.binary_bytes = bin.size();
  stats.file_bytes = bytes.size();
  write_file_atomically(out, [&](util::OutputFile& f) { f.write(bytes); });
  return stats;
}

} // namespace relray::io
