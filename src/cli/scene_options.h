// The options that `relray render` and `relray info` share: the scene file, --set, --spp
// and --seed, and loading the scene with them.
#pragma once

#include "relray/scene/scene.h"

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace relray::cli {

struct SceneOptions {
  std::string scene;
  std::vector<std::string> sets;
  int spp = 0;
  std::string seed; // passed to the loader as text, which checks the full uint64 range
};

// Adds the scene argument, --set, --spp and --seed to `cmd`.
void add_scene_options(CLI::App* cmd, SceneOptions& options);
// The scene with the overrides applied; what a glTF loader ignored is printed to stderr as
// one warning line each.
scene::Scene load_scene(const SceneOptions& options);

} // namespace relray::cli
