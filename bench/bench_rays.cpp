#include "bench_rays.h"

#include "relray/geometry/fp_mode.h"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <glm/geometric.hpp>
#include <limits>
#include <sys/resource.h>
#include <time.h>

namespace relray::bench {

double thread_cpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double process_cpu() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

bool smoke() {
  static const bool s = [] {
    const char* e = std::getenv("RELRAY_BENCH_SMOKE");
    return e && *e && std::strcmp(e, "0") != 0;
  }();
  return s;
}

RTCRay to_rtc(const glm::dvec3& o, const glm::dvec3& d, double tfar) {
  RTCRay e{};
  e.org_x = float(o.x);
  e.org_y = float(o.y);
  e.org_z = float(o.z);
  e.dir_x = float(d.x);
  e.dir_y = float(d.y);
  e.dir_z = float(d.z);
  e.tnear = 0.0f;
  e.tfar = tfar >= double(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity()
                                                             : float(tfar);
  e.mask = 0xFFFFFFFFu;
  return e;
}

void RaySet::add(const render::PreparedScene& ps, const scene::Scene& sc, const geometry::Ray& ray) {
  const geometry::Hit hit = ps.geometry().intersect(ray);
  const bool plane = hit.hit && sc.objects[size_t(hit.object)].type == scene::ObjectDesc::Type::Plane;
  primary.push_back(to_rtc(ray.origin, ray.direction, plane ? hit.t : ray.tfar));
  if (!hit.hit) return;
  const render::ShadingModel& sh = ps.shading();
  if (sh.materials[size_t(ps.material_at(hit))].emitter) return;
  // integrator.cpp's shadow_offset: ~64 float ulps of the largest coordinate involved.
  const double mag =
      std::max({std::abs(hit.position.x), std::abs(hit.position.y), std::abs(hit.position.z),
                std::abs(ray.origin.x), std::abs(ray.origin.y), std::abs(ray.origin.z), hit.t});
  const double eps = 64.0 * 0x1.0p-24 * std::max(mag, 1e-30);
  for (const render::PreparedLight& l : sh.lights) {
    if (glm::dot(hit.shading_normal, l.to_light) <= 0.0) continue;
    // integrator.cpp's shadow_origin: from the smooth surface, off the plane on the light's side.
    const double side = glm::dot(hit.normal, l.to_light) >= 0.0 ? eps : -eps;
    shadow.push_back(to_rtc(hit.position + hit.smooth_offset + side * hit.normal, l.to_light,
                            std::numeric_limits<double>::infinity()));
  }
}

double single_pass(RTCScene scene, const RaySet& rs) {
  const double t0 = thread_cpu();
  {
    const geometry::ScopedTraceFpMode fp;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (const RTCRay& r : rs.primary) {
      RTCRayHit rh;
      rh.ray = r;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      benchmark::DoNotOptimize(rh.hit.geomID);
    }
    for (const RTCRay& r0 : rs.shadow) {
      RTCRay r = r0;
      rtcOccluded1(scene, &ctx, &r);
      benchmark::DoNotOptimize(r.tfar);
    }
  }
  return thread_cpu() - t0;
}

void Packets16::pack(const std::vector<RTCRay>& v, std::vector<Packet>& out, std::vector<Valid>& valid,
                     std::vector<float>& tfar) {
  out.assign((v.size() + 15) / 16, Packet{});
  valid.assign(out.size(), Valid{});
  tfar.resize(out.size() * 16, 0.0f);
  for (size_t i = 0; i < v.size(); ++i) {
    RTCRayHit16& p = out[i / 16].rh;
    const int k = int(i % 16);
    const RTCRay& e = v[i];
    p.ray.org_x[k] = e.org_x;
    p.ray.org_y[k] = e.org_y;
    p.ray.org_z[k] = e.org_z;
    p.ray.tnear[k] = e.tnear;
    p.ray.dir_x[k] = e.dir_x;
    p.ray.dir_y[k] = e.dir_y;
    p.ray.dir_z[k] = e.dir_z;
    p.ray.time[k] = 0.0f;
    p.ray.mask[k] = e.mask;
    p.ray.id[k] = 0;
    p.ray.flags[k] = 0;
    tfar[i] = e.tfar;
    valid[i / 16].v[k] = -1;
  }
}

void Packets16::reset(std::vector<Packet>& p, const std::vector<float>& tfar) {
  for (size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 16; ++k) {
      p[i].rh.ray.tfar[k] = tfar[i * 16 + size_t(k)];
      p[i].rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      p[i].rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
}

Packets16::Packets16(const RaySet& rs) {
  pack(rs.primary, primary_, vp_, tp_);
  pack(rs.shadow, shadow_, vs_, ts_);
}

double Packets16::pass(RTCScene scene) {
  reset(primary_, tp_);
  reset(shadow_, ts_);
  const double t0 = thread_cpu();
  {
    const geometry::ScopedTraceFpMode fp;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t i = 0; i < primary_.size(); ++i)
      rtcIntersect16(vp_[i].v, scene, &ctx, &primary_[i].rh);
    for (size_t i = 0; i < shadow_.size(); ++i)
      rtcOccluded16(vs_[i].v, scene, &ctx, &shadow_[i].rh.ray);
  }
  const double t = thread_cpu() - t0;
  benchmark::DoNotOptimize(primary_.data());
  benchmark::DoNotOptimize(shadow_.data());
  return t;
}

} // namespace relray::bench
