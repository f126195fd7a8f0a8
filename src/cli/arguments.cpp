#include "arguments.h"

#include "relray/scene/message_text.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace relray::cli {

CLI::Validator non_empty(const std::string& what) {
  return CLI::Validator(
      [what](std::string& s) {
        return s.empty() ? "expected " + what + ", got an empty string" : std::string();
      },
      "", "non-empty");
}

CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& s) {
        // strtod, not CLI11's conversion: "nan" and "inf" parse, and are refused here.
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        const bool whole = !s.empty() && end == s.c_str() + s.size();
        return whole && std::isfinite(v) && v > 0.0
                   ? std::string()
                   : "expected a finite number > 0, got '" + scene::clip_utf8(s, 40) + "'";
      },
      "", "positive");
}

CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& s) {
        const std::string expected =
            "expected a whole number from 0 to 2^64 - 1 (18446744073709551615), got '" +
            scene::clip_utf8(s, 40) + "'";
        if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return expected;
        errno = 0;
        (void)std::strtoull(s.c_str(), nullptr, 10);
        return errno == ERANGE ? expected : std::string();
      },
      "UINT64", "seed");
}

std::string unknown_subcommand(const CLI::App& app, int argc, const char* const* argv) {
  if (argc < 2) return "";
  const std::string first = argv[1];
  if (!first.empty() && first[0] == '-') return "";
  std::string names;
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (sub->get_name() == first) return "";
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  return "unknown subcommand '" + first + "' (expected one of " + names + ")";
}

} // namespace relray::cli
