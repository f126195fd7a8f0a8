// Issue 26 item 5: the EXR write's share of a 1920x1080, 1-spp render of the default
// scene (its AOVs doppler and depth: six channels), as `relray render scenes/default.json
// --set camera.resolution=[1920,1080] --spp 1` does it: each repetition renders the frame
// (render_observer, in process CPU time) and writes it (io::write_exr, process CPU time,
// OpenEXR's pool threads included) with one compression, zip level and thread count.
// Counters: render_cpu_s, write_cpu_s, write_share = write / (render + write), size_MiB.
#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/io/exr.h"
#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"

#include <benchmark/benchmark.h>
#include <filesystem>
#include <memory>
#include <sys/resource.h>

namespace {

using namespace relray;

double process_cpu() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Frame {
  scene::Scene scene;
  std::unique_ptr<render::PreparedScene> prepared;
  std::unique_ptr<const camera::Projection> projection;
  std::unique_ptr<camera::Observer> observer;
};

const Frame& frame() {
  static std::unique_ptr<Frame> f;
  if (f) return *f;
  f = std::make_unique<Frame>();
  f->scene = scene::load_scene_file(std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json",
                                    {"camera.resolution=[1920,1080]", "render.spp=1"});
  f->prepared = std::make_unique<render::PreparedScene>(f->scene);
  f->projection = camera::make_projection(f->scene.camera);
  f->observer = std::make_unique<camera::Observer>(camera::Observer::from_camera(f->scene.camera));
  return *f;
}

// range(0): output.compression (ExrCompression's order: None, Rle, Zips, Zip, Piz);
// range(1): zip level; range(2): render and write threads.
void BM_RenderThenWrite1080p(benchmark::State& state) {
  const Frame& f = frame();
  const auto compression = scene::ExrCompression(state.range(0));
  const int level = int(state.range(1)), threads = int(state.range(2));
  const auto path = std::filesystem::temp_directory_path() / "relray_render_write_bench.exr";
  double render_s = 0.0, write_s = 0.0;
  for (auto _ : state) {
    const double t0 = process_cpu();
    render::FrameOptions options{1, f.scene.render.seed, threads, nullptr};
    const render::RenderResult r =
        render::render_observer(*f.prepared, *f.observer, *f.projection, f.scene.output.aovs, options, true);
    const double t1 = process_cpu();
    io::write_exr(r.image, path, io::WriteOptions{compression, false, threads, level});
    const double t2 = process_cpu();
    render_s = t1 - t0;
    write_s = t2 - t1;
    state.SetIterationTime(t2 - t0);
  }
  state.counters["render_cpu_s"] = render_s;
  state.counters["write_cpu_s"] = write_s;
  state.counters["write_share"] = write_s / (render_s + write_s);
  state.counters["size_MiB"] = double(std::filesystem::file_size(path)) / double(1 << 20);
  const bool zlib = compression == scene::ExrCompression::Zip || compression == scene::ExrCompression::Zips;
  state.SetLabel(std::string(scene::to_string(compression)) +
                 (zlib ? " level " + std::to_string(level) : "") + ", " + std::to_string(threads) +
                 (threads == 1 ? " thread" : " threads"));
  std::filesystem::remove(path);
}
BENCHMARK(BM_RenderThenWrite1080p)
    ->Args({3, 4, 1}) // ZIP at OpenEXR 3.1's default level: the write before issue 26
    ->Args({3, 1, 1}) // ZIP at relray's level now
    ->Args({3, 1, 2})
    ->Args({2, 1, 1}) // ZIPS
    ->Args({4, 1, 1}) // PIZ
    ->Args({1, 1, 1}) // RLE
    ->Args({0, 1, 1}) // none
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

} // namespace
