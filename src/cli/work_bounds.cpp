#include "work_bounds.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/resource.h>

namespace relray::cli {

namespace {

// Channels per AOV key (docs/outputs.md's AOV table).
int aov_channels(scene::Aov a) {
  switch (a) {
  case scene::Aov::WorldDirection:
  case scene::Aov::Normal:
  case scene::Aov::Stderr:
    return 3;
  default:
    return 1;
  }
}

std::string gib(std::uint64_t b) {
  char buf[32];
  if (b >= (1ull << 30))
    std::snprintf(buf, sizeof buf, "%.2f GiB", double(b) / double(1ull << 30));
  else
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(b) / double(1ull << 20));
  return buf;
}

// A "Key: N kB" line of a /proc file, in bytes; 0 when absent.
std::uint64_t proc_kb(const char* file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ":", 0) == 0)
      return std::strtoull(line.c_str() + key.size() + 1, nullptr, 10) * 1024;
  return 0;
}

std::uint64_t read_number(const char* file) {
  std::ifstream in(file);
  std::string s;
  if (!(in >> s) || s == "max") return 0;
  return std::strtoull(s.c_str(), nullptr, 10);
}

void take(MemoryLimit& m, std::uint64_t bytes, const std::string& source) {
  if (bytes > 0 && (m.bytes == 0 || bytes < m.bytes)) m = {bytes, source};
}

} // namespace

MemoryEstimate estimate_memory(const scene::Scene& sc, bool display) {
  MemoryEstimate e;
  e.pixels = std::uint64_t(sc.camera.width) * std::uint64_t(sc.camera.height);
  e.channels = 3;
  for (scene::Aov a : sc.output.aovs)
    e.channels += aov_channels(a);
  // Film: float32 per channel, plus a double luminance, a double variance and a uint32
  // sample count per pixel (render/film.h).
  e.film = e.pixels * (4ull * std::uint64_t(e.channels) + 8 + 8 + 4);
  e.write = e.pixels * 4ull * std::uint64_t(e.channels);
  e.display = display ? e.pixels * (3ull + 4ull * 3ull) : 0;
  std::uint64_t shapes = 0;
  for (const scene::ObjectDesc& o : sc.objects) {
    e.triangles += o.triangles.size();
    shapes += 1;
  }
  // Embree's BVH build peaks at a few hundred bytes per primitive (its references, the
  // tree and the float copy of the vertices); 256 is an upper estimate for triangle meshes.
  e.geometry = (e.triangles + shapes) * 256ull;
  return e;
}

std::string MemoryEstimate::describe() const {
  return gib(total()) + " (film " + gib(film) + " for " + std::to_string(pixels) + " pixels x " +
         std::to_string(channels) + " channels, EXR write buffer " + gib(write) +
         (display > 0 ? ", display image " + gib(display) : std::string()) + ", geometry " + gib(geometry) +
         " for " + std::to_string(triangles) + " triangles)";
}

MemoryLimit available_memory() {
  MemoryLimit m;
  if (const char* env = std::getenv("RELRAY_MEMORY_LIMIT"); env && *env)
    take(m, std::strtoull(env, nullptr, 10), "RELRAY_MEMORY_LIMIT");
  take(m, proc_kb("/proc/meminfo", "MemAvailable"), "MemAvailable in /proc/meminfo");
  const std::uint64_t cg_max = read_number("/sys/fs/cgroup/memory.max");
  const std::uint64_t cg_cur = read_number("/sys/fs/cgroup/memory.current");
  if (cg_max > cg_cur) take(m, cg_max - cg_cur, "the cgroup's memory.max");
  const std::uint64_t mapped = proc_kb("/proc/self/status", "VmSize");
  rlimit r{};
  if (getrlimit(RLIMIT_AS, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
    take(m, std::uint64_t(r.rlim_cur) > mapped ? std::uint64_t(r.rlim_cur) - mapped : 1,
         "RLIMIT_AS (ulimit -v)");
  const std::uint64_t data = proc_kb("/proc/self/status", "VmData");
  if (getrlimit(RLIMIT_DATA, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
    take(m, std::uint64_t(r.rlim_cur) > data ? std::uint64_t(r.rlim_cur) - data : 1,
         "RLIMIT_DATA (ulimit -d)");
  return m;
}

void check_memory(const scene::Scene& sc, bool display) {
  const MemoryEstimate e = estimate_memory(sc, display);
  const MemoryLimit m = available_memory();
  if (m.bytes == 0 || e.total() <= m.bytes) return;
  const std::string name = sc.file.empty() ? std::string("scene") : sc.file.string();
  throw std::runtime_error(name + ": the render needs about " + e.describe() + ", more than the " +
                           gib(m.bytes) + " available (" + m.source +
                           "); lower camera.resolution, drop AOVs from output.aovs or simplify the meshes");
}

} // namespace relray::cli
