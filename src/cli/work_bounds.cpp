#include "work_bounds.h"

#include "relray/render/film.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace relray::cli {

namespace {

// Channels per AOV key, from the film's AOV table (docs/outputs.md); a Cryptomatte AOV has
// an RGBA layer per two ranks.
int aov_channels(scene::Aov a, int cryptomatte_depth) {
  if (scene::is_cryptomatte(a)) return 4 * render::cryptomatte_layers(cryptomatte_depth);
  return int(render::aov_spec(a).channels.size());
}

std::string gib(std::uint64_t b) { return util::format_bytes(b); }

} // namespace

MemoryEstimate estimate_memory(const scene::Scene& sc, bool display) {
  MemoryEstimate e;
  e.pixels = std::uint64_t(sc.camera.width) * std::uint64_t(sc.camera.height);
  e.channels = 4; // R, G, B, A
  for (scene::Aov a : sc.output.aovs)
    e.channels += aov_channels(a, sc.output.cryptomatte_depth);
  // Film: float32 per channel, plus a double luminance, a double variance and a uint32
  // sample count per pixel (render/film.h).
  e.film = e.pixels * (4ull * std::uint64_t(e.channels) + 8 + 8 + 4);
  e.write = e.pixels * 4ull * std::uint64_t(e.channels);
  if (!sc.output.spectral_exr.empty()) {
    // The spectral film (R, G, B, A and a float per wavelength), and its write buffer.
    const std::uint64_t sc_channels = 4 + sc.output.spectral_wavelengths_nm.size();
    e.film += e.pixels * 4ull * sc_channels;
    e.write = std::max<std::uint64_t>(e.write, e.pixels * 4ull * sc_channels);
  }
  e.display = display ? e.pixels * (3ull + 4ull * 3ull) : 0;
  std::uint64_t shapes = 0;
  for (const scene::ObjectDesc& o : sc.objects) {
    e.triangles += o.triangles.size();
    shapes += 1 + o.instances.size(); // a glTF node is one Embree instance
  }
  for (const scene::MeshPtr& m : sc.meshes) // glTF meshes: built once however often placed
    e.triangles += m->triangle_count();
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

void check_memory(const scene::Scene& sc, bool display) {
  const MemoryEstimate e = estimate_memory(sc, display);
  const util::MemoryLimit m = util::available_memory();
  if (m.bytes == 0 || e.total() <= m.bytes) return;
  const std::string name = sc.display_name();
  throw std::runtime_error(name + ": the render needs about " + e.describe() + ", more than the " +
                           gib(m.bytes) + " available (" + m.source +
                           "); lower camera.resolution, drop AOVs from output.aovs or simplify the meshes");
}

} // namespace relray::cli
