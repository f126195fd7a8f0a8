// Checks of command-line arguments that CLI11 does not make itself, so that each mistake
// is a one-line command-line error (exit code 2) that says what was expected.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace relray::cli {

// Refuses an empty value ("-o ''", "render ''"): "expected <what>, got an empty string".
CLI::Validator non_empty(const std::string& what);
// A seed: a whole number from 0 to 2^64 - 1, digits only.
CLI::Validator seed_value();

// The message for a first argument that names no subcommand of `app` ("frobnicate"), or
// "" when it names one or is an option.
std::string unknown_subcommand(const CLI::App& app, int argc, const char* const* argv);

} // namespace relray::cli
