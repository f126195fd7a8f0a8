// `relray trace` (issue 26 items 6-7; tools/bench.py --trace prints the table): on the
// default scene, 1,000,000 rays from its eye in directions spread over the sphere,
//   (a) a baseline casting exactly the rays relray casts through Embree and doing nothing
//       else (bench_rays.h): each world ray (relray's inverse aberration, computed before
//       timing), bounded by its floor-plane hit (relray intersects planes in double beside
//       Embree), and the shadow ray of each lit Lambert hit; one at a time
//       (rtcIntersect1 / rtcOccluded1) and in packets of 16;
//   (b) relray's answers alone (render::RayTracer::answer per ray, no text);
//   (c) the whole command, cli::run_trace: read the list, parse, trace, shade, observe,
//       format and write the CSV through the atomic writer, set-up included;
// (a) and (b) in this thread's CPU time on one thread, (c) in process CPU time on one
// thread and wall time on two (counter cpu_s: its process CPU time), counted in rays; and
// (c) on a list of one ray, its set-up alone.
#include "bench_rays.h"
#include "relray/render/prepared_scene.h"
#include "relray/render/ray_batch.h"
#include "relray/scene/scene_loader.h"
#include "trace_command.h"

#include <benchmark/benchmark.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <embree3/rtcore.h>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <limits>
#include <memory>
#include <unistd.h>

namespace {

using namespace relray;

// 1e6 in the full run (issue 26 item 6 states its target for lists of millions), 2,000 in
// the smoke run (bench_rays.h).
const int kRays = bench::smoke() ? 2000 : 1000000;

std::string scene_path() { return std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json"; }

struct TraceSet {
  std::filesystem::path list;
  std::vector<scene::ObserverRay> rays;
  scene::Scene scene;
  std::unique_ptr<render::PreparedScene> prepared;
  std::unique_ptr<render::RayTracer> tracer;
  bench::RaySet baseline; // (a)'s rays
  std::unique_ptr<bench::Packets16> packets;
};

const TraceSet& trace_set() {
  static std::unique_ptr<TraceSet> ts;
  if (ts) return *ts;
  ts = std::make_unique<TraceSet>();
  ts->list = std::filesystem::temp_directory_path() / "relray_trace_bench_rays.csv";
  {
    std::ofstream f(ts->list, std::ios::binary);
    f << scene::kRayListHeader << "\nt,x,y,z,dx,dy,dz\n";
    std::uint64_t x = 88172645463325252ull;
    auto u = [&] {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      return double(x >> 11) * 0x1.0p-53 * 2.0 - 1.0;
    };
    char b[160];
    for (int i = 0; i < kRays; ++i) {
      std::snprintf(b, sizeof b, "0,0,1.2,0,%.9f,%.9f,%.9f\n", u(), u(), u() + 1e-9);
      f << b;
    }
  }
  ts->rays = scene::load_ray_list_file(ts->list);
  ts->scene = scene::load_scene_file(scene_path(), render::RayTracer::scene_overrides());
  ts->prepared = std::make_unique<render::PreparedScene>(ts->scene, ts->scene.camera.velocity.rapidity());
  ts->tracer =
      std::make_unique<render::RayTracer>(*ts->prepared, ts->scene.camera.velocity, std::vector<double>{});
  for (const scene::ObserverRay& r : ts->rays) // the world ray relray traces (RayTracer::answer)
    ts->baseline.add(
        *ts->prepared, ts->scene,
        {r.position, ts->tracer->answer(r).world.direction, 0.0, std::numeric_limits<double>::infinity()});
  ts->packets = std::make_unique<bench::Packets16>(ts->baseline);
  return *ts;
}

// range(0): 1 for one ray at a time, 16 for packets of 16.
void BM_TraceBaselineEmbree(benchmark::State& state) {
  const TraceSet& ts = trace_set();
  RTCScene scene = bench::embree(*ts.prepared);
  for (auto _ : state)
    state.SetIterationTime(state.range(0) == 16 ? ts.packets->pass(scene)
                                                : bench::single_pass(scene, ts.baseline));
  state.SetItemsProcessed(state.iterations() * kRays);
  state.counters["primary"] = double(ts.baseline.primary.size());
  state.counters["shadow"] = double(ts.baseline.shadow.size());
}

void BM_TraceAnswers(benchmark::State& state) {
  const TraceSet& ts = trace_set();
  for (auto _ : state) {
    const double t0 = bench::thread_cpu();
    for (const scene::ObserverRay& r : ts.rays)
      benchmark::DoNotOptimize(ts.tracer->answer(r).xyz);
    state.SetIterationTime(bench::thread_cpu() - t0);
  }
  state.SetItemsProcessed(state.iterations() * kRays);
}

// run_trace prints its summary line on stdout, where Google Benchmark writes its JSON: it
// goes to /dev/null while the command runs.
struct QuietStdout {
  int saved;
  QuietStdout() : saved(::dup(STDOUT_FILENO)) {
    std::fflush(stdout);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::close(null);
  }
  ~QuietStdout() {
    std::fflush(stdout);
    ::dup2(saved, STDOUT_FILENO);
    ::close(saved);
  }
};

// range(0): threads; range(1): 1 for a list of one ray (the set-up alone: scene, Embree,
// the 4096-node quadrature and its Planck table).
void BM_TraceCli(benchmark::State& state) {
  const TraceSet& ts = trace_set();
  const int threads = int(state.range(0));
  const bool one = state.range(1) == 1;
  const auto one_list = std::filesystem::temp_directory_path() / "relray_trace_bench_one.csv";
  if (one) std::ofstream(one_list) << scene::kRayListHeader << "\nt,x,y,z,dx,dy,dz\n0,0,1.2,0,0,0,1\n";
  cli::TraceArgs args;
  args.scene = scene_path();
  args.rays = one ? one_list.string() : ts.list.string();
  args.output = (std::filesystem::temp_directory_path() / "relray_trace_bench_out.csv").string();
  args.threads = threads;
  args.quiet = true;
  for (auto _ : state) {
    const double c0 = bench::process_cpu();
    const auto w0 = std::chrono::steady_clock::now();
    {
      const QuietStdout q;
      cli::run_trace(args);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    const double cpu = bench::process_cpu() - c0;
    state.SetIterationTime(threads == 1 ? cpu : wall);
    state.counters["wall_s"] = wall;
    state.counters["cpu_s"] = cpu;
  }
  state.SetItemsProcessed(state.iterations() * (one ? 1 : kRays));
  state.counters["output_MiB"] = double(std::filesystem::file_size(args.output)) / double(1 << 20);
  std::filesystem::remove(args.output);
}

BENCHMARK(BM_TraceBaselineEmbree)
    ->Arg(1)
    ->Arg(16)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_TraceAnswers)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_TraceCli)
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

} // namespace
