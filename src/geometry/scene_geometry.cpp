#include "relray/geometry/embree_scene.h"

#include "packet_lanes.h"
#include "relray/geometry/fp_mode.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>
#include <limits>
#include <string>

namespace relray::geometry {

namespace {

RTCGeometry make_triangles(RTCDevice dev, const std::vector<glm::dvec3>& v,
                           const std::vector<glm::ivec3>& tri) {
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree allocates these buffers itself, with the padding its 16-byte loads need.
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), v.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), tri.size()));
  if (!vb || !ib) return g; // the error callback has the reason; Device::check throws
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k)
      vb[3 * i + size_t(k)] = float(v[i][k]);
  for (size_t i = 0; i < tri.size(); ++i)
    for (int k = 0; k < 3; ++k)
      ib[3 * i + size_t(k)] = unsigned(tri[i][k]);
  return g;
}

// The light does not see the back of a single-sided glTF primitive either
// (MeshPrimitive::double_sided): such a face shadows only what lies behind its front, as
// seen from the light. A shadow ray runs from the surface toward the light, against the
// light's own rays, so the face is skipped when the shadow ray meets its front
// (d . Ng < 0). A closed mesh still shadows: a ray through it meets a back face as it leaves.
// Embree calls this for each candidate hit of a shadow ray on such a primitive, with the ray
// in the instanced mesh's own coordinates; there the test is the world one,
// d_local . Ng = (M^-1 d) . Ng = d . (M^-T Ng), with the normal end_intersect places
// (Embree's Ng faces the counter-clockwise front, as end_intersect finds it).
void cull_back_faces(const RTCFilterFunctionNArguments* args) {
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const double d = double(RTCRayN_dir_x(args->ray, args->N, i)) * RTCHitN_Ng_x(args->hit, args->N, i) +
                     double(RTCRayN_dir_y(args->ray, args->N, i)) * RTCHitN_Ng_y(args->hit, args->N, i) +
                     double(RTCRayN_dir_z(args->ray, args->N, i)) * RTCHitN_Ng_z(args->hit, args->N, i);
    if (d < 0.0) args->valid[i] = 0;
  }
}

// One glTF mesh as an Embree scene of its own (one triangle geometry per primitive, geomID
// = primitive index), instanced by every node that places the mesh. The vertex and index
// arrays are shared with Embree, not copied (the positions carry the padding float its
// 16-byte loads need: scene/mesh.h).
RTCScene make_mesh_scene(RTCDevice dev, const scene::MeshDesc& mesh) {
  RTCScene s = rtcNewScene(dev);
  rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
  for (const scene::MeshPrimitive& p : mesh.primitives) {
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, p.positions.data(), 0,
                               3 * sizeof(float), p.vertex_count());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, p.indices.data(), 0,
                               3 * sizeof(std::uint32_t), p.triangle_count());
    if (!p.double_sided) rtcSetGeometryOccludedFilterFunction(g, &cull_back_faces);
    rtcCommitGeometry(g);
    rtcAttachGeometry(s, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(s);
  return s;
}

void box_mesh(const glm::dvec3& lo, const glm::dvec3& hi, std::vector<glm::dvec3>& v,
              std::vector<glm::ivec3>& t) {
  for (int i = 0; i < 8; ++i)
    v.emplace_back(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
  // Two triangles per face, wound outward (normals are faced toward the viewer anyway).
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    t.emplace_back(q[0], q[1], q[2]);
    t.emplace_back(q[0], q[2], q[3]);
  }
}

} // namespace

namespace packet {

void check_ray(const Ray& r) {
  constexpr double kMax = 1e18;
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(r.origin[i]) < kMax) || !std::isfinite(r.direction[i]))
      throw GeometryError(
          "ray outside the range Embree can trace (origin beyond 1e18 or non-finite direction)");
}

RTCRay to_embree(const Ray& r) {
  check_ray(r);
  RTCRay e;
  e.org_x = float(r.origin.x);
  e.org_y = float(r.origin.y);
  e.org_z = float(r.origin.z);
  e.dir_x = float(r.direction.x);
  e.dir_y = float(r.direction.y);
  e.dir_z = float(r.direction.z);
  e.tnear = float(r.tnear);
  e.tfar = r.tfar >= double(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity()
                                                               : float(r.tfar);
  e.time = 0.0f;
  e.mask = 0xFFFFFFFFu;
  e.id = 0;
  e.flags = 0;
  return e;
}

} // namespace packet

using packet::to_embree;

SceneGeometry::SceneGeometry(const Device& device, const scene::Scene& sc) : device_(device) {
  RTCDevice dev = static_cast<RTCDevice>(device.handle());
  RTCScene s = rtcNewScene(dev);
  scene_ = s;
  device.check("creating the scene");
  rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
  for (size_t oi = 0; oi < sc.objects.size(); ++oi) {
    const scene::ObjectDesc& o = sc.objects[oi];
    RTCGeometry g = nullptr;
    glm::dvec3 center(0.0);
    const bool sphere = o.type == scene::ObjectDesc::Type::Sphere;
    switch (o.type) {
    case scene::ObjectDesc::Type::Sphere: {
      g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
      auto* vb = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
      if (vb) {
        vb[0] = float(o.center.x);
        vb[1] = float(o.center.y);
        vb[2] = float(o.center.z);
        vb[3] = float(o.radius);
      }
      center = o.center;
      ++stats_.spheres;
      break;
    }
    case scene::ObjectDesc::Type::Plane:
      planes_.push_back(Plane{o.point, glm::normalize(o.normal), int(oi)});
      ++stats_.planes;
      continue; // not in the BVH

    case scene::ObjectDesc::Type::Box: {
      std::vector<glm::dvec3> v;
      std::vector<glm::ivec3> t;
      box_mesh(o.box_min, o.box_max, v, t);
      g = make_triangles(dev, v, t);
      stats_.triangles += int(t.size());
      break;
    }
    case scene::ObjectDesc::Type::Mesh:
      g = make_triangles(dev, o.vertices, o.triangles);
      stats_.triangles += int(o.triangles.size());
      break;
    case scene::ObjectDesc::Type::Gltf:
      add_instances(sc, int(oi));
      continue;
    }
    device.check("creating geometry for objects[" + std::to_string(oi) + "]");
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(s, g);
    rtcReleaseGeometry(g);
    device.check("attaching objects[" + std::to_string(oi) + "]");
    if (id >= object_of_geom_.size()) {
      object_of_geom_.resize(id + 1, -1);
      sphere_center_.resize(id + 1, glm::dvec3(0.0));
      is_sphere_.resize(id + 1, 0);
    }
    is_sphere_[id] = sphere ? 1 : 0;
    object_of_geom_[id] = int(oi);
    sphere_center_[id] = center;
  }
  rtcCommitScene(s);
  device.check("building the BVH");
  // Packets of the widest native width Embree was built for, unless single rays are forced.
  const char* single = std::getenv("RELRAY_SINGLE_RAYS");
  if (!(single && *single && std::string(single) != "0")) {
    if (rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED))
      packet_width_ = 16;
    else if (rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED))
      packet_width_ = 8;
    else if (rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED))
      packet_width_ = 4;
  }
  bvh_empty_ = object_of_geom_.empty();
  if (!bvh_empty_) {
    RTCBounds b;
    rtcGetSceneBounds(s, &b);
    bvh_lower_ = {b.lower_x, b.lower_y, b.lower_z};
    bvh_upper_ = {b.upper_x, b.upper_y, b.upper_z};
  }
}

void SceneGeometry::add_instances(const scene::Scene& sc, int oi) {
  RTCDevice dev = static_cast<RTCDevice>(device_.handle());
  RTCScene top = static_cast<RTCScene>(scene_);
  if (mesh_scenes_.size() < sc.meshes.size()) {
    mesh_scenes_.resize(sc.meshes.size(), nullptr);
    meshes_.resize(sc.meshes.size());
  }
  const scene::ObjectDesc& o = sc.objects[std::size_t(oi)];
  for (std::size_t k = 0; k < o.instances.size(); ++k) {
    const scene::InstanceDesc& in = o.instances[k];
    const std::size_t mi = std::size_t(in.mesh);
    if (!mesh_scenes_[mi]) {
      meshes_[mi] = sc.meshes[mi];
      mesh_scenes_[mi] = make_mesh_scene(dev, *meshes_[mi]);
      device_.check("building the BVH of mesh " + meshes_[mi]->name);
      stats_.stored_triangles += (long long)meshes_[mi]->triangle_count();
    }
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, static_cast<RTCScene>(mesh_scenes_[mi]));
    const glm::mat4 m(in.transform); // Embree's transforms are single precision
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, glm::value_ptr(m));
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(top, g);
    rtcReleaseGeometry(g);
    device_.check("instancing " + o.name + " node " + in.node);
    if (id >= object_of_geom_.size()) {
      object_of_geom_.resize(id + 1, -1);
      sphere_center_.resize(id + 1, glm::dvec3(0.0));
      is_sphere_.resize(id + 1, 0);
    }
    if (id >= instance_of_geom_.size()) instance_of_geom_.resize(id + 1);
    object_of_geom_[id] = oi;
    // Normals transform with the inverse transpose; it also keeps a mirrored node's faces
    // facing out (a negative determinant flips the winding, glTF 2.0 section 3.7.4).
    instance_of_geom_[id] = Instance{
        meshes_[mi].get(), glm::transpose(glm::inverse(glm::dmat3(in.transform))), glm::dmat3(in.transform)};
    ++stats_.instances;
    stats_.instanced_triangles += (long long)meshes_[mi]->triangle_count();
  }
}

// Planes see the ray as Embree's geometry does, with origin and direction rounded to
// float (then intersected in double), so that a plane and the triangles resting on it
// resolve their contact alike.
SceneGeometry::PlaneHit SceneGeometry::nearest_plane(const Ray& ray) const {
  PlaneHit best{ray.tfar, nullptr};
  // (Origins beyond float's range, on far plane hits, stay in double.)
  // (Directions with a component below float's normal range, such as the ~e^-eta downward
  // component of a world ray looking against the motion at eta > 87, stay in double too:
  // rounded to float they would be 0 or lose their precision, and the plane be missed.)
  // (|o| < 1e30 as |o|^2 < 1e60: the same test without the square root.)
  const bool in_float = glm::dot(ray.origin, ray.origin) < 1e60;
  const glm::dvec3 o = in_float ? glm::dvec3(glm::vec3(ray.origin)) : ray.origin;
  constexpr double fmin = double(std::numeric_limits<float>::min());
  const auto tiny = [](double c) { return c != 0.0 && std::abs(c) < fmin; };
  const bool dir_in_float = !(tiny(ray.direction.x) || tiny(ray.direction.y) || tiny(ray.direction.z));
  const glm::dvec3 d = dir_in_float ? glm::dvec3(glm::vec3(ray.direction)) : ray.direction;
  for (const Plane& p : planes_) {
    const double denom = glm::dot(p.normal, d);
    if (denom == 0.0) continue;
    const double t = glm::dot(p.point - o, p.normal) / denom;
    if (t >= ray.tnear && t <= best.t) best = {t, &p};
  }
  return best;
}

// The loader keeps coordinates within 1e12, so only origins on far plane hits (rays close
// to grazing reach them at any distance) lie beyond; Embree aborts on origins past ~1e18
// and loses all precision well before. Such a ray is moved along itself to where it meets
// the BVH's bounds (which it then cannot have met earlier), or reported as missing it.
Ray SceneGeometry::traceable(const Ray& ray, bool& misses_bvh) const {
  misses_bvh = bvh_empty_;
  constexpr double kNear = 1e12;
  const glm::dvec3& o = ray.origin;
  if (misses_bvh || (std::abs(o.x) <= kNear && std::abs(o.y) <= kNear && std::abs(o.z) <= kNear)) return ray;
  double t0 = ray.tnear, t1 = ray.tfar;
  for (int i = 0; i < 3; ++i) {
    const double inv = 1.0 / ray.direction[i];
    double ta = (bvh_lower_[i] - o[i]) * inv, tb = (bvh_upper_[i] - o[i]) * inv;
    if (ta > tb) std::swap(ta, tb);
    if (!std::isnan(ta)) t0 = std::max(t0, ta);
    if (!std::isnan(tb)) t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) {
    misses_bvh = true;
    return ray;
  }
  // Start a little before the box (its size, in double) and keep the remaining range.
  const double margin = glm::length(bvh_upper_ - bvh_lower_) + 1.0;
  const double start = std::max(ray.tnear, t0 - margin);
  return Ray{o + start * ray.direction, ray.direction, 0.0, ray.tfar - start};
}

SceneGeometry::~SceneGeometry() {
  if (scene_) rtcReleaseScene(static_cast<RTCScene>(scene_));
  for (void* m : mesh_scenes_)
    if (m) rtcReleaseScene(static_cast<RTCScene>(m));
}

bool SceneGeometry::begin_intersect(const Ray& ray, Hit& h, Ray& traced, double& shift) const {
  h = Hit{};
  traced = ray;
  // Planes first, in double; their distance is reported at Embree's single precision like
  // every other hit, so that one shadow-ray offset (64 float ulps) fits all geometry.
  if (!planes_.empty()) {
    const PlaneHit ph = nearest_plane(ray);
    if (ph.plane) traced.tfar = plane_hit(ray.origin, ray.direction, ph, h);
  }
  bool misses_bvh = false;
  traced = traceable(traced, misses_bvh);
  shift = traced.origin == ray.origin ? 0.0 : glm::length(traced.origin - ray.origin);
  return !misses_bvh;
}

double SceneGeometry::plane_hit(const glm::dvec3& origin, const glm::dvec3& direction, const PlaneHit& ph,
                                Hit& h) const {
  const double tf = ph.t < double(std::numeric_limits<float>::max()) ? double(float(ph.t)) : ph.t;
  h.hit = true;
  h.t = tf;
  h.position = origin + h.t * direction;
  h.object = ph.plane->object;
  h.normal = glm::dot(ph.plane->normal, direction) > 0.0 ? -ph.plane->normal : ph.plane->normal;
  h.shading_normal = h.normal;
  return tf;
}

// (end_intersect, gather_hit and finish_hits: hit_normals.cpp)

Hit SceneGeometry::past_culled(Ray ray, double t) const {
  // Each culled face is stepped over by a relative 2^-20 of its distance (float's own
  // rounding of Embree's hit distance is 2^-24), at most 64 of them along one ray.
  for (int n = 0; n < 64; ++n) {
    ray.tnear = std::max(ray.tnear, t + std::max(t, 1e-30) * 0x1p-20);
    Hit h;
    Ray traced;
    double shift = 0.0;
    if (!begin_intersect(ray, h, traced, shift)) return h;
    const EmbreeHit e = trace_one(traced);
    if (!end_intersect(ray.origin, ray.direction, shift, e, h)) return h;
    t = h.t;
  }
  return Hit{}; // a stack of more than 64 culled faces: seen through
}

SceneGeometry::EmbreeHit SceneGeometry::trace_one(const Ray& traced) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray = to_embree(traced);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  {
    // FTZ/DAZ only around Embree's own work (fp_mode.h): shading keeps IEEE subnormals.
    const ScopedTraceFpMode fp;
    rtcIntersect1(static_cast<RTCScene>(scene_), &ctx, &rh);
  }
  return EmbreeHit{rh.hit.geomID,
                   rh.hit.instID[0],
                   rh.hit.primID,
                   rh.ray.tfar,
                   rh.hit.u,
                   rh.hit.v,
                   {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z}};
}

Hit SceneGeometry::intersect(const Ray& ray) const {
  Hit h;
  Ray traced;
  double shift = 0.0;
  if (!begin_intersect(ray, h, traced, shift)) return h;
  if (end_intersect(ray.origin, ray.direction, shift, trace_one(traced), h)) return past_culled(ray, h.t);
  return h;
}

bool SceneGeometry::occluded(const Ray& ray) const {
  if (!planes_.empty() && nearest_plane(ray).plane) return true;
  bool misses_bvh = false;
  const Ray t = traceable(ray, misses_bvh);
  if (misses_bvh) return false;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r = to_embree(t);
  {
    const ScopedTraceFpMode fp;
    rtcOccluded1(static_cast<RTCScene>(scene_), &ctx, &r);
  }
  return r.tfar < 0.0f;
}

} // namespace relray::geometry
