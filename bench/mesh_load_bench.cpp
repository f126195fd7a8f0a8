// Issue 10 point 5: loading an inline mesh. The scene is scenes/default.json plus the
// 1M-triangle wavy sheet (1000 x 500 quads) that tools/make_mesh_scene.py writes, as the
// same text (vertices with 7 significant digits, one [x, y, z] per line), made here once
// before timing. Each iteration loads it from the string, as `relray` does after reading
// the file, in process CPU time (manual time):
//   BM_InlineMeshLoad/0: text -> validated scene::Scene (parsing and checks);
//   BM_InlineMeshLoad/1: the same plus the Embree BVH (geometry::SceneGeometry), which is
//                        what `relray info` and a render prepare before tracing.
// Items are triangles, so items_per_second is triangles per second (target >= 1e6). The
// counters: embree_MiB, what Embree's memory monitor reports it holds after the build (the
// BVH and its copies of the buffers); mesh_MiB, the scene's arrays (double vertices, int
// triangles); text_MiB, the scene text; wall_ms, the wall time of an iteration (the arrays
// are read on two threads, and Embree builds on all).
#include "relray/geometry/embree_scene.h"
#include "relray/scene/scene_loader.h"

#include <benchmark/benchmark.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/resource.h>

namespace {

using namespace relray;

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The text tools/make_mesh_scene.py writes for 1,000,000 triangles (nx = 1000, ny = 500).
const std::string& mesh_scene_text() {
  static const std::string text = [] {
    std::ifstream in(std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json");
    nlohmann::json scene = nlohmann::json::parse(std::string(std::istreambuf_iterator<char>(in), {}));
    scene["output"]["exr"] = "mesh_scene.exr";
    scene["objects"].push_back({{"type", "mesh"},
                                {"name", "sheet"},
                                {"material", "white"},
                                {"vertices", "@V"},
                                {"triangles", "@T"}});
    const int nx = 1000, ny = 500;
    char buf[128];
    std::string verts = "[\n", tris = "[\n";
    for (int j = 0; j <= ny; ++j) {
      const double y = 6.0 * j / ny;
      for (int i = 0; i <= nx; ++i) {
        const double x = -12.0 + 24.0 * i / nx;
        const double z = 12.0 + 0.3 * std::sin(3.0 * x) * std::cos(2.0 * y);
        std::snprintf(buf, sizeof buf, "[%.7g, %.7g, %.7g]%s", x, y, z, j == ny && i == nx ? "\n" : ",\n");
        verts += buf;
      }
    }
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int p = j * (nx + 1) + i, q = p + nx + 1, r = p + 1;
        std::snprintf(buf, sizeof buf, "[%d, %d, %d], [%d, %d, %d]%s", p, r, r + nx + 1, p, r + nx + 1, q,
                      j == ny - 1 && i == nx - 1 ? "\n" : ",\n");
        tris += buf;
      }
    std::string out = scene.dump(2);
    out.replace(out.find("\"@V\""), 4, verts + "]");
    out.replace(out.find("\"@T\""), 4, tris + "]");
    return out;
  }();
  return text;
}

void BM_InlineMeshLoad(benchmark::State& state) {
  const bool build = state.range(0) != 0;
  const std::string& text = mesh_scene_text();
  const geometry::Device device;
  std::size_t triangles = 0, vertices = 0;
  double embree_bytes = 0.0, wall = 0.0;
  for (auto _ : state) {
    const double t0 = process_cpu_seconds();
    const auto w0 = std::chrono::steady_clock::now();
    auto stop = [&] {
      state.SetIterationTime(process_cpu_seconds() - t0);
      wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    };
    {
      const scene::Scene sc = scene::load_scene_string(text, "mesh_scene.json", RELRAY_SOURCE_DIR);
      triangles = sc.objects.back().triangles.size();
      vertices = sc.objects.back().vertices.size();
      if (build) {
        const geometry::SceneGeometry g(device, sc);
        embree_bytes = double(device.embree_bytes());
        stop();
      } else {
        stop();
      }
    } // freeing the scene (and the BVH) is not timed
  }
  state.counters["wall_ms"] = 1e3 * wall / double(state.iterations());
  state.SetItemsProcessed(state.iterations() * int64_t(triangles));
  state.counters["triangles"] = double(triangles);
  state.counters["text_MiB"] = double(text.size()) / double(1 << 20);
  state.counters["mesh_MiB"] =
      double(vertices * sizeof(glm::dvec3) + triangles * sizeof(glm::ivec3)) / double(1 << 20);
  if (build) state.counters["embree_MiB"] = embree_bytes / double(1 << 20);
}

BENCHMARK(BM_InlineMeshLoad)->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

} // namespace
