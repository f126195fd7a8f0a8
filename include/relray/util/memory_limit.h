// How much memory this process can still get, for refusing work up front (issue 13
// item 4): the scene loader before it builds a JSON document, the CLI before it renders.
#pragma once

#include <cstdint>
#include <string>

namespace relray::util {

struct MemoryLimit {
  std::uint64_t bytes = 0; // 0: unknown (no bound applies)
  std::string source;      // "MemAvailable in /proc/meminfo", "RLIMIT_AS (ulimit -v)", ...
};

// The least of: RELRAY_MEMORY_LIMIT (bytes, from the environment), MemAvailable in
// /proc/meminfo, the cgroup's memory.max less memory.current, and RLIMIT_AS / RLIMIT_DATA
// less what the process already maps.
MemoryLimit available_memory();

// "2.09 GiB", "915.5 MiB".
std::string format_bytes(std::uint64_t bytes);

} // namespace relray::util
