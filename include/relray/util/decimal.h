// printf's "%.17g" of a double, the number format of relray's CSV outputs (docs/trace.md),
// fast: exact integer arithmetic where |v| is in [1e-22, 1e16) (the directions, Doppler
// factors, distances and radiances a trace prints), std::to_chars (specified as printf's
// conversion) elsewhere. The same characters as snprintf("%.17g") for every double
// (tests/util/decimal_test.cpp compares them over random bit patterns, every range and
// the exact ties).
#pragma once

#include <string>

namespace relray::util {

// Writes the characters at `out` (at most 32) and returns the end.
char* format_g17(char* out, double v);

inline void append_g17(std::string& s, double v) {
  char b[32];
  s.append(b, format_g17(b, v));
}

// The same as a string: the round-trip text of a double in metadata, messages and files.
inline std::string g17(double v) {
  char b[32];
  return std::string(b, format_g17(b, v));
}

} // namespace relray::util
