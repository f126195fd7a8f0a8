// A gltf object's glTF file placed in the scene: the chosen glTF scene's node hierarchy
// walked, each mesh made once (accessor.cpp) with its materials (materials.cpp), and each
// node that places a mesh an instance (glTF 2.0 sections 3.5 and 3.7).
#include "loader.h"

#include "../sections.h"
#include "accessor.h"
#include "document.h"
#include "extensions.h"
#include "materials.h"
#include "relray/scene/limits.h"
#include "relray/spectral/rgb_upsampling.h"
#include "relray/util/message_text.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <set>

namespace relray::scene::detail {

namespace {

using gltf::Document;

class Loader {
public:
  Loader(const Context& ctx, const GltfRequest& req, Scene& scene, ObjectDesc& obj)
      : ctx_(ctx), req_(req), doc_(ctx, req), model_(doc_.model()), materials_(doc_, scene), scene_(scene),
        obj_(obj) {}

  void run() {
    const int si = choose_scene();
    // Meshes (and so materials and textures) are made when first used by a node of the
    // chosen scene.
    mesh_of_.assign(model_.meshes.size(), -1);
    std::set<int> on_path;
    for (std::size_t i = 0; i < model_.scenes[std::size_t(si)].nodes.size(); ++i)
      visit(model_.scenes[std::size_t(si)].nodes[i], req_.transform, on_path,
            "scenes[" + std::to_string(si) + "].nodes[" + std::to_string(i) + "]");
    if (obj_.instances.empty()) fail("", "the scene has no mesh with triangles");
    take_camera();
    if (lights_skipped_ > 0)
      warn("the file's KHR_lights_punctual lights are not used: the object's \"lights\": true imports its "
           "directional lights");
    doc_.flush_warnings(scene_);
  }

private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const { doc_.fail(where, what); }
  void warn(const std::string& kind, const std::string& name = "") { doc_.warn(kind, name); }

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
    // The file's own "scene" (checked against `scenes` by Document), or scene 0 when it
    // has none (glTF 2.0 section 3.5.1 leaves the choice to the client).
    return model_.defaultScene >= 0 ? model_.defaultScene : 0;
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
    doc_.checked(ni, model_.nodes.size(), where, "node", "nodes");
    if (!on_path.insert(ni).second) fail(where, "node " + std::to_string(ni) + " is its own ancestor");
    const tinygltf::Node& n = model_.nodes[std::size_t(ni)];
    const std::string np = "nodes[" + std::to_string(ni) + "]";
    const std::string label = n.name.empty() ? np : util::printable(n.name);
    for (double x : n.matrix)
      if (!std::isfinite(x)) fail(np + ".matrix", "expected finite numbers");
    for (const auto* v : {&n.translation, &n.rotation, &n.scale})
      for (double x : *v)
        if (!std::isfinite(x)) fail(np, "expected finite translation, rotation and scale");
    const glm::dmat4 world = parent * node_matrix(n);
    if (n.skin >= 0) warn("skins are ignored: meshes are rendered in their bind pose (static)", label);
    if (n.mesh >= 0) {
      doc_.checked(n.mesh, model_.meshes.size(), np + ".mesh", "mesh", "meshes");
      const int mi = mesh(n.mesh);
      if (mi >= 0) {
        // EXT_mesh_gpu_instancing: the node places its mesh once per row of its TRS
        // attributes, each row's matrix applied before the node's (world x T x R x S).
        const auto inst = n.extensions.find("EXT_mesh_gpu_instancing");
        if (inst == n.extensions.end()) {
          place(mi, world, label, np);
        } else {
          const std::vector<glm::dmat4> rows =
              instance_rows(inst->second, np + ".extensions.EXT_mesh_gpu_instancing");
          for (std::size_t r = 0; r < rows.size(); ++r)
            place(mi, world * rows[r], label + " #" + std::to_string(r), np);
        }
      }
    }
    if (n.camera >= 0) cameras_.push_back({ni, world});
    if (auto l = n.extensions.find("KHR_lights_punctual"); l != n.extensions.end())
      light(l->second, world, np);
    for (std::size_t c = 0; c < n.children.size(); ++c)
      visit(n.children[c], world, on_path, np + ".children[" + std::to_string(c) + "]");
    on_path.erase(ni);
  }

  // One instance of scene mesh `mi` at `world` (its determinant non-zero and finite).
  void place(int mi, const glm::dmat4& world, const std::string& label, const std::string& np) {
    const double det = glm::determinant(glm::dmat3(world));
    if (!(std::abs(det) > 0.0) || !std::isfinite(det))
      fail(np, "the world transform of " + label + " is singular or not finite (determinant " +
                   format_double(det) + ")");
    InstanceDesc in;
    in.mesh = mi;
    in.transform = world;
    in.node = label;
    add_bounds(*scene_.meshes[std::size_t(mi)], world, np);
    obj_.instances.push_back(std::move(in));
  }

  // EXT_mesh_gpu_instancing's rows: TRANSLATION (float VEC3), ROTATION (float or
  // normalised signed byte or short VEC4, a unit quaternion x, y, z, w) and SCALE (float
  // VEC3), each optional, all of one count.
  std::vector<glm::dmat4> instance_rows(const tinygltf::Value& ext, const std::string& ep) {
    if (!ext.IsObject() || !ext.Has("attributes") || !ext.Get("attributes").IsObject())
      fail(ep, "expected an object with \"attributes\"");
    const tinygltf::Value& at = ext.Get("attributes");
    std::size_t count = 0;
    bool any = false;
    std::vector<double> cols[3];
    const char* names[3] = {"TRANSLATION", "ROTATION", "SCALE"};
    for (int a = 0; a < 3; ++a) {
      if (!at.Has(names[a])) continue;
      const std::string ap = ep + ".attributes." + names[a];
      if (!at.Get(names[a]).IsInt()) fail(ap, "expected an accessor index");
      int got = 0;
      cols[a] = read_values(model_, at.Get(names[a]).GetNumberAsInt(), ap, {a == 1 ? 4 : 3},
                            a == 1 ? std::initializer_list<int>{TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                                TINYGLTF_COMPONENT_TYPE_BYTE,
                                                                TINYGLTF_COMPONENT_TYPE_SHORT}
                                   : std::initializer_list<int>{TINYGLTF_COMPONENT_TYPE_FLOAT},
                            got, [&](const std::string& w, const std::string& what) { fail(w, what); });
      const std::size_t c = cols[a].size() / std::size_t(got);
      if (any && c != count)
        fail(ap, "expected " + std::to_string(count) + " elements, as the other attributes");
      count = c;
      any = true;
      for (double x : cols[a])
        if (!std::isfinite(x)) fail(ap, "expected finite values");
    }
    if (!any) fail(ep + ".attributes", "expected TRANSLATION, ROTATION or SCALE");
    std::vector<glm::dmat4> rows(count, glm::dmat4(1.0));
    for (std::size_t i = 0; i < count; ++i) {
      glm::dmat4& m = rows[i];
      if (!cols[0].empty())
        m = glm::translate(m, glm::dvec3(cols[0][3 * i], cols[0][3 * i + 1], cols[0][3 * i + 2]));
      if (!cols[1].empty()) {
        const glm::dquat q(cols[1][4 * i + 3], cols[1][4 * i], cols[1][4 * i + 1], cols[1][4 * i + 2]);
        const double len = glm::length(q);
        if (!(std::abs(len - 1.0) < 1e-2)) // normalised integers carry ~1e-4 of rounding
          fail(ep + ".attributes.ROTATION", "element " + std::to_string(i) +
                                                " is not a unit quaternion (length " + format_double(len) +
                                                ")");
        m = m * glm::mat4_cast(q / len);
      }
      if (!cols[2].empty())
        m = glm::scale(m, glm::dvec3(cols[2][3 * i], cols[2][3 * i + 1], cols[2][3 * i + 2]));
    }
    return rows;
  }

  // KHR_lights_punctual on a node: a directional light shines along the node's -Z
  // (the extension's definition), its intensity is illuminance in lux and its colour a
  // linear Rec.709 RGB, upsampled like an rgb light (relray's light spectrum). Point and spot
  // lights have no counterpart in relray (directional lights only): warned.
  void light(const tinygltf::Value& ext, const glm::dmat4& world, const std::string& np) {
    if (!req_.import_lights) {
      ++lights_skipped_;
      return;
    }
    const std::string ep = np + ".extensions.KHR_lights_punctual";
    if (!ext.IsObject() || !ext.Has("light") || !ext.Get("light").IsInt())
      fail(ep, "expected {\"light\": index}");
    const int li = ext.Get("light").GetNumberAsInt();
    const auto top = model_.extensions.find("KHR_lights_punctual");
    if (top == model_.extensions.end() || !top->second.IsObject() || !top->second.Has("lights") ||
        !top->second.Get("lights").IsArray())
      fail(ep, "the file has no KHR_lights_punctual.lights array");
    const tinygltf::Value& lights = top->second.Get("lights");
    const std::size_t idx = doc_.checked(li, lights.ArrayLen(), ep + ".light", "light", "lights");
    const tinygltf::Value& l = lights.Get(int(idx));
    const std::string lp = "extensions.KHR_lights_punctual.lights[" + std::to_string(li) + "]";
    const std::string type =
        l.Has("type") && l.Get("type").IsString() ? l.Get("type").Get<std::string>() : "";
    const std::string name =
        l.Has("name") && l.Get("name").IsString() ? util::printable(l.Get("name").Get<std::string>()) : lp;
    if (type != "directional") {
      warn("point and spot lights are not imported (relray has directional lights only)",
           name + " (" + type + ")");
      return;
    }
    glm::dvec3 colour(1.0);
    if (l.Has("color")) {
      const tinygltf::Value& c = l.Get("color");
      if (!c.IsArray() || c.ArrayLen() != 3) fail(lp + ".color", "expected three numbers in [0, 1]");
      for (int k = 0; k < 3; ++k) {
        colour[k] = c.Get(k).IsNumber() ? c.Get(k).GetNumberAsDouble() : -1.0;
        if (!(colour[k] >= 0.0 && colour[k] <= 1.0)) fail(lp + ".color", "expected three numbers in [0, 1]");
      }
    }
    double lux = 1.0;
    if (l.Has("intensity")) {
      lux = l.Get("intensity").IsNumber() ? l.Get("intensity").GetNumberAsDouble() : -1.0;
      if (!(lux >= 0.0) || !(lux <= kMaxScale))
        fail(lp + ".intensity", "expected a number in [0, 1e30] (lux)");
    }
    if (lux == 0.0 || colour == glm::dvec3(0.0)) {
      warn("lights of zero intensity are not imported", name);
      return;
    }
    const glm::dvec3 to_light = glm::dmat3(world) * glm::dvec3(0, 0, 1); // against the light's -Z
    const double len = glm::length(to_light);
    if (!(len > 0.0) || !std::isfinite(len))
      fail(np, "the light's direction is degenerate (singular transform)");
    LightDesc d;
    d.name = req_.object_name + "/" + name;
    d.direction_to_light = to_light / len;
    d.spectrum.smooth = spectral::rgb_illuminant_spectrum(colour);
    d.illuminance_lux = lux;
    // A light `relray export` wrote keeps its relray light in extras.relray.light
    // (docs/export.md): with "relray_extras": true its spectrum replaces the colour's.
    if (req_.relray_extras && l.Has("extras")) {
      const nlohmann::json x = gltf::relray_extra(l.Get("extras"), "light");
      if (!x.is_null()) {
        const Context ctx(ctx_.file() + ": " + req_.path + ": " + req_.file.string(), {},
                          req_.file.parent_path());
        LightDesc r =
            std::move(parse_lights(ctx, nlohmann::json::array({x}), lp + ".extras.relray.light").front());
        d.spectrum = std::move(r.spectrum);
        d.json = std::move(r.json);
      }
    }
    scene_.lights.push_back(std::move(d));
  }

  // The glTF camera named by the object's "camera" key becomes the scene camera: placed by
  // its node's world matrix (a camera looks along its -Z with +Y up), with its vertical
  // field of view (yfov); the scene's resolution, model and velocity stay.
  void take_camera() {
    if (!req_.camera_node && !req_.camera_name) return;
    if (!scene_.camera_source.empty())
      ctx_.fail(req_.camera_path, "the scene camera is already the glTF camera of " + scene_.camera_source);
    const std::string want =
        req_.camera_node ? "node " + std::to_string(*req_.camera_node) : "node \"" + *req_.camera_name + "\"";
    const CameraNode* found = nullptr;
    std::string have;
    for (const CameraNode& c : cameras_) {
      const tinygltf::Node& n = model_.nodes[std::size_t(c.node)];
      if ((req_.camera_node && c.node == *req_.camera_node) ||
          (req_.camera_name && n.name == *req_.camera_name))
        found = &c;
      have += (have.empty() ? "" : ", ") + std::to_string(c.node) +
              (n.name.empty() ? "" : " \"" + util::printable(n.name) + "\"");
    }
    if (!found)
      ctx_.fail(req_.camera_path,
                "expected a node with a camera in the placed scene of " + req_.file.string() + ", got " +
                    want + (have.empty() ? " (the scene has no camera)" : "; its camera nodes: " + have));
    const tinygltf::Node& n = model_.nodes[std::size_t(found->node)];
    const std::size_t ci =
        doc_.checked(n.camera, model_.cameras.size(), "nodes[" + std::to_string(found->node) + "].camera",
                     "camera", "cameras");
    const tinygltf::Camera& gc = model_.cameras[ci];
    const std::string cp = "cameras[" + std::to_string(ci) + "]";
    if (gc.type != "perspective")
      fail(cp, "only perspective cameras can be the scene camera (got \"" + util::printable(gc.type) + "\")");
    const double yfov = gc.perspective.yfov;
    if (!(yfov > 0.0 && yfov < 3.14159265358979))
      fail(cp + ".perspective.yfov", "expected radians in (0, pi)");
    const glm::dmat3 lin(found->world);
    const glm::dvec3 fwd = lin * glm::dvec3(0, 0, -1), up = lin * glm::dvec3(0, 1, 0);
    const glm::dvec3 pos(found->world[3]);
    if (!(glm::length(fwd) > 0.0) || !(glm::length(glm::cross(fwd, up)) > 0.0))
      fail("nodes[" + std::to_string(found->node) + "]", "the camera's orientation is degenerate");
    for (int k = 0; k < 3; ++k)
      if (!(std::abs(pos[k]) <= kMaxCoordinate))
        fail("nodes[" + std::to_string(found->node) + "]", "the camera lies beyond 1e12 scene units");
    CameraDesc& cam = scene_.camera;
    cam.position = pos;
    cam.forward = glm::normalize(fwd);
    cam.up = glm::normalize(up - glm::dot(up, cam.forward) * cam.forward);
    cam.fov_deg = yfov * 180.0 / 3.14159265358979323846;
    cam.fov_axis = 'y';
    if (gc.perspective.aspectRatio > 0.0 &&
        std::abs(gc.perspective.aspectRatio - double(cam.width) / double(cam.height)) >
            1e-3 * gc.perspective.aspectRatio)
      warn("the camera's aspectRatio differs from camera.resolution's: the vertical field of view is kept",
           format_double(gc.perspective.aspectRatio));
    scene_.camera_source = req_.camera_path + ": " + req_.file.string() + ": nodes[" +
                           std::to_string(found->node) + "]" +
                           (n.name.empty() ? "" : " \"" + util::printable(n.name) + "\"") + ", " + cp;
  }

  // Rays are traced in single precision: placed vertices must stay within kMaxCoordinate.
  // The object's world bounds grow with every placed vertex (relray info).
  void add_bounds(const MeshDesc& m, const glm::dmat4& world, const std::string& np) {
    for (const MeshPrimitive& p : m.primitives)
      for (std::size_t v = 0; v < p.vertex_count(); ++v) {
        const glm::dvec3 w(world *
                           glm::dvec4(p.positions[3 * v], p.positions[3 * v + 1], p.positions[3 * v + 2], 1));
        for (int k = 0; k < 3; ++k)
          if (!(std::abs(w[k]) <= kMaxCoordinate))
            fail(np, "a vertex placed by this node lies at " + format_double(w[k]) + ", beyond " +
                         format_double(kMaxCoordinate) +
                         " scene units (rays are traced in single precision)");
        if (!bounded_) {
          obj_.bounds_min = obj_.bounds_max = w;
          bounded_ = true;
        }
        obj_.bounds_min = glm::min(obj_.bounds_min, w);
        obj_.bounds_max = glm::max(obj_.bounds_max, w);
      }
  }

  // The scene's mesh index of glTF mesh `gi` (made on first use), or -1 when it has no
  // triangles.
  int mesh(int gi) {
    if (mesh_of_[std::size_t(gi)] != -1)
      return mesh_of_[std::size_t(gi)] < 0 ? -1 : mesh_of_[std::size_t(gi)];
    const tinygltf::Mesh& gm = model_.meshes[std::size_t(gi)];
    auto out = std::make_shared<MeshDesc>();
    out->name = gm.name.empty() ? "meshes[" + std::to_string(gi) + "]" : gm.name;
    for (std::size_t pi = 0; pi < gm.primitives.size(); ++pi) {
      const std::string pp = "meshes[" + std::to_string(gi) + "].primitives[" + std::to_string(pi) + "]";
      const tinygltf::Primitive& p = gm.primitives[pi];
      if (!p.targets.empty()) warn("morph targets are ignored: meshes are rendered without them", out->name);
      MeshPrimitive prim;
      if (!read_primitive(
              model_, p, pp, prim, [&](const std::string& w, const std::string& what) { fail(w, what); },
              [&](const std::string& what) { warn(what, out->name); }))
        continue; // points or lines
      prim.material = materials_.material(p.material, !prim.colours.empty(), pp);
      // The default material (no "material") is single-sided too (glTF 2.0 section 3.9.6).
      prim.double_sided = p.material >= 0 && model_.materials[std::size_t(p.material)].doubleSided;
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

  const Context& ctx_;
  const GltfRequest& req_;
  Document doc_;
  const tinygltf::Model& model_;
  gltf::Materials materials_;
  Scene& scene_;
  ObjectDesc& obj_;
  std::vector<int> mesh_of_; // glTF mesh -> scene mesh; -1 not yet made, -2 no triangles
  struct CameraNode {
    int node;
    glm::dmat4 world;
  };
  std::vector<CameraNode> cameras_; // nodes of the placed scene with a camera
  int lights_skipped_ = 0;          // KHR_lights_punctual nodes not imported ("lights" not set)
  bool bounded_ = false;
};

} // namespace

void load_gltf(const Context& ctx, const GltfRequest& request, Scene& scene, ObjectDesc& obj) {
  Loader(ctx, request, scene, obj).run();
}

} // namespace relray::scene::detail
