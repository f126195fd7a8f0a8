// Checks of command-line arguments that CLI11 does not make itself, so that each mistake
// is a one-line command-line error (exit code 2) that says what was expected.
#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

namespace relray::cli {

// A command-line mistake found after parsing (options that do not go together, outputs
// that clash): main prints it as one line and exits with 2, as for CLI11's own errors.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Refuses an empty value ("-o ''", "render ''"): "expected <what>, got an empty string".
CLI::Validator non_empty(const std::string& what);
// A finite number > 0 (NaN, infinities, 0 and negatives refused with the text as given).
CLI::Validator positive_number();
// A finite number in [lo, hi]: "expected a number in [lo, hi], got '<the text>'", the bounds
// as short as they read back (CLI::Range would print 1e-9 as 0.000000 and a bound of
// DBL_MAX with 309 digits).
CLI::Validator number_in(double lo, double hi);
// A whole number (digits, an optional leading minus) in [lo, hi].
CLI::Validator whole_number_in(long long lo, long long hi);
// A seed: a whole number from 0 to 2^64 - 1, digits only.
CLI::Validator seed_value();

// The message for a first argument that names no subcommand of `app` ("frobnicate"), or
// "" when it names one or is an option.
std::string unknown_subcommand(const CLI::App& app, int argc, const char* const* argv);

} // namespace relray::cli
