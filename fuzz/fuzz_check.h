// What every fuzz target checks beyond "no crash, no sanitizer report": a parser's error
// is one printable line of bounded length (issue 13, "one-line error").
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

namespace relray::fuzz {

inline void check_message(const std::string& m) {
  bool ok = !m.empty() && m.size() <= 1200;
  for (unsigned char c : m)
    ok = ok && c >= 0x20 && c != 0x7F;
  if (!ok) {
    std::fprintf(stderr,
                 "fuzz: error message is not one printable line of <= 1200 bytes (%zu bytes): %.300s\n",
                 m.size(), m.c_str());
    std::abort();
  }
}

} // namespace relray::fuzz
