#include "trace_command.h"

#include "relray/render/prepared_scene.h"
#include "relray/render/ray_query.h"
#include "relray/scene/atomic_file.h"
#include "relray/scene/limits.h"
#include "relray/scene/message_text.h"
#include "relray/scene/ray_list_file.h"
#include "relray/scene/scene_loader.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace relray::cli {

namespace {

std::vector<double> parse_wavelengths(const std::string& s) {
  std::vector<double> out;
  std::stringstream list(s);
  for (std::string w; std::getline(list, w, ',');) {
    double v = 0.0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (w.empty() || r.ec != std::errc() || r.ptr != w.data() + w.size() || !(v > 0.0) || !std::isfinite(v) ||
        v > 1e9)
      throw std::runtime_error(
          "--wavelengths: expected observer wavelengths in nm, > 0, comma-separated (such as "
          "450,550,650), got '" +
          w + "'");
    out.push_back(v);
  }
  return out;
}

std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// CSV field: quoted, with quotes doubled (names are the scene's own strings).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

} // namespace

CLI::App* add_trace_subcommand(CLI::App& app, TraceArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "trace",
      "Answer a list of observer-frame rays exactly: world direction, D, hit, observed XYZ and spectra");
  cmd->add_option("scene", a.scene, "Scene file (relray-scene/1 JSON)")->required();
  cmd->add_option("--rays", a.rays, "Ray list CSV (relray-rays/1, docs/trace.md)")->required();
  cmd->add_option("-o,--output", a.output, "Output CSV")->required();
  cmd->add_option("--wavelengths", a.wavelengths,
                  "Observer wavelengths in nm for spectral radiance columns, comma-separated");
  cmd->add_option("--set", a.sets, "Override a scene key: path=value; repeatable")->take_all();
  return cmd;
}

int run_trace(const TraceArgs& args) {
  if (args.output.empty()) throw std::runtime_error("-o: expected an output file name, got an empty one");
  const std::vector<double> wavelengths = parse_wavelengths(args.wavelengths);
  // Exact answers: direct quadrature of every smooth term on the finest node grid the
  // loader accepts (docs/trace.md states the resulting error).
  std::vector<std::string> sets = args.sets;
  sets.push_back("render.spectral.method=\"exact\"");
  sets.push_back("render.spectral.samples=" + std::to_string(scene::kMaxSpectralSamples));
  const scene::Scene sc = scene::load_scene_file(args.scene, sets);
  const std::vector<scene::ObserverRay> rays = scene::load_ray_list_file(args.rays);
  const std::filesystem::path out = std::filesystem::absolute(args.output);
  const render::PreparedScene prepared(sc);
  {
    std::ostringstream f;
    f << "# relray-trace/1 scene " << args.scene << "; observer velocity: rapidity "
      << g17(sc.camera.velocity.rapidity()) << " along [" << g17(sc.camera.velocity.direction().x) << ", "
      << g17(sc.camera.velocity.direction().y) << ", " << g17(sc.camera.velocity.direction().z)
      << "]; spectral: exact, " << scene::kMaxSpectralSamples << " nodes; effects "
      << sc.render.effects.to_string() << "\n";
    f << "line,t,x,y,z,dx,dy,dz,world_dx,world_dy,world_dz,D,hit,distance,object,object_name,material,"
         "material_"
         "name,X,Y,Z";
    for (double w : wavelengths)
      f << ",L_" << g17(w) << "nm";
    f << "\n";
    for (const scene::ObserverRay& r : rays) {
      const render::RayAnswer a =
          render::query_ray(prepared, sc.camera.velocity, r.t, r.position, r.direction, wavelengths);
      f << r.line << "," << g17(r.t) << "," << g17(r.position.x) << "," << g17(r.position.y) << ","
        << g17(r.position.z) << "," << g17(r.direction.x) << "," << g17(r.direction.y) << ","
        << g17(r.direction.z) << "," << g17(a.world.direction.x) << "," << g17(a.world.direction.y) << ","
        << g17(a.world.direction.z) << "," << g17(a.world.doppler) << "," << (a.hit ? 1 : 0) << ","
        << g17(a.distance) << "," << a.object << ","
        << quoted(a.object >= 0 ? sc.objects[size_t(a.object)].name : "") << "," << a.material << ","
        << quoted(a.material >= 0 ? sc.materials[size_t(a.material)].name : "") << "," << g17(a.xyz.x) << ","
        << g17(a.xyz.y) << "," << g17(a.xyz.z);
      for (double v : a.spectral_radiance)
        f << "," << g17(v);
      f << "\n";
    }
    try {
      scene::write_text_file(out, f.str());
    } catch (const scene::FileError& e) {
      throw std::runtime_error(e.what());
    }
  }
  std::printf("traced %zu rays (exact, %lld spectral nodes%s) -> %s\n", rays.size(),
              (long long)scene::kMaxSpectralSamples, wavelengths.empty() ? "" : ", with spectral radiance",
              scene::printable(args.output).c_str());
  return 0;
}

} // namespace relray::cli
