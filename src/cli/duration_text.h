// Times as every relray command prints them: three significant digits in a unit that fits
// (a render of a small image takes well under a millisecond, a sequence hours).
#pragma once

#include <string>

namespace relray::cli {

// "0.41 ms", "12.3 ms", "1.25 s", "59.9 s", "2 min 3 s", "3 h 25 min": milliseconds below
// 1 s, seconds below a minute (3 significant digits, trailing zeros dropped), then whole
// minutes and seconds, then hours and minutes. "0 s" for 0, "n/a" for a negative or
// non-finite value (a time that was not measured).
std::string duration_text(double seconds);

} // namespace relray::cli
