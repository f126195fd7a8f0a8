// `relray info SCENE`: the parsed scene and the render plan, printed without rendering.
#pragma once

#include "scene_options.h"

#include <CLI/CLI.hpp>

namespace relray::cli {

struct InfoArgs {
  SceneOptions scene;
};

CLI::App* add_info_subcommand(CLI::App& app, InfoArgs& args);
// Throws std::runtime_error (one line) for a scene the render would refuse.
int run_info(const InfoArgs& args);

} // namespace relray::cli
