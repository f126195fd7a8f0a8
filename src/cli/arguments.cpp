#include "arguments.h"

#include "relray/util/message_text.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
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
                   : "expected a finite number > 0, got '" + util::clip_utf8(s, 40) + "'";
      },
      "", "positive");
}

namespace {

// A bound as people write it: 1e-9, 0.5, 1000000, never "0.000000" or 309 digits.
std::string bound_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.15g", v);
  std::string s = b;
  // %g writes 1e-09 and 1e+30; the exponent loses its '+' and leading zeros.
  if (const std::size_t e = s.find('e'); e != std::string::npos) {
    std::string mantissa = s.substr(0, e), exp = s.substr(e + 1);
    const bool negative = !exp.empty() && exp[0] == '-';
    if (!exp.empty() && (exp[0] == '-' || exp[0] == '+')) exp.erase(0, 1);
    exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
    s = mantissa + "e" + (negative ? "-" : "") + exp;
  }
  return s;
}

// The whole text as one double (from_chars: no leading spaces, '+' or hex), or nothing.
bool whole_double(const std::string& s, double& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

} // namespace

CLI::Validator number_in(double lo, double hi) {
  const std::string range = "[" + bound_text(lo) + ", " + bound_text(hi) + "]";
  return CLI::Validator(
      [range, lo, hi](std::string& s) {
        double v = 0.0;
        return whole_double(s, v) && std::isfinite(v) && v >= lo && v <= hi
                   ? std::string()
                   : "expected a number in " + range + ", got '" + util::clip_utf8(s, 40) + "'";
      },
      "in " + range, "number_in");
}

CLI::Validator whole_number_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [range, lo, hi](std::string& s) {
        long long v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        const bool whole = !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
        return whole && v >= lo && v <= hi
                   ? std::string()
                   : "expected a whole number in " + range + ", got '" + util::clip_utf8(s, 40) + "'";
      },
      "in " + range, "whole_number_in");
}

CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& s) {
        const std::string expected =
            "expected a whole number from 0 to 2^64 - 1 (18446744073709551615), got '" +
            util::clip_utf8(s, 40) + "'";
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
