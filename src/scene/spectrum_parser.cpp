// Spectra as written in scene files. Every form is one entry of kForms below: its key,
// the places that accept it, its text in messages and its parse function, which builds
// the spectrum object (spectral/spectrum.h) or the lines. A new kind of spectrum is one
// SmoothSpectrum class and one entry here. The forms the design announces but the
// renderer cannot evaluate yet would be entries without a parser, rejected with a message
// that says so rather than as unknown keys.
#include "sections.h"

#include "relray/scene/formats/spectrum_table.h"
#include "relray/scene/limits.h"
#include "relray/spectral/data_path.h"
#include "relray/spectral/rgb_upsampling.h"
#include "relray/spectral/spectrum.h"
#include "relray/spectral/tabulated.h"

#include <algorithm>
#include <filesystem>
#include <limits>

#include <memory>
#include <vector>

namespace relray::scene::detail {

namespace {

using Parse = SpectrumDesc (*)(const Context& ctx, const Json& body, const std::string& path,
                               SpectrumUse use);

// Bit flags of the SpectrumUse values that accept a form.
constexpr unsigned bit(SpectrumUse u) { return 1u << unsigned(u); }
constexpr unsigned kEmission = bit(SpectrumUse::Emission);
constexpr unsigned kReflectance = bit(SpectrumUse::Reflectance);
constexpr unsigned kLight = bit(SpectrumUse::Light);

struct SpectrumForm {
  const char* key;              // {"key": body}; nullptr for the bare number (a grey spectrum)
  unsigned uses;                // where it is accepted; 0: planned, not supported yet
  const char* text;             // the form in messages
  const char* reflectance_text; // the form in messages about reflectances, when it differs
  Parse parse;                  // nullptr for planned forms
};

double parse_temperature(const Context& ctx, const Json& v, const std::string& path) {
  ObjectReader r(ctx, v, path);
  const double t = r.number("temperature_K", Range::greater(0));
  r.finish();
  if (t > kMaxTemperature)
    ctx.fail(r.path_of("temperature_K"), "expected a temperature <= " + format_double(kMaxTemperature) +
                                             " K (a sanity bound), got " + format_double(t));
  return t;
}

SpectrumDesc smooth(spectral::SpectrumPtr s) {
  SpectrumDesc d;
  d.smooth = std::move(s);
  return d;
}

SpectrumDesc parse_grey(const Context& ctx, const Json& v, const std::string& path, SpectrumUse use) {
  const Range range = use == SpectrumUse::Reflectance ? Range::closed(0, 1) : Range::closed(0, kMaxScale);
  return smooth(std::make_shared<spectral::ConstantSpectrum>(read_number(ctx, v, path, range)));
}

SpectrumDesc parse_planck(const Context& ctx, const Json& v, const std::string& path, SpectrumUse) {
  return smooth(std::make_shared<spectral::PlanckSpectrum>(parse_temperature(ctx, v, path), 1.0));
}

SpectrumDesc parse_rayleigh_jeans(const Context& ctx, const Json& v, const std::string& path, SpectrumUse) {
  return smooth(std::make_shared<spectral::RayleighJeansSpectrum>(parse_temperature(ctx, v, path), 1.0));
}

// Reflectance line weights are equivalent widths in nm (integral of the reflectance over
// wavelength), so they are not bounded by 1; see docs/scene-format.md.
SpectrumDesc parse_lines(const Context& ctx, const Json& v, const std::string& path, SpectrumUse) {
  const std::string of = "[wavelength_nm, weight] pairs";
  read_array(ctx, v, path, of);
  if (v.empty()) ctx.fail(path, "expected a non-empty array of " + of + ", got an empty array");
  SpectrumDesc out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string p = index_path(path, i);
    const Json& line = v[i];
    if (!line.is_array() || line.size() != 2)
      ctx.fail(p, "expected a pair [wavelength_nm, weight], got " + describe_value(line));
    const double nm = read_number(ctx, line[0], index_path(p, 0), Range::greater(0));
    const double weight = read_number(ctx, line[1], index_path(p, 1), Range::closed(0, kMaxScale));
    out.lines.lines.push_back({nm * 1e-9, weight}); // stored in metres, like every wavelength in code
  }
  return out;
}

spectral::Extrapolation read_extrapolation(ObjectReader& r) {
  const Json* e = r.require("extrapolation", "\"zero\", \"clamp\" or \"error\" (how the spectrum continues "
                                             "beyond its table: lambda'/D leaves any finite range)");
  if (!e) {
    r.finish(); // throws: the missing key
    throw std::logic_error("unreachable: a missing key is an error");
  }
  const std::string v = read_choice(r.ctx(), *e, r.path_of("extrapolation"), {"zero", "clamp", "error"});
  return v == "zero" ? spectral::Extrapolation::Zero
                     : v == "clamp" ? spectral::Extrapolation::Clamp : spectral::Extrapolation::Error;
}

SpectrumDesc tabulated(const Context& ctx, const std::string& path, const SpectrumTable& t,
                       spectral::Extrapolation e, const std::string& label) {
  std::vector<double> lambda;
  for (double nm : t.nm)
    lambda.push_back(nm * 1e-9);
  SpectrumDesc d = smooth(std::make_shared<spectral::TabulatedSpectrum>(lambda, t.values, e, label));
  if (e == spectral::Extrapolation::Error) d.coverage = CoverageRequirement{path, t.nm.front(), t.nm.back()};
  (void)ctx;
  return d;
}

// {"table": {"file": "x.csv" | "values": [[nm, value], ...], "extrapolation": ...}}; a file
// is relative to the scene file's folder.
SpectrumDesc parse_table(const Context& ctx, const Json& v, const std::string& path, SpectrumUse use) {
  ObjectReader r(ctx, v, path);
  const double max_value = use == SpectrumUse::Reflectance ? 1.0 : std::numeric_limits<double>::infinity();
  const Json* file = r.find("file");
  const Json* values = r.find("values");
  if ((file != nullptr) == (values != nullptr))
    ctx.fail(path, "expected exactly one of \"file\" (a CSV of wavelength_nm,value) or \"values\" "
                   "([[nm, value], ...])");
  SpectrumTable t;
  std::string label;
  if (file) {
    const std::string name = read_string(ctx, *file, r.path_of("file"));
    const std::filesystem::path resolved = ctx.base_dir() / name;
    try {
      t = load_spectrum_table_file(resolved, max_value);
    } catch (const SpectrumTableError& err) {
      ctx.fail(r.path_of("file"), err.what());
    }
    label = "table " + name;
  } else {
    const std::string vp = r.path_of("values");
    read_array(ctx, *values, vp, "[nm, value] rows");
    for (size_t i = 0; i < values->size(); ++i) {
      const Json& row = (*values)[i];
      const std::string p = index_path(vp, i);
      if (!row.is_array() || row.size() != 2) ctx.fail(p, "expected a row [nm, value], got " + describe_value(row));
      const double nm = read_number(ctx, row[0], index_path(p, 0), Range::greater(0));
      if (!t.nm.empty() && !(nm > t.nm.back()))
        ctx.fail(index_path(p, 0), "expected wavelengths strictly increasing, got " + format_double(nm) + " after " +
                                       format_double(t.nm.back()));
      t.nm.push_back(nm);
      t.values.push_back(read_number(ctx, row[1], index_path(p, 1), Range::closed(0, max_value)));
    }
    if (t.nm.size() < 2) ctx.fail(vp, "expected at least two rows [nm, value], got " + std::to_string(t.nm.size()));
    label = "table " + path;
  }
  const spectral::Extrapolation e = read_extrapolation(r); // after the other keys: finish() reports them first
  r.finish();
  return tabulated(ctx, path, t, e, label);
}

// {"illuminant": {"name": "D65", "extrapolation": ...}} (the CIE table, 300-780 nm at 5 nm)
// or {"illuminant": {"name": "A"}} (CIE 015 eq. 4.1, defined at every wavelength).
SpectrumDesc parse_illuminant(const Context& ctx, const Json& v, const std::string& path, SpectrumUse) {
  ObjectReader r(ctx, v, path);
  const Json* n = r.require("name", "\"D65\" or \"A\"");
  if (!n) {
    r.finish(); // throws: the missing key
    throw std::logic_error("unreachable: a missing key is an error");
  }
  const std::string name = read_choice(ctx, *n, r.path_of("name"), {"D65", "A"});
  if (name == "A") {
    if (r.has("extrapolation"))
      ctx.fail(r.path_of("extrapolation"),
               "illuminant A is defined by its formula at every wavelength; remove extrapolation");
    r.finish();
    return smooth(std::make_shared<spectral::CieIlluminantA>());
  }
  const spectral::Extrapolation e = read_extrapolation(r);
  r.finish();
  SpectrumTable t;
  try {
    t = load_spectrum_table_file(spectral::find_data_file("cie_d65_5nm.csv"),
                                 std::numeric_limits<double>::infinity());
  } catch (const std::exception& err) {
    ctx.fail(path, std::string("cannot load the CIE D65 table: ") + err.what());
  }
  return tabulated(ctx, path, t, e, "CIE D65 (table)");
}

// {"rgb": [r, g, b]} in linear Rec.709 (spectral/rgb_upsampling.h). A reflectance takes
// components in [0, 1] and is the upsampled reflectance; a light's rgb is a colour (its
// illuminance sets the brightness): the upsampled chromaticity times D65; an emitter's or the
// background's rgb is a radiance in the output's units (Y in cd/m^2): the upsampled
// chromaticity times D65, scaled so that the colour at rest is rgb.
SpectrumDesc parse_rgb(const Context& ctx, const Json& v, const std::string& path, SpectrumUse use) {
  if (!v.is_array() || v.size() != 3)
    ctx.fail(path, "expected an array [r, g, b] of three numbers (linear Rec.709), got " + describe_value(v));
  const Range range = use == SpectrumUse::Reflectance ? Range::closed(0, 1) : Range::closed(0, kMaxScale);
  glm::dvec3 rgb;
  for (int k = 0; k < 3; ++k)
    rgb[k] = read_number(ctx, v[std::size_t(k)], index_path(path, std::size_t(k)), range);
  if (use == SpectrumUse::Light && !(std::max({rgb.x, rgb.y, rgb.z}) > 0.0))
    ctx.fail(path, "expected a light colour with a component > 0, got [0, 0, 0]");
  try {
    if (use == SpectrumUse::Reflectance)
      return smooth(std::make_shared<spectral::RgbReflectanceSpectrum>(spectral::fit_rgb_reflectance(rgb), rgb));
    if (use == SpectrumUse::Light) return smooth(spectral::rgb_illuminant_spectrum(rgb));
    return smooth(spectral::rgb_radiance_spectrum(rgb));
  } catch (const std::runtime_error& err) { // the D65 or CIE table is missing
    ctx.fail(path, std::string("cannot upsample the rgb colour: ") + err.what());
  }
}

// The forms, in the order messages list them.
constexpr SpectrumForm kForms[] = {
    {nullptr, kEmission | kReflectance, "a number >= 0", "a number in [0, 1]", parse_grey},
    {"planck", kEmission | kLight, "{\"planck\": {\"temperature_K\": T}}", nullptr, parse_planck},
    {"rayleigh_jeans", kEmission | kLight, "{\"rayleigh_jeans\": {\"temperature_K\": T}}", nullptr,
     parse_rayleigh_jeans},
    {"lines_nm", kEmission | kReflectance, "{\"lines_nm\": [[nm, weight], ...]}",
     "{\"lines_nm\": [[nm, equivalent width in nm >= 0], ...]}", parse_lines},
    {"table", kEmission | kReflectance | kLight,
     "{\"table\": {\"file\" or \"values\", \"extrapolation\"}}", nullptr, parse_table},
    {"illuminant", kEmission | kLight, "{\"illuminant\": {\"name\": \"D65\" or \"A\"}}", nullptr,
     parse_illuminant},
    {"rgb", kEmission | kReflectance | kLight, "{\"rgb\": [r, g, b]}", "{\"rgb\": [r, g, b] in [0, 1]}",
     parse_rgb},
};

bool accepts(const SpectrumForm& f, SpectrumUse use) { return (f.uses & bit(use)) != 0; }

// "A, B or C": the forms a place accepts, for messages.
std::string forms(SpectrumUse use) {
  std::vector<std::string> texts;
  for (const SpectrumForm& f : kForms)
    if (accepts(f, use))
      texts.emplace_back(use == SpectrumUse::Reflectance && f.reflectance_text ? f.reflectance_text : f.text);
  std::string out;
  for (std::size_t i = 0; i < texts.size(); ++i)
    out += (i == 0 ? "" : i + 1 == texts.size() ? " or " : ", ") + texts[i];
  return out;
}

// Why a place does not take a form it knows: lights need a smooth shape (the lux value
// sets the scale), reflectances are bounded (no radiance shapes).
std::string rejection(const std::string& key, SpectrumUse use) {
  if (use == SpectrumUse::Light) return "lights need a smooth spectrum shape; use " + forms(use);
  if (use == SpectrumUse::Reflectance)
    return "a reflectance cannot be a \"" + key + "\" spectrum; use " + forms(use);
  return "\"" + key + "\" spectra are not accepted here; use " + forms(use);
}

} // namespace

SpectrumDesc parse_spectrum(const Context& ctx, const Json& v, const std::string& path, SpectrumUse use) {
  if (v.is_number())
    for (const SpectrumForm& f : kForms)
      if (!f.key && accepts(f, use)) return f.parse(ctx, v, path, use);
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
  const std::string body_path = key_path(path, key);
  for (const SpectrumForm& f : kForms) {
    if (!f.key || key != f.key) continue;
    if (!f.parse) ctx.fail(body_path, "\"" + key + "\" spectra are not supported yet; use " + forms(use));
    if (!accepts(f, use)) ctx.fail(body_path, rejection(key, use));
    return f.parse(ctx, v.begin().value(), body_path, use);
  }
  ctx.fail(body_path, "unknown spectrum type; expected " + forms(use));
}

} // namespace relray::scene::detail
