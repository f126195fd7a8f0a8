// Issue 26 item 7 (tools/bench.py prints the table of docs/benchmarks.md): relray's render
// loop against Embree alone on the same rays, in one run, on the scenes users render
// (scenes/default.json, scenes/paper_fig7_lambert_2800K.json, the textured glTF
// scenes/duck.json, and the default scene with a 1M-triangle mesh added) at 1 spp
// (1920x1080) and 16 spp (960x540), as `relray render` runs them without AOVs. One benchmark,
// BM_SpeedPaired/<scene>/<spp>; each repetition runs back to back
//   (a1) Embree alone, one ray at a time, on exactly relray's primary and shadow rays;
//   (a16) the same rays in packets of 16;
//   (c) relray's tile loop in full (render_frame on a fresh film), 1 thread;
//   (b) the same with the relativistic effects off (aberration, Doppler, searchlight), 1 thread;
//   (a16) and (a1) again;
//   (c2) relray in full on 2 threads (wall time);
// and reports each pass's rate (counters a1, a16, b, c, c2: M rays/s) and the ratios within
// the repetition (c_over_a1, c_over_a16: c's rate over the mean of the two baseline passes
// around it; time_c_over_b: c's CPU per frame over b's), so that a shared machine's slow
// and fast spells, which last seconds, mostly cancel. One-thread passes are timed in this
// thread's CPU time (relray's loop runs on its caller's thread on one thread).
// The baseline's rays are generated before timing by relray's own camera, PixelSampler
// (the renderer's points at any spp: replicas included), aberration and hit, with the
// integrator's shadow-ray rule (bench_rays.h), and their number is checked against
// relray's statistics (counter same_rays = 1).
#include "bench_rays.h"
#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/render/film.h"
#include "relray/render/prepared_scene.h"
#include "relray/render/render_frame.h"
#include "relray/render/sampler.h"
#include "relray/scene/scene_loader.h"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

namespace {

using namespace relray;

enum SceneId { kDefault = 0, kMesh = 1, kFig7 = 2, kDuck = 3 };

// The frame size at `spp`: 1080p at 1 spp; 960x540 at 16 spp (16 x 0.5M primary rays:
// the baseline's rays, stored, stay within a few GB); tiny in the smoke run.
int width(int spp) { return bench::smoke() ? (spp == 1 ? 64 : 32) : (spp == 1 ? 1920 : 960); }
int height(int spp) { return width(spp) * 9 / 16; }

const char* scene_file(int id) {
  switch (id) {
  case kFig7:
    return "/scenes/paper_fig7_lambert_2800K.json";
  case kDuck:
    return "/scenes/duck.json";
  default:
    return "/scenes/default.json";
  }
}

// A wavy sheet of 2 nx ny triangles (1M in the full run) standing where the default
// camera looks, behind the sphere ahead.
void add_sheet(scene::Scene& sc) {
  scene::ObjectDesc o;
  o.type = scene::ObjectDesc::Type::Mesh;
  o.name = "sheet";
  o.material = sc.objects[1].material;
  const int nx = bench::smoke() ? 20 : 1000, ny = nx / 2;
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

scene::Scene speed_scene(int id, int spp, bool effects) {
  scene::Scene sc = scene::load_scene_file(
      std::string(RELRAY_SOURCE_DIR) + scene_file(id),
      {"camera.resolution=[" + std::to_string(width(spp)) + "," + std::to_string(height(spp)) + "]",
       "render.spp=" + std::to_string(spp), "output.aovs=[]"});
  if (!effects)
    sc.render.effects.aberration = sc.render.effects.doppler = sc.render.effects.searchlight = false;
  if (id == kMesh) add_sheet(sc);
  return sc;
}

struct Prepared {
  scene::Scene scene;
  std::unique_ptr<render::PreparedScene> prepared;
  std::unique_ptr<const camera::Projection> projection;
  std::unique_ptr<camera::Observer> observer;
};

struct Group {
  int id = -1, spp = 0;
  Prepared full, off;
  bench::RaySet rays; // (c)'s
  std::unique_ptr<bench::Packets16> packets;
};

void prepare(Prepared& p, int id, int spp, bool effects) {
  p.scene = speed_scene(id, spp, effects);
  p.prepared = std::make_unique<render::PreparedScene>(p.scene);
  p.projection = camera::make_projection(p.scene.camera);
  p.observer = std::make_unique<camera::Observer>(camera::Observer::from_camera(p.scene.camera));
}

// relray full's rays, in its order: tile by tile (16 x 16, as render_frame), pixel by pixel,
// each pixel's samples from the renderer's PixelSampler.
void generate(const Prepared& p, bench::RaySet& rs) {
  const int W = p.projection->width(), H = p.projection->height(), spp = p.scene.render.spp;
  render::PixelSampler sampler(std::uint32_t(spp), std::uint32_t(p.scene.render.replicas),
                               p.scene.render.seed, W);
  constexpr int kTile = 16;
  for (int ty = 0; ty < H; ty += kTile)
    for (int tx = 0; tx < W; tx += kTile)
      for (int y = ty; y < std::min(ty + kTile, H); ++y)
        for (int x = tx; x < std::min(tx + kTile, W); ++x) {
          sampler.start_pixel(x, y);
          for (int s = 0; s < spp; ++s) {
            const glm::dvec2 f = sampler.film_point(std::uint32_t(s));
            const auto d = p.projection->direction(f.x, f.y);
            if (!d) continue;
            const auto w = p.observer->aberration().to_world(p.observer->to_frame(*d));
            rs.add(*p.prepared, p.scene,
                   {p.observer->position(), w.direction, 0.0, std::numeric_limits<double>::infinity()});
          }
        }
}

// The group of the benchmark running; one at a time (a repetition's passes share it), so
// that a run of every group holds one group's rays.
const Group& group(int id, int spp) {
  static std::unique_ptr<Group> g;
  if (g && g->id == id && g->spp == spp) return *g;
  g.reset();
  g = std::make_unique<Group>();
  g->id = id;
  g->spp = spp;
  prepare(g->full, id, spp, true);
  prepare(g->off, id, spp, false);
  generate(g->full, g->rays);
  g->packets = std::make_unique<bench::Packets16>(g->rays);
  return *g;
}

// relray's tile loop on a fresh film made as render_observer makes it (the noise
// estimate's arrays where there are replicas); this thread's CPU time on one thread, the
// loop's wall time on more.
double relray_pass(const Prepared& p, int threads, render::RenderStats& st) {
  render::FrameOptions opt{std::uint32_t(p.scene.render.spp), p.scene.render.seed, threads};
  opt.replicas = std::uint32_t(p.scene.render.replicas);
  render::Film film(p.projection->width(), p.projection->height(), p.scene.output.aovs,
                    p.prepared->info().colorspace, render::replica_count(opt.spp, opt.replicas) > 1);
  const double t0 = bench::thread_cpu();
  st = render::render_frame(*p.prepared, *p.observer, *p.projection, film, opt);
  return threads == 1 ? bench::thread_cpu() - t0 : st.seconds;
}

double rays_of(const render::RenderStats& st) { return double(st.primary_rays + st.shadow_rays); }

void BM_SpeedPaired(benchmark::State& state) {
  const int id = int(state.range(0)), spp = int(state.range(1));
  const Group& g = group(id, spp);
  RTCScene scene = bench::embree(*g.full.prepared);
  const double n = double(g.rays.size());
  render::RenderStats sc, sb, sc2;
  for (auto _ : state) {
    const double a1 = bench::single_pass(scene, g.rays);
    const double p1 = g.packets->pass(scene);
    const double c = relray_pass(g.full, 1, sc);
    const double b = relray_pass(g.off, 1, sb);
    const double p2 = g.packets->pass(scene);
    const double a2 = bench::single_pass(scene, g.rays);
    const double c2 = relray_pass(g.full, 2, sc2);
    const double rate_c = rays_of(sc) / c;
    state.counters["a1"] = 2e-6 * n / (a1 + a2);
    state.counters["a16"] = 2e-6 * n / (p1 + p2);
    state.counters["b"] = 1e-6 * rays_of(sb) / b;
    state.counters["c"] = 1e-6 * rate_c;
    state.counters["c2"] = 1e-6 * rays_of(sc2) / c2;
    state.counters["c_over_a1"] = rate_c / (2.0 * n / (a1 + a2));
    state.counters["c_over_a16"] = rate_c / (2.0 * n / (p1 + p2));
    state.counters["time_c_over_b"] = c / b;
    state.counters["c_ms"] = 1e3 * c;
    state.counters["b_ms"] = 1e3 * b;
    state.SetIterationTime(c);
  }
  state.counters["primary"] = double(sc.primary_rays);
  state.counters["shadow"] = double(sc.shadow_rays);
  state.counters["off_rays"] = rays_of(sb);
  state.counters["same_rays"] =
      g.rays.primary.size() == sc.primary_rays && g.rays.shadow.size() == sc.shadow_rays;
  state.counters["packet_width"] = g.full.prepared->geometry().packet_width();
  state.counters["width"] = g.full.projection->width();
  state.counters["height"] = g.full.projection->height();
  state.SetItemsProcessed(state.iterations() * int64_t(sc.primary_rays + sc.shadow_rays));
}

// (scene, spp): SceneId and 1 or 16.
BENCHMARK(BM_SpeedPaired)
    ->ArgsProduct({{kDefault, kFig7, kDuck, kMesh}, {1, 16}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

} // namespace
