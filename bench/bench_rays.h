// The raw-Embree baseline of the benchmarks (bench/speed_bench.cpp, bench/trace_bench.cpp):
// the rays relray casts, generated before timing, and loops that cast them through Embree
// and do nothing else, one ray at a time (rtcIntersect1 / rtcOccluded1) or in packets of 16
// (rtcIntersect16 / rtcOccluded16). docs/benchmarks.md says what the table compares.
#pragma once

#include "relray/geometry/ray.h"
#include "relray/render/prepared_scene.h"
#include "relray/scene/scene.h"

#include <cstddef>
#include <cstdint>
#include <embree3/rtcore.h>
#include <vector>

namespace relray::bench {

// This thread's CPU time: unaffected by other work on a shared machine (and by other
// threads of this process), so a one-thread pass's time is its own.
double thread_cpu();
// The process's CPU time (user + system, all threads: OpenEXR's and TBB's included).
double process_cpu();

// The tiny sizes of the ctest smoke run (environment RELRAY_BENCH_SMOKE=1, set by the test
// bench.smoke): every benchmark on a few thousand rays, to show that it runs and that its
// baseline casts relray's rays, not to measure.
bool smoke();

// Embree's form of a ray; tfar beyond float's range is infinity.
RTCRay to_rtc(const glm::dvec3& origin, const glm::dvec3& direction, double tfar);

// The rays relray casts, in the order it casts them.
struct RaySet {
  std::vector<RTCRay> primary, shadow;
  std::size_t size() const { return primary.size() + shadow.size(); }

  // Adds what relray casts for the primary world ray `ray` of `scene` (prepared as `ps`):
  // the ray itself, bounded by its plane hit where a plane is nearest (relray intersects
  // planes in double beside Embree, so that Embree then finds nothing nearer), and, unless
  // it misses or hits an emitter, the shadow ray of each light its shading normal faces,
  // from where the integrator starts it (src/render/integrator.cpp: shadow_offset,
  // shadow_origin, shade_hit; a copy of that rule: the benchmarks check the counts against
  // relray's statistics, counter same_rays).
  void add(const render::PreparedScene& ps, const scene::Scene& scene, const geometry::Ray& ray);
};

// One pass over the rays one at a time; this thread's CPU time.
double single_pass(RTCScene scene, const RaySet& rays);

// The same rays in packets of 16 (the last one partly valid), packed once; each pass
// resets tfar and the hits (untimed) and casts every packet.
class Packets16 {
public:
  explicit Packets16(const RaySet& rays);
  // One pass; this thread's CPU time.
  double pass(RTCScene scene);

private:
  struct alignas(64) Packet {
    RTCRayHit16 rh;
  };
  struct alignas(64) Valid {
    int v[16];
  };
  static void pack(const std::vector<RTCRay>& in, std::vector<Packet>& out, std::vector<Valid>& valid,
                   std::vector<float>& tfar);
  static void reset(std::vector<Packet>& p, const std::vector<float>& tfar);
  std::vector<Packet> primary_, shadow_;
  std::vector<Valid> vp_, vs_;
  std::vector<float> tp_, ts_; // the rays' tfar (Embree overwrites it)
};

inline RTCScene embree(const render::PreparedScene& ps) {
  return static_cast<RTCScene>(ps.geometry().embree_scene());
}

} // namespace relray::bench
