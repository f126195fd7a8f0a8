// libFuzzer target: the worldline CSV reader and its sampler (issue 13 item 3).
//
// The reader may only accept the file or throw WorldlineFileError with a one-line message.
// An accepted worldline is sampled at its ends and in between: every sample must be
// finite, with tau inside the worldline.
#include "fuzz_check.h"
#include "relray/scene/formats/worldline_file.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

bool finite(const relray::relativity::WorldlineSample& s) {
  bool ok = std::isfinite(s.tau) && std::isfinite(s.event.t);
  for (int i = 0; i < 3; ++i)
    ok = ok && std::isfinite(s.event.x[i]);
  ok = ok && std::isfinite(s.velocity.rapidity());
  for (int i = 0; i < 4; ++i)
    ok = ok && std::isfinite(s.orientation[i]);
  return ok;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const relray::relativity::Worldline w = relray::scene::load_worldline_string(text, "fuzz.csv");
    const double a = w.tau_begin(), b = w.tau_end();
    for (double f : {0.0, 0.37, 0.5, 1.0}) {
      const double tau = f == 1.0 ? b : a + f * (b - a);
      const relray::relativity::WorldlineSample s = w.sample(tau);
      if (!finite(s)) {
        std::fprintf(stderr, "fuzz: non-finite worldline sample at tau %.17g\n", tau);
        std::abort();
      }
    }
  } catch (const relray::scene::WorldlineFileError& e) {
    relray::fuzz::check_message(e.what());
  }
  return 0;
}
