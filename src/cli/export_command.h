// `relray export SCENE -o scene.glb` (or .gltf): the scene as a glTF 2.0 file
// (docs/export.md; io/gltf_export.h). Exit status 0 written, 2 trouble (a scene that does
// not load, a bad output name, a file that cannot be written), with one error line.
#pragma once

#include "relray/io/gltf_export.h"

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace relray::cli {

struct ExportArgs {
  std::string scene;
  std::string output;
  std::vector<std::string> sets;
  io::GltfExportOptions options;
};

CLI::App* add_export_subcommand(CLI::App& app, ExportArgs& args);
// Prints what was written and the notes on what was approximated; returns the exit status.
int run_export(const ExportArgs& args);

} // namespace relray::cli
