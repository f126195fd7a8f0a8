// Lights, materials and the background: everything that says how much light leaves a
// direction.
#include "sections.h"

#include "relray/scene/limits.h"

namespace relray::scene::detail {

namespace {

// The "type" member that selects an object's model, and so the keys it reads: read
// first and required at once (no other key can be judged without it).
std::string read_type(ObjectReader& r, std::initializer_list<const char*> types) {
  std::string list;
  for (const char* t : types)
    list += (list.empty() ? "\"" : ", \"") + std::string(t) + "\"";
  const Json* t = r.find("type");
  if (!t) r.ctx().fail(r.path_of("type"), "missing required key (expected one of " + list + ")");
  return read_choice(r.ctx(), *t, r.path_of("type"), types);
}

} // namespace

std::string effective_json(const Context& ctx, const Json& v) {
  // A spectrum table's "file" resolves against the scene file's folder (spectrum_parser.cpp):
  // made absolute here, so that the JSON means the same wherever it is read again.
  struct Walk {
    const Context& ctx;
    Json operator()(const Json& j) const {
      if (j.is_array()) {
        Json out = Json::array();
        for (const Json& e : j)
          out.push_back((*this)(e));
        return out;
      }
      if (!j.is_object()) return j;
      Json out = Json::object();
      for (auto it = j.begin(); it != j.end(); ++it) {
        Json e = (*this)(it.value());
        if (it.key() == "table" && e.is_object() && e.contains("file") && e["file"].is_string()) {
          const std::filesystem::path f(e["file"].get<std::string>());
          if (f.is_relative()) e["file"] = (ctx.base_dir() / f).lexically_normal().string();
        }
        out[it.key()] = std::move(e);
      }
      return out;
    }
  };
  return Walk{ctx}(v).dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::vector<LightDesc> parse_lights(const Context& ctx, const Json& v, const std::string& path) {
  read_array(ctx, v, path, "light objects");
  std::vector<LightDesc> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    ObjectReader r(ctx, v[i], index_path(path, i));
    read_type(r, {"directional"});
    LightDesc light;
    light.direction_to_light = r.direction("direction_to_light");
    if (const Json* s = r.require("spectrum", "{\"planck\": ...} or {\"rayleigh_jeans\": ...}"))
      light.spectrum = parse_spectrum(ctx, *s, r.path_of("spectrum"), SpectrumUse::Light);
    light.illuminance_lux = r.number("illuminance_lux", Range::open(0, kMaxScale), 1000.0);
    r.finish();
    light.json = effective_json(ctx, v[i]);
    out.push_back(std::move(light));
  }
  return out;
}

std::vector<MaterialDesc> parse_materials(const Context& ctx, const Json& v, const std::string& path) {
  if (!v.is_object())
    ctx.fail(path, "expected an object mapping material names to materials, got " + describe_value(v));
  std::vector<MaterialDesc> out;
  // nlohmann keeps object keys sorted, so material indices follow name order: stable
  // under reformatting of the file.
  for (const auto& [name, body] : v.items()) {
    const std::string p = key_path(path, name);
    if (name.empty()) ctx.fail(p, "a material name must not be empty");
    ObjectReader r(ctx, body, p);
    MaterialDesc m;
    m.name = name;
    if (read_type(r, {"lambert", "emitter"}) == "lambert") {
      m.type = MaterialDesc::Type::Lambert;
      if (const Json* s = r.require("reflectance", "a number in [0, 1] or {\"lines_nm\": ...}"))
        m.spectrum = parse_spectrum(ctx, *s, r.path_of("reflectance"), SpectrumUse::Reflectance);
    } else {
      m.type = MaterialDesc::Type::Emitter;
      if (const Json* s = r.require("spectrum", "a spectrum"))
        m.spectrum = parse_spectrum(ctx, *s, r.path_of("spectrum"), SpectrumUse::Emission);
      m.scale = r.number("scale", Range::closed(0, kMaxScale), 1.0);
    }
    r.finish();
    m.json = effective_json(ctx, body);
    out.push_back(std::move(m));
  }
  return out;
}

BackgroundDesc parse_background(const Context& ctx, const Json& v, const std::string& path) {
  ObjectReader r(ctx, v, path);
  BackgroundDesc bg;
  if (const Json* s = r.find("spectrum"))
    bg.spectrum = parse_spectrum(ctx, *s, r.path_of("spectrum"), SpectrumUse::Emission);
  bg.scale = r.number("scale", Range::closed(0, kMaxScale), 1.0);
  r.finish();
  bg.json = effective_json(ctx, v);
  return bg;
}

} // namespace relray::scene::detail
