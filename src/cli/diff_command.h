// `relray diff A.exr B.exr`: error statistics and a statistical test of two renders
// (docs/diff.md; io/image_diff.h). Exit status like diff(1): 0 the same within noise or
// tolerance, 1 different, 2 trouble (an unreadable file, different sizes, a bad option).
#pragma once

#include "relray/io/image_diff.h"

#include <CLI/CLI.hpp>
#include <string>

namespace relray::cli {

struct DiffArgs {
  std::string a, b;
  std::string channels; // comma-separated
  io::DiffOptions options;
  std::string diff_image;
  double scale = 5.0; // |t| (or relative error / threshold) at full colour in the difference image
};

CLI::App* add_diff_subcommand(CLI::App& app, DiffArgs& args);
// Prints the report; returns the exit status (errors are printed as one line, status 2).
int run_diff(const DiffArgs& args);

} // namespace relray::cli
