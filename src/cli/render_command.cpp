#include "render_command.h"

#include "arguments.h"
#include "duration_text.h"
#include "interrupt.h"
#include "progress.h"
#include "work_bounds.h"

#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/io/exr.h"
#include "relray/render/prepared_scene.h"
#include "relray/render/render_plan.h"
#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"
#include "relray/util/message_text.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

namespace relray::cli {

CLI::App* add_render_subcommand(CLI::App& app, RenderArgs& a) {
  CLI::App* render = app.add_subcommand("render", "Render a scene to a scene-linear EXR");
  add_scene_options(render, a.scene);
  render
      ->add_option("-o,--output", a.output,
                   "Output EXR (overrides output.exr; relative to the current folder)")
      ->check(non_empty("an output file name"));
  render
      ->add_option("--spectral-exr", a.spectral_output,
                   "Also write the observed spectral radiance per pixel to this EXR (spectral layout of "
                   "Fichet et al. 2021; overrides output.spectral_exr)")
      ->check(non_empty("a spectral EXR file name"));
  render
      ->add_option("--compression", a.compression,
                   "EXR compression: none, rle, zips, zip (default), piz; dwaa or dwab (lossy) only with "
                   "--set output.lossy=true and no AOVs (overrides output.compression)")
      ->check(CLI::IsMember({"none", "rle", "zips", "zip", "piz", "dwaa", "dwab"}));
  render->add_flag("-q,--quiet", a.run.quiet,
                   "No progress bar (drawn only when stderr is a terminal) and no per-frame or per-pass "
                   "lines: only the summary (docs/cli.md)");
  render
      ->add_option("--on-interrupt", a.run.on_interrupt,
                   "On Ctrl-C or SIGTERM: write the finished tiles as an EXR marked partial (write, the "
                   "default) or write nothing (discard)")
      ->check(CLI::IsMember({"write", "discard"}));
  render->add_option("--threads", a.threads, "Worker threads (default: all cores)")
      ->check(whole_number_in(1, 4096));
  render->add_flag("--reproducible", a.reproducible,
                   "Leave wall time and thread count out of the metadata (byte-identical files)");
  render->add_flag("-v,--verbose", a.verbose, "Print the render plan before rendering");
  render
      ->add_option("--target-noise", a.target.target_noise,
                   "Render passes of doubling spp until the estimated relative noise is at most P")
      ->check(number_in(1e-9, 10.0));
  render
      ->add_option("--time-limit", a.target.time_limit_s,
                   "Render passes of doubling spp while the next one fits in S seconds")
      ->check(number_in(1e-6, 1e9));
  SequenceOptions& seq = a.sequence;
  render->add_option("--worldline", seq.worldline,
                     "Render a frame sequence along this camera worldline CSV (docs/worldlines.md)");
  render->add_option("--frames", seq.frames, "With --worldline: frames A:B, inclusive (default: all)");
  render
      ->add_option("--fps", seq.fps,
                   "With --worldline: frames per unit of proper time (frame k at tau_0 + k/fps)")
      ->check(positive_number());
  render->add_flag("--per-row", seq.per_row, "With --worldline: one frame per worldline row");
  render->add_flag("--resume", seq.resume,
                   "With --worldline: keep frames whose file is complete and says it is this frame of this "
                   "job (scene, worldline, frame, tau, settings); render the others");
  a.key_frame_opt =
      render
          ->add_option("--key-frame", seq.key_frame,
                       "With --worldline and --display: the frame whose automatic exposure every display "
                       "image takes (default: the worldline's middle frame)")
          ->check(whole_number_in(0, 999999999));
  add_display_options(render, a.display);
  return render;
}

namespace {

// One image: the EXR (and the spectral EXR), the summary line, the display image.
int render_image(const RenderArgs& a, const SceneOptions& o) {
  const std::string& output = a.output;
  const std::string& spectral_output = a.spectral_output;
  const render::TargetOptions& target = a.target;
  render::FrameControl control;
  watch_interrupts(&control);
  scene::Scene sc = load_scene(o);
  if (!output.empty()) {
    // Not recorded in the metadata: where a file goes does not change what is in it, and
    // recording it would make otherwise identical renders differ in bytes.
    sc.output.exr = std::filesystem::absolute(output);
  }
  if (!spectral_output.empty()) sc.output.spectral_exr = std::filesystem::absolute(spectral_output);
  // The summary names the files as they were given (-o, --spectral-exr), or as the scene's
  // output section gives them relative to the scene file's folder: not made absolute.
  const std::string exr_shown = output.empty() ? sc.output.exr.string() : output;
  const std::string spectral_shown =
      spectral_output.empty() ? sc.output.spectral_exr.string() : spectral_output;
  // The loader checked output.compression against the scene; --spectral-exr came after.
  if (const std::string why = scene::lossy_refusal(sc.output); !why.empty())
    throw std::runtime_error("output.compression: " + why);
  io::check_writable(sc.output.exr);
  if (!sc.output.spectral_exr.empty()) io::check_writable(sc.output.spectral_exr);
  const std::optional<DisplayJob> display = prepare_display(a.display);
  // Two outputs under one name would leave one of them (and the success line would name
  // both): refused before anything is rendered. (A display image cannot clash: its name
  // must end in .png, .jpg or .tif, an EXR's in .exr.)
  const auto same_file = [](const std::filesystem::path& x, const std::filesystem::path& y) {
    return std::filesystem::weakly_canonical(x) == std::filesystem::weakly_canonical(y);
  };
  if (!sc.output.spectral_exr.empty() && same_file(sc.output.spectral_exr, sc.output.exr))
    throw UsageError("the spectral EXR " + util::message_line(sc.output.spectral_exr.string()) +
                     " is the RGB EXR's name too: give --spectral-exr (output.spectral_exr) another name");
  check_memory(sc, display.has_value()); // before anything large is allocated
  // Prepared once; each frame is one render_observer call on it (one frame today).
  const render::PreparedScene prepared(sc);
  const camera::Observer observer = camera::Observer::from_camera(sc.camera);
  const std::unique_ptr<const camera::Projection> projection = camera::make_projection(sc.camera);
  render::FrameOptions options{std::uint32_t(sc.render.spp), sc.render.seed, a.threads, &control};
  options.replicas = std::uint32_t(sc.render.replicas);
  if (!sc.output.spectral_exr.empty()) options.spectral_nm = sc.output.spectral_wavelengths_nm;
  if (a.verbose) {
    std::cout << render::make_plan(prepared, observer, sc.output.aovs).describe() << std::flush;
  }
  render::RenderResult r;
  {
    const ProgressBar bar(control, std::uint64_t(projection->width()) * std::uint64_t(projection->height()),
                          progress_wanted(a.run.quiet));
    if (target.target_noise > 0.0 || target.time_limit_s > 0.0) {
      // Passes of doubling spp (docs/outputs.md, "Rendering to a target").
      render::TargetResult t = render::render_to_target(prepared, observer, *projection, sc.output.aovs,
                                                        options, a.reproducible, target);
      if (!a.run.quiet) { // per-pass lines: the summary line says the spp and noise reached
        for (const render::PassReport& p : t.passes)
          std::printf("pass: %u spp, noise %.3g %%, %s\n", p.spp, 100.0 * p.relative_noise,
                      duration_text(p.seconds).c_str());
        std::printf("target: %s after %zu passes, %u spp\n", t.stop_reason.c_str(), t.passes.size(),
                    t.passes.back().spp);
      }
      r = std::move(t.result);
      sc.render.spp = int(t.passes.back().spp);
      std::string passes;
      for (const render::PassReport& p : t.passes)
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
      r.image.attributes.push_back(
          render::Attribute::str("relray:target", asked + ": " + t.stop_reason + "; passes " + passes));
    } else {
      r = render::render_observer(prepared, observer, *projection, sc.output.aovs, options, a.reproducible);
    }
  }
  if (interrupt_signal() != 0)
    return finish_interrupted(r, sc.output.exr, a.run.on_interrupt == "discard",
                              io::write_options(sc.output, r.stats.threads), sc.output.spectral_exr);
  write_render(r, sc.output.exr, io::write_options(sc.output, r.stats.threads), sc.output.spectral_exr);
  const auto& st = r.stats;
  const double mrays = st.seconds > 0.0 ? double(st.rays()) / st.seconds * 1e-6 : 0.0;
  char noise[64] = "noise n/a (needs spp >= 2 and a non-black image)";
  if (st.relative_noise >= 0.0)
    std::snprintf(noise, sizeof noise, "noise %.3g %%", 100.0 * st.relative_noise);
  std::printf("rendered %dx%d, %d spp, %s, %.2f Mrays/s (%llu primary, %llu shadow), %d threads, %s -> %s\n",
              r.image.width, r.image.height, sc.render.spp, duration_text(st.seconds).c_str(), mrays,
              (unsigned long long)st.primary_rays, (unsigned long long)st.shadow_rays, st.threads, noise,
              util::printable(exr_shown).c_str());
  if (r.spectral)
    std::printf("spectral image: %zu wavelengths, %g to %g nm -> %s\n",
                sc.output.spectral_wavelengths_nm.size(), sc.output.spectral_wavelengths_nm.front(),
                sc.output.spectral_wavelengths_nm.back(), util::printable(spectral_shown).c_str());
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
  if (display) finish_display(*display, r.image);
  // A signal that came while the files were being written: they were finished (a write
  // is never cut short by the first signal), and the exit code still says that the
  // process was asked to stop, as schedulers expect.
  if (const int sig = interrupt_signal(); sig != 0) {
    std::fprintf(stderr, "relray: %s arrived while the outputs were being written: they are complete\n",
                 signal_name(sig).c_str());
    return 128 + sig;
  }
  return 0;
}

} // namespace

int run_render(const RenderArgs& a) {
  // Through the loader, which checks it with the rest of the output section.
  SceneOptions o = a.scene;
  if (!a.compression.empty()) o.sets.push_back("output.compression=" + a.compression);
  const bool key_frame_given = a.key_frame_opt && a.key_frame_opt->count() > 0;
  if (!a.sequence.worldline.empty()) {
    if (a.target.target_noise > 0.0 || a.target.time_limit_s > 0.0)
      throw UsageError("--target-noise and --time-limit render one image, not a --worldline sequence");
    const scene::Scene sc = load_scene(o);
    if (!a.spectral_output.empty() || !sc.output.spectral_exr.empty())
      throw UsageError("--spectral-exr and output.spectral_exr make one image, not a --worldline sequence");
    SequenceOptions seq = a.sequence;
    seq.output = a.output;
    seq.display = a.display;
    if (key_frame_given && (a.display.output.empty() || a.display.exposure_opt->count() > 0))
      throw UsageError("--key-frame chooses the automatic exposure of --display: it needs "
                       "--display and no --exposure");
    seq.threads = a.threads;
    seq.reproducible = a.reproducible;
    seq.quiet = a.run.quiet;
    return run_sequence(sc, seq);
  }
  const SequenceOptions& seq = a.sequence;
  if (!seq.frames.empty() || seq.fps != 0.0 || seq.per_row || seq.resume || key_frame_given)
    throw UsageError("--frames, --fps, --per-row, --resume and --key-frame go with --worldline");
  return render_image(a, o);
}

} // namespace relray::cli
