#include "export_command.h"

#include "arguments.h"
#include "duration_text.h"
#include "relray/scene/scene_loader.h"
#include "relray/util/message_text.h"

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>

namespace relray::cli {

CLI::App* add_export_subcommand(CLI::App& app, ExportArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "export", "Write the scene as a glTF 2.0 file (.glb or .gltf), with what glTF cannot hold in "
                "extras.relray (docs/export.md)");
  cmd->add_option("scene", a.scene, "Scene file (relray-scene/1 JSON)")
      ->required()
      ->check(non_empty("a scene file name"));
  cmd->add_option("-o,--output", a.output, "Output file: .glb (binary) or .gltf (JSON, embedded buffer)")
      ->required()
      ->check(non_empty("an output file name"))
      ->check(
          [](const std::string& v) {
            std::string ext = std::filesystem::path(v).extension().string();
            for (char& c : ext)
              c = char(std::tolower(static_cast<unsigned char>(c)));
            return ext == ".glb" || ext == ".gltf"
                       ? std::string()
                       : "expected a file name ending in .glb or .gltf, got " + util::message_line(v);
          },
          "a .glb or .gltf file name");
  cmd->add_option("--set", a.sets, "Override a scene key: path=value; repeatable")->take_all();
  cmd->add_option("--sphere-tolerance", a.options.sphere_tolerance,
                  "Largest distance of a sphere's triangles from the sphere, in radii (default 5e-4)")
      ->check(number_in(1e-7, 0.1));
  cmd->add_option("--plane-extent", a.options.plane_extent,
                  "Half-size of a plane's square in units of the scene's size (default 1000)")
      ->check(number_in(1.0, 1e6));
  cmd->add_option("--checker-cells", a.options.checker_cells,
                  "Checker squares kept exact each way from the camera's foot point (default 64)")
      ->check(whole_number_in(2, 1024));
  return cmd;
}

int run_export(const ExportArgs& a) {
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const scene::Scene sc = scene::load_scene_file(a.scene, a.sets);
    for (const std::string& w : sc.warnings)
      std::fprintf(stderr, "relray: warning: %s\n", util::message_line(w).c_str());
    const auto t1 = std::chrono::steady_clock::now();
    const io::GltfExportStats s = io::export_gltf(sc, a.output, a.options);
    const auto t2 = std::chrono::steady_clock::now();
    const auto secs = [](auto d) { return std::chrono::duration<double>(d).count(); };
    std::printf("exported %s -> %s: %zu nodes, %zu meshes, %zu primitives, %zu triangles, %zu vertices, "
                "%zu materials, %zu lights; %zu bytes (JSON %zu, binary %zu); load %s, export %s\n",
                util::printable(a.scene).c_str(), util::printable(a.output).c_str(), s.nodes, s.meshes,
                s.primitives, s.triangles, s.vertices, s.materials, s.lights, s.file_bytes, s.json_bytes,
                s.binary_bytes, duration_text(secs(t1 - t0)).c_str(), duration_text(secs(t2 - t1)).c_str());
    for (const std::string& n : s.notes)
      std::printf("note: %s\n", n.c_str());
    return 0;
  } catch (const std::exception& e) {
    // The scene, the file system: input and runtime errors (command-line errors are
    // CLI11's, exit 2, before this runs).
    std::fprintf(stderr, "relray: error: %s\n", util::message_line(e.what()).c_str());
    return 1;
  }
}

} // namespace relray::cli
