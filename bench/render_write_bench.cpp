// Issue 26 item 5: the EXR write's share of a 1920x1080, 1-spp render of the default
// scene (its AOVs doppler and depth: six channels), as `relray render scenes/default.json
// --set camera.resolution=[1920,1080] --spp 1` does it: each repetition renders the frame
// (render_observer, in process CPU time) and writes it (io::write_exr, process CPU time,
// OpenEXR's pool threads included) with one compression, zip level and thread count.
// Counters: render_cpu_s, write_cpu_s, write_share = write / (render + write), size_MiB,
// and the same in wall time (render_wall_s, write_wall_s, write_wall_share). The row with
// compression -1 is the command's own choice: the scene's output options through
// io::write_options on the render's thread count, all cores (issue 26 item 5's target).
#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/io/exr.h"
#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"

#include "bench_rays.h"

#include <benchmark/benchmark.h>
#include <chrono>
#include <filesystem>
#include <memory>

namespace {

using namespace relray;

using bench::process_cpu;

// 1920x1080 (64x36 in the smoke run, bench_rays.h).
std::string resolution() {
  return bench::smoke() ? "camera.resolution=[64,36]" : "camera.resolution=[1920,1080]";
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
                                    {resolution(), "render.spp=1"});
  f->prepared = std::make_unique<render::PreparedScene>(f->scene);
  f->projection = camera::make_projection(f->scene.camera);
  f->observer = std::make_unique<camera::Observer>(camera::Observer::from_camera(f->scene.camera));
  return *f;
}

// range(0): output.compression (ExrCompression's order: None, Rle, Zips, Zip, Piz), or -1
// for the command's choice (range(1), range(2), range(3) unused); range(1): zip level;
// range(2): render and write threads; range(3): ZIP/ZIPS encoder, 0 relray's (libdeflate),
// 1 OpenEXR's own zlib (Imf::OutputFile, the write before relray wrote its own blocks), 2
// ISA-L at level 1 (relray's encoder in stop 36, dropped: its bytes vary between runs).
io::WriteOptions::ZipEncoder encoder_of(std::int64_t arg) {
  using E = io::WriteOptions::ZipEncoder;
  return arg == 1 ? E::OpenExrZlib : arg == 2 ? E::IsalLevel1 : E::Relray;
}

std::string encoder_name(const io::WriteOptions& wo) {
  if (wo.zip_encoder == io::WriteOptions::ZipEncoder::OpenExrZlib) return " (OpenEXR's zlib)";
  if (wo.zip_encoder == io::WriteOptions::ZipEncoder::IsalLevel1 && wo.zip_level == 1 &&
      wo.compression == scene::ExrCompression::Zip)
    return " (ISA-L, not relray's: bytes vary between runs)";
  return " (libdeflate)";
}

void BM_RenderThenWrite1080p(benchmark::State& state) {
  const Frame& f = frame();
  const bool command = state.range(0) < 0;
  const int threads = command ? 0 : int(state.range(2));
  const auto path = std::filesystem::temp_directory_path() / "relray_render_write_bench.exr";
  double render_s = 0.0, write_s = 0.0, render_w = 0.0, write_w = 0.0;
  io::WriteOptions wo;
  for (auto _ : state) {
    using clock = std::chrono::steady_clock;
    const double t0 = process_cpu();
    const auto w0 = clock::now();
    render::FrameOptions options{1, f.scene.render.seed, threads, nullptr};
    const render::RenderResult r =
        render::render_observer(*f.prepared, *f.observer, *f.projection, f.scene.output.aovs, options, true);
    const double t1 = process_cpu();
    const auto w1 = clock::now();
    wo = command ? io::write_options(f.scene.output, r.stats.threads)
                 : io::WriteOptions{scene::ExrCompression(state.range(0)), false, threads,
                                    int(state.range(1)), encoder_of(state.range(3))};
    io::write_exr(r.image, path, wo);
    const double t2 = process_cpu();
    const auto w2 = clock::now();
    render_s = t1 - t0;
    write_s = t2 - t1;
    render_w = std::chrono::duration<double>(w1 - w0).count();
    write_w = std::chrono::duration<double>(w2 - w1).count();
    state.SetIterationTime(t2 - t0);
  }
  const scene::ExrCompression compression = wo.compression;
  const int level = wo.zip_level;
  state.counters["render_cpu_s"] = render_s;
  state.counters["write_cpu_s"] = write_s;
  state.counters["write_share"] = write_s / (render_s + write_s);
  state.counters["render_wall_s"] = render_w;
  state.counters["write_wall_s"] = write_w;
  state.counters["write_wall_share"] = write_w / (render_w + write_w);
  state.counters["size_MiB"] = double(std::filesystem::file_size(path)) / double(1 << 20);
  const bool zlib = compression == scene::ExrCompression::Zip || compression == scene::ExrCompression::Zips;
  state.SetLabel(std::string(command ? "as relray render writes it: " : "") + scene::to_string(compression) +
                 (zlib ? encoder_name(wo) + " level " + std::to_string(level) : "") + ", " +
                 std::to_string(wo.threads) + (wo.threads == 1 ? " thread" : " threads"));
  std::filesystem::remove(path);
}
BENCHMARK(BM_RenderThenWrite1080p)
    ->Args({-1, 0, 0, 0}) // relray render's own: the scene's output options, all cores
    ->Args({3, 4, 1, 1})  // ZIP through OpenEXR's zlib at its default level: before issue 26
    ->Args({3, 1, 1, 1})  // ZIP through OpenEXR's zlib at level 1: before relray's own blocks
    ->Args({3, 1, 1, 2})  // ZIP, ISA-L level 1: faster, but not reproducible (docs/outputs.md)
    ->Args({3, 1, 1, 0})  // ZIP, libdeflate level 1: relray's default
    ->Args({3, 1, 2, 0})
    ->Args({2, 1, 1, 0}) // ZIPS
    ->Args({4, 1, 1, 0}) // PIZ
    ->Args({1, 1, 1, 0}) // RLE
    ->Args({0, 1, 1, 0}) // none
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

} // namespace
