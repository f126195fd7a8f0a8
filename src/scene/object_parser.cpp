// Scene objects: analytic shapes and triangle meshes.
#include "gltf/loader.h"
#include "inline_mesh_text.h"
#include "sections.h"

#include "relray/scene/limits.h"

#include <glm/common.hpp>

#include <algorithm>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

namespace relray::scene::detail {

namespace {

// A feature (radius, box edge) must be large against the float spacing at its position,
// or Embree's single-precision geometry cannot represent it.
void require_resolvable(const ObjectReader& r, const std::string& key, double size, const glm::dvec3& where) {
  const double m = std::max({1e-24, std::abs(where.x), std::abs(where.y), std::abs(where.z)});
  const double lo = kMinRelativeFeature * m;
  if (size < lo)
    r.ctx().fail(r.path_of(key), "expected a size >= " + format_double(lo) +
                                     " (1e-6 of the object's largest coordinate; rays are traced in "
                                     "single precision), got " +
                                     format_double(size));
}

// Index of the material called by the string at `v`.
int material_index(const Context& ctx, const Json& v, const std::string& path,
                   const std::vector<MaterialDesc>& materials) {
  const std::string name = read_string(ctx, v, path);
  const auto it =
      std::find_if(materials.begin(), materials.end(), [&](const MaterialDesc& m) { return m.name == name; });
  if (it != materials.end()) return int(it - materials.begin());
  std::string known;
  for (const MaterialDesc& m : materials)
    known += (known.empty() ? "\"" : ", \"") + m.name + "\"";
  ctx.fail(path, "unknown material \"" + name + "\"; " +
                     (known.empty() ? std::string("the scene defines no materials")
                                    : "defined materials: " + known));
}

// The keys every object type has, read right after its type: the optional name and the
// material.
void read_common(ObjectReader& r, ObjectDesc& obj, const std::vector<MaterialDesc>& materials) {
  if (const Json* n = r.find("name")) {
    obj.name = read_string(r.ctx(), *n, r.path_of("name"));
    if (obj.name.empty()) r.ctx().fail(r.path_of("name"), "expected a non-empty string, got an empty string");
  }
  if (const Json* m = r.require("material", "a material name"))
    obj.material = material_index(r.ctx(), *m, r.path_of("material"), materials);
}

void read_sphere(ObjectReader& r, ObjectDesc& obj) {
  obj.type = ObjectDesc::Type::Sphere;
  obj.center = r.position("center");
  obj.radius = r.number("radius", Range::greater(0));
  r.finish();
  if (obj.radius > kMaxCoordinate)
    r.ctx().fail(r.path_of("radius"), "expected a radius <= " + format_double(kMaxCoordinate) +
                                          " scene units (rays are traced in single precision), got " +
                                          format_double(obj.radius));
  require_resolvable(r, "radius", obj.radius, obj.center);
}

void read_plane(ObjectReader& r, ObjectDesc& obj, const std::vector<MaterialDesc>& materials) {
  obj.type = ObjectDesc::Type::Plane;
  obj.point = r.position("point");
  obj.normal = r.direction("normal");
  if (const Json* c = r.find("checker")) {
    ObjectReader cr(r.ctx(), *c, r.path_of("checker"));
    CheckerDesc checker;
    checker.size = cr.number("size", Range::greater(0), 1.0);
    if (const Json* m = cr.require("material", "a material name"))
      checker.material = material_index(r.ctx(), *m, cr.path_of("material"), materials);
    cr.finish();
    obj.checker = checker;
  }
  r.finish();
}

void read_box(ObjectReader& r, ObjectDesc& obj) {
  obj.type = ObjectDesc::Type::Box;
  obj.box_min = r.position("min");
  obj.box_max = r.position("max");
  r.finish();
  for (int a = 0; a < 3; ++a)
    if (!(obj.box_min[a] < obj.box_max[a]))
      r.ctx().fail(index_path(r.path_of("max"), std::size_t(a)),
                   "expected max > min on every axis, got min " + format_double(obj.box_min[a]) +
                       " and max " + format_double(obj.box_max[a]) + " on axis " + "xyz"[a]);
  for (int a = 0; a < 3; ++a)
    require_resolvable(r, "max", obj.box_max[a] - obj.box_min[a],
                       glm::max(glm::abs(obj.box_min), glm::abs(obj.box_max)));
}

// Zero area (repeated or collinear vertices): no normal, and Embree would drop it
// silently. The test is relative (sine of the corner angle), so scale does not matter.
bool zero_area(const std::vector<glm::dvec3>& v, const glm::ivec3& tri) {
  const glm::dvec3 e1 = v[std::size_t(tri[1])] - v[std::size_t(tri[0])];
  const glm::dvec3 e2 = v[std::size_t(tri[2])] - v[std::size_t(tri[0])];
  const double l1 = glm::length(e1), l2 = glm::length(e2);
  return l1 == 0.0 || l2 == 0.0 || glm::length(glm::cross(e1 / l1, e2 / l2)) < 1e-12;
}

void read_mesh(ObjectReader& r, ObjectDesc& obj) {
  obj.type = ObjectDesc::Type::Mesh;
  const Context& ctx = r.ctx();
  const std::string vp = r.path_of("vertices");
  const std::string tp = r.path_of("triangles");
  const Json* verts_json = r.require("vertices", "an array of [x, y, z] vertices");
  const Json* tris_json = r.require("triangles", "an array of [i, j, k] vertex indices");
  r.finish();

  // Arrays the loader's fast path read (inline_mesh_text.h) are in the document as []:
  // their numbers were read exactly as below and their coordinates bounded; the checks that
  // need both arrays follow, and a failed one has the file read again the generic way,
  // which reports it.
  InlineMeshes* fast = ctx.inline_meshes();
  MeshArray* fast_verts = fast ? fast->find(vp) : nullptr;
  MeshArray* fast_tris = fast ? fast->find(tp) : nullptr;

  if (fast_verts) {
    obj.vertices = std::move(fast_verts->vertices);
    fast_verts->taken = true;
  } else {
    const Json& verts = read_array(ctx, *verts_json, vp, "[x, y, z] vertices");
    if (verts.empty()) ctx.fail(vp, "expected a non-empty array of [x, y, z] vertices, got an empty array");
    obj.vertices.reserve(verts.size());
    for (std::size_t i = 0; i < verts.size(); ++i)
      obj.vertices.push_back(read_position(ctx, verts[i], index_path(vp, i)));
  }

  const long long last = static_cast<long long>(obj.vertices.size()) - 1;
  if (fast_tris) {
    for (const glm::ivec3& tri : fast_tris->triangles)
      if (tri[0] > last || tri[1] > last || tri[2] > last || zero_area(obj.vertices, tri))
        throw FastPathRetry{};
    obj.triangles = std::move(fast_tris->triangles);
    fast_tris->taken = true;
    return;
  }
  const Json& tris = read_array(ctx, *tris_json, tp, "[i, j, k] vertex indices");
  if (tris.empty())
    ctx.fail(tp, "expected a non-empty array of [i, j, k] vertex indices, got an empty array");
  obj.triangles.reserve(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const std::string p = index_path(tp, t);
    if (!tris[t].is_array() || tris[t].size() != 3)
      ctx.fail(p, "expected a triangle [i, j, k] of vertex indices, got " + describe_value(tris[t]));
    glm::ivec3 tri;
    for (int k = 0; k < 3; ++k) {
      const std::string ip = index_path(p, std::size_t(k));
      const Json& idx = tris[t][std::size_t(k)];
      if (!idx.is_number())
        ctx.fail(ip, "expected a vertex index (an integer in [0, " + std::to_string(last) + "]), got " +
                         describe_value(idx));
      tri[k] = int(read_integer(ctx, idx, ip, 0, last));
    }
    if (zero_area(obj.vertices, tri))
      ctx.fail(p, "degenerate triangle [" + std::to_string(tri[0]) + ", " + std::to_string(tri[1]) + ", " +
                      std::to_string(tri[2]) + "]: its vertices are repeated or collinear (zero area)");
    obj.triangles.push_back(tri);
  }
}

// The object's transform on top of the file's node hierarchy: translate * rotate * scale.
glm::dmat4 read_transform(ObjectReader& r) {
  const Context& ctx = r.ctx();
  glm::dmat4 m(1.0);
  if (r.has("translate")) m = glm::translate(m, r.position("translate"));
  if (const Json* rot = r.find("rotate")) {
    ObjectReader rr(ctx, *rot, r.path_of("rotate"));
    if (const Json* q = rr.find("quaternion")) {
      const std::string qp = rr.path_of("quaternion");
      const Json& a = read_array(ctx, *q, qp, "[x, y, z, w] quaternion components");
      if (a.size() != 4) ctx.fail(qp, "expected a quaternion [x, y, z, w], got " + describe_value(*q));
      glm::dquat quat(read_number(ctx, a[3], index_path(qp, 3)), read_number(ctx, a[0], index_path(qp, 0)),
                      read_number(ctx, a[1], index_path(qp, 1)), read_number(ctx, a[2], index_path(qp, 2)));
      const double len = glm::length(quat);
      if (!(len > 0.0)) ctx.fail(qp, "expected a non-zero quaternion");
      rr.finish();
      m = m * glm::mat4_cast(quat / len);
    } else {
      const glm::dvec3 axis = rr.direction("axis");
      const double angle = rr.number("angle_deg", Range::any());
      rr.finish();
      m = glm::rotate(m, angle * 3.14159265358979323846 / 180.0, axis);
    }
  }
  if (const Json* s = r.find("scale")) {
    const std::string sp = r.path_of("scale");
    glm::dvec3 k;
    if (s->is_number())
      k = glm::dvec3(read_number(ctx, *s, sp, Range::greater(0)));
    else
      k = read_vec3(ctx, *s, sp);
    for (int a = 0; a < 3; ++a)
      if (!(k[a] != 0.0)) ctx.fail(sp, "expected non-zero scale factors");
    m = glm::scale(m, k);
  }
  return m;
}

void read_gltf(ObjectReader& r, ObjectDesc& obj, Scene& scene) {
  obj.type = ObjectDesc::Type::Gltf;
  const Context& ctx = r.ctx();
  if (const Json* n = r.find("name")) {
    obj.name = read_string(ctx, *n, r.path_of("name"));
    if (obj.name.empty()) ctx.fail(r.path_of("name"), "expected a non-empty string, got an empty string");
  }
  GltfRequest req;
  req.path = r.path_of("file");
  const std::string file = r.string("file");
  if (const Json* s = r.find("scene")) {
    if (s->is_string())
      req.scene_name = read_string(ctx, *s, r.path_of("scene"));
    else
      req.scene_index = read_integer(ctx, *s, r.path_of("scene"), 0);
  }
  req.transform = read_transform(r);
  req.emissive_luminance = r.number("emissive_luminance", Range::at_least(0), 1000.0);
  if (const Json* l = r.find("lights")) req.import_lights = read_bool(ctx, *l, r.path_of("lights"));
  if (const Json* x = r.find("relray_extras"))
    req.relray_extras = read_bool(ctx, *x, r.path_of("relray_extras"));
  if (const Json* a = r.find("allow_outside_folder"))
    req.allow_outside_folder = read_bool(ctx, *a, r.path_of("allow_outside_folder"));
  if (const Json* c = r.find("camera")) {
    req.camera_path = r.path_of("camera");
    if (c->is_string())
      req.camera_name = read_string(ctx, *c, req.camera_path);
    else
      req.camera_node = read_integer(ctx, *c, req.camera_path, 0);
  }
  r.finish();
  if (file.empty()) ctx.fail(req.path, "expected a glTF file name (.gltf or .glb), got an empty string");
  req.file = ctx.base_dir() / std::filesystem::path(file);
  req.object_name = obj.name;
  obj.gltf_file = req.file;
  load_gltf(ctx, req, scene, obj);
}

} // namespace

void parse_objects(const Context& ctx, const Json& v, const std::string& path, Scene& scene) {
  const std::vector<MaterialDesc>& materials = scene.materials;
  read_array(ctx, v, path, "objects");
  std::vector<ObjectDesc>& out = scene.objects;
  std::size_t planes = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string p = index_path(path, i);
    ObjectReader r(ctx, v[i], p);
    // The type selects the model, and with it every other key the object may have.
    const std::string type_p = r.path_of("type");
    const Json* type_json = r.find("type");
    if (!type_json)
      ctx.fail(type_p,
               "missing required key (expected one of \"sphere\", \"plane\", \"box\", \"mesh\", \"gltf\")");
    const std::string type = read_choice(ctx, *type_json, type_p, {"sphere", "plane", "box", "mesh", "gltf"});

    ObjectDesc obj;
    obj.name = p;
    if (type == "gltf") {
      read_gltf(r, obj, scene);
      out.push_back(std::move(obj));
      continue;
    }
    read_common(r, obj, materials);
    if (type == "sphere")
      read_sphere(r, obj);
    else if (type == "plane") {
      // Planes are intersected by every ray outside the BVH, so their number multiplies
      // the cost of a render: bounded, to keep render time linear in pixels x spp x lights.
      if (++planes > std::size_t(kMaxPlanes))
        ctx.fail(type_p, "too many planes: at most " + std::to_string(kMaxPlanes) +
                             " per scene (every ray tests every plane; use boxes or meshes for more)");
      read_plane(r, obj, materials);
    } else if (type == "box")
      read_box(r, obj);
    else
      read_mesh(r, obj);
    out.push_back(std::move(obj));
  }
}

} // namespace relray::scene::detail
