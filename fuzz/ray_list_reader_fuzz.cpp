// libFuzzer target: the ray list reader of `relray trace` (scene/formats/ray_list_file.h).
//
// The reader may only accept the list or throw RayListError with a one-line message. An
// accepted list has at least one ray, each with finite event coordinates within 1e12 and
// a unit, finite direction.
#include "fuzz_check.h"
#include "relray/scene/formats/ray_list_file.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto rays = relray::scene::load_ray_list_string(text, "fuzz.csv");
    if (rays.empty()) {
      std::fprintf(stderr, "fuzz: an accepted ray list with no rays\n");
      std::abort();
    }
    for (const auto& r : rays) {
      bool ok = std::isfinite(r.t) && std::abs(glm::length(r.direction) - 1.0) < 1e-12;
      for (int i = 0; i < 3; ++i)
        ok = ok && std::abs(r.position[i]) <= 1e12 && std::isfinite(r.direction[i]);
      if (!ok) {
        std::fprintf(stderr, "fuzz: an accepted ray (line %lld) is not finite or not unit\n",
                     (long long)r.line);
        std::abort();
      }
    }
  } catch (const relray::scene::RayListError& e) {
    relray::fuzz::check_message(e.what());
  }
  return 0;
}
