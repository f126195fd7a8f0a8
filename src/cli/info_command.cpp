#include "info_command.h"

#include "relray/camera/observer.h"
#include "relray/render/prepared_scene.h"
#include "relray/render/render_plan.h"
#include "relray/scene/scene_loader.h"

#include <iostream>

namespace relray::cli {

CLI::App* add_info_subcommand(CLI::App& app, InfoArgs& a) {
  CLI::App* cmd = app.add_subcommand("info", "Print the parsed scene and the render plan");
  add_scene_options(cmd, a.scene);
  return cmd;
}

int run_info(const InfoArgs& a) {
  const scene::Scene sc = load_scene(a.scene);
  // The plan is read from what is built for the render (the BVH and shading included).
  // Prepared before anything is printed, so that a scene the render would refuse (a light
  // without visible power) is one error line here too.
  const render::PreparedScene prepared(sc);
  std::cout << scene::describe_scene(sc);
  const camera::Observer observer = camera::Observer::from_camera(sc.camera);
  std::cout << "\nrender plan (what will be computed):\n"
            << render::make_plan(prepared, observer, sc.output.aovs).describe();
  return 0;
}

} // namespace relray::cli
