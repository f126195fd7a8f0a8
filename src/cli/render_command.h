// `relray render SCENE`: one image (to a noise target or a time limit if asked), or with
// --worldline a frame sequence (sequence.h); the display image with --display.
#pragma once

#include "display_command.h"
#include "scene_options.h"
#include "sequence.h"

#include "relray/render/render_target.h"

#include <CLI/CLI.hpp>
#include <string>

namespace relray::cli {

// What a render does when Ctrl-C or SIGTERM stops it, and whether it draws progress.
struct RunControl {
  bool quiet = false;
  std::string on_interrupt = "write"; // or "discard"
};

struct RenderArgs {
  SceneOptions scene;
  std::string output, spectral_output, compression;
  int threads = 0;
  bool reproducible = false, verbose = false;
  RunControl run;
  render::TargetOptions target;
  SequenceOptions sequence; // --worldline and the options that go with it
  CLI::Option* key_frame_opt = nullptr;
  DisplayArgs display;
};

CLI::App* add_render_subcommand(CLI::App& app, RenderArgs& args);
// Throws UsageError for options that do not go together, std::runtime_error (one line)
// for a bad scene or output.
int run_render(const RenderArgs& args);

} // namespace relray::cli
