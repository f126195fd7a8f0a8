// Spectra as written in scene files: a grey number, {"planck": {...}},
// {"rayleigh_jeans": {...}} or {"lines_nm": [[nm, weight], ...]}. The forms that
// the design announces but the renderer cannot evaluate yet (rgb, table) are rejected
// with a message that says so, rather than as unknown keys.
#include "sections.h"

#include "relray/scene/limits.h"

namespace relray::scene::detail {

namespace {

// The forms a place accepts, for messages.
std::string forms(SpectrumUse use) {
  switch (use) {
  case SpectrumUse::Emission:
    return "a number >= 0, {\"planck\": {\"temperature_K\": T}}, {\"rayleigh_jeans\": {\"temperature_K\": "
           "T}} "
           "or {\"lines_nm\": [[nm, weight], ...]}";
  case SpectrumUse::Reflectance:
    return "a number in [0, 1] or {\"lines_nm\": [[nm, equivalent width in nm >= 0], ...]}";
  case SpectrumUse::Light:
    return "{\"planck\": {\"temperature_K\": T}} or {\"rayleigh_jeans\": {\"temperature_K\": T}}";
  }
  return "";
}

double parse_temperature(const Context& ctx, const Json& v, const std::string& path) {
  const ObjectReader r(ctx, v, path, {"temperature_K"});
  const double t = r.number("temperature_K", Range::greater(0));
  if (t > kMaxTemperature)
    r.ctx().fail(r.path_of("temperature_K"), "expected a temperature <= " + format_double(kMaxTemperature) +
                                                 " K (a sanity bound), got " + format_double(t));
  return t;
}

spectral::LineSpectrum parse_lines(const Context& ctx, const Json& v, const std::string& path,
                                   const Range& weight_range) {
  const std::string of = "[wavelength_nm, weight] pairs";
  read_array(ctx, v, path, of);
  if (v.empty()) ctx.fail(path, "expected a non-empty array of " + of + ", got an empty array");
  spectral::LineSpectrum out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string p = index_path(path, i);
    const Json& line = v[i];
    if (!line.is_array() || line.size() != 2)
      ctx.fail(p, "expected a pair [wavelength_nm, weight], got " + describe_value(line));
    const double nm = read_number(ctx, line[0], index_path(p, 0), Range::greater(0));
    const double weight = read_number(ctx, line[1], index_path(p, 1), weight_range);
    out.lines.push_back({nm * 1e-9, weight}); // stored in metres, like every wavelength in code
  }
  return out;
}

} // namespace

SpectrumDesc parse_spectrum(const Context& ctx, const Json& v, const std::string& path, SpectrumUse use) {
  SpectrumDesc out;
  if (v.is_number() && use != SpectrumUse::Light) {
    out.kind = SpectrumDesc::Kind::Constant;
    out.value = read_number(
        ctx, v, path, use == SpectrumUse::Reflectance ? Range::closed(0, 1) : Range::closed(0, kMaxScale));
    return out;
  }
  if (!v.is_object() || v.size() != 1) {
    std::string found = describe_value(v);
    if (v.is_object() && !v.empty()) {
      found = "an object with keys";
      for (const auto& [key, member] : v.items())
        found += " " + key;
    }
    ctx.fail(path, "expected " + forms(use) + ", got " + found);
  }

  const std::string key = v.begin().key();
  const Json& body = v.begin().value();
  const std::string body_path = key_path(path, key);
  if (key == "rgb" || key == "table") {
    ctx.fail(body_path, "\"" + key + "\" spectra are not supported yet; use " + forms(use));
  }
  if (use == SpectrumUse::Light && key == "lines_nm")
    ctx.fail(body_path, "lights need a smooth spectrum shape; use " + forms(use));
  if (use == SpectrumUse::Reflectance && (key == "planck" || key == "rayleigh_jeans"))
    ctx.fail(body_path, "a reflectance cannot be a \"" + key + "\" spectrum; use " + forms(use));

  if (key == "planck" || key == "rayleigh_jeans") {
    out.kind = key == "planck" ? SpectrumDesc::Kind::Planck : SpectrumDesc::Kind::RayleighJeans;
    out.temperature_K = parse_temperature(ctx, body, body_path);
  } else if (key == "lines_nm") {
    out.kind = SpectrumDesc::Kind::Lines;
    // Reflectance line weights are equivalent widths in nm (integral of the reflectance
    // over wavelength), so they are not bounded by 1; see docs/scene-format.md.
    out.lines = parse_lines(ctx, body, body_path, Range::closed(0, kMaxScale));
  } else {
    ctx.fail(body_path, "unknown spectrum type; expected " + forms(use));
  }
  return out;
}

} // namespace relray::scene::detail
