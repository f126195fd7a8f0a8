// Benchmarks (never timed unit tests): per-sample costs of the pipeline stages and a
// whole render, against a baseline measured in the same run: tracing the same primary
// rays with Embree alone. tools/bench.py prints the ratios of medians.
#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/geometry/embree_scene.h"
#include "relray/geometry/fp_mode.h"
#include "relray/relativity/aberration.h"
#include "relray/render/renderer.h"
#include "relray/render/shading.h"
#include "relray/scene/scene_loader.h"
#include "relray/spectral/observation.h"
#include "relray/spectral/observed.h"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <chrono>
#include <glm/geometric.hpp>

namespace {

relray::scene::Scene bench_scene(int w, int h) {
  return relray::scene::load_scene_file(
      std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json",
      {"camera.resolution=[" + std::to_string(w) + "," + std::to_string(h) + "]", "render.spp=1",
       "output.aovs=[]"});
}

// Baseline: the primary rays of the default scene (aberrated as the renderer does),
// traced by Embree with no shading.
void BM_BaselineEmbreePrimary(benchmark::State& state) {
  const auto sc = bench_scene(160, 90);
  relray::geometry::Device dev;
  relray::geometry::SceneGeometry geom(dev, sc);
  const auto proj = relray::camera::make_projection(sc.camera);
  const auto obs = relray::camera::Observer::from_camera(sc.camera);
  std::vector<glm::dvec3> dirs;
  for (int y = 0; y < proj->height(); ++y)
    for (int x = 0; x < proj->width(); ++x)
      dirs.push_back(obs.aberration().to_world(obs.to_frame(*proj->direction(x + 0.5, y + 0.5))).direction);
  relray::geometry::ScopedTraceFpMode fp;
  for (auto _ : state)
    for (const glm::dvec3& d : dirs)
      benchmark::DoNotOptimize(geom.intersect({sc.camera.position, d, 0.0, 1e30}));
  state.SetItemsProcessed(state.iterations() * int64_t(dirs.size()));
}
BENCHMARK(BM_BaselineEmbreePrimary)->Unit(benchmark::kMillisecond);

// The whole integrator on one thread: primary + shadow rays + spectral shading.
void BM_RenderDefaultOneThread(benchmark::State& state) {
  const auto sc = bench_scene(160, 90);
  relray::render::RenderSettings s;
  s.threads = 1;
  for (auto _ : state)
    benchmark::DoNotOptimize(relray::render::render(sc, s));
  state.SetItemsProcessed(state.iterations() * 160 * 90);
}
BENCHMARK(BM_RenderDefaultOneThread)->Unit(benchmark::kMillisecond);

// Ten frames of one prepared scene (an animation's shape), all of the same observer so
// that every frame does the same work. Counters: later_over_first, the median whole cost
// (film, loop, develop, metadata) of frames 2..10 over the first frame's tile loop (at or
// below ~1: later frames rebuild nothing); later_overhead_ms, the median time of frames
// 2..10 outside their tile loop.
void BM_TenFramesOnePreparedScene(benchmark::State& state) {
  const auto sc = bench_scene(160, 90);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::vector<double> ratios, overheads;
  for (auto _ : state) {
    const relray::render::PreparedScene prepared(sc);
    const auto proj = relray::camera::make_projection(sc.camera);
    const auto observer = relray::camera::Observer::from_camera(sc.camera);
    double first_loop = 0.0;
    std::vector<double> walls, over;
    for (int i = 0; i < 10; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = relray::render::render_observer(prepared, observer, *proj, {}, {1, 1, 1}, true);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (i == 0) {
        first_loop = r.stats.seconds;
      } else {
        walls.push_back(wall);
        over.push_back(wall - r.stats.seconds);
      }
    }
    ratios.push_back(median(walls) / first_loop);
    overheads.push_back(1e3 * median(over));
  }
  state.counters["later_over_first"] = median(ratios);
  state.counters["later_overhead_ms"] = median(overheads);
  state.SetItemsProcessed(state.iterations() * 10 * 160 * 90);
}
BENCHMARK(BM_TenFramesOnePreparedScene)->Unit(benchmark::kMillisecond);

void BM_InverseAberration(benchmark::State& state) {
  const relray::relativity::Aberration ab(relray::relativity::Velocity::from_beta(0.9, {0, 0, 1}));
  glm::dvec3 d = glm::normalize(glm::dvec3(0.3, 0.2, 0.9));
  for (auto _ : state) {
    const auto w = ab.to_world(d);
    benchmark::DoNotOptimize(w);
    d.x = w.direction.x * 1e-3 + 0.3; // keep the input changing so nothing is hoisted
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_InverseAberration);

// One observed-XYZ quadrature of a grey x Planck pair, per spectral sample count.
void BM_ObservePlanckGrey(benchmark::State& state) {
  const auto cmf = relray::spectral::ColorMatchingFunctions::load_cie1931();
  const relray::spectral::SpectralQuadrature q(cmf, int(state.range(0)));
  const relray::spectral::ProductSpectrum s(std::make_shared<relray::spectral::ConstantSpectrum>(0.8),
                                            std::make_shared<relray::spectral::PlanckSpectrum>(2800, 1.0),
                                            1.0);
  double D = 0.4;
  for (auto _ : state) {
    benchmark::DoNotOptimize(relray::spectral::observed_xyz(s, D, {}, q));
    D = D < 3.0 ? D * 1.001 : 0.4;
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ObservePlanckGrey)->Arg(32)->Arg(128);

// The same observation through method "auto": Planck terms as B(lambda', T/D) per node.
void BM_ObservePlanckClosedForm(benchmark::State& state) {
  const auto cmf = relray::spectral::ColorMatchingFunctions::load_cie1931();
  const relray::spectral::SpectralQuadrature q(cmf, int(state.range(0)));
  const auto obs = relray::spectral::make_observation(
      std::make_shared<relray::spectral::PlanckSpectrum>(2800, 0.8), q, {}, true);
  double D = 0.4;
  for (auto _ : state) {
    benchmark::DoNotOptimize(obs->xyz(D));
    D = D < 3.0 ? D * 1.001 : 0.4;
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ObservePlanckClosedForm)->Arg(32)->Arg(128);

} // namespace

BENCHMARK_MAIN();
