// Write time of a 1920x1080 EXR with R, G, B, A and the AOVs of a full render (Z, N, ids,
// doppler; 13 channels) per output.compression and OpenEXR thread count: the bytes are the
// same for any thread count (tests/io/exr_test.cpp), the time is not.
#include "relray/io/exr.h"

#include <benchmark/benchmark.h>
#include <cmath>
#include <filesystem>

namespace {

relray::render::Image film_like_image() {
  relray::render::Image img;
  img.width = 1920;
  img.height = 1080;
  const size_t n = size_t(img.width) * size_t(img.height);
  std::uint32_t x = 1;
  for (const char* name : {"R", "G", "B", "A", "doppler.D", "Z", "N.X", "N.Y", "N.Z", "object_id",
                           "material_id", "world_dir.X", "world_dir.Y"}) {
    relray::render::Channel c{name, std::vector<float>(n)};
    c.integer = std::string(name).find("_id") != std::string::npos;
    for (size_t p = 0; p < n; ++p) {
      x = x * 1664525u + 1013904223u;
      // Smooth with some noise, like a render: a gradient plus a few low bits of noise.
      const float base = float(p % 1920) / 1920.0f + float(p / 1920) / 1080.0f;
      c.data[p] = c.integer ? float((p / 4000) % 7) : base * 1000.0f + float(x >> 20) * 1e-3f;
    }
    img.channels.push_back(std::move(c));
  }
  return img;
}

void BM_WriteExr1080p(benchmark::State& state) {
  static const relray::render::Image img = film_like_image();
  const auto compression = relray::scene::ExrCompression(state.range(0));
  const int threads = int(state.range(1));
  const auto path = std::filesystem::temp_directory_path() / "relray_exr_write_bench.exr";
  for (auto _ : state)
    relray::io::write_exr(img, path, relray::io::WriteOptions{compression, false, threads});
  state.SetLabel(std::string(relray::scene::to_string(compression)) + ", " + std::to_string(threads) +
                 " threads, " + std::to_string(std::filesystem::file_size(path) >> 10) + " KiB");
  std::filesystem::remove(path);
}
// None, Rle, Zips, Zip, Piz (ExrCompression's order), on 1 and 2 threads.
BENCHMARK(BM_WriteExr1080p)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

} // namespace
