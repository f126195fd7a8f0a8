// The relray command line: `relray render SCENE`, `relray info SCENE`, `relray display`,
// `relray diff`, `relray trace`, `relray worldline`, `relray spectrum` and `relray export`.
#include "arguments.h"
#include "diff_command.h"
#include "display_command.h"
#include "export_command.h"
#include "info_command.h"
#include "relray/util/message_text.h"
#include "render_command.h"
#include "spectrum_command.h"
#include "trace_command.h"
#include "worldline_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>
#include <string>

int main(int argc, char** argv) {
  CLI::App app{"relray " RELRAY_VERSION ": a physically based special-relativistic ray tracer"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "relray " RELRAY_VERSION);

  // The subcommands in the order --help lists them.
  relray::cli::RenderArgs render_args;
  CLI::App* render = relray::cli::add_render_subcommand(app, render_args);
  relray::cli::InfoArgs info_args;
  CLI::App* info = relray::cli::add_info_subcommand(app, info_args);
  relray::cli::DisplayArgs display_args;
  CLI::App* display = relray::cli::add_display_subcommand(app, display_args);
  relray::cli::DiffArgs diff_args;
  CLI::App* diff = relray::cli::add_diff_subcommand(app, diff_args);
  relray::cli::TraceArgs trace_args;
  CLI::App* trace = relray::cli::add_trace_subcommand(app, trace_args);
  relray::cli::WorldlineArgs worldline_args;
  CLI::App* worldline = relray::cli::add_worldline_subcommand(app, worldline_args);
  relray::cli::SpectrumArgs spectrum_args;
  CLI::App* spectrum = relray::cli::add_spectrum_subcommand(app, spectrum_args);
  relray::cli::ExportArgs export_args;
  CLI::App* export_cmd = relray::cli::add_export_subcommand(app, export_args);

  // CLI11 would say "A subcommand is required" for a misspelt one.
  if (const std::string bad = relray::cli::unknown_subcommand(app, argc, argv); !bad.empty()) {
    std::fprintf(stderr, "relray: error: %s (see relray --help)\n", relray::util::message_line(bad).c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) { // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other relray error; --help explains the options.
    std::fprintf(stderr, "relray: error: %s (see relray --help)\n",
                 relray::util::message_line(e.what()).c_str());
    return 2;
  }
  try {
    if (render->parsed()) return relray::cli::run_render(render_args);
    if (info->parsed()) return relray::cli::run_info(info_args);
    if (display->parsed()) return relray::cli::run_display(display_args);
    if (diff->parsed()) return relray::cli::run_diff(diff_args);
    if (trace->parsed()) return relray::cli::run_trace(trace_args);
    if (worldline->parsed()) return relray::cli::run_worldline(worldline_args);
    if (spectrum->parsed()) return relray::cli::run_spectrum(spectrum_args);
    if (export_cmd->parsed()) return relray::cli::run_export(export_args);
    return 2; // require_subcommand(1): not reached
  } catch (const relray::cli::UsageError& e) {
    std::fprintf(stderr, "relray: error: %s (see relray --help)\n",
                 relray::util::message_line(e.what()).c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "relray: error: out of memory: the scene needs more memory than this process could get "
                 "(lower camera.resolution, the AOVs or the mesh sizes)\n");
    return 1;
  } catch (const std::exception& e) {
    // One printable line, whatever the message quotes from the input (message_line).
    std::fprintf(stderr, "relray: error: %s\n", relray::util::message_line(e.what()).c_str());
    return 1;
  }
}
