#include "spectrum_command.h"

#include "relray/io/display.h"
#include "relray/render/shading.h"
#include "relray/scene/spectrum_json.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/colour.h"
#include "relray/util/atomic_file.h"
#include "relray/util/message_text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/common.hpp>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

namespace relray::cli {

namespace {

constexpr int kPlotWidth = 640, kPlotHeight = 360;
constexpr double kPlotLoNm = 300.0, kPlotHiNm = 900.0;

// JSON text starts like a JSON value; anything else is a file name.
bool looks_like_json(const std::string& s) {
  const std::size_t i = s.find_first_not_of(" \t\r\n");
  if (i == std::string::npos) return false;
  const char c = s[i];
  return c == '{' || c == '[' || c == '-' || (c >= '0' && c <= '9');
}

// relray caps rapidity at 700 (docs/physics.md section 1: cosh overflows double above
// ~710), and a Doppler factor is at most e^eta and at least e^-eta: a D outside
// [e^-700, e^700] (about 9.86e-305 to 1.01e304) belongs to no motion relray renders.
constexpr double kMaxLnDoppler = 700.0;

// The text as D, or nothing: the whole text one finite double (from_chars, which also
// reads subnormals such as 1e-308 instead of calling them out of range), in that range.
std::optional<double> doppler_of(const std::string& text) {
  double d = 0.0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), d);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(d) ||
      !(d > 0.0) || !(std::abs(std::log(d)) <= kMaxLnDoppler))
    return std::nullopt;
  return d;
}

CLI::Validator doppler_factor() {
  return CLI::Validator(
      [](std::string& s) {
        if (s.empty()) return std::string("expected a Doppler factor D, got an empty string");
        if (doppler_of(s)) return std::string();
        return "expected a Doppler factor D from e^-700 (9.86e-305) to e^700 (1.01e304) (|ln D| <= 700, "
               "relray's rapidity cap), got '" +
               util::clip_utf8(s, 40) + "'";
      },
      "D", "doppler");
}

// The IEC 61966-2-1 sRGB encoding of a linear component in [0, 1].
double srgb_encode(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }

// `log_xyz`: ln X, ln Y, ln Z, for XYZ beyond double's range (a cold Planck spectrum's
// e^-17000 at rest, or its blue shift's e^+17000 times a scale: docs/physics.md section 3).
void print_observation(const char* label, double D, const glm::dvec3& plain, const glm::dvec3& log_xyz) {
  const bool in_range = std::isfinite(plain.x + plain.y + plain.z) &&
                        std::max({plain.x, plain.y, plain.z}) >= std::numeric_limits<double>::min();
  const double ltop = std::max({log_xyz.x, log_xyz.y, log_xyz.z});
  // Beyond double's range the chromaticity comes from the logarithms: XYZ / e^top.
  const glm::dvec3 xyz =
      in_range || !std::isfinite(ltop)
          ? plain
          : glm::dvec3(std::exp(log_xyz.x - ltop), std::exp(log_xyz.y - ltop), std::exp(log_xyz.z - ltop));
  if (in_range || !std::isfinite(ltop)) {
    std::printf("%s (D = %.9g): XYZ %.9g %.9g %.9g\n", label, D, plain.x, plain.y, plain.z);
  } else {
    std::printf(
        "%s (D = %.9g): XYZ %s %s %s (beyond double's range: from ln X, ln Y, ln Z = %.9g %.9g %.9g)\n",
        label, D, spectral::exp_text(log_xyz.x).c_str(), spectral::exp_text(log_xyz.y).c_str(),
        spectral::exp_text(log_xyz.z).c_str(), log_xyz.x, log_xyz.y, log_xyz.z);
  }
  if (!(xyz.y > 0.0) || !std::isfinite(xyz.x + xyz.y + xyz.z)) {
    std::printf("  no luminance (Y = %.9g): no chromaticity or display colour\n", xyz.y);
    return;
  }
  const glm::dvec2 c = spectral::chromaticity(xyz);
  // The chromaticity at Y = 1: X = x / y, Z = (1 - x - y) / y.
  const glm::dvec3 unit(c.x / c.y, 1.0, (1.0 - c.x - c.y) / c.y);
  const glm::dvec3 rgb = spectral::xyz_to_rec709(unit);
  // The 8-bit colour: negative components (outside the Rec.709 gamut) clipped to 0, then,
  // where the brightest component passes 1 (a bright chromaticity at Y = 1, e.g. a warm
  // white), all three divided by it, so the hue survives instead of clipping to white.
  glm::dvec3 shown = glm::max(rgb, glm::dvec3(0.0));
  const bool clipped = rgb.x < -1e-3 || rgb.y < -1e-3 || rgb.z < -1e-3; // not rounding at white
  const double top = std::max({shown.x, shown.y, shown.z});
  const bool scaled = top > 1.0 + 1e-3;
  if (top > 1.0) shown /= top;
  int code[3];
  for (int k = 0; k < 3; ++k)
    code[k] = int(std::lround(255.0 * srgb_encode(std::clamp(shown[k], 0.0, 1.0))));
  std::printf("  chromaticity x %.6f y %.6f\n", c.x, c.y);
  std::printf("  display colour at Y = 1: linear Rec.709 %.6f %.6f %.6f, sRGB 8-bit %d %d %d%s%s\n", rgb.x,
              rgb.y, rgb.z, code[0], code[1], code[2],
              clipped ? " (negative component clipped to [0, 1]: outside the Rec.709 gamut)" : "",
              scaled ? " (scaled so that the brightest component is 1)" : "");
}

// A raster plot, white background: the world spectrum (blue) and the observed spectrum
// (red) over 300-900 nm, each normalised to its own maximum there; lines become spikes.
class Plot {
public:
  Plot() : rgb_(std::size_t(kPlotWidth) * kPlotHeight * 3, 255) {}

  void axes() {
    const std::uint8_t grid[3] = {215, 215, 215}, black[3] = {0, 0, 0};
    for (double nm = kPlotLoNm; nm <= kPlotHiNm + 1e-9; nm += 100.0)
      line(px(nm), py(0), px(nm), py(1), grid);
    for (double f = 0.25; f <= 1.0 + 1e-9; f += 0.25)
      line(px(kPlotLoNm), py(f), px(kPlotHiNm), py(f), grid);
    line(px(kPlotLoNm), py(0), px(kPlotHiNm), py(0), black);
    line(px(kPlotLoNm), py(0), px(kPlotLoNm), py(1), black);
    for (double nm = kPlotLoNm; nm <= kPlotHiNm + 1e-9; nm += 50.0) {
      const int len = std::fmod(nm, 100.0) == 0.0 ? 8 : 4;
      line(px(nm), py(0), px(nm), py(0) + len, black);
    }
    for (double f = 0.0; f <= 1.0 + 1e-9; f += 0.25)
      line(px(kPlotLoNm) - 6, py(f), px(kPlotLoNm), py(f), black);
  }

  // values[i] at nm[i], normalised to their maximum.
  void curve(const std::vector<double>& values, const std::uint8_t colour[3]) {
    double mx = 0.0;
    for (double v : values)
      if (std::isfinite(v)) mx = std::max(mx, v);
    if (!(mx > 0.0)) return;
    for (std::size_t i = 1; i < values.size(); ++i)
      line(px(nm_of(i - 1, values.size())), py(values[i - 1] / mx), px(nm_of(i, values.size())),
           py(values[i] / mx), colour);
  }

  void spikes(const std::vector<std::pair<double, double>>& nm_weight, const std::uint8_t colour[3]) {
    double mx = 0.0;
    for (const auto& [nm, w] : nm_weight)
      if (nm >= kPlotLoNm && nm <= kPlotHiNm) mx = std::max(mx, w);
    if (!(mx > 0.0)) return;
    for (const auto& [nm, w] : nm_weight)
      if (nm >= kPlotLoNm && nm <= kPlotHiNm) line(px(nm), py(0), px(nm), py(w / mx), colour);
  }

  static double nm_of(std::size_t i, std::size_t n) {
    return kPlotLoNm + (kPlotHiNm - kPlotLoNm) * double(i) / double(n - 1);
  }

  io::DisplayImage image() const {
    io::DisplayImage d;
    d.width = kPlotWidth;
    d.height = kPlotHeight;
    d.rgb = rgb_;
    d.stats.view = "plot";
    d.stats.pixels = std::size_t(kPlotWidth) * kPlotHeight;
    return d;
  }

private:
  static constexpr int kLeft = 40, kRight = 20, kTop = 20, kBottom = 30;
  static int px(double nm) {
    return kLeft +
           int(std::lround((nm - kPlotLoNm) / (kPlotHiNm - kPlotLoNm) * (kPlotWidth - kLeft - kRight)));
  }
  static int py(double f) {
    const double c = std::clamp(f, 0.0, 1.0);
    return kPlotHeight - kBottom - int(std::lround(c * (kPlotHeight - kTop - kBottom)));
  }
  void set(int x, int y, const std::uint8_t c[3]) {
    if (x < 0 || y < 0 || x >= kPlotWidth || y >= kPlotHeight) return;
    std::uint8_t* p = &rgb_[(std::size_t(y) * kPlotWidth + std::size_t(x)) * 3];
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
  // Bresenham.
  void line(int x0, int y0, int x1, int y1, const std::uint8_t c[3]) {
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    for (;;) {
      set(x0, y0, c);
      if (x0 == x1 && y0 == y1) break;
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        x0 += sx;
      }
      if (e2 <= dx) {
        err += dx;
        y0 += sy;
      }
    }
  }
  std::vector<std::uint8_t> rgb_;
};

// The curves of a plot: each normalised to its own maximum over 300-900 nm; a line
// spectrum as its lines (wavelength, weight).
struct PlotData {
  bool lines = false;
  std::vector<std::pair<double, double>> world_lines, observed_lines;
  std::vector<double> world, observed; // at Plot::nm_of(i, n)
};

PlotData plot_data(const scene::SpectrumDesc& desc, std::optional<double> D) {
  PlotData p;
  constexpr std::size_t n = 1201; // 0.5 nm steps
  if (desc.is_lines()) {
    p.lines = true;
    for (const spectral::SpectralLine& l : desc.lines.lines) {
      p.world_lines.emplace_back(l.lambda_m * 1e9, l.weight);
      // A line moves to D lambda_i (docs/physics.md section 3); its factor is common to all lines.
      if (D) p.observed_lines.emplace_back(*D * l.lambda_m * 1e9, l.weight);
    }
    return p;
  }
  p.world.resize(n);
  if (D) p.observed.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double lambda = Plot::nm_of(i, n) * 1e-9;
    // Logarithms first: each curve is normalised to its maximum, and a cold Planck
    // spectrum (e^-17000 at 1 K) has no values in double otherwise.
    p.world[i] = desc.smooth->log_value(lambda);
    // L'(lambda') = D^-5 L(lambda'/D) (docs/physics.md section 3); D^-5 is common to all
    // samples and drops out of the normalisation.
    if (D) p.observed[i] = desc.smooth->log_value(lambda / *D);
  }
  for (std::vector<double>* c : {&p.world, &p.observed}) {
    double top = -std::numeric_limits<double>::infinity();
    for (double v : *c)
      if (!std::isnan(v)) top = std::max(top, v);
    for (double& v : *c)
      v = std::isfinite(top) && !std::isnan(v) ? std::exp(v - top) : 0.0;
  }
  return p;
}

void write_plot(const PlotData& p, std::optional<double> D, const std::filesystem::path& out) {
  Plot plot;
  plot.axes();
  const std::uint8_t world_colour[3] = {0, 90, 200}, observed_colour[3] = {220, 40, 30};
  if (p.lines) {
    plot.spikes(p.world_lines, world_colour);
    if (D) plot.spikes(p.observed_lines, observed_colour);
  } else {
    plot.curve(p.world, world_colour);
    if (D) plot.curve(p.observed, observed_colour);
  }
  io::write_display(plot.image(), out);
}

// A wavelength in nm to 10 digits: a line at 450e-9 m is "450", not 450.00000000000006.
std::string nm_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// The shortest text that reads back to v.
std::string shortest(double v) {
  char b[32];
  *std::to_chars(b, b + sizeof b - 1, v).ptr = '\0';
  return b;
}

// The plot's data for tools/plot-spectrum.py: a comment line naming the spectrum, then
// wavelength_nm,world[,observed]. A line spectrum has a row per line, the other column
// empty where the line is not (the observed lines sit at D lambda).
void write_csv(const PlotData& p, const scene::SpectrumDesc& desc, std::optional<double> D, bool reflectance,
               const std::filesystem::path& out) {
  std::string t = "# relray spectrum: " + std::string(p.lines ? "lines" : "smooth") + "; " +
                  (reflectance ? "reflectance" : "radiance") + "; D " +
                  (D ? shortest(*D) : std::string("none")) + "; " + desc.describe() + "\n";
  t += D ? "wavelength_nm,world,observed\n" : "wavelength_nm,world\n";
  if (p.lines) {
    double top = 0.0;
    for (const auto& [nm, w] : p.world_lines)
      top = std::max(top, w);
    for (const auto& [nm, w] : p.world_lines)
      t += nm_text(nm) + "," + shortest(top > 0.0 ? w / top : 0.0) + (D ? ",\n" : "\n");
    for (const auto& [nm, w] : p.observed_lines)
      t += nm_text(nm) + ",," + shortest(top > 0.0 ? w / top : 0.0) + "\n";
  } else {
    for (std::size_t i = 0; i < p.world.size(); ++i)
      t += nm_text(Plot::nm_of(i, p.world.size())) + "," + shortest(p.world[i]) +
           (D ? "," + shortest(p.observed[i]) : std::string()) + "\n";
  }
  util::write_text_file(out, t);
}

bool is_csv(const std::string& name) {
  std::string ext = std::filesystem::path(name).extension().string();
  for (char& c : ext)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".csv";
}

} // namespace

CLI::App* add_spectrum_subcommand(CLI::App& app, SpectrumArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "spectrum", "Print a scene-format spectrum's XYZ, chromaticity and display colour at rest and at a "
                  "Doppler factor, and plot it (docs/spectrum.md)");
  cmd->add_option(
         "spec", a.spec,
         "The spectrum as a scene file writes one: JSON text (e.g. '{\"planck\": {\"temperature_K\": "
         "5800}}') or a .json file holding it")
      ->required();
  cmd->add_option("--doppler", a.doppler,
                  "Doppler factor D to observe at, besides rest: e^-700 <= D <= e^700 (docs/physics.md)")
      ->check(doppler_factor());
  cmd->add_flag(
      "--reflectance", a.reflectance,
      "Read SPEC as a Lambert reflectance (grey and rgb in [0, 1]) instead of an emitter's radiance; "
      "it is then observed as a radiance spectrum of the same shape");
  cmd->add_option("-o,--output", a.plot,
                  "NAME.csv: the plot's data for tools/plot-spectrum.py (axes, units, legend); NAME.png: a "
                  "640x360 plot without labels: world spectrum blue, observed spectrum red, 300-900 nm, each "
                  "normalised to its own maximum");
  return cmd;
}

int run_spectrum(const SpectrumArgs& a) {
  // Checked by doppler_factor() when given (an empty --doppler is refused there).
  const std::optional<double> D = a.doppler.empty() ? std::nullopt : doppler_of(a.doppler);
  if (!a.plot.empty() && !is_csv(a.plot)) io::check_display_name(a.plot);
  const scene::SpectrumRole role =
      a.reflectance ? scene::SpectrumRole::Reflectance : scene::SpectrumRole::Emission;
  const bool inline_json = looks_like_json(a.spec);
  const std::string source = inline_json ? "spec argument" : a.spec;
  const scene::SpectrumDesc desc = inline_json ? scene::parse_spectrum_json(a.spec, source, {}, role)
                                               : scene::load_spectrum_json_file(a.spec, role);
  if (desc.coverage) {
    // Observed 360-830 nm come from world wavelengths lambda'/D (docs/physics.md section 3):
    // a table with extrapolation "error" must cover them at rest and at D, as in a render.
    const double d = D.value_or(1.0);
    const double lo = std::min(360.0, 360.0 / d), hi = std::max(830.0, 830.0 / d);
    const scene::CoverageRequirement& c = *desc.coverage;
    if (c.lo_nm > lo || c.hi_nm < hi) {
      char msg[512];
      std::snprintf(
          msg, sizeof msg,
          "%s: %s: the table covers %.4g-%.4g nm with extrapolation \"error\", but observing it at "
          "D = %.9g needs world wavelengths %.4g-%.4g nm; extend the table or give \"extrapolation\": "
          "\"zero\" or \"clamp\"",
          source.c_str(), c.path.c_str(), c.lo_nm, c.hi_nm, d, lo, hi);
      throw std::runtime_error(msg);
    }
  }

  // The same sensor a render builds (render::SpectralSensor with the default
  // render.spectral settings, method "auto", all effects): its node count is chosen so the
  // quadrature bound over the Doppler range [1/D, D] is within its tolerance.
  const spectral::ColorMatchingFunctions cmf = spectral::ColorMatchingFunctions::load_cie1931();
  render::SpectralPolicy policy;
  policy.rapidity = D ? std::abs(std::log(*D)) : 0.0;
  const render::SpectralSensor sensor(cmf, policy, relativity::Effects{}, true);
  render::ShadingModel model;
  model.has_background = true;
  model.background.smooth = desc.smooth;
  model.background.lines = desc.lines;
  sensor.bind(model);
  const render::RadianceTerm& term = model.background;

  // Observed first: an error is then the only line printed. Beyond double's range (either
  // way) a value is printed from its logarithms; NaN, or inf without them, is an error.
  const double at[2] = {1.0, D.value_or(1.0)};
  glm::dvec3 plain[2], logs[2];
  for (int k = 0; k < (D ? 2 : 1); ++k) {
    plain[k] = sensor.observe(term, at[k]);
    logs[k] = sensor.observe_log(term, at[k]);
    const glm::dvec3 &v = plain[k], &l = logs[k];
    const bool ok = std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    if (!ok && !(std::isfinite(std::max({l.x, l.y, l.z})) && !std::isnan(l.x + l.y + l.z))) {
      if (k == 0)
        throw std::runtime_error(source + ": the spectrum's observed XYZ is not finite (" + desc.describe() +
                                 ")");
      throw std::runtime_error("--doppler: at D = '" + a.doppler + "' the observed XYZ of " +
                               desc.describe() +
                               " is not finite, even in logarithms (docs/physics.md section 3)");
    }
  }
  std::printf("spectrum: %s%s\n", desc.describe().c_str(),
              a.reflectance ? " (a reflectance, observed as a radiance spectrum of the same shape)" : "");
  if (term.is_lines())
    std::printf("observation: exact line sums\n");
  else
    std::printf("observation: %s, %d wavelength nodes\n", term.observation->method().c_str(), term.nodes);
  std::printf("XYZ: Y = K_m integral ybar L' d lambda with K_m = 683 lm/W (cd/m^2 for a radiance in W sr^-1 "
              "m^-3), as a render of this radiance gives it\n");
  for (int k = 0; k < (D ? 2 : 1); ++k)
    print_observation(k == 0 ? "rest" : "observed", at[k], plain[k], logs[k]);
  if (!a.plot.empty()) {
    const PlotData data = plot_data(desc, D);
    if (is_csv(a.plot)) {
      write_csv(data, desc, D, a.reflectance, a.plot);
      std::printf("plot data: %s (draw it with tools/plot-spectrum.py %s out.png)\n",
                  util::printable(a.plot).c_str(), util::printable(a.plot).c_str());
    } else {
      write_plot(data, D, a.plot);
      // The picture has no text: the CSV and the script give axes, units and a legend.
      std::printf("plot: %s (without labels; -o NAME.csv and tools/plot-spectrum.py draw a labelled "
                  "one)\n",
                  util::printable(a.plot).c_str());
    }
  }
  return 0;
}

} // namespace relray::cli
