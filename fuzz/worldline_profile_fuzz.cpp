// libFuzzer target: the worldline profile reader of `relray worldline`
// (scene/formats/worldline_profile.h) and, for small profiles, the generator.
//
// The reader may only accept the profile or throw SceneError with a one-line message.
// An accepted profile of at most 64 segments and 4096 rows is generated: the generator
// may refuse it (AccelerationProfileError, one line) or return rows that are all finite.
#include "fuzz_check.h"
#include "relray/scene/formats/worldline_profile.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  relray::scene::WorldlineProfile p;
  try {
    p = relray::scene::load_worldline_profile_string(text, "fuzz.json");
  } catch (const relray::scene::SceneError& e) {
    relray::fuzz::check_message(e.what());
    return 0;
  }
  // Small profiles only, so that one input runs in milliseconds: few rows and a total
  // rapidity change (|a| x duration summed) of at most 50.
  double span = 0.0, turn = 0.0;
  for (const auto& s : p.profile.segments) {
    span += s.duration;
    turn += std::max(std::sqrt(s.from.x * s.from.x + s.from.y * s.from.y + s.from.z * s.from.z),
                     std::sqrt(s.to.x * s.to.x + s.to.y * s.to.y + s.to.z * s.to.z)) *
            s.duration;
  }
  if (!(turn <= 50.0)) return 0;
  const double rows = p.profile.row_step > 0 ? span / p.profile.row_step : 0.0;
  if (p.profile.segments.size() > 64 || !(rows <= 4096)) return 0;
  try {
    const auto g = relray::relativity::generate_worldline(p.profile);
    for (const auto& r : g.rows) {
      bool ok = std::isfinite(r.tau) && std::isfinite(r.event.t);
      for (int i = 0; i < 3; ++i)
        ok = ok && std::isfinite(r.event.x[i]) && std::isfinite(r.u[i]);
      if (!ok) {
        std::fprintf(stderr, "fuzz: a generated row is not finite\n");
        std::abort();
      }
    }
  } catch (const relray::relativity::AccelerationProfileError& e) {
    relray::fuzz::check_message(e.what());
  }
  return 0;
}
