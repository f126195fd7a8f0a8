// Issue 10's comparison, in one run (tools/bench.py prints the table): on the default
// scene and on it with a 1M-triangle mesh added, at 1920x1080 and 1 spp,
//   (a) a baseline casting exactly relray's primary and shadow rays through Embree and
//       doing nothing else: one ray at a time (rtcIntersect1 / rtcOccluded1) and in
//       packets of the widest native width (rtcIntersectN / rtcOccludedN);
//   (b) relray's tile loop with the relativistic effects off;
//   (c) relray's tile loop in full;
// each timed over its loop only (manual time: process CPU time for the baselines, the
// loop thread's CPU time for relray on one thread, wall time on two) and counted in rays
// (primary + shadow).
// The baseline's rays are generated before timing by relray's own camera, sampler,
// aberration and hit (SceneGeometry::intersect), with the integrator's shadow-ray rule, and
// their number is checked against relray's statistics (counter `same_rays` = 1).
// Planes are not in Embree's BVH (relray intersects them in double beside it); the
// baseline bounds each primary ray by its plane hit before timing, which leaves Embree
// exactly relray's work.
#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/geometry/embree_scene.h"
#include "relray/geometry/fp_mode.h"
#include "relray/render/film.h"
#include "relray/render/prepared_scene.h"
#include "relray/render/render_frame.h"
#include "relray/render/sampler.h"
#include "relray/scene/scene_loader.h"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <chrono>
#include <cmath>
#include <cstring>
#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <sys/resource.h>
#include <time.h>

namespace {

using namespace relray;

constexpr int kW = 1920, kH = 1080;

// Process CPU time (user + system, all threads): on a machine shared with other work,
// wall time counts their time too; CPU time counts only this process's.
// The process's CPU time (every thread relray runs, TBB's workers included) by default;
// with process = false this thread's alone.
double cpu_seconds(bool process = true) {
  if (process) {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// The default scene at 1920x1080, 1 spp, no AOVs; with `mesh`, plus a 1M-triangle wavy
// sheet (1000 x 500 quads) standing where the camera looks, behind the sphere ahead.
scene::Scene speed_scene(bool mesh, bool effects) {
  scene::Scene sc =
      scene::load_scene_file(std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json",
                             {"camera.resolution=[" + std::to_string(kW) + "," + std::to_string(kH) + "]",
                              "render.spp=1", "output.aovs=[]"});
  if (!effects)
    sc.render.effects.aberration = sc.render.effects.doppler = sc.render.effects.searchlight = false;
  if (mesh) {
    scene::ObjectDesc o;
    o.type = scene::ObjectDesc::Type::Mesh;
    o.name = "sheet";
    o.material = sc.objects[1].material;
    const int nx = 1000, ny = 500;
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const double x = -12.0 + 24.0 * i / nx, y = 6.0 * j / ny;
        o.vertices.emplace_back(x, y, 12.0 + 0.3 * std::sin(3.0 * x) * std::cos(2.0 * y));
      }
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
        o.triangles.emplace_back(a, b, d);
        o.triangles.emplace_back(a, d, c);
      }
    sc.objects.push_back(std::move(o));
  }
  return sc;
}

struct Prepared {
  scene::Scene scene;
  std::unique_ptr<render::PreparedScene> prepared;
  std::unique_ptr<const camera::Projection> projection;
  std::unique_ptr<camera::Observer> observer;
};

const Prepared& prepared(bool mesh, bool effects) {
  static std::map<std::pair<bool, bool>, std::unique_ptr<Prepared>> cache;
  std::unique_ptr<Prepared>& p = cache[{mesh, effects}];
  if (!p) {
    p = std::make_unique<Prepared>();
    p->scene = speed_scene(mesh, effects);
    p->prepared = std::make_unique<render::PreparedScene>(p->scene);
    p->projection = camera::make_projection(p->scene.camera);
    p->observer = std::make_unique<camera::Observer>(camera::Observer::from_camera(p->scene.camera));
  }
  return *p;
}

RTCRay to_rtc(const geometry::Ray& r, double tfar) {
  RTCRay e{};
  e.org_x = float(r.origin.x);
  e.org_y = float(r.origin.y);
  e.org_z = float(r.origin.z);
  e.dir_x = float(r.direction.x);
  e.dir_y = float(r.direction.y);
  e.dir_z = float(r.direction.z);
  e.tnear = 0.0f;
  e.tfar = tfar >= double(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity()
                                                             : float(tfar);
  e.mask = 0xFFFFFFFFu;
  return e;
}

// relray full's primary and shadow rays (1 spp: each pixel's PixelSampler point).
struct RaySet {
  std::vector<RTCRay> primary, shadow;
};

const RaySet& rays(bool mesh) {
  static std::map<bool, std::unique_ptr<RaySet>> cache;
  std::unique_ptr<RaySet>& rs = cache[mesh];
  if (rs) return *rs;
  rs = std::make_unique<RaySet>();
  const Prepared& p = prepared(mesh, true);
  const render::PreparedScene& ps = *p.prepared;
  const render::ShadingModel& sh = ps.shading();
  const std::uint64_t seed = p.scene.render.seed;
  render::PixelSampler sampler(1, 1, seed, kW);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      sampler.start_pixel(x, y);
      const glm::dvec2 f = sampler.film_point(0);
      const auto d = p.projection->direction(f.x, f.y);
      if (!d) continue;
      const auto w = p.observer->aberration().to_world(p.observer->to_frame(*d));
      const geometry::Ray ray{p.observer->position(), w.direction, 0.0,
                              std::numeric_limits<double>::infinity()};
      const geometry::Hit hit = ps.geometry().intersect(ray);
      // Bounded by the plane hit when the plane is nearest: Embree then finds nothing.
      const bool plane =
          hit.hit && p.scene.objects[size_t(hit.object)].type == scene::ObjectDesc::Type::Plane;
      rs->primary.push_back(to_rtc(ray, plane ? hit.t : ray.tfar));
      if (!hit.hit) continue;
      const int m = ps.objects()[size_t(hit.object)].material_at(hit.position);
      if (sh.materials[size_t(m)].emitter) continue;
      const double mag =
          std::max({std::abs(hit.position.x), std::abs(hit.position.y), std::abs(hit.position.z),
                    std::abs(ray.origin.x), std::abs(ray.origin.y), std::abs(ray.origin.z), hit.t});
      const double eps = 64.0 * 0x1.0p-24 * std::max(mag, 1e-30);
      for (const render::PreparedLight& l : sh.lights)
        if (glm::dot(hit.normal, l.to_light) > 0.0)
          rs->shadow.push_back(to_rtc(
              {hit.position + eps * hit.normal, l.to_light, 0.0, std::numeric_limits<double>::infinity()},
              std::numeric_limits<double>::infinity()));
    }
  return *rs;
}

// (a) one ray at a time: one pass over the rays, its process CPU time.
double single_baseline_pass(bool mesh) {
  const RaySet& rs = rays(mesh);
  RTCScene scene = static_cast<RTCScene>(prepared(mesh, true).prepared->geometry().embree_scene());
  const double t0 = cpu_seconds();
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
  return cpu_seconds() - t0;
}

void BM_SpeedBaselineSingle(benchmark::State& state) {
  const bool mesh = state.range(0) != 0;
  const RaySet& rs = rays(mesh);
  for (auto _ : state)
    state.SetIterationTime(single_baseline_pass(mesh));
  state.counters["primary"] = double(rs.primary.size());
  state.counters["shadow"] = double(rs.shadow.size());
  state.SetItemsProcessed(state.iterations() * int64_t(rs.primary.size() + rs.shadow.size()));
}

template <int N> void fill(RTCRayHitNt<N>& p, int k, const RTCRay& e) {
  p.ray.org_x[k] = e.org_x;
  p.ray.org_y[k] = e.org_y;
  p.ray.org_z[k] = e.org_z;
  p.ray.tnear[k] = e.tnear;
  p.ray.dir_x[k] = e.dir_x;
  p.ray.dir_y[k] = e.dir_y;
  p.ray.dir_z[k] = e.dir_z;
  p.ray.time[k] = 0.0f;
  p.ray.tfar[k] = e.tfar;
  p.ray.mask[k] = e.mask;
  p.ray.id[k] = 0;
  p.ray.flags[k] = 0;
  p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
  p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
}

// (a) in packets of N, built before timing (each iteration traces fresh copies).
template <int N> void packet_baseline(benchmark::State& state) {
  const bool mesh = state.range(0) != 0;
  const RaySet& rs = rays(mesh);
  RTCScene scene = static_cast<RTCScene>(prepared(mesh, true).prepared->geometry().embree_scene());
  // Embree's N-wide loads want the packets and masks aligned to their size.
  struct alignas(64) Packet {
    RTCRayHitNt<N> rh;
  };
  struct alignas(64) Valid {
    int v[N];
  };
  auto pack = [](const std::vector<RTCRay>& v, std::vector<Packet>& out, std::vector<Valid>& valid) {
    out.resize((v.size() + N - 1) / N);
    valid.assign(out.size(), Valid{});
    for (size_t i = 0; i < v.size(); ++i) {
      fill<N>(out[i / N].rh, int(i % N), v[i]);
      valid[i / N].v[i % N] = -1;
    }
  };
  std::vector<Packet> prim, shad, work_p, work_s;
  std::vector<Valid> vp, vs;
  pack(rs.primary, prim, vp);
  pack(rs.shadow, shad, vs);
  work_p = prim;
  work_s = shad;
  for (auto _ : state) {
    std::memcpy(static_cast<void*>(work_p.data()), prim.data(), prim.size() * sizeof(prim[0]));
    std::memcpy(static_cast<void*>(work_s.data()), shad.data(), shad.size() * sizeof(shad[0]));
    const double t0 = cpu_seconds();
    {
      const geometry::ScopedTraceFpMode fp;
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      for (size_t i = 0; i < work_p.size(); ++i) {
        if constexpr (N == 16)
          rtcIntersect16(vp[i].v, scene, &ctx, reinterpret_cast<RTCRayHit16*>(&work_p[i].rh));
        if constexpr (N == 8)
          rtcIntersect8(vp[i].v, scene, &ctx, reinterpret_cast<RTCRayHit8*>(&work_p[i].rh));
        if constexpr (N == 4)
          rtcIntersect4(vp[i].v, scene, &ctx, reinterpret_cast<RTCRayHit4*>(&work_p[i].rh));
      }
      for (size_t i = 0; i < work_s.size(); ++i) {
        if constexpr (N == 16)
          rtcOccluded16(vs[i].v, scene, &ctx, reinterpret_cast<RTCRay16*>(&work_s[i].rh.ray));
        if constexpr (N == 8)
          rtcOccluded8(vs[i].v, scene, &ctx, reinterpret_cast<RTCRay8*>(&work_s[i].rh.ray));
        if constexpr (N == 4)
          rtcOccluded4(vs[i].v, scene, &ctx, reinterpret_cast<RTCRay4*>(&work_s[i].rh.ray));
      }
    }
    state.SetIterationTime(cpu_seconds() - t0);
    benchmark::DoNotOptimize(work_p.data());
  }
  state.SetItemsProcessed(state.iterations() * int64_t(rs.primary.size() + rs.shadow.size()));
}
void BM_SpeedBaselinePacket16(benchmark::State& s) { packet_baseline<16>(s); }
void BM_SpeedBaselinePacket8(benchmark::State& s) { packet_baseline<8>(s); }

// (b) and (c): relray's tile loop (render_frame) on a prepared scene, one fresh film per
// frame, timed by the loop's own clock; `threads` threads.
double relray_pass(const Prepared& p, int threads, render::RenderStats& st) {
  // As render_observer makes it for 1 spp: without the noise estimate's arrays.
  render::Film film(kW, kH, p.scene.output.aovs, scene::OutputColourSpace::Rec709, false);
  const double t0 = cpu_seconds(false);
  st = render::render_frame(*p.prepared, *p.observer, *p.projection, film, {1, p.scene.render.seed, threads});
  // One thread: the loop runs on this thread (the arena's slot reserved for its caller),
  // so this thread's CPU time is the loop's, unaffected by other work on the machine;
  // more threads: the loop's wall time (what scaling is about).
  return threads == 1 ? cpu_seconds(false) - t0 : st.seconds;
}

void relray_loop(benchmark::State& state, bool effects) {
  const bool mesh = state.range(0) != 0;
  const int threads = int(state.range(1));
  const Prepared& p = prepared(mesh, effects);
  render::RenderStats st;
  for (auto _ : state)
    state.SetIterationTime(relray_pass(p, threads, st));
  state.counters["primary"] = double(st.primary_rays);
  state.counters["shadow"] = double(st.shadow_rays);
  if (effects) {
    const RaySet& rs = rays(mesh);
    state.counters["same_rays"] = rs.primary.size() == st.primary_rays && rs.shadow.size() == st.shadow_rays;
  }
  state.counters["packet_width"] = p.prepared->geometry().packet_width();
  state.SetItemsProcessed(state.iterations() * int64_t(st.primary_rays + st.shadow_rays));
}
void BM_SpeedRelrayEffectsOff(benchmark::State& s) { relray_loop(s, false); }
void BM_SpeedRelrayFull(benchmark::State& s) { relray_loop(s, true); }

// (a), (c), (b) and (a) again, back to back, one thread: the ratios of each repetition's
// own passes (counters c_over_a, the throughput ratio against the mean of the two (a)
// passes around it, and time_c_over_b, b's throughput over c's). A shared machine's slow
// and fast spells last many seconds, so they shift the medians of separately interleaved
// runs (the rows above) but mostly cancel within one repetition of this.
void BM_SpeedPaired(benchmark::State& state) {
  const bool mesh = state.range(0) != 0;
  const RaySet& rs = rays(mesh);
  const double rays_a = double(rs.primary.size() + rs.shadow.size());
  render::RenderStats sc, sb;
  double ca = 0.0, cb = 0.0;
  for (auto _ : state) {
    const double a1 = single_baseline_pass(mesh);
    const double c = relray_pass(prepared(mesh, true), 1, sc);
    const double b = relray_pass(prepared(mesh, false), 1, sb);
    const double a2 = single_baseline_pass(mesh);
    const double rate_c = double(sc.primary_rays + sc.shadow_rays) / c;
    const double rate_b = double(sb.primary_rays + sb.shadow_rays) / b;
    ca = rate_c / (rays_a / (0.5 * (a1 + a2)));
    cb = rate_b / rate_c;
    state.SetIterationTime(c);
  }
  state.counters["c_over_a"] = ca;
  state.counters["time_c_over_b"] = cb;
  state.counters["same_rays"] = rs.primary.size() == sc.primary_rays && rs.shadow.size() == sc.shadow_rays;
  state.SetItemsProcessed(state.iterations() * int64_t(sc.primary_rays + sc.shadow_rays));
}

// range(0): 0 = default scene, 1 = with the 1M-triangle mesh.
BENCHMARK(BM_SpeedBaselineSingle)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_SpeedBaselinePacket16)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_SpeedBaselinePacket8)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_SpeedRelrayEffectsOff)
    ->Args({0, 1})
    ->Args({1, 1})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_SpeedPaired)->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_SpeedRelrayFull)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 2})
    ->Args({1, 2})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

} // namespace
