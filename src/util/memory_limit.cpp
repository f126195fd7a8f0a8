#include "relray/util/memory_limit.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sys/resource.h>

namespace relray::util {

namespace {

std::string bytes_text(std::uint64_t b) {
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

std::string format_bytes(std::uint64_t b) { return bytes_text(b); }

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

} // namespace relray::util
