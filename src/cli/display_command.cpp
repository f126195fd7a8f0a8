#include "display_command.h"

#include "relray/io/exr.h"

#include <cstdio>

namespace relray::cli {

namespace {

void add_view_options(CLI::App* cmd, DisplayArgs& a, CLI::Option* needs) {
  a.exposure_opt = cmd->add_option("--exposure", a.exposure,
                                   "Display exposure in stops: pixels are multiplied by 2^EV before the view "
                                   "(default: automatic, see --auto-percentile)")
                       ->check(CLI::Range(-1000.0, 1000.0));
  CLI::Option* view =
      cmd->add_option("--view", a.view, "Display view: standard, filmic or raw (default standard)");
  CLI::Option* pct =
      cmd->add_option("--auto-percentile", a.percentile,
                      "Automatic exposure: the EV that takes this percentile of luminance to scene-linear 1, "
                      "display white in the standard view (default 99)")
          ->check(CLI::Range(1e-9, 100.0));
  a.exposure_opt->excludes(pct);
  if (needs) {
    a.exposure_opt->needs(needs);
    view->needs(needs);
    pct->needs(needs);
  }
}

io::DisplaySettings settings_of(const DisplayArgs& a) {
  io::DisplaySettings s;
  s.view = a.view;
  s.percentile = a.percentile;
  if (a.exposure_opt && a.exposure_opt->count() > 0) s.exposure_ev = a.exposure;
  return s;
}

} // namespace

void add_display_options(CLI::App* render, DisplayArgs& a) {
  CLI::Option* d = render->add_option(
      "--display", a.output, "Also write an 8-bit sRGB display image (.png, .jpg, .jpeg, .tif, .tiff)");
  add_view_options(render, a, d);
}

CLI::App* add_display_subcommand(CLI::App& app, DisplayArgs& a) {
  CLI::App* cmd = app.add_subcommand("display", "Make an 8-bit sRGB display image from a scene-linear EXR");
  cmd->add_option("input", a.input, "Scene-linear EXR (channels R, G, B)")->required();
  cmd->add_option("output", a.output, "Display image (.png, .jpg, .jpeg, .tif, .tiff)")->required();
  add_view_options(cmd, a, nullptr);
  return cmd;
}

std::optional<DisplayJob> prepare_display(const DisplayArgs& a) {
  if (a.output.empty()) return std::nullopt;
  io::check_display_name(a.output);
  return DisplayJob{a.output, io::DisplayTransform(a.view), settings_of(a)};
}

void finish_display(const DisplayJob& job, const render::Image& image) {
  const io::DisplayImage d = io::make_display(image, job.transform, job.settings);
  io::write_display(d, job.output, &image);
  std::printf("%s\n", d.stats.summary(job.output).c_str());
}

int run_display(const DisplayArgs& a) {
  std::optional<DisplayJob> job = prepare_display(a);
  const render::Image image = io::read_exr(a.input);
  const io::DisplayImage d = io::make_display(image, job->transform, job->settings, a.input);
  io::write_display(d, job->output, &image);
  std::printf("%s\n", d.stats.summary(job->output).c_str());
  return 0;
}

} // namespace relray::cli
