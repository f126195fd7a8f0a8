// RAII wrappers for an Embree device and a committed Embree scene built from the scene
// description (Embree 3 API). Embree reports errors through a callback; we record them
// and turn them into GeometryError exceptions after each set-up call, so that no C
// callback ever throws through Embree.
#pragma once

#include "relray/geometry/ray.h"
#include "relray/scene/scene.h"

#include <glm/mat3x3.hpp>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace relray::geometry {

class GeometryError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Owns an RTCDevice. Not copyable; the scenes made from it must not outlive it.
class Device {
public:
  explicit Device(const std::string& config = "");
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  void* handle() const { return device_; } // RTCDevice, opaque outside src/geometry
  // Throws GeometryError if Embree reported an error since the last check.
  void check(const std::string& during) const;
  // The bytes Embree holds now (BVHs, instances, its copies of buffers), from its memory
  // monitor callback: for memory measurements (bench/gltf_instancing_bench.cpp).
  long long embree_bytes() const;

  struct ErrorState;

private:
  void* device_ = nullptr;
  std::unique_ptr<ErrorState> errors_;
};

// Per-object counts, for `relray info` and statistics.
struct GeometryStats {
  int spheres = 0, planes = 0, triangles = 0; // triangles: of boxes and inline meshes
  // glTF: Embree instances, the triangles they place, and the triangles stored once per
  // mesh (the memory: a mesh placed by many nodes is stored once).
  long long instances = 0, instanced_triangles = 0, stored_triangles = 0;
};

// An immutable, committed Embree scene plus the scene's infinite planes. Thread-safe for
// concurrent queries. It does not depend on where the camera is: spheres, boxes and meshes
// are in Embree's BVH, and planes are intersected analytically in double beside it (an
// infinite plane has no finite bounds for a BVH), so one build serves an observer anywhere.
class SceneGeometry {
public:
  SceneGeometry(const Device& device, const scene::Scene& scene);
  ~SceneGeometry();
  SceneGeometry(const SceneGeometry&) = delete;
  SceneGeometry& operator=(const SceneGeometry&) = delete;

  // Closest hit along the ray within [tnear, tfar].
  Hit intersect(const Ray& ray) const;
  // True if anything blocks the ray within [tnear, tfar] (shadow rays).
  bool occluded(const Ray& ray) const;
  // The same for many rays at once: hits[i] = intersect(rays[i]), blocked[i] =
  // occluded(rays[i]), traced through Embree's ray packets of packet_width() (rtcIntersect4/
  // 8/16 and rtcOccluded4/8/16), or one ray at a time when the width is 1. The spans have
  // the same size. Embree's packet traversal rounds a few hit distances differently from
  // its single-ray traversal (a few float ulps of t): images agree within 1e-5 per pixel
  // (tests/e2e/fast_paths_test.cpp).
  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const;
  // Primary rays: hits[i] = intersect(Ray{origin, directions[i]}) (tnear 0, tfar infinite),
  // the same hits, with what depends only on the shared origin (its rounding to float, each
  // plane's numerator, its range checks) worked out once.
  void intersect(const glm::dvec3& origin, std::span<const glm::dvec3> directions, std::span<Hit> hits) const;
  // The batch shading's lean form of intersect(origin, directions, hits), for a scene and
  // origin where lean_from(origin) holds: the same hits in arrays, only what the shading of
  // such a scene reads (no glTF instances: no surface, no shading normal or smooth offset
  // of a hit's own; traceable() leaves the origin alone). Ray i's hit: object[i] (-1 for a
  // miss, when the other arrays' element i is not written), t[i], the point p*[i] and the
  // unit normal n*[i], each the bits intersect() gives. No Hit structs to clear and fill.
  struct HitArrays {
    double *t, *px, *py, *pz, *nx, *ny, *nz;
    int* object;
  };
  bool lean_from(const glm::dvec3& origin) const;
  void intersect_lean(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                      const HitArrays& out) const;
  // occluded(direction, origins, blocked) where lean_from holds for the primary rays'
  // origin: the same answers, the planes' tests over a chunk in SIMD lanes and a chunk's
  // packets traced in one FTZ/DAZ scope (origins beyond traceable()'s range, or a direction
  // that is not finite, go through occluded itself).
  void occluded_lean(const glm::dvec3& direction, std::span<const glm::dvec3> origins,
                     std::span<char> blocked) const;
  void occluded(std::span<const Ray> rays, std::span<char> blocked) const;
  // Shadow rays toward a directional light: blocked[i] = occluded(Ray{origins[i], direction})
  // (tnear 0, tfar infinite), with what depends only on the shared direction (its rounding
  // to float, each plane's denominator, its range check) worked out once.
  void occluded(const glm::dvec3& direction, std::span<const glm::dvec3> origins,
                std::span<char> blocked) const;
  // The widest packet Embree reports native support for (rtcGetDeviceProperty
  // RTC_DEVICE_PROPERTY_NATIVE_RAY16/8/4_SUPPORTED), or 1 when RELRAY_SINGLE_RAYS is set
  // in the environment to a value other than 0 (to compare the two, or to rule packets out).
  int packet_width() const { return packet_width_; }
  // The committed RTCScene (opaque outside src/geometry), for benchmarks that trace the
  // same rays through Embree alone.
  void* embree_scene() const { return scene_; }

  const GeometryStats& stats() const { return stats_; }
  bool empty() const { return bvh_empty_ && planes_.empty(); }

private:
  struct Plane {
    glm::dvec3 point, normal; // normal unit
    int object;
  };
  // The nearest plane hit with t in [tnear, tfar], or none.
  struct PlaneHit {
    double t;
    const Plane* plane;
  };
  PlaneHit nearest_plane(const Ray& ray) const;
  // Embree instances of the gltf object `object`'s nodes (one Embree scene per mesh).
  void add_instances(const scene::Scene& scene, int object);
  // Embree's part of a query, for rays whose origin may lie beyond what Embree traces.
  Ray traceable(const Ray& ray, bool& misses_bvh) const;
  // The two halves of intersect() around Embree's query, shared by single rays and packets,
  // working in place on the caller's Hit (no per-lane copies of it in the packet loop).
  // begin_intersect writes the plane hit (or no hit) into `h` and what Embree traces into
  // `traced` (tfar bounded by the plane hit), and `shift`, how far traceable() moved its
  // origin along the ray; false: the ray misses the BVH and `h` is the answer.
  bool begin_intersect(const Ray& ray, Hit& h, Ray& traced, double& shift) const;
  // Embree's answer for one ray (a single query or one lane of a packet).
  struct EmbreeHit {
    unsigned geom_id, inst_id, prim_id;
    float tfar, u, v;
    float ng[3];
  };
  // Embree's answer for one traceable ray.
  EmbreeHit trace_one(const Ray& traced) const;
  // Lane k of an Embree packet's answer (P: RTCRayHitNt<N>; defined where Embree is).
  template <class P> static EmbreeHit lane_hit(const P& packet, int k);
  // Replaces `h` (the plane hit begin_intersect wrote) where Embree found a nearer hit.
  // Returns true when that hit is the back of a single-sided glTF primitive
  // (MeshPrimitive::double_sided), which camera rays do not see: the caller traces on
  // beyond it (past_culled).
  bool end_intersect(const glm::dvec3& origin, const glm::dvec3& direction, double shift, const EmbreeHit& e,
                     Hit& h) const;
  struct Instance;
  // end_intersect in two steps (hit_normals.cpp), so that a packet's square roots and
  // divisions (normalising the geometric and shading normals) run in SIMD lanes:
  // gather_hit does each lane's scalar part and appends it to HitLanes (false: Embree
  // found nothing, h untouched), finish_hits normalises all lanes at once and writes them.
  // The same IEEE operations in the same order as for one ray: the same bits.
  struct HitLanes {
    static constexpr int kMax = 16;
    int count = 0;
    Hit* hit[kMax];
    const Instance* inst[kMax];
    bool culled[kMax];
    bool smooth[kMax];       // vertex normals: the shading normal and smooth offset to do
    std::size_t vi[kMax][3]; // (smooth lanes) the triangle's vertices and weights
    double w[kMax][3];
    // The unnormalised geometric normal, the direction and the placed interpolated normal
    // (zero for lanes without vertex normals); finish_hits normalises them in place.
    alignas(32) double nx[kMax], ny[kMax], nz[kMax], dx[kMax], dy[kMax], dz[kMax];
    alignas(32) double px[kMax], py[kMax], pz[kMax];
    alignas(32) char ok[kMax], flip[kMax];
  };
  bool gather_hit(const glm::dvec3& origin, const glm::dvec3& direction, double shift, const EmbreeHit& e,
                  Hit& h, HitLanes& lanes) const;
  void finish_hits(HitLanes& lanes) const;
  // The hit of `ray` beyond the culled back face at distance t (ray.tnear moved past it).
  Hit past_culled(Ray ray, double t) const;
  // Writes a plane hit at t (nearest_plane's) into h; returns the tfar left to Embree.
  double plane_hit(const glm::dvec3& origin, const glm::dvec3& direction, const PlaneHit& ph, Hit& h) const;
  template <int N> void intersect_packets(std::span<const Ray> rays, std::span<Hit> hits) const;
  // nearest_plane()'s parts that rays sharing an origin, or a direction, share: per plane j
  // (of at most packet::kPlanes) its numerator dot(point - o, normal), o the origin as
  // nearest_plane rounds it, or its denominator dot(normal, d), d the direction so rounded.
  void plane_numerators(const glm::dvec3& origin, double* num) const;
  void plane_denominators(const glm::dvec3& direction, double* denom) const;
  template <int N>
  void intersect_from(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                      std::span<Hit> hits) const;
  template <int N>
  void intersect_lean_n(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                        const HitArrays& out) const;
  template <int N>
  void occluded_lean_n(const glm::dvec3& direction, std::span<const glm::dvec3> origins,
                       std::span<char> blocked) const;
  template <int N> void occluded_packets(std::span<const Ray> rays, std::span<char> blocked) const;
  template <int N>
  void occluded_along(const glm::dvec3& direction, std::span<const glm::dvec3> origins,
                      std::span<char> blocked) const;

  // Not read: held so that the device visibly outlives the scene built on it.
  [[maybe_unused]] const Device& device_;
  void* scene_ = nullptr;                 // RTCScene
  std::vector<int> object_of_geom_;       // geomID -> object index
  std::vector<glm::dvec3> sphere_center_; // per geomID (spheres only)
  std::vector<char> is_sphere_;           // per geomID
  std::vector<Plane> planes_;
  // glTF instances, per top-level geomID (object_of_geom_ gives their object).
  struct Instance {
    const scene::MeshDesc* mesh = nullptr;
    glm::dmat3 normal_matrix{1.0}; // inverse transpose of the linear part
    glm::dmat3 linear{1.0};        // the linear part (displacements in the mesh's coordinates)
  };
  std::vector<Instance> instance_of_geom_;
  std::vector<scene::MeshPtr> meshes_;         // shared with Embree's buffers: kept alive here
  std::vector<void*> mesh_scenes_;             // RTCScene per scene mesh (nullptr: unused)
  glm::dvec3 bvh_lower_{0.0}, bvh_upper_{0.0}; // bounds of the BVH's geometry
  bool bvh_empty_ = true;
  int packet_width_ = 1;
  GeometryStats stats_;
};

} // namespace relray::geometry
