// Internal to the scene module: small text helpers shared by the CSV readers (ray lists,
// spectrum tables).
#pragma once

#include "relray/util/message_text.h"

#include <string>

namespace relray::scene::detail {

// `s` without leading and trailing spaces, tabs and carriage returns.
inline std::string trim_csv(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// What was found, quoted for a one-line message: printable, at most 40 bytes.
inline std::string shown_csv(const std::string& s) {
  return "'" + util::printable(util::clip_utf8(s, 40)) + "'";
}

} // namespace relray::scene::detail
