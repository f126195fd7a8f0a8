#include "scene_options.h"

#include "arguments.h"

#include "relray/scene/scene_loader.h"
#include "relray/util/message_text.h"

#include <cstdio>

namespace relray::cli {

void add_scene_options(CLI::App* cmd, SceneOptions& o) {
  cmd->add_option("scene", o.scene, "Scene file (relray-scene/1 JSON)")
      ->required()
      ->check(non_empty("a scene file name"));
  cmd->add_option("--set", o.sets,
                  "Override a scene key: path=value (e.g. camera.velocity.beta=0.9); repeatable")
      ->take_all();
  cmd->add_option("--spp", o.spp, "Samples per pixel (overrides render.spp)")
      ->check(whole_number_in(1, 1 << 24));
  cmd->add_option("--seed", o.seed, "Sampler seed, 0 to 2^64-1 (overrides render.seed)")->check(seed_value());
}

scene::Scene load_scene(const SceneOptions& o) {
  std::vector<std::string> overrides = o.sets;
  if (o.spp > 0) overrides.push_back("render.spp=" + std::to_string(o.spp));
  if (!o.seed.empty()) overrides.push_back("render.seed=" + o.seed);
  scene::Scene sc = scene::load_scene_file(o.scene, overrides);
  // What a glTF loader ignored (skins, unsupported material features): one line each.
  for (const std::string& w : sc.warnings)
    std::fprintf(stderr, "relray: warning: %s\n", util::message_line(w).c_str());
  return sc;
}

} // namespace relray::cli
