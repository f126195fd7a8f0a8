// The relray command line: `relray render SCENE`, `relray info SCENE`, `relray display`,
// `relray diff`, `relray trace`, `relray worldline`, `relray spectrum` and `relray export`.
#include "arguments.h"
#include "diff_command.h"
#include "display_command.h"
#include "export_command.h"
#include "interrupt.h"
#include "progress.h"
#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/io/exr.h"
#include "relray/render/prepared_scene.h"
#include "relray/render/render_plan.h"
#include "relray/render/render_target.h"
#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"
#include "relray/util/message_text.h"
#include "sequence.h"
#include "spectrum_command.h"
#include "trace_command.h"
#include "work_bounds.h"
#include "worldline_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>
#include <vector>

namespace {

struct CommonOptions {
  std::string scene;
  std::vector<std::string> sets;
  int spp = 0;
  std::string seed; // passed to the loader as text, which checks the full uint64 range
};

void add_common(CLI::App* cmd, CommonOptions& o) {
  cmd->add_option("scene", o.scene, "Scene file (relray-scene/1 JSON)")
      ->required()
      ->check(relray::cli::non_empty("a scene file name"));
  cmd->add_option("--set", o.sets,
                  "Override a scene key: path=value (e.g. camera.velocity.beta=0.9); repeatable")
      ->take_all();
  cmd->add_option("--spp", o.spp, "Samples per pixel (overrides render.spp)")
      ->check(relray::cli::whole_number_in(1, 1 << 24));
  cmd->add_option("--seed", o.seed, "Sampler seed, 0 to 2^64-1 (overrides render.seed)")
      ->check(relray::cli::seed_value());
}

relray::scene::Scene load(const CommonOptions& o) {
  std::vector<std::string> overrides = o.sets;
  if (o.spp > 0) overrides.push_back("render.spp=" + std::to_string(o.spp));
  if (!o.seed.empty()) overrides.push_back("render.seed=" + o.seed);
  relray::scene::Scene sc = relray::scene::load_scene_file(o.scene, overrides);
  // What a glTF loader ignored (skins, unsupported material features): one line each.
  for (const std::string& w : sc.warnings)
    std::fprintf(stderr, "relray: warning: %s\n", relray::scene::message_line(w).c_str());
  return sc;
}

// What a render does when Ctrl-C or SIGTERM stops it, and whether it draws progress.
struct RunControl {
  bool quiet = false;
  std::string on_interrupt = "write"; // or "discard"
};

int run_render(const CommonOptions& o, const std::string& output, const std::string& spectral_output,
               int threads, bool reproducible, bool verbose, const relray::cli::DisplayArgs& display_args,
               const relray::render::TargetOptions& target, const RunControl& run) {
  relray::render::FrameControl control;
  relray::cli::watch_interrupts(&control);
  relray::scene::Scene sc = load(o);
  if (!output.empty()) {
    // Not recorded in the metadata: where a file goes does not change what is in it, and
    // recording it would make otherwise identical renders differ in bytes.
    sc.output.exr = std::filesystem::absolute(output);
  }
  if (!spectral_output.empty()) sc.output.spectral_exr = std::filesystem::absolute(spectral_output);
  // The loader checked output.compression against the scene; --spectral-exr came after.
  if (const std::string why = relray::scene::lossy_refusal(sc.output); !why.empty())
    throw std::runtime_error("output.compression: " + why);
  relray::io::check_writable(sc.output.exr);
  if (!sc.output.spectral_exr.empty()) relray::io::check_writable(sc.output.spectral_exr);
  const std::optional<relray::cli::DisplayJob> display = relray::cli::prepare_display(display_args);
  // Two outputs under one name would leave one of them (and the success line would name
  // both): refused before anything is rendered. (A display image cannot clash: its name
  // must end in .png, .jpg or .tif, an EXR's in .exr.)
  const auto same_file = [](const std::filesystem::path& a, const std::filesystem::path& b) {
    return std::filesystem::weakly_canonical(a) == std::filesystem::weakly_canonical(b);
  };
  if (!sc.output.spectral_exr.empty() && same_file(sc.output.spectral_exr, sc.output.exr))
    throw relray::cli::UsageError(
        "the spectral EXR " + relray::scene::message_line(sc.output.spectral_exr.string()) +
        " is the RGB EXR's name too: give --spectral-exr (output.spectral_exr) another name");
  relray::cli::check_memory(sc, display.has_value()); // before anything large is allocated
  // Prepared once; each frame is one render_observer call on it (one frame today).
  const relray::render::PreparedScene prepared(sc);
  const relray::camera::Observer observer = relray::camera::Observer::from_camera(sc.camera);
  const std::unique_ptr<const relray::camera::Projection> projection =
      relray::camera::make_projection(sc.camera);
  relray::render::FrameOptions options{std::uint32_t(sc.render.spp), sc.render.seed, threads, &control};
  options.replicas = std::uint32_t(sc.render.replicas);
  if (!sc.output.spectral_exr.empty()) options.spectral_nm = sc.output.spectral_wavelengths_nm;
  if (verbose) {
    std::cout << relray::render::make_plan(prepared, observer, sc.output.aovs).describe() << std::flush;
  }
  relray::render::RenderResult r;
  {
    const relray::cli::ProgressBar bar(
        control, std::uint64_t(projection->width()) * std::uint64_t(projection->height()),
        relray::cli::progress_wanted(run.quiet));
    if (target.target_noise > 0.0 || target.time_limit_s > 0.0) {
      // Passes of doubling spp (docs/outputs.md, "Rendering to a target").
      relray::render::TargetResult t = relray::render::render_to_target(
          prepared, observer, *projection, sc.output.aovs, options, reproducible, target);
      for (const relray::render::PassReport& p : t.passes)
        std::printf("pass: %u spp, noise %.3g %%, %.3f s\n", p.spp, 100.0 * p.relative_noise, p.seconds);
      std::printf("target: %s after %zu passes, %u spp\n", t.stop_reason.c_str(), t.passes.size(),
                  t.passes.back().spp);
      r = std::move(t.result);
      sc.render.spp = int(t.passes.back().spp);
      std::string passes;
      for (const relray::render::PassReport& p : t.passes)
        passes += (passes.empty() ? "" : ", ") + std::to_string(p.spp) +
                  " spp: " + std::to_string(p.relative_noise);
      // An option not given is said so: 0 is no noise target (nor a time limit) of 0.
      const auto g = [](double v) {
        char b[32];
        std::snprintf(b, sizeof b, "%.9g", v);
        return std::string(b);
      };
      const std::string asked =
          (target.target_noise > 0.0 ? "target noise " + g(target.target_noise) : "no target noise") + ", " +
          (target.time_limit_s > 0.0 ? "time limit " + g(target.time_limit_s) + " s" : "no time limit");
      r.image.attributes.push_back(relray::render::Attribute::str(
          "relray:target", asked + ": " + t.stop_reason + "; passes " + passes));
    } else {
      r = relray::render::render_observer(prepared, observer, *projection, sc.output.aovs, options,
                                          reproducible);
    }
  }
  if (relray::cli::interrupt_signal() != 0)
    return relray::cli::finish_interrupted(r, sc.output.exr, run.on_interrupt == "discard",
                                           relray::io::write_options(sc.output, r.stats.threads),
                                           sc.output.spectral_exr);
  relray::cli::write_render(r, sc.output.exr, relray::io::write_options(sc.output, r.stats.threads),
                            sc.output.spectral_exr);
  const auto& st = r.stats;
  const double mrays = st.seconds > 0.0 ? double(st.rays()) / st.seconds * 1e-6 : 0.0;
  char noise[64] = "noise n/a (needs spp >= 2 and a non-black image)";
  if (st.relative_noise >= 0.0)
    std::snprintf(noise, sizeof noise, "noise %.3g %%", 100.0 * st.relative_noise);
  std::printf(
      "rendered %dx%d, %d spp, %.3f s, %.2f Mrays/s (%llu primary, %llu shadow), %d threads, %s -> %s\n",
      r.image.width, r.image.height, sc.render.spp, st.seconds, mrays, (unsigned long long)st.primary_rays,
      (unsigned long long)st.shadow_rays, st.threads, noise,
      relray::scene::printable(sc.output.exr.string()).c_str());
  if (r.spectral)
    std::printf("spectral image: %zu wavelengths, %g to %g nm -> %s\n",
                sc.output.spectral_wavelengths_nm.size(), sc.output.spectral_wavelengths_nm.front(),
                sc.output.spectral_wavelengths_nm.back(),
                relray::scene::printable(sc.output.spectral_exr.string()).c_str());
  if (st.nonfinite_samples > 0)
    std::fprintf(stderr,
                 "relray: warning: %llu samples were NaN and were left out of their pixels; see "
                 "relray:nonfinite_samples in the metadata\n",
                 (unsigned long long)st.nonfinite_samples);
  if (st.clamped_samples > 0)
    std::fprintf(
        stderr,
        "relray: warning: %llu samples overflowed double (beyond ~1.8e308, e.g. T/D at eta ~ 700) "
        "and were clamped to the float maximum 3.4e38 keeping their colour; see relray:clamped_samples "
        "in the metadata\n",
        (unsigned long long)st.clamped_samples);
  if (st.clamped_values > 0)
    std::fprintf(
        stderr,
        "relray: warning: %llu pixel values exceeded the float32 range and were scaled or clamped to "
        "+-3.4e38 (a colour as a whole, keeping its chromaticity); see relray:clamped_values in the "
        "metadata\n",
        (unsigned long long)st.clamped_values);
  if (display) relray::cli::finish_display(*display, r.image);
  // A signal that came while the files were being written: they were finished (a write
  // is never cut short by the first signal), and the exit code still says that the
  // process was asked to stop, as schedulers expect.
  if (const int sig = relray::cli::interrupt_signal(); sig != 0) {
    std::fprintf(stderr, "relray: %s arrived while the outputs were being written: they are complete\n",
                 relray::cli::signal_name(sig).c_str());
    return 128 + sig;
  }
  return 0;
}

int run_info(const CommonOptions& o) {
  const relray::scene::Scene sc = load(o);
  // The plan is read from what is built for the render (the BVH and shading included).
  // Prepared before anything is printed, so that a scene the render would refuse (a light
  // without visible power) is one error line here too.
  const relray::render::PreparedScene prepared(sc);
  std::cout << relray::scene::describe_scene(sc);
  const relray::camera::Observer observer = relray::camera::Observer::from_camera(sc.camera);
  std::cout << "\nrender plan (what will be computed):\n"
            << relray::render::make_plan(prepared, observer, sc.output.aovs).describe();
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"relray " RELRAY_VERSION ": a physically based special-relativistic ray tracer"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "relray " RELRAY_VERSION);

  CommonOptions render_opts, info_opts;
  std::string output, spectral_output;
  int threads = 0;
  bool reproducible = false, verbose = false;
  RunControl run;
  CLI::App* render = app.add_subcommand("render", "Render a scene to a scene-linear EXR");
  add_common(render, render_opts);
  render
      ->add_option("-o,--output", output, "Output EXR (overrides output.exr; relative to the current folder)")
      ->check(relray::cli::non_empty("an output file name"));
  render
      ->add_option("--spectral-exr", spectral_output,
                   "Also write the observed spectral radiance per pixel to this EXR (spectral layout of "
                   "Fichet et al. 2021; overrides output.spectral_exr)")
      ->check(relray::cli::non_empty("a spectral EXR file name"));
  std::string compression;
  render
      ->add_option("--compression", compression,
                   "EXR compression: none, rle, zips, zip (default), piz; dwaa or dwab (lossy) only with "
                   "--set output.lossy=true and no AOVs (overrides output.compression)")
      ->check(CLI::IsMember({"none", "rle", "zips", "zip", "piz", "dwaa", "dwab"}));
  render->add_flag("-q,--quiet", run.quiet, "No progress bar (it is drawn only when stderr is a terminal)");
  render
      ->add_option("--on-interrupt", run.on_interrupt,
                   "On Ctrl-C or SIGTERM: write the finished tiles as an EXR marked partial (write, the "
                   "default) or write nothing (discard)")
      ->check(CLI::IsMember({"write", "discard"}));
  render->add_option("--threads", threads, "Worker threads (default: all cores)")
      ->check(relray::cli::whole_number_in(1, 4096));
  render->add_flag("--reproducible", reproducible,
                   "Leave wall time and thread count out of the metadata (byte-identical files)");
  render->add_flag("-v,--verbose", verbose, "Print the render plan before rendering");
  relray::render::TargetOptions target;
  render
      ->add_option("--target-noise", target.target_noise,
                   "Render passes of doubling spp until the estimated relative noise is at most P")
      ->check(relray::cli::number_in(1e-9, 10.0));
  render
      ->add_option("--time-limit", target.time_limit_s,
                   "Render passes of doubling spp while the next one fits in S seconds")
      ->check(relray::cli::number_in(1e-6, 1e9));
  relray::cli::SequenceOptions seq;
  render->add_option("--worldline", seq.worldline,
                     "Render a frame sequence along this camera worldline CSV (docs/worldlines.md)");
  render->add_option("--frames", seq.frames, "With --worldline: frames A:B, inclusive (default: all)");
  render
      ->add_option("--fps", seq.fps,
                   "With --worldline: frames per unit of proper time (frame k at tau_0 + k/fps)")
      ->check(relray::cli::positive_number());
  render->add_flag("--per-row", seq.per_row, "With --worldline: one frame per worldline row");
  render->add_flag("--resume", seq.resume,
                   "With --worldline: keep frames whose file is complete and says it is this frame of this "
                   "job (scene, worldline, frame, tau, settings); render the others");
  CLI::Option* key_frame =
      render
          ->add_option("--key-frame", seq.key_frame,
                       "With --worldline and --display: the frame whose automatic exposure every display "
                       "image takes (default: the worldline's middle frame)")
          ->check(relray::cli::whole_number_in(0, 999999999));
  relray::cli::DisplayArgs render_display, display_args;
  relray::cli::add_display_options(render, render_display);

  CLI::App* info = app.add_subcommand("info", "Print the parsed scene and the render plan");
  add_common(info, info_opts);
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
    std::fprintf(stderr, "relray: error: %s (see relray --help)\n", relray::scene::message_line(bad).c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) { // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other relray error; --help explains the options.
    std::fprintf(stderr, "relray: error: %s (see relray --help)\n",
                 relray::scene::message_line(e.what()).c_str());
    return 2;
  }
  // Through the loader, which checks it with the rest of the output section.
  if (!compression.empty()) render_opts.sets.push_back("output.compression=" + compression);
  try {
    if (render->parsed() && !seq.worldline.empty()) {
      if (target.target_noise > 0.0 || target.time_limit_s > 0.0)
        throw relray::cli::UsageError(
            "--target-noise and --time-limit render one image, not a --worldline sequence");
      const relray::scene::Scene sc = load(render_opts);
      if (!spectral_output.empty() || !sc.output.spectral_exr.empty())
        throw relray::cli::UsageError(
            "--spectral-exr and output.spectral_exr make one image, not a --worldline sequence");
      seq.output = output;
      seq.display = render_display;
      if (key_frame->count() > 0 &&
          (render_display.output.empty() || render_display.exposure_opt->count() > 0))
        throw relray::cli::UsageError("--key-frame chooses the automatic exposure of --display: it needs "
                                      "--display and no --exposure");
      seq.threads = threads;
      seq.reproducible = reproducible;
      seq.quiet = run.quiet;
      return relray::cli::run_sequence(sc, seq);
    }
    if (render->parsed()) {
      if (!seq.frames.empty() || seq.fps != 0.0 || seq.per_row || seq.resume || key_frame->count() > 0)
        throw relray::cli::UsageError(
            "--frames, --fps, --per-row, --resume and --key-frame go with --worldline");
      return run_render(render_opts, output, spectral_output, threads, reproducible, verbose, render_display,
                        target, run);
    }
    if (display->parsed()) return relray::cli::run_display(display_args);
    if (diff->parsed()) return relray::cli::run_diff(diff_args);
    if (trace->parsed()) return relray::cli::run_trace(trace_args);
    if (worldline->parsed()) return relray::cli::run_worldline(worldline_args);
    if (spectrum->parsed()) return relray::cli::run_spectrum(spectrum_args);
    if (export_cmd->parsed()) return relray::cli::run_export(export_args);
    return run_info(info_opts);
  } catch (const relray::cli::UsageError& e) {
    std::fprintf(stderr, "relray: error: %s (see relray --help)\n",
                 relray::scene::message_line(e.what()).c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "relray: error: out of memory: the scene needs more memory than this process could get "
                 "(lower camera.resolution, the AOVs or the mesh sizes)\n");
    return 1;
  } catch (const std::exception& e) {
    // One printable line, whatever the message quotes from the input (message_line).
    std::fprintf(stderr, "relray: error: %s\n", relray::scene::message_line(e.what()).c_str());
    return 1;
  }
}
