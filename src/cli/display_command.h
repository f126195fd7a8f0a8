// Display images on the command line: the --display options of `relray render` and the
// `relray display in.exr out.png` subcommand (docs/display.md).
#pragma once

#include "relray/io/display.h"
#include "relray/render/image.h"

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

namespace relray::cli {

struct DisplayArgs {
  std::string input;  // `relray display` only
  std::string output; // --display for `render`
  double exposure = 0.0;
  std::string view = "standard";
  double percentile = io::kDefaultAutoPercentile;
  CLI::Option* exposure_opt = nullptr;
};

// A display image to be made after the render, checked and loaded before it.
struct DisplayJob {
  std::string output;
  io::DisplayTransform transform;
  io::DisplaySettings settings;
};

// Adds --display, --exposure, --view and --auto-percentile to `render`.
void add_display_options(CLI::App* render, DisplayArgs& args);
// Adds the `display` subcommand.
CLI::App* add_display_subcommand(CLI::App& app, DisplayArgs& args);

// Before the render: the display name (extension, folder) and the view, so that a bad one
// fails before any work. Empty when --display was not given (nothing else is done then).
std::optional<DisplayJob> prepare_display(const DisplayArgs& args);
// Writes the display image and prints its one-line summary.
void finish_display(const DisplayJob& job, const render::Image& image);
// The image in scene-linear Rec.709, the display path's reference space: an ACEScg EXR
// (output.colorspace) converted back with the inverse of the film's own matrix.
render::Image as_rec709(const render::Image& image);
// `relray display`.
int run_display(const DisplayArgs& args);

} // namespace relray::cli
