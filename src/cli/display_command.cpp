#include "display_command.h"

#include "arguments.h"

#include "relray/util/message_text.h"

#include "relray/io/exr.h"
#include "relray/spectral/colour.h"

#include <glm/matrix.hpp>

#include <cstdio>

namespace relray::cli {

namespace {

void add_view_options(CLI::App* cmd, DisplayArgs& a, CLI::Option* needs) {
  a.exposure_opt = cmd->add_option("--exposure", a.exposure,
                                   "Display exposure in stops: pixels are multiplied by 2^EV before the view "
                                   "(default: automatic, see --auto-percentile)")
                       ->check(number_in(-1000.0, 1000.0));
  CLI::Option* view =
      cmd->add_option("--view", a.view, "Display view: standard, filmic or raw (default standard)");
  CLI::Option* pct =
      cmd->add_option("--auto-percentile", a.percentile,
                      "Automatic exposure: the EV that takes this percentile of luminance to scene-linear 1, "
                      "display white in the standard view (default 99)")
          ->check(number_in(1e-9, 100.0));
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

// The display path works in scene-linear Rec.709 (data/config.ocio's reference space). An
// ACEScg EXR (output.colorspace, recognised by its relray:colorspace text) is converted
// back with the inverse of the film's own matrix, so its display image equals that of the
// Rec.709 render of the same scene to float rounding.
render::Image as_rec709(const render::Image& image) {
  bool aces = false;
  for (const render::Attribute& a : image.attributes)
    if (a.name == "relray:colorspace" && a.s.find("ACEScg") != std::string::npos) aces = true;
  render::Image out = image;
  if (!aces) return out;
  const glm::dmat3 m = spectral::xyz_to_rec709_matrix() * glm::inverse(spectral::xyz_to_acescg_matrix());
  render::Channel* c[3] = {nullptr, nullptr, nullptr};
  for (render::Channel& ch : out.channels)
    for (int k = 0; k < 3; ++k)
      if (ch.name == std::string(1, "RGB"[k])) c[k] = &ch;
  if (!c[0] || !c[1] || !c[2]) return out;
  for (std::size_t i = 0; i < c[0]->data.size(); ++i) {
    const glm::dvec3 v = m * glm::dvec3(c[0]->data[i], c[1]->data[i], c[2]->data[i]);
    for (int k = 0; k < 3; ++k)
      c[k]->data[i] = float(v[k]);
  }
  return out;
}

void add_display_options(CLI::App* render, DisplayArgs& a) {
  CLI::Option* d = render->add_option(
      "--display", a.output,
      "Also write an 8-bit sRGB display image (.png, .jpg, .jpeg, .tif, .tiff); with --worldline a name with "
      "%04d: one per frame, all at one exposure");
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

void finish_display(const DisplayJob& job, const render::Image& rendered) {
  const render::Image image = as_rec709(rendered);
  const io::DisplayImage d = io::make_display(image, job.transform, job.settings);
  io::write_display(d, job.output, &image);
  std::printf("%s\n", d.stats.summary(util::printable(job.output)).c_str());
}

int run_display(const DisplayArgs& a) {
  std::optional<DisplayJob> job = prepare_display(a);
  const render::Image image = as_rec709(io::read_exr(a.input));
  const io::DisplayImage d = io::make_display(image, job->transform, job->settings, a.input);
  io::write_display(d, job->output, &image);
  std::printf("%s\n", d.stats.summary(util::printable(job->output)).c_str());
  return 0;
}

} // namespace relray::cli
