// `relray worldline PROFILE.json -o w.csv [--tolerance T]`: a camera worldline file from
// a profile of proper accelerations (docs/worldlines.md, "Generating a worldline").
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace relray::cli {

struct WorldlineArgs {
  std::string profile;
  std::string output;
  double tolerance = 0.0;
  CLI::Option* tolerance_opt = nullptr;
};

CLI::App* add_worldline_subcommand(CLI::App& app, WorldlineArgs& args);
// Throws std::runtime_error with a one-line message naming the profile (and the JSON path
// of the segment) or the output file; writes nothing then.
int run_worldline(const WorldlineArgs& args);

} // namespace relray::cli
