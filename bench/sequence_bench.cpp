// A frame sequence along a worldline in one process (issue: animation along camera
// worldlines): 100 frames of the default scene at 320x180 through the real
// `relray render --worldline` code (cli::run_sequence, EXR writing included), against 100
// times the tile loop of one frame of the same observer measured in the same run. The
// ratio is what the sequence costs beyond rendering: the one-time set-up (scene
// preparation, BVH) and the per-frame work outside the tile loop (worldline sample,
// film, develop, metadata, EXR write). Counter `sequence_over_100_loops`: target <= 1.1.
// Both sides are measured in process CPU time (getrusage), which other programs on a
// shared machine do not inflate the way they inflate wall time; `wall_ratio` is beside it.
// Arguments: threads, and the EXR compression (0: the scene's, ZIP, through libdeflate;
// 1: none), so that the cost of deflate is shown apart from the rest of the per-frame work
// (zlib took about 16 ms per 1.4 MB frame here, at any level; libdeflate about half).
#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"
#include "sequence.h"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

namespace {

constexpr int kFrames = 100;

double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// An inertial worldline with the default camera's event and velocity (beta 0.7 along +z),
// rows 1e-6 apart in proper time so that every frame sees the same image and does the same
// work as the single frame it is compared with.
std::filesystem::path write_inertial_worldline(const std::filesystem::path& dir,
                                               const relray::scene::CameraDesc& cam) {
  const double eta = cam.velocity.rapidity();
  const glm::dvec3 n = cam.velocity.direction();
  const glm::dvec3 u = std::sinh(eta) * n;
  const std::filesystem::path f = dir / "inertial.csv";
  std::ofstream o(f);
  o << "# relray-worldline/1 units: c = 1, lengths in scene units, tau and t in scene units / c\n"
    << "tau,t,x,y,z,ux,uy,uz\n";
  char line[512];
  for (int k = 0; k < kFrames; ++k) {
    const double tau = 1e-6 * k;
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", tau,
                  cam.time + std::cosh(eta) * tau, cam.position.x + u.x * tau, cam.position.y + u.y * tau,
                  cam.position.z + u.z * tau, u.x, u.y, u.z);
    o << line;
  }
  return f;
}

relray::scene::Scene bench_scene(bool compress) {
  std::vector<std::string> overrides = {"camera.resolution=[320,180]"};
  if (!compress) overrides.push_back("output.compression=none");
  return relray::scene::load_scene_file(std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json", overrides);
}

// The thread counts the benchmark is registered with.
constexpr int kThreadCounts[] = {1, 2};

// One frame's tile loop as a plain `relray render` runs it: the median of three, in CPU and
// wall seconds.
struct LoopReference {
  double cpu_s = 0.0;
  double wall_s = 0.0;
};

LoopReference measure_loop(const relray::scene::Scene& sc, int threads) {
  const relray::render::PreparedScene prepared(sc);
  const auto proj = relray::camera::make_projection(sc.camera);
  const auto obs = relray::camera::Observer::from_camera(sc.camera);
  std::vector<double> cpu, wall;
  for (int i = 0; i < 3; ++i) {
    const double c0 = cpu_seconds();
    const auto r = relray::render::render_observer(
        prepared, obs, *proj, sc.output.aovs, {std::uint32_t(sc.render.spp), sc.render.seed, threads}, true);
    cpu.push_back(cpu_seconds() - c0);
    wall.push_back(r.stats.seconds);
  }
  std::sort(cpu.begin(), cpu.end());
  std::sort(wall.begin(), wall.end());
  return {cpu[1], wall[1]};
}

// The references of every thread count, measured once, before the process runs its first
// sequence: `run_sequence` raises glibc's mmap and trim thresholds for good (it keeps each
// frame's freed buffers in the heap for the next frame: src/cli/sequence.cpp), which a plain
// render never does, and a tile loop measured after that is about 15 % cheaper than a plain
// render's (measured: 100 loops 3.7-4.1 s before, 3.3-3.4 s after). Measuring them first makes
// the ratio the same whichever arguments run, and in whatever order; the reference is still
// not a cold process (the second and third of the three loops reuse the first's heap).
const LoopReference& loop_reference(int threads) {
  static const std::vector<LoopReference> refs = [] {
    const relray::scene::Scene sc = bench_scene(true);
    std::vector<LoopReference> r;
    for (int t : kThreadCounts)
      r.push_back(measure_loop(sc, t));
    return r;
  }();
  for (std::size_t i = 0; i < std::size(kThreadCounts); ++i)
    if (kThreadCounts[i] == threads) return refs[i];
  throw std::logic_error("sequence_bench: no reference for " + std::to_string(threads) + " threads");
}

// Standard output sent to /dev/null while it lives: run_sequence prints its summary line
// even when quiet (as `relray render --worldline -q` does), and this process's standard
// output is Google Benchmark's report, which tools/bench.py reads as JSON.
class StdoutSilenced {
public:
  StdoutSilenced() {
    std::fflush(stdout);
    saved_ = ::dup(1);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 1);
    if (null >= 0) ::close(null);
  }
  ~StdoutSilenced() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, 1);
      ::close(saved_);
    }
  }
  StdoutSilenced(const StdoutSilenced&) = delete;
  StdoutSilenced& operator=(const StdoutSilenced&) = delete;

private:
  int saved_ = -1;
};

void BM_HundredFrameSequence(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("relray_bench_seq_" + std::to_string(::getpid()));
  const int threads = int(state.range(0));
  const LoopReference& ref = loop_reference(threads);
  std::filesystem::create_directories(dir);
  const relray::scene::Scene sc = bench_scene(state.range(1) == 0);
  const std::filesystem::path worldline = write_inertial_worldline(dir, sc.camera);
  const double loop_s = kFrames * ref.cpu_s;
  double ratio = 0.0, wall_ratio = 0.0, seq_s = 0.0;
  for (auto _ : state) {
    relray::cli::SequenceOptions o;
    o.worldline = worldline.string();
    o.per_row = true;
    o.output = (dir / "f.%04d.exr").string();
    o.threads = threads;
    o.reproducible = true;
    o.quiet = true;
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    {
      const StdoutSilenced silenced;
      relray::cli::run_sequence(sc, o);
    }
    seq_s = cpu_seconds() - c0;
    wall_ratio =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / (kFrames * ref.wall_s);
    ratio = seq_s / loop_s;
  }
  state.counters["sequence_over_100_loops"] = ratio;
  state.counters["wall_ratio"] = wall_ratio;
  state.counters["sequence_s"] = seq_s;
  state.counters["hundred_loops_s"] = loop_s;
  state.SetItemsProcessed(state.iterations() * kFrames * 320 * 180);
  std::filesystem::remove_all(dir);
}
// One thread first: a one-thread sequence run after a two-thread one in the same process
// took 10-40 % more CPU (measured: 3.3-4.1 s against 2.9 s without compression; the cause
// is not found), while the references are measured before both.
BENCHMARK(BM_HundredFrameSequence)
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

} // namespace
