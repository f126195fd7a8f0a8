// The sections that configure rather than describe the scene: units, render, output.
#include "sections.h"

#include "relray/scene/limits.h"

#include <algorithm>

namespace relray::scene::detail {

double parse_units(const Context& ctx, const Json& v, const std::string& path) {
  ObjectReader r(ctx, v, path);
  const double length_m = r.number("length_m", Range::greater(0), 1.0);
  r.finish();
  return length_m;
}

RenderOptions parse_render(const Context& ctx, const Json& v, const std::string& path) {
  ObjectReader r(ctx, v, path);
  RenderOptions opt;
  opt.spp = int(r.integer("spp", 1, kMaxSpp, 16));
  opt.replicas = int(r.integer("replicas", 1, kMaxReplicas, 4));
  if (const Json* s = r.find("seed")) opt.seed = read_uint64(ctx, *s, r.path_of("seed"));

  if (const Json* e = r.find("effects")) {
    ObjectReader er(ctx, *e, r.path_of("effects"));
    opt.effects.aberration = er.boolean("aberration", true);
    opt.effects.doppler = er.boolean("doppler", true);
    opt.effects.searchlight = er.boolean("searchlight", true);
    er.finish();
  }

  if (const Json* s = r.find("spectral")) {
    ObjectReader sr(ctx, *s, r.path_of("spectral"));
    if (const Json* m = sr.find("method")) {
      // "auto": exact closed forms per spectrum where they exist (same quadrature);
      // "exact" (alias "quadrature"): direct quadrature of every smooth spectrum.
      const std::string method = read_choice(ctx, *m, sr.path_of("method"), {"auto", "exact", "quadrature"});
      opt.spectral.method = method == "auto" ? SpectralMethod::Auto : SpectralMethod::Exact;
    }
    opt.spectral.samples = int(sr.integer("samples", 2, kMaxSpectralSamples, 128));
    sr.finish();
  }
  if (const Json* o = r.find("observer"))
    opt.observer =
        read_choice(ctx, *o, r.path_of("observer"), {"cie1931_2deg", "cie1964_10deg"}) == "cie1931_2deg"
            ? ColourObserver::Cie1931_2deg
            : ColourObserver::Cie1964_10deg;
  r.finish();
  return opt;
}

namespace {

// output.spectral_wavelengths: a list of nm, or {"from", "to", "step"} (both ends
// included where the step lands on "to"). Increasing, distinct to the channel names' 1e-6 nm.
std::vector<double> parse_wavelengths(const Context& ctx, const Json& v, const std::string& path) {
  std::vector<double> nm;
  if (v.is_object()) {
    ObjectReader r(ctx, v, path);
    const double from = r.number("from", Range::greater(0));
    const double to = r.number("to", Range::greater(0));
    const double step = r.number("step", Range::greater(0));
    r.finish();
    if (to < from)
      ctx.fail(r.path_of("to"),
               "expected \"to\" >= \"from\" (" + format_double(from) + "), got " + format_double(to));
    const double count = std::floor((to - from) / step * (1.0 + 1e-12)) + 1.0;
    if (count > double(kMaxSpectralWavelengths))
      ctx.fail(path, "expected at most " + std::to_string(kMaxSpectralWavelengths) + " wavelengths, got " +
                         format_double(count));
    for (long long i = 0; i < (long long)count; ++i)
      nm.push_back(from + double(i) * step);
  } else {
    read_array(ctx, v, path, "wavelengths in nm, or an object {\"from\", \"to\", \"step\"}");
    if (v.empty()) ctx.fail(path, "expected at least one wavelength, got an empty list");
    if (v.size() > size_t(kMaxSpectralWavelengths))
      ctx.fail(path, "expected at most " + std::to_string(kMaxSpectralWavelengths) + " wavelengths, got " +
                         std::to_string(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) {
      nm.push_back(read_number(ctx, v[i], index_path(path, i), Range::greater(0)));
      if (i > 0 && !(nm[i] > nm[i - 1]))
        ctx.fail(index_path(path, i), "expected wavelengths in increasing order, got " +
                                          format_double(nm[i]) + " after " + format_double(nm[i - 1]));
    }
  }
  for (size_t i = 1; i < nm.size(); ++i)
    if (!(nm[i] - nm[i - 1] >= 1e-6))
      ctx.fail(path,
               "expected wavelengths at least 1e-6 nm apart (the channel names have six decimals), got " +
                   format_double(nm[i - 1]) + " and " + format_double(nm[i]));
  return nm;
}

} // namespace

OutputDesc parse_output(const Context& ctx, const Json& v, const std::string& path,
                        const std::filesystem::path& base_dir) {
  ObjectReader r(ctx, v, path);
  r.planned("display", "display images are not supported yet");
  OutputDesc out;
  if (const Json* e = r.find("exr")) {
    const std::string exr = read_string(ctx, *e, r.path_of("exr"));
    if (exr.empty()) ctx.fail(r.path_of("exr"), "expected a non-empty file path, got an empty string");
    out.exr = exr;
  }
  // Relative to the scene file, so that a scene renders to the same place from any
  // working directory; absolute paths are kept as given.
  if (out.exr.is_relative()) out.exr = (base_dir / out.exr).lexically_normal();

  if (const Json* c = r.find("colorspace"))
    out.colorspace = read_choice(ctx, *c, r.path_of("colorspace"), {"rec709", "acescg"}) == "rec709"
                         ? OutputColourSpace::Rec709
                         : OutputColourSpace::AcesCg;

  if (const Json* a = r.find("aovs")) {
    const std::string ap = r.path_of("aovs");
    read_array(ctx, *a, ap, "AOV names");
    for (std::size_t i = 0; i < a->size(); ++i) {
      std::vector<const char*> keys;
      for (Aov k : all_aovs())
        keys.push_back(to_string(k));
      const std::string name = read_choice(ctx, (*a)[i], index_path(ap, i), keys);
      const Aov aov = *aov_from_string(name);
      if (std::find(out.aovs.begin(), out.aovs.end(), aov) != out.aovs.end())
        ctx.fail(index_path(ap, i), "duplicate AOV \"" + name + "\" (each AOV may be listed once)");
      out.aovs.push_back(aov);
    }
  }
  if (const Json* c = r.find("compression")) {
    std::vector<const char*> names;
    for (ExrCompression k : all_compressions())
      names.push_back(to_string(k));
    out.compression = *compression_from_string(read_choice(ctx, *c, r.path_of("compression"), names));
  }
  if (r.find("lossy")) out.lossy = r.boolean("lossy");
  if (r.find("half_aovs")) out.half_aovs = r.boolean("half_aovs");
  if (r.find("cryptomatte_depth")) {
    out.cryptomatte_depth = int(r.integer("cryptomatte_depth", 1, kMaxCryptomatteDepth));
    if (std::none_of(out.aovs.begin(), out.aovs.end(), is_cryptomatte))
      ctx.fail(r.path_of("cryptomatte_depth"),
               "needs a Cryptomatte AOV in output.aovs (cryptomatte_object or cryptomatte_material)");
  }
  if (const Json* e = r.find("spectral_exr")) {
    const std::string se = read_string(ctx, *e, r.path_of("spectral_exr"));
    if (se.empty())
      ctx.fail(r.path_of("spectral_exr"), "expected a non-empty file path, got an empty string");
    out.spectral_exr = std::filesystem::path(se).is_relative() ? (base_dir / se).lexically_normal()
                                                               : std::filesystem::path(se);
  }
  if (const Json* w = r.find("spectral_wavelengths"))
    out.spectral_wavelengths_nm = parse_wavelengths(ctx, *w, r.path_of("spectral_wavelengths"));
  else
    for (int nm = 360; nm <= 830; nm += 10)
      out.spectral_wavelengths_nm.push_back(nm);
  if (const std::string why = lossy_refusal(out); !why.empty()) ctx.fail(r.path_of("compression"), why);
  r.finish();
  return out;
}

} // namespace relray::scene::detail

namespace relray::scene {

std::string lossy_refusal(const OutputDesc& out) {
  if (!is_lossy(out.compression)) return {};
  const std::string name = to_string(out.compression);
  if (!out.lossy)
    return name +
           " is lossy, for preview files only: set output.lossy: true to ask for it (or use a lossless "
           "compression: none, rle, zips, zip, piz)";
  if (!out.aovs.empty())
    return name +
           " is lossy, for preview files of colour only: not with output.aovs (ids, depth and the other "
           "AOVs are data, written losslessly)";
  if (!out.spectral_exr.empty())
    return name + " is lossy, for preview files of colour only: not with a spectral EXR";
  return {};
}

} // namespace relray::scene
