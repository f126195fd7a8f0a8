#include "duration_text.h"

#include <cmath>
#include <cstdio>

namespace relray::cli {

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0.0) return "n/a";
  if (s == 0.0) return "0 s";
  char buf[48];
  // The unit is chosen after rounding to 3 digits: 0.9996 s is "1 s", not "1e+03 ms", and
  // 59.96 s is "1 min 0 s", not "60 s".
  if (s * 1e3 < 999.5) {
    // Below a microsecond %g would switch to an exponent; such a time is not measurable.
    if (s < 1e-6) return "< 0.001 ms";
    std::snprintf(buf, sizeof buf, "%.3g ms", s * 1e3);
  } else if (s < 59.95) {
    std::snprintf(buf, sizeof buf, "%.3g s", s);
  } else if (s < 3599.5) {
    const long long t = std::llround(s);
    std::snprintf(buf, sizeof buf, "%lld min %lld s", t / 60, t % 60);
  } else {
    const long long m = std::llround(s / 60.0);
    std::snprintf(buf, sizeof buf, "%lld h %lld min", m / 60, m % 60);
  }
  return buf;
}

} // namespace relray::cli
