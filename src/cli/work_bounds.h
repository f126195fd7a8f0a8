// Work bounds a user can rely on (issue 13 item 4): a scene whose render would need more
// memory than this process can get is refused before anything large is allocated, with
// the estimate and the limit in the message. The time of an accepted render is linear in
// pixels x spp x lights (each sample traces one primary ray and one shadow ray per light;
// the BVH makes a ray's cost logarithmic in the number of objects).
#pragma once

#include "relray/scene/scene.h"
#include "relray/util/memory_limit.h"

#include <cstdint>
#include <string>

namespace relray::cli {

struct MemoryEstimate {
  std::uint64_t film = 0;     // the film: channels, per-pixel luminance, variance, counts
  std::uint64_t write = 0;    // the EXR writer's interleaved copy of the channels
  std::uint64_t display = 0;  // the 8-bit display image and its float copy, with --display
  std::uint64_t geometry = 0; // Embree's BVH and its build for the meshes and shapes
  int channels = 0;
  std::uint64_t pixels = 0, triangles = 0;
  std::uint64_t total() const { return film + write + display + geometry; }
  std::string describe() const;
};

MemoryEstimate estimate_memory(const scene::Scene& scene, bool display);
// Throws std::runtime_error naming `scene.file` with both numbers when the estimate
// exceeds the limit.
void check_memory(const scene::Scene& scene, bool display);

} // namespace relray::cli
