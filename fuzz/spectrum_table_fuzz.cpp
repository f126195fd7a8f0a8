// libFuzzer target: the spectrum table reader (scene/formats/spectrum_table.h) and the spectrum it
// builds (spectral/tabulated.h).
//
// The reader may only accept the table or throw SpectrumTableError with a one-line
// message. An accepted table has at least two rows, strictly increasing finite
// wavelengths > 0 and finite values in [0, max]; the spectrum built from it is finite at
// its rows, between them and beyond them (zero and clamp extrapolation).
#include "fuzz_check.h"
#include "relray/scene/formats/spectrum_table.h"
#include "relray/spectral/tabulated.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The first byte picks a reflectance (values <= 1) or an emission table.
  const double max_value = (data[0] & 1) ? 1.0 : std::numeric_limits<double>::infinity();
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    const relray::scene::SpectrumTable t = relray::scene::parse_spectrum_table(text, "fuzz.csv", max_value);
    bool ok = t.nm.size() >= 2 && t.nm.size() == t.values.size();
    for (size_t i = 0; ok && i < t.nm.size(); ++i)
      ok = std::isfinite(t.nm[i]) && t.nm[i] > 0 && (i == 0 || t.nm[i] > t.nm[i - 1]) &&
           std::isfinite(t.values[i]) && t.values[i] >= 0 && t.values[i] <= max_value;
    if (!ok) {
      std::fprintf(stderr, "fuzz: an accepted table breaks its contract\n");
      std::abort();
    }
    std::vector<double> l;
    for (double nm : t.nm)
      l.push_back(nm * 1e-9);
    for (const auto e : {relray::spectral::Extrapolation::Zero, relray::spectral::Extrapolation::Clamp}) {
      try {
        const relray::spectral::TabulatedSpectrum s(l, t.values, e, "fuzz");
        for (size_t i = 0; i < l.size(); ++i)
          for (double f : {0.0, 0.5})
            if (i + 1 < l.size() || f == 0.0) {
              const double v = s.value(l[i] + f * (i + 1 < l.size() ? l[i + 1] - l[i] : 0.0));
              if (!std::isfinite(v)) {
                std::fprintf(stderr, "fuzz: a table spectrum is not finite inside its range\n");
                std::abort();
              }
            }
        if (!std::isfinite(s.value(l.front() * 0.5)) || !std::isfinite(s.value(l.back() * 2.0))) {
          std::fprintf(stderr, "fuzz: zero/clamp extrapolation is not finite\n");
          std::abort();
        }
      } catch (const std::invalid_argument&) {
        // nm * 1e-9 may round two distinct wavelengths to one: the spectrum refuses it.
      }
    }
  } catch (const relray::scene::SpectrumTableError& e) {
    relray::fuzz::check_message(e.what());
  }
  return 0;
}
